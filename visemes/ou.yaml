# The rounded vowel /u/: rounder and more protruded than the thesis's /o/ (the MRI model
# gives /u/ 8 % more protrusion than /o/ and the same lip distance), with a smaller jaw
# opening: corners drawn in 0.6 cm (the inner corners 0.9 cm, rounding the opening), lips
# forward 0.32 cm, opening ~0.65 cm.
# J = 0.35, L = 0.45, U = 0.14, W = -0.6 (inner -0.9), C = -0.15, Pu = 0.32, Pl = 0.3, Pc = 0.15.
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
name: ou
phonemes: [UH, UW, u]
description: "close back rounded vowel /u/ as in \"loop\": lips tightly rounded and pushed forward, small opening"
source: "chosen, after an MRI-fitted articulatory model (one speaker; guide values: /u/ lip protrusion 0.80 cm vs 0.74 for /o/, vertical lip distance 0.27 cm like /o/'s 0.26) and the thesis's /o/ (§4)"
mirror: true
method: min-energy
transition: {fraction: 0.5}
stages:
  outer:
    outer.0: [~, 0.112, 0.32]
    outer.1: [-0.12, 0.102, 0.313]
    outer.2: [-0.24, 0.07, 0.293]
    outer.3: [-0.36, 0.018, 0.259]
    outer.4: [-0.48, -0.056, 0.211]
    outer.5: [-0.6, -0.15, 0.15]
    outer.6: [-0.48, -0.258, 0.204]
    outer.7: [-0.36, -0.342, 0.246]
    outer.8: [-0.24, -0.402, 0.276]
    outer.9: [-0.12, -0.438, 0.294]
    outer.10: [~, -0.45, 0.3]
  inner:
    inner.0: [~, 0.14, 0.32]
    inner.1: [-0.129, 0.134, 0.321]
    inner.2: [-0.257, 0.116, 0.322]
    inner.3: [-0.386, 0.087, 0.326]
    inner.4: [-0.514, 0.045, 0.33]
    inner.5: [-0.643, -0.008, 0.335]
    inner.6: [-0.771, -0.073, 0.342]
    inner.7: [-0.9, -0.15, 0.35]
    inner.8: [-0.675, -0.281, 0.328]
    inner.9: [-0.45, -0.375, 0.312]
    inner.10: [-0.225, -0.431, 0.303]
    inner.11: [~, -0.45, 0.3]
  chin:
    chin.0: [~, -0.35, ~]
    chin.1: [~, ~, -0.032]
    chin.2: [~, ~, -0.038]
    chin.3: [~, ~, -0.056]
    chin.4: [~, ~, -0.105]
    chin.5: [~, ~, -0.161]
