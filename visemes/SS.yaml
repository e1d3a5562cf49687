# /s/: the teeth almost together (the jaw drops only 0.08 cm), the lips parted just enough to
# show them (opening ~0.3 cm), slightly spread.
# J = 0.08, L = 0.17, U = 0.1, W = +0.15, C = -0.02, Pu = 0, Pl = 0, Pc = -0.05.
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
name: SS
phonemes: [s, z]
description: "sibilants /s z/: teeth nearly closed, lips slightly apart and spread"
source: "chosen, after the thesis (§5: /s/ and /z/ need the teeth closed) and Rhubarb's B shape (slightly open, clenched teeth)"
mirror: true
method: min-energy
stages:
  outer:
    outer.0: [~, 0.08, 0]
    outer.1: [0.03, 0.076, -0.002]
    outer.2: [0.06, 0.064, -0.008]
    outer.3: [0.09, 0.044, -0.018]
    outer.4: [0.12, 0.016, -0.032]
    outer.5: [0.15, -0.02, -0.05]
    outer.6: [0.12, -0.074, -0.032]
    outer.7: [0.09, -0.116, -0.018]
    outer.8: [0.06, -0.146, -0.008]
    outer.9: [0.03, -0.164, -0.002]
    outer.10: [~, -0.17, 0]
  inner:
    inner.0: [~, 0.1, 0]
    inner.1: [0.021, 0.098, -0.001]
    inner.2: [0.043, 0.09, -0.004]
    inner.3: [0.064, 0.078, -0.009]
    inner.4: [0.086, 0.061, -0.016]
    inner.5: [0.107, 0.039, -0.026]
    inner.6: [0.129, 0.012, -0.037]
    inner.7: [0.15, -0.02, -0.05]
    inner.8: [0.112, -0.086, -0.028]
    inner.9: [0.075, -0.133, -0.013]
    inner.10: [0.037, -0.161, -0.003]
    inner.11: [~, -0.17, 0]
  chin:
    chin.0: [~, -0.08, ~]
    chin.1: [~, ~, -0.007]
    chin.2: [~, ~, -0.009]
    chin.3: [~, ~, -0.013]
    chin.4: [~, ~, -0.024]
    chin.5: [~, ~, -0.037]
