# The mid front vowel /e/: about half the opening of /a/ (opening ~0.85 cm), lips spread
# (each corner 0.3 cm out), no protrusion (MRI guide: 0.01 cm).
# J = 0.7, L = 0.75, U = 0.12, W = +0.3, C = -0.2, Pu = 0, Pl = -0.05, Pc = -0.08.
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
name: E
phonemes: [EH, EY, e]
description: "mid vowel /e/ as in \"bed\": jaw half open, lips spread"
source: "chosen, after an MRI-fitted articulatory model (one speaker; guide values: /e/ jaw angle two thirds of /a/, lip protrusion 0.01 cm, vertical lip distance 0.54 cm vs 0.69 for /a/)"
mirror: true
method: min-energy
stages:
  outer:
    outer.0: [~, 0.096, 0]
    outer.1: [0.06, 0.084, -0.003]
    outer.2: [0.12, 0.049, -0.013]
    outer.3: [0.18, -0.011, -0.029]
    outer.4: [0.24, -0.093, -0.051]
    outer.5: [0.3, -0.2, -0.08]
    outer.6: [0.24, -0.398, -0.069]
    outer.7: [0.18, -0.552, -0.061]
    outer.8: [0.12, -0.662, -0.055]
    outer.9: [0.06, -0.728, -0.051]
    outer.10: [~, -0.75, -0.05]
  inner:
    inner.0: [~, 0.12, 0]
    inner.1: [0.043, 0.113, -0.002]
    inner.2: [0.086, 0.094, -0.007]
    inner.3: [0.129, 0.061, -0.015]
    inner.4: [0.171, 0.016, -0.026]
    inner.5: [0.214, -0.043, -0.041]
    inner.6: [0.257, -0.115, -0.059]
    inner.7: [0.3, -0.2, -0.08]
    inner.8: [0.225, -0.441, -0.067]
    inner.9: [0.15, -0.613, -0.058]
    inner.10: [0.075, -0.716, -0.052]
    inner.11: [~, -0.75, -0.05]
  chin:
    chin.0: [~, -0.7, ~]
    chin.1: [~, ~, -0.063]
    chin.2: [~, ~, -0.077]
    chin.3: [~, ~, -0.112]
    chin.4: [~, ~, -0.21]
    chin.5: [~, ~, -0.322]
