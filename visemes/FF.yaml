# /f/ /v/: the upper lip lifts to bare the upper incisors; the lower lip is drawn up and back
# under their edges: its inner edge goes 0.6 cm back (to just behind the incisors' front face,
# 0.1 cm above their edge) and its outer border 0.35 cm back, while the jaw opens slightly
# (the lower lip rises relative to the jaw: L < 0 < J).
# J = 0.15, L = -0.05 (outer border -0.1), U = 0.2, W = +0.05, C = -0.05, Pu = 0.02,
# Pl = -0.6 (outer border -0.35), Pc = -0.08.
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
name: FF
phonemes: [f, v]
description: "labiodentals /f v/: the lower lip tucked up and back under the upper teeth"
source: "chosen, after the thesis (§5: the upper teeth bite the lower lip lightly) and an MRI-fitted articulatory model (one speaker; guide values: labiodental jaw angle -1.5 deg, lip protrusion -0.1 cm)"
mirror: true
method: min-energy
stages:
  outer:
    outer.0: [~, 0.16, 0.02]
    outer.1: [0.01, 0.152, 0.016]
    outer.2: [0.02, 0.126, 0.004]
    outer.3: [0.03, 0.084, -0.016]
    outer.4: [0.04, 0.026, -0.044]
    outer.5: [0.05, -0.05, -0.08]
    outer.6: [0.04, 0.004, -0.177]
    outer.7: [0.03, 0.046, -0.253]
    outer.8: [0.02, 0.076, -0.307]
    outer.9: [0.01, 0.094, -0.339]
    outer.10: [~, 0.1, -0.35]
  inner:
    inner.0: [~, 0.2, 0.02]
    inner.1: [0.007, 0.195, 0.018]
    inner.2: [0.014, 0.18, 0.012]
    inner.3: [0.021, 0.154, 0.002]
    inner.4: [0.029, 0.118, -0.013]
    inner.5: [0.036, 0.072, -0.031]
    inner.6: [0.043, 0.016, -0.053]
    inner.7: [0.05, -0.05, -0.08]
    inner.8: [0.038, -0.006, -0.307]
    inner.9: [0.025, 0.025, -0.47]
    inner.10: [0.013, 0.044, -0.568]
    inner.11: [~, 0.05, -0.6]
  chin:
    chin.0: [~, -0.15, ~]
    chin.1: [~, ~, -0.013]
    chin.2: [~, ~, -0.017]
    chin.3: [~, ~, -0.024]
    chin.4: [~, ~, -0.045]
    chin.5: [~, ~, -0.069]
