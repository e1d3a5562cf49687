# /θ/: lips apart (~0.8 cm), the jaw open enough (0.55 cm) for a gap between the incisors,
# and the tongue pushed 1.26 cm forward through it, between the upper and lower teeth, its tip
# 0.35 cm in front of the upper incisors (still behind the lips) and sloping down 17 degrees
# from the blade, so that it shows its upper surface between the lips.
# The tongue (its own FE body, root clamped; tip at rest (0, -0.55, -0.76) cm, just behind the
# lower incisors; the upper incisors span y -0.15 ... 0.95 with their front at z 0.14).
# J = 0.55, L = 0.65, U = 0.15, W = +0.1, C = -0.12, Pu = 0, Pl = 0, Pc = 0.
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
name: TH
phonemes: [th, DH]
description: "dental fricatives /θ ð/: lips apart, the tongue tip forward between the teeth"
source: "chosen, after the thesis (§5: the tongue between the upper and lower teeth for th)"
mirror: true
method: min-energy
stages:
  outer:
    outer.0: [~, 0.12, 0]
    outer.1: [0.02, 0.11, 0]
    outer.2: [0.04, 0.082, 0]
    outer.3: [0.06, 0.034, 0]
    outer.4: [0.08, -0.034, 0]
    outer.5: [0.1, -0.12, 0]
    outer.6: [0.08, -0.311, 0]
    outer.7: [0.06, -0.459, 0]
    outer.8: [0.04, -0.565, 0]
    outer.9: [0.02, -0.629, 0]
    outer.10: [~, -0.65, 0]
  inner:
    inner.0: [~, 0.15, 0]
    inner.1: [0.014, 0.144, 0]
    inner.2: [0.029, 0.128, 0]
    inner.3: [0.043, 0.1, 0]
    inner.4: [0.057, 0.062, 0]
    inner.5: [0.071, 0.012, 0]
    inner.6: [0.086, -0.048, 0]
    inner.7: [0.1, -0.12, 0]
    inner.8: [0.075, -0.352, 0]
    inner.9: [0.05, -0.518, 0]
    inner.10: [0.025, -0.617, 0]
    inner.11: [~, -0.65, 0]
  chin:
    chin.0: [~, -0.55, ~]
    chin.1: [~, ~, -0.05]
    chin.2: [~, ~, -0.061]
    chin.3: [~, ~, -0.088]
    chin.4: [~, ~, -0.165]
    chin.5: [~, ~, -0.253]
  tongue:
    tongue.tip: [~, 0.2, 1.26]
    tongue.blade: [~, 0, 0.83]
