# /l/: lips and teeth open (the jaw turned 4 degrees) and the tongue shaped as an l: the tip
# raised onto the back of the upper incisors, 0.8 mm above their edge (the ridge the tongue
# can reach on this face, docs/motion.md "Tongue targets"), where its rounded front shows below
# the edge; the blade behind it scooped (lower than the line from the tip to the body), the
# body (dorsum) and the sides (tongue.side) lowered, as for the air that passes beside it.
# The tip tells /l/ from /n/.
# Parameters (cm, degrees): jaw = 4, U = 0.14, H = 0.75, W = 0.08, C = -0.08, Pu = 0, Pl = 0, Pc = -0.05
# Authored with the recipe of docs/visemes.md ("How the library was authored"): lip
# targets are relative to the jaw, the opening's shape authored in place.
name: ll
phonemes: [l]
description: '/l/: lips slightly open, the tongue tip raised to touch behind the upper teeth'
source: 'chosen, after the thesis (§5: /l/ with the lips slightly open and the tongue pressed lightly against the palate; §4.6: tip up)'
mirror: true
method: min-energy
jaw: {angle: 4}
stages:
  outer:
    outer.0: [~, 0.112, 0]
    outer.1: [0.006, 0.111, 0]
    outer.2: [0.017, 0.104, -0.003]
    outer.3: [0.033, 0.09, -0.018]
    outer.4: [0.054, 0.097, -0.042]
    outer.5: [0.08, 0.253, -0.041]
    outer.6: [0.054, 0.087, -0.043]
    outer.7: [0.033, 0.009, -0.019]
    outer.8: [0.017, -0.022, -0.003]
    outer.9: [0.006, -0.031, 0]
    outer.10: [~, -0.032, 0]
  inner:
    inner.0: [~, 0.14, 0]
    inner.1: [0.004, 0.14, 0]
    inner.2: [0.01, 0.137, -0.001]
    inner.3: [0.019, 0.129, -0.005]
    inner.4: [0.03, 0.116, -0.015]
    inner.5: [0.045, 0.105, -0.032]
    inner.6: [0.061, 0.127, -0.052]
    inner.7: [0.08, 0.254, -0.064]
    inner.8: [0.05, 0.065, -0.04]
    inner.9: [0.025, -0.017, -0.01]
    inner.10: [0.01, -0.038, -0.001]
    inner.11: [~, -0.042, 0]
  tongue:
    tongue.tip: [~, 0.888, 0.845]
    tongue.tip_side: [~, 0.719, 0.817]
    tongue.blade: [~, 0.157, ~]
    tongue.side: [~, 0.093, ~]
    tongue.dorsum: [~, -0.194, ~]
