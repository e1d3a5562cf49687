# /l/: lips and teeth open (~0.8 cm; the incisors overlap 0.37 cm at rest) so the raised
# tongue tip shows: the tip goes up 0.9 cm and forward 0.4 cm, to touch the back of the
# upper incisors, the blade following; through the gap between the teeth the raised tongue
# then closes off the dark mouth.
# The tongue (its own FE body, root clamped; tip at rest (0, -0.55, -0.76) cm, just behind the
# lower incisors; the upper incisors span y -0.15 ... 0.95 with their front at z 0.14).
# J = 0.6, L = 0.65, U = 0.1, W = +0.08, C = -0.15, Pu = 0, Pl = 0, Pc = 0.
# How the numbers were authored (all visemes but oh, which is the thesis's own): a few
# articulatory parameters, in cm, spread along the lip contours the way the thesis's /o/
# spreads them. With s = 0 at the midline and 1 at the mouth corner (landmark index along
# the contour), a point of the upper lip moves
#   x = W s,  y = U (1 - s^2) + C s^2,  z = Pu (1 - s^2) + Pc s^2
# and a point of the lower lip  y = -L (1 - s^2) + C s^2,  z = Pl (1 - s^2) + Pc s^2,
# where W widens (+) or narrows (-) each corner, C lowers (-) or raises the corners, U
# raises the upper lip, L lowers the lower lip, Pu, Pl, Pc push the upper lip, lower lip and
# corners forward. The inner contour takes these values with s running to the inner corner;
# the outer border's upper lip rises 0.8 U (the lip thins as it opens) and its lower lip
# drops L, unless a file says otherwise (inner-corner W or P, outer-border L or Pl). The jaw
# opens through the stiff chin region: chin.0 goes down by J and chin.1 ... chin.5 back by J
# times (0.09, 0.11, 0.16, 0.30, 0.46), the ratios of the thesis's /o/ chin stage
# (Liu 2005, §4.3), i.e. the jaw's rotation.
name: ll
phonemes: [l]
description: "/l/: lips slightly open, the tongue tip raised to touch behind the upper teeth"
source: "chosen, after the thesis (§5: /l/ with the lips slightly open and the tongue pressed lightly against the palate; §4.6: tip up)"
mirror: true
method: min-energy
stages:
  outer:
    outer.0: [~, 0.08, 0]
    outer.1: [0.016, 0.071, 0]
    outer.2: [0.032, 0.043, 0]
    outer.3: [0.048, -0.003, 0]
    outer.4: [0.064, -0.067, 0]
    outer.5: [0.08, -0.15, 0]
    outer.6: [0.064, -0.33, 0]
    outer.7: [0.048, -0.47, 0]
    outer.8: [0.032, -0.57, 0]
    outer.9: [0.016, -0.63, 0]
    outer.10: [~, -0.65, 0]
  inner:
    inner.0: [~, 0.1, 0]
    inner.1: [0.011, 0.095, 0]
    inner.2: [0.023, 0.08, 0]
    inner.3: [0.034, 0.054, 0]
    inner.4: [0.046, 0.018, 0]
    inner.5: [0.057, -0.028, 0]
    inner.6: [0.069, -0.084, 0]
    inner.7: [0.08, -0.15, 0]
    inner.8: [0.06, -0.369, 0]
    inner.9: [0.04, -0.525, 0]
    inner.10: [0.02, -0.619, 0]
    inner.11: [~, -0.65, 0]
  chin:
    chin.0: [~, -0.6, ~]
    chin.1: [~, ~, -0.054]
    chin.2: [~, ~, -0.066]
    chin.3: [~, ~, -0.096]
    chin.4: [~, ~, -0.18]
    chin.5: [~, ~, -0.276]
  tongue:
    tongue.tip: [~, 0.9, 0.4]
    tongue.blade: [~, 0.5, ~]
