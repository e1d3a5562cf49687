# The open vowel /a/: the most open mouth of the library (opening ~1.6 cm, near Stevens's
# 2 cm maximum lip-opening height), lips neither spread nor rounded (W = +0.08), a little
# forward (the MRI model gives /a/ 0.17 cm protrusion: Pu = 0.1 here, the lower lip follows
# the jaw back). The thesis's /a/ "shows wide opening" (§2.2).
# J = 1.3, L = 1.45, U = 0.15, W = +0.08, C = -0.55, Pu = 0.1, Pl = -0.1, Pc = -0.05.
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
name: aa
phonemes: [AA, AE, AH, AW, AX, AY, a]
description: "open vowel /a/ as in \"father\": the jaw wide open, lips relaxed, corners slightly out and down"
source: "chosen, after Stevens 1998 (lip opening height up to 20 mm) and an MRI-fitted articulatory model (one speaker; guide values: /a/ the widest jaw angle of the unrounded vowels, protrusion 0.17 cm)"
mirror: true
method: min-energy
stages:
  outer:
    outer.0: [~, 0.12, 0.1]
    outer.1: [0.016, 0.093, 0.094]
    outer.2: [0.032, 0.013, 0.076]
    outer.3: [0.048, -0.121, 0.046]
    outer.4: [0.064, -0.309, 0.004]
    outer.5: [0.08, -0.55, -0.05]
    outer.6: [0.064, -0.874, -0.068]
    outer.7: [0.048, -1.126, -0.082]
    outer.8: [0.032, -1.306, -0.092]
    outer.9: [0.016, -1.414, -0.098]
    outer.10: [~, -1.45, -0.1]
  inner:
    inner.0: [~, 0.15, 0.1]
    inner.1: [0.011, 0.136, 0.097]
    inner.2: [0.023, 0.093, 0.088]
    inner.3: [0.034, 0.021, 0.072]
    inner.4: [0.046, -0.079, 0.051]
    inner.5: [0.057, -0.207, 0.023]
    inner.6: [0.069, -0.364, -0.01]
    inner.7: [0.08, -0.55, -0.05]
    inner.8: [0.06, -0.944, -0.072]
    inner.9: [0.04, -1.225, -0.088]
    inner.10: [0.02, -1.394, -0.097]
    inner.11: [~, -1.45, -0.1]
  chin:
    chin.0: [~, -1.3, ~]
    chin.1: [~, ~, -0.117]
    chin.2: [~, ~, -0.143]
    chin.3: [~, ~, -0.208]
    chin.4: [~, ~, -0.39]
    chin.5: [~, ~, -0.598]
