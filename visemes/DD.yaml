# /t/ /d/: lips a little apart, the jaw turned 2 degrees; the tongue's tip up at the
# alveolar ridge behind the upper incisors, hidden by them.
# Parameters (cm, degrees): jaw = 2, U = 0.1, H = 0.4, W = 0.1, C = -0.05, Pu = 0, Pl = 0, Pc = -0.05
# Authored with the recipe of docs/visemes.md ("How the library was authored"): lip
# targets are relative to the jaw, the opening's shape authored in place.
name: DD
phonemes: [t, d]
description: 'alveolar stops /t d/: lips slightly open and relaxed, tongue tip up at the ridge'
source: 'chosen, after the thesis (§2.2: /t/ differs from /p/ only slightly; §5: a static consonant)'
mirror: true
method: min-energy
jaw: {angle: 2}
stages:
  outer:
    outer.0: [~, 0.08, 0]
    outer.1: [0.007, 0.079, 0]
    outer.2: [0.021, 0.075, -0.003]
    outer.3: [0.041, 0.063, -0.021]
    outer.4: [0.068, 0.057, -0.047]
    outer.5: [0.1, 0.117, -0.035]
    outer.6: [0.068, 0.027, -0.048]
    outer.7: [0.041, -0.016, -0.022]
    outer.8: [0.021, -0.033, -0.004]
    outer.9: [0.007, -0.038, 0]
    outer.10: [~, -0.039, 0]
  inner:
    inner.0: [~, 0.1, 0]
    inner.1: [0.005, 0.1, 0]
    inner.2: [0.012, 0.098, -0.001]
    inner.3: [0.024, 0.092, -0.005]
    inner.4: [0.038, 0.082, -0.017]
    inner.5: [0.056, 0.07, -0.036]
    inner.6: [0.076, 0.071, -0.058]
    inner.7: [0.1, 0.118, -0.067]
    inner.8: [0.063, 0.015, -0.045]
    inner.9: [0.031, -0.031, -0.011]
    inner.10: [0.012, -0.042, -0.001]
    inner.11: [~, -0.044, 0]
  tongue:
    tongue.tip: [~, 1.006, 0.144]
    tongue.blade: [~, 0.751, ~]
