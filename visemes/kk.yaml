# /k/ /g/ /ŋ/ and /h/: lips open ~0.6 cm, slightly spread, the jaw turned 3 degrees; the back
# of the tongue raised toward the soft palate, the tip staying low behind the lower incisors.
# Parameters (cm, degrees): jaw = 3, U = 0.1, H = 0.5, W = 0.1, C = -0.05, Pu = 0, Pl = 0, Pc = -0.05
# Authored with the recipe of docs/visemes.md ("How the library was authored"): lip
# targets are relative to the jaw, the opening's shape authored in place.
name: kk
phonemes: [g, k, ng, HH, h]
description: 'velars /k g ŋ/ and /h/: jaw and lips open a little, the tongue back raised'
source: 'chosen, after the thesis (§5: /k/ and /h/ are static consonants that change the lips little)'
mirror: true
method: min-energy
jaw: {angle: 3}
stages:
  outer:
    outer.0: [~, 0.08, 0]
    outer.1: [0.007, 0.079, 0]
    outer.2: [0.021, 0.075, -0.003]
    outer.3: [0.041, 0.066, -0.021]
    outer.4: [0.068, 0.075, -0.047]
    outer.5: [0.1, 0.2, -0.035]
    outer.6: [0.068, 0.104, -0.048]
    outer.7: [0.041, 0.062, -0.022]
    outer.8: [0.021, 0.045, -0.004]
    outer.9: [0.007, 0.041, 0]
    outer.10: [~, 0.04, 0]
  inner:
    inner.0: [~, 0.1, 0]
    inner.1: [0.005, 0.1, 0]
    inner.2: [0.012, 0.098, -0.001]
    inner.3: [0.024, 0.092, -0.005]
    inner.4: [0.038, 0.084, -0.017]
    inner.5: [0.056, 0.078, -0.036]
    inner.6: [0.076, 0.099, -0.058]
    inner.7: [0.1, 0.201, -0.067]
    inner.8: [0.063, 0.092, -0.045]
    inner.9: [0.031, 0.046, -0.011]
    inner.10: [0.012, 0.034, -0.001]
    inner.11: [~, 0.032, 0]
  tongue:
    tongue.dorsum: [~, 0.2, ~]
    tongue.back: [~, 0.35, ~]
