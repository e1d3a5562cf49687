# The close front vowel /i/: the widest mouth of the library (each corner 0.45 cm out), a
# narrow opening (~0.5 cm) with the teeth close, lips drawn back a little (MRI guide:
# protrusion -0.02 cm), corners slightly up.
# J = 0.35, L = 0.4, U = 0.12, W = +0.45, C = +0.03, Pu = 0, Pl = -0.05, Pc = -0.12.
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
name: ih
phonemes: [IH, IY, y, i]
description: "close front vowel /i/ as in \"beet\": lips spread wide, teeth close, corners back"
source: "chosen, after an MRI-fitted articulatory model (one speaker; guide values: /i/ the smallest jaw angle, lip protrusion -0.02 cm; Rhubarb's B shape for EE: slightly open, clenched teeth)"
mirror: true
method: min-energy
stages:
  outer:
    outer.0: [~, 0.096, 0]
    outer.1: [0.09, 0.093, -0.005]
    outer.2: [0.18, 0.085, -0.019]
    outer.3: [0.27, 0.072, -0.043]
    outer.4: [0.36, 0.054, -0.077]
    outer.5: [0.45, 0.03, -0.12]
    outer.6: [0.36, -0.125, -0.095]
    outer.7: [0.27, -0.245, -0.075]
    outer.8: [0.18, -0.331, -0.061]
    outer.9: [0.09, -0.383, -0.053]
    outer.10: [~, -0.4, -0.05]
  inner:
    inner.0: [~, 0.12, 0]
    inner.1: [0.064, 0.118, -0.002]
    inner.2: [0.129, 0.113, -0.01]
    inner.3: [0.193, 0.103, -0.022]
    inner.4: [0.257, 0.091, -0.039]
    inner.5: [0.321, 0.074, -0.061]
    inner.6: [0.386, 0.054, -0.088]
    inner.7: [0.45, 0.03, -0.12]
    inner.8: [0.338, -0.158, -0.089]
    inner.9: [0.225, -0.293, -0.068]
    inner.10: [0.113, -0.373, -0.054]
    inner.11: [~, -0.4, -0.05]
  chin:
    chin.0: [~, -0.35, ~]
    chin.1: [~, ~, -0.032]
    chin.2: [~, ~, -0.038]
    chin.3: [~, ~, -0.056]
    chin.4: [~, ~, -0.105]
    chin.5: [~, ~, -0.161]
