# /s/ /z/: the teeth almost together (the jaw turned 0.8 degrees), the lips parted just
# enough to show them, slightly spread; the tongue's tip up toward the ridge, behind the teeth.
# Parameters (cm, degrees): jaw = 0.8, U = 0.1, H = 0.22, W = 0.15, C = -0.02, Pu = 0, Pl = 0, Pc = -0.05
# Authored with the recipe of docs/visemes.md ("How the library was authored"): lip
# targets are relative to the jaw, the opening's shape authored in place.
name: SS
phonemes: [s, z]
description: 'sibilants /s z/: teeth nearly closed, lips slightly apart and spread'
source: 'chosen, after the thesis (§5: /s/ and /z/ need the teeth closed) and Rhubarb''s B shape (slightly open, clenched teeth)'
mirror: true
method: min-energy
jaw: {angle: 0.8}
stages:
  outer:
    outer.0: [~, 0.08, 0]
    outer.1: [0.011, 0.079, 0]
    outer.2: [0.032, 0.076, -0.004]
    outer.3: [0.062, 0.065, -0.027]
    outer.4: [0.102, 0.049, -0.059]
    outer.5: [0.15, 0.047, -0.016]
    outer.6: [0.102, -0.021, -0.061]
    outer.7: [0.062, -0.056, -0.029]
    outer.8: [0.032, -0.07, -0.005]
    outer.9: [0.011, -0.075, 0]
    outer.10: [~, -0.075, 0]
  inner:
    inner.0: [~, 0.1, 0]
    inner.1: [0.007, 0.1, 0]
    inner.2: [0.019, 0.098, -0.001]
    inner.3: [0.035, 0.094, -0.006]
    inner.4: [0.057, 0.084, -0.022]
    inner.5: [0.083, 0.07, -0.047]
    inner.6: [0.115, 0.053, -0.072]
    inner.7: [0.15, 0.047, -0.074]
    inner.8: [0.094, -0.03, -0.057]
    inner.9: [0.046, -0.066, -0.014]
    inner.10: [0.019, -0.076, -0.001]
    inner.11: [~, -0.077, 0]
