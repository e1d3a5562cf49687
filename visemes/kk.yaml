# /k/ /g/: lips open ~0.5 cm, slightly spread; the back of the tongue raised toward the
# soft palate, the tip staying low.
# The tongue (its own FE body, root clamped; tip at rest (0, -0.55, -0.76) cm, just behind the
# lower incisors; the upper incisors span y -0.15 ... 0.95 with their front at z 0.14).
# J = 0.4, L = 0.45, U = 0.06, W = +0.1, C = -0.12, Pu = 0, Pl = 0, Pc = 0.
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
name: kk
phonemes: [g, k, ng, HH, h]
description: "velars /k g ŋ/ and /h/: jaw and lips open a little, the tongue back raised"
source: "chosen, after the thesis (§5: /k/ and /h/ are static consonants that change the lips little)"
mirror: true
method: min-energy
stages:
  outer:
    outer.0: [~, 0.048, 0]
    outer.1: [0.02, 0.041, 0]
    outer.2: [0.04, 0.021, 0]
    outer.3: [0.06, -0.012, 0]
    outer.4: [0.08, -0.06, 0]
    outer.5: [0.1, -0.12, 0]
    outer.6: [0.08, -0.239, 0]
    outer.7: [0.06, -0.331, 0]
    outer.8: [0.04, -0.397, 0]
    outer.9: [0.02, -0.437, 0]
    outer.10: [~, -0.45, 0]
  inner:
    inner.0: [~, 0.06, 0]
    inner.1: [0.014, 0.056, 0]
    inner.2: [0.029, 0.045, 0]
    inner.3: [0.043, 0.027, 0]
    inner.4: [0.057, 0.001, 0]
    inner.5: [0.071, -0.032, 0]
    inner.6: [0.086, -0.072, 0]
    inner.7: [0.1, -0.12, 0]
    inner.8: [0.075, -0.264, 0]
    inner.9: [0.05, -0.368, 0]
    inner.10: [0.025, -0.429, 0]
    inner.11: [~, -0.45, 0]
  chin:
    chin.0: [~, -0.4, ~]
    chin.1: [~, ~, -0.036]
    chin.2: [~, ~, -0.044]
    chin.3: [~, ~, -0.064]
    chin.4: [~, ~, -0.12]
    chin.5: [~, ~, -0.184]
  tongue:
    tongue.dorsum: [~, 0.45, ~]
    tongue.tip: [~, 0, 0]
