# The close front vowel /i/: the widest mouth of the library (each corner 0.42 cm out), a
# narrow opening with the teeth close (the jaw turned 2 degrees), lips drawn back a little
# (the MRI guide: protrusion -0.02 cm), corners slightly up.
# Parameters (cm, degrees): jaw = 2, U = 0.1, H = 0.4, W = 0.42, C = 0.04, Pu = -0.03, Pl = -0.05, Pc = -0.15
# Authored with the recipe of docs/visemes.md ("How the library was authored"): lip
# targets are relative to the jaw, the opening's shape authored in place.
name: ih
phonemes: [IH, IY, y, i]
description: 'close front vowel /i/ as in "beet": lips spread wide, teeth close, corners back'
source: 'chosen, after an MRI-fitted articulatory model (one speaker; guide values: /i/ the smallest jaw angle, lip protrusion -0.02 cm; Rhubarb''s B shape for EE: slightly open, clenched teeth)'
mirror: true
method: min-energy
jaw: {angle: 2}
stages:
  outer:
    outer.0: [~, 0.08, -0.03]
    outer.1: [0.031, 0.08, -0.031]
    outer.2: [0.089, 0.079, -0.042]
    outer.3: [0.174, 0.078, -0.103]
    outer.4: [0.285, 0.098, -0.18]
    outer.5: [0.42, 0.207, 0.075]
    outer.6: [0.285, 0.068, -0.195]
    outer.7: [0.174, -0.001, -0.125]
    outer.8: [0.089, -0.029, -0.063]
    outer.9: [0.031, -0.038, -0.051]
    outer.10: [~, -0.039, -0.05]
  inner:
    inner.0: [~, 0.1, -0.03]
    inner.1: [0.019, 0.1, -0.03]
    inner.2: [0.052, 0.099, -0.032]
    inner.3: [0.099, 0.097, -0.048]
    inner.4: [0.16, 0.095, -0.093]
    inner.5: [0.234, 0.098, -0.159]
    inner.6: [0.321, 0.123, -0.212]
    inner.7: [0.42, 0.208, -0.154]
    inner.8: [0.263, 0.05, -0.193]
    inner.9: [0.129, -0.022, -0.086]
    inner.10: [0.052, -0.041, -0.052]
    inner.11: [~, -0.044, -0.05]
