# The mid front vowel /e/ as in "bed": half the opening of /a/ (the jaw turned 3.5 degrees),
# lips spread (each corner 0.25 cm out), no protrusion (the MRI guide: 0.01 cm).
# Parameters (cm, degrees): jaw = 3.5, U = 0.2, H = 0.7, W = 0.25, C = -0.05, Pu = 0, Pl = -0.03, Pc = -0.1, prof = 3
# Authored with the recipe of docs/visemes.md ("How the library was authored"): lip
# targets are relative to the jaw, the opening's shape authored in place.
name: E
phonemes: [EH, EY, e]
description: 'mid vowel /e/ as in "bed": jaw half open, lips spread'
source: 'chosen, after an MRI-fitted articulatory model (one speaker; guide values: /e/ jaw angle two thirds of /a/, lip protrusion 0.01 cm, vertical lip distance 0.54 cm vs 0.69 for /a/)'
mirror: true
method: min-energy
jaw: {angle: 3.5}
stages:
  outer:
    outer.0: [~, 0.16, 0]
    outer.1: [0.018, 0.159, -0.001]
    outer.2: [0.053, 0.151, -0.008]
    outer.3: [0.103, 0.133, -0.047]
    outer.4: [0.17, 0.128, -0.105]
    outer.5: [0.25, 0.242, -0.01]
    outer.6: [0.17, 0.062, -0.124]
    outer.7: [0.104, -0.024, -0.076]
    outer.8: [0.053, -0.059, -0.038]
    outer.9: [0.018, -0.07, -0.03]
    outer.10: [~, -0.071, -0.03]
  inner:
    inner.0: [~, 0.2, 0]
    inner.1: [0.011, 0.2, 0]
    inner.2: [0.031, 0.199, -0.002]
    inner.3: [0.059, 0.196, -0.012]
    inner.4: [0.095, 0.188, -0.04]
    inner.5: [0.139, 0.179, -0.085]
    inner.6: [0.191, 0.183, -0.128]
    inner.7: [0.25, 0.243, -0.131]
    inner.8: [0.156, -0.064, -0.119]
    inner.9: [0.077, -0.098, -0.052]
    inner.10: [0.031, -0.085, -0.031]
    inner.11: [~, -0.08, -0.03]
