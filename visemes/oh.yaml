# /o/ as in "toe": rounded, forward and open: the jaw turned 6 degrees (the MRI guide:
# 6.1), a rounded opening wider and taller than /u/'s, lips 0.5 cm forward.
# Not the thesis's /o/ (Liu 2005, §4): its numbers, literally applied on this mesh, fold the
# inner corners and cross the lips there by 0.9 mm (the inner corner 0.82 cm in, 0.34 cm further
# than the outer corner beside it), protrude the lips only 0.23 cm where a rounded /o/ protrudes
# about 0.7, and move the chin's skin back instead of turning a jaw; tests/test_face_fe.py keeps
# the worked example reproducible (docs/visemes.md).
# Parameters (cm, degrees): jaw = 6, U = 0.15, H = 0.95, W = -0.5, Wi = -0.75, C = -0.2, Pu = 0.52, Pl = 0.6, Pc = 0.2, Pi = 0.1, a = 1
# Authored with the recipe of docs/visemes.md ("How the library was authored"): lip
# targets are relative to the jaw, the opening's shape authored in place.
name: oh
phonemes: [AO, OW, OY, o]
description: '/o/ as in "toe": lips rounded and pushed forward, corners drawn in about 0.5 cm, the lower lip and the jaw down about 1 cm.'
source: 'chosen, after an MRI-fitted articulatory model (one speaker; guide values: /o/ jaw angle 6.09 deg, lip protrusion 0.74 cm) and the thesis''s /o/ (Liu 2005, §4: corners drawn in about 0.5 cm, the lower lip down about 1 cm)'
mirror: true
method: min-energy
jaw: {angle: 6}
stages:
  outer:
    outer.0: [~, 0.12, 0.52]
    outer.1: [-0.037, 0.118, 0.518]
    outer.2: [-0.106, 0.107, 0.51]
    outer.3: [-0.207, 0.081, 0.516]
    outer.4: [-0.339, 0.082, 0.499]
    outer.5: [-0.5, 0.297, 0.287]
    outer.6: [-0.339, 0.183, 0.549]
    outer.7: [-0.207, 0.139, 0.588]
    outer.8: [-0.106, 0.124, 0.587]
    outer.9: [-0.037, 0.121, 0.598]
    outer.10: [~, 0.12, 0.6]
  inner:
    inner.0: [~, 0.15, 0.62]
    inner.1: [-0.034, 0.149, 0.619]
    inner.2: [-0.093, 0.145, 0.614]
    inner.3: [-0.177, 0.132, 0.601]
    inner.4: [-0.285, 0.108, 0.61]
    inner.5: [-0.417, 0.08, 0.623]
    inner.6: [-0.573, 0.056, 0.597]
    inner.7: [-0.75, 0.299, 0.454]
    inner.8: [-0.469, 0.305, 0.669]
    inner.9: [-0.231, 0.125, 0.677]
    inner.10: [-0.093, 0.11, 0.692]
    inner.11: [~, 0.108, 0.7]
