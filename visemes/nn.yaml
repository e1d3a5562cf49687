# /n/: the lips as for /l/ (the thesis: the two look alike from outside) but the jaw
# less open (2 degrees); the tongue's tip up at the alveolar ridge, hidden behind the upper
# incisors, the blade raised toward it.
# Parameters (cm, degrees): jaw = 2, U = 0.1, H = 0.45, W = 0.08, C = -0.05, Pu = 0, Pl = 0, Pc = -0.05
# Authored with the recipe of docs/visemes.md ("How the library was authored"): lip
# targets are relative to the jaw, the opening's shape authored in place.
name: nn
phonemes: [n]
description: '/n/: lips slightly open, the tongue flat with its blade raised (the thesis tells n from l by the tongue)'
source: 'chosen, after the thesis (§5: /l/ and /n/ look alike on the lips; /n/ has the tongue flat)'
mirror: true
method: min-energy
jaw: {angle: 2}
stages:
  outer:
    outer.0: [~, 0.08, 0]
    outer.1: [0.006, 0.079, 0]
    outer.2: [0.017, 0.075, -0.003]
    outer.3: [0.033, 0.063, -0.018]
    outer.4: [0.054, 0.057, -0.042]
    outer.5: [0.08, 0.117, -0.041]
    outer.6: [0.054, 0, -0.043]
    outer.7: [0.033, -0.057, -0.019]
    outer.8: [0.017, -0.081, -0.003]
    outer.9: [0.006, -0.088, 0]
    outer.10: [~, -0.089, 0]
  inner:
    inner.0: [~, 0.1, 0]
    inner.1: [0.004, 0.1, 0]
    inner.2: [0.01, 0.098, -0.001]
    inner.3: [0.019, 0.092, -0.005]
    inner.4: [0.03, 0.082, -0.015]
    inner.5: [0.045, 0.07, -0.032]
    inner.6: [0.061, 0.071, -0.052]
    inner.7: [0.08, 0.118, -0.064]
    inner.8: [0.05, -0.016, -0.04]
    inner.9: [0.025, -0.076, -0.01]
    inner.10: [0.01, -0.091, -0.001]
    inner.11: [~, -0.094, 0]
  tongue:
    tongue.tip: [~, 1.006, 0.144]
    tongue.blade: [~, 0.751, ~]
