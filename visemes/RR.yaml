# /r/: protrusion +13.2 % (0.22 cm on the same reading as ww), width unchanged (-0.1 %), a
# small aperture (~0.4 cm).
# J = 0.3, L = 0.35, U = 0.05, W = 0, C = -0.1, Pu = 0.22, Pl = 0.2, Pc = 0.06.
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
name: RR
phonemes: [ER, r]
description: "/r/ as in \"red\" (and r-coloured ER): lips slightly rounded and forward"
source: "chosen, after King & Ferragne 2020 (/r/ vs neutral protrusion +13.2 %, width -0.1 %, aperture +16.2 %)"
mirror: true
method: min-energy
stages:
  outer:
    outer.0: [~, 0.04, 0.22]
    outer.1: [0, 0.034, 0.214]
    outer.2: [0, 0.018, 0.194]
    outer.3: [0, -0.01, 0.162]
    outer.4: [0, -0.05, 0.118]
    outer.5: [0, -0.1, 0.06]
    outer.6: [0, -0.19, 0.11]
    outer.7: [0, -0.26, 0.15]
    outer.8: [0, -0.31, 0.178]
    outer.9: [0, -0.34, 0.194]
    outer.10: [~, -0.35, 0.2]
  inner:
    inner.0: [~, 0.05, 0.22]
    inner.1: [0, 0.047, 0.217]
    inner.2: [0, 0.038, 0.207]
    inner.3: [0, 0.022, 0.191]
    inner.4: [0, 0.001, 0.168]
    inner.5: [0, -0.027, 0.138]
    inner.6: [0, -0.06, 0.102]
    inner.7: [0, -0.1, 0.06]
    inner.8: [0, -0.209, 0.121]
    inner.9: [0, -0.287, 0.165]
    inner.10: [0, -0.334, 0.191]
    inner.11: [~, -0.35, 0.2]
  chin:
    chin.0: [~, -0.3, ~]
    chin.1: [~, ~, -0.027]
    chin.2: [~, ~, -0.033]
    chin.3: [~, ~, -0.048]
    chin.4: [~, ~, -0.09]
    chin.5: [~, ~, -0.138]
