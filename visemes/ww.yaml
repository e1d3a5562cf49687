# /w/: strong rounding. Width -11.9 % of the 4.91 cm mouth = -0.29 cm per corner; protrusion
# +18.7 % (read against the ~1.7 cm lip-to-incisor depth: 0.32 cm); a small round aperture
# (the inner corners drawn in 0.75 cm).
# J = 0.2, L = 0.3, U = 0.1, W = -0.29 (inner -0.75), C = -0.08, Pu = 0.32, Pl = 0.3, Pc = 0.12.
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
name: ww
phonemes: [w]
description: "glide /w/: strong rounding, lips forward, a small round opening"
source: "chosen, after King & Ferragne 2020 (/w/ vs neutral protrusion +18.7 %, width -11.9 %, aperture +24.5 %)"
mirror: true
method: min-energy
stages:
  outer:
    outer.0: [~, 0.08, 0.32]
    outer.1: [-0.058, 0.074, 0.312]
    outer.2: [-0.116, 0.054, 0.288]
    outer.3: [-0.174, 0.022, 0.248]
    outer.4: [-0.232, -0.022, 0.192]
    outer.5: [-0.29, -0.08, 0.12]
    outer.6: [-0.232, -0.159, 0.185]
    outer.7: [-0.174, -0.221, 0.235]
    outer.8: [-0.116, -0.265, 0.271]
    outer.9: [-0.058, -0.291, 0.293]
    outer.10: [~, -0.3, 0.3]
  inner:
    inner.0: [~, 0.1, 0.32]
    inner.1: [-0.107, 0.096, 0.319]
    inner.2: [-0.214, 0.085, 0.314]
    inner.3: [-0.321, 0.067, 0.307]
    inner.4: [-0.429, 0.041, 0.297]
    inner.5: [-0.536, 0.008, 0.284]
    inner.6: [-0.643, -0.032, 0.269]
    inner.7: [-0.75, -0.08, 0.25]
    inner.8: [-0.562, -0.176, 0.272]
    inner.9: [-0.375, -0.245, 0.287]
    inner.10: [-0.188, -0.286, 0.297]
    inner.11: [~, -0.3, 0.3]
  chin:
    chin.0: [~, -0.2, ~]
    chin.1: [~, ~, -0.018]
    chin.2: [~, ~, -0.022]
    chin.3: [~, ~, -0.032]
    chin.4: [~, ~, -0.06]
    chin.5: [~, ~, -0.092]
