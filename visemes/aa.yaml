# The open vowel /a/: the jaw turned 7 degrees (1.1 cm of incisor opening; connected
# speech reaches 10-15 mm for low vowels), lips relaxed and a little apart beyond it.
# Parameters (cm, degrees): jaw = 7, U = 0.3, H = 1.35, W = 0.08, C = -0.1, Pu = 0.1, Pl = 0.05, Pc = -0.05, prof = 3
# Authored with the recipe of docs/visemes.md ("How the library was authored"): lip
# targets are relative to the jaw, the opening's shape authored in place.
name: aa
phonemes: [AA, AE, AH, AW, AX, AY, a]
description: 'open vowel /a/ as in "father": the jaw wide open, lips relaxed, corners slightly out and down'
source: 'chosen, after Stevens 1998 (lip opening height up to 20 mm) and an MRI-fitted articulatory model (one speaker; guide values: /a/ the widest jaw angle of the unrounded vowels, protrusion 0.17 cm)'
mirror: true
method: min-energy
jaw: {angle: 7}
stages:
  outer:
    outer.0: [~, 0.24, 0.1]
    outer.1: [0.006, 0.238, 0.099]
    outer.2: [0.017, 0.226, 0.092]
    outer.3: [0.033, 0.2, 0.065]
    outer.4: [0.054, 0.211, 0.012]
    outer.5: [0.08, 0.478, -0.041]
    outer.6: [0.054, 0.142, -0.016]
    outer.7: [0.033, -0.019, 0.023]
    outer.8: [0.017, -0.084, 0.045]
    outer.9: [0.006, -0.103, 0.049]
    outer.10: [~, -0.106, 0.05]
  inner:
    inner.0: [~, 0.3, 0.1]
    inner.1: [0.004, 0.3, 0.1]
    inner.2: [0.01, 0.298, 0.098]
    inner.3: [0.019, 0.292, 0.09]
    inner.4: [0.03, 0.282, 0.07]
    inner.5: [0.045, 0.275, 0.037]
    inner.6: [0.061, 0.309, -0.01]
    inner.7: [0.08, 0.48, -0.064]
    inner.8: [0.05, -0.098, -0.009]
    inner.9: [0.025, -0.157, 0.036]
    inner.10: [0.01, -0.129, 0.048]
    inner.11: [~, -0.119, 0.05]
