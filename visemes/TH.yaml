# /θ ð/: lips apart, the jaw turned 3.5 degrees for a gap between the incisors, and the
# tongue's tip pushed forward into it, between the upper and lower teeth: the tip 0.6 mm under
# the upper incisal edge, 0.4 mm behind its front (between its front and back), and the tip's
# front edge broad (tongue.tip_side under the edge too), not a point; the tongue's sides behind
# the lower teeth (tongue.side), not draped over them.
# Parameters (cm, degrees): jaw = 3.5, U = 0.12, H = 0.72, W = 0.1, C = -0.1, Pu = 0, Pl = 0, Pc = -0.05
# Authored with the recipe of docs/visemes.md ("How the library was authored"): lip
# targets are relative to the jaw, the opening's shape authored in place.
name: TH
phonemes: [th, DH]
description: 'dental fricatives /θ ð/: lips apart, the tongue tip forward between the teeth'
source: 'chosen, after the thesis (§5: the tongue between the upper and lower teeth for th)'
mirror: true
method: min-energy
jaw: {angle: 3.5}
stages:
  outer:
    outer.0: [~, 0.096, 0]
    outer.1: [0.007, 0.095, 0]
    outer.2: [0.021, 0.088, -0.003]
    outer.3: [0.041, 0.072, -0.021]
    outer.4: [0.068, 0.07, -0.047]
    outer.5: [0.1, 0.192, -0.035]
    outer.6: [0.068, 0.028, -0.048]
    outer.7: [0.041, -0.049, -0.022]
    outer.8: [0.021, -0.08, -0.004]
    outer.9: [0.007, -0.09, 0]
    outer.10: [~, -0.091, 0]
  inner:
    inner.0: [~, 0.12, 0]
    inner.1: [0.005, 0.12, 0]
    inner.2: [0.012, 0.117, -0.001]
    inner.3: [0.024, 0.109, -0.005]
    inner.4: [0.038, 0.095, -0.017]
    inner.5: [0.056, 0.081, -0.036]
    inner.6: [0.076, 0.093, -0.058]
    inner.7: [0.1, 0.193, -0.067]
    inner.8: [0.063, 0.007, -0.045]
    inner.9: [0.031, -0.075, -0.011]
    inner.10: [0.012, -0.096, -0.001]
    inner.11: [~, -0.1, 0]
  tongue:
    tongue.tip: [~, 0.673, 1.0]
    tongue.tip_side: [~, 0.605, 0.95]
    tongue.side: [~, 0.1, 0.3]
    tongue.blade: [~, 0.316, 0.961]
