# /t/ /d/: a static consonant (thesis §5), lips a little apart (~0.4 cm), jaw slightly open;
# the tongue tip up at the alveolar ridge as for /l/ (hidden behind the teeth).
# The tongue (its own FE body, root clamped; tip at rest (0, -0.55, -0.76) cm, just behind the
# lower incisors; the upper incisors span y -0.15 ... 0.95 with their front at z 0.14).
# J = 0.3, L = 0.35, U = 0.05, W = +0.1, C = -0.1, Pu = 0, Pl = 0, Pc = 0.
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
name: DD
phonemes: [t, d]
description: "alveolar stops /t d/: lips slightly open and relaxed, tongue tip up at the ridge"
source: "chosen, after the thesis (§2.2: /t/ differs from /p/ only slightly; §5: a static consonant)"
mirror: true
method: min-energy
stages:
  outer:
    outer.0: [~, 0.04, 0]
    outer.1: [0.02, 0.034, 0]
    outer.2: [0.04, 0.018, 0]
    outer.3: [0.06, -0.01, 0]
    outer.4: [0.08, -0.05, 0]
    outer.5: [0.1, -0.1, 0]
    outer.6: [0.08, -0.19, 0]
    outer.7: [0.06, -0.26, 0]
    outer.8: [0.04, -0.31, 0]
    outer.9: [0.02, -0.34, 0]
    outer.10: [~, -0.35, 0]
  inner:
    inner.0: [~, 0.05, 0]
    inner.1: [0.014, 0.047, 0]
    inner.2: [0.029, 0.038, 0]
    inner.3: [0.043, 0.022, 0]
    inner.4: [0.057, 0.001, 0]
    inner.5: [0.071, -0.027, 0]
    inner.6: [0.086, -0.06, 0]
    inner.7: [0.1, -0.1, 0]
    inner.8: [0.075, -0.209, 0]
    inner.9: [0.05, -0.287, 0]
    inner.10: [0.025, -0.334, 0]
    inner.11: [~, -0.35, 0]
  chin:
    chin.0: [~, -0.3, ~]
    chin.1: [~, ~, -0.027]
    chin.2: [~, ~, -0.033]
    chin.3: [~, ~, -0.048]
    chin.4: [~, ~, -0.09]
    chin.5: [~, ~, -0.138]
  tongue:
    tongue.tip: [~, 1, 0.25]
    tongue.blade: [~, 0.5, ~]
