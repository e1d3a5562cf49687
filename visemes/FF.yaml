# /f/ /v/: the upper lip lifts to bare the upper incisors; the lower lip is drawn up and back
# so that its inner edge lies against the incisors' edge, just below and in front of it; the
# jaw nearly closed (1 degree; the MRI guide: 1.5 for labiodentals).
# Parameters (cm, degrees): jaw = 1, U = 0.15, H = 0.083, Ho = -0.05, W = 0.05, C = -0.05, Pu = 0.02, Pl = -0.3, Pil = -0.21, Pc = -0.08
# Authored with the recipe of docs/visemes.md ("How the library was authored"): lip
# targets are relative to the jaw, the opening's shape authored in place.
name: FF
phonemes: [f, v]
description: 'labiodentals /f v/: the lower lip tucked up and back under the upper teeth'
source: 'chosen, after the thesis (§5: the upper teeth bite the lower lip lightly) and an MRI-fitted articulatory model (one speaker; guide values: labiodental jaw angle -1.5 deg, lip protrusion -0.1 cm)'
mirror: true
method: min-energy
jaw: {angle: 1}
stages:
  outer:
    outer.0: [~, 0.12, 0.02]
    outer.1: [0.004, 0.119, 0.019]
    outer.2: [0.011, 0.113, 0.015]
    outer.3: [0.021, 0.093, -0.003]
    outer.4: [0.034, 0.06, -0.038]
    outer.5: [0.05, 0.034, -0.077]
    outer.6: [0.034, 0.137, -0.212]
    outer.7: [0.021, 0.195, -0.269]
    outer.8: [0.011, 0.222, -0.291]
    outer.9: [0.004, 0.23, -0.299]
    outer.10: [~, 0.231, -0.3]
  inner:
    inner.0: [~, 0.15, 0.02]
    inner.1: [0.002, 0.15, 0.02]
    inner.2: [0.006, 0.147, 0.018]
    inner.3: [0.012, 0.139, 0.013]
    inner.4: [0.019, 0.123, 0.001]
    inner.5: [0.028, 0.096, -0.022]
    inner.6: [0.038, 0.062, -0.053]
    inner.7: [0.05, 0.034, -0.089]
    inner.8: [0.031, 0.069, -0.089]
    inner.9: [0.015, 0.088, -0.462]
    inner.10: [0.006, 0.094, -0.503]
    inner.11: [~, 0.095, -0.51]
