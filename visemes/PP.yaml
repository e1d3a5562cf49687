# /p/ /b/ /m/: the base shape and the start state are the closure: the inner lip edges stay
# where they are at rest, together (their y held at 0), while the jaw opens slightly
# (J = 0.12), so the lips are pressed,
# their vermilion compressed (the outer borders move 0.06 cm toward the slit) and a little
# forward (0.07 cm, the MRI model's bilabial protrusion). The end state is the release: the
# lips parted (~0.3 cm) and slightly forward, the jaw a little more open.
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
name: PP
phonemes: [b, m, p]
description: "bilabials /p b m/: the lips pressed together (start), then parted by the release (end)"
source: "chosen, after the thesis (§5: /p/ starts with the lips pressed, then the air burst parts them, the lips moving slightly forward and apart) and an MRI-fitted articulatory model (one speaker; guide values: bilabial jaw angle -3.1 deg, protrusion 0.07 cm, lips compressed)"
mirror: true
method: min-energy
stages:
  outer:
    outer.0: [~, -0.06, 0.07]
    outer.1: [0, -0.058, 0.068]
    outer.2: [0, -0.05, 0.062]
    outer.3: [0, -0.038, 0.052]
    outer.4: [0, -0.022, 0.038]
    outer.5: [0, 0, 0.02]
    outer.6: [0, 0.022, 0.038]
    outer.7: [0, 0.038, 0.052]
    outer.8: [0, 0.05, 0.062]
    outer.9: [0, 0.058, 0.068]
    outer.10: [~, 0.06, 0.07]
  inner:
    inner.0: [~, 0, 0.07]
    inner.1: [0, 0, 0.069]
    inner.2: [0, 0, 0.066]
    inner.3: [0, 0, 0.061]
    inner.4: [0, 0, 0.054]
    inner.5: [0, 0, 0.044]
    inner.6: [0, 0, 0.033]
    inner.7: [0, 0, 0.02]
    inner.8: [0, 0, 0.042]
    inner.9: [0, 0, 0.058]
    inner.10: [0, 0, 0.067]
    inner.11: [~, 0, 0.07]
  chin:
    chin.0: [~, -0.12, ~]
    chin.1: [~, ~, -0.011]
    chin.2: [~, ~, -0.013]
    chin.3: [~, ~, -0.019]
    chin.4: [~, ~, -0.036]
    chin.5: [~, ~, -0.055]
states:
  start:
    description: "lips pressed together, slightly forward (the closure)"
    stages: {}   # the base stages as they are
  end:
    description: "the release: lips parted by the burst, slightly forward"
    stages:
      outer:
        outer.0: [~, 0.04, 0.1]
        outer.1: [0, 0.036, 0.097]
        outer.2: [0, 0.026, 0.087]
        outer.3: [0, 0.008, 0.071]
        outer.4: [0, -0.018, 0.049]
        outer.5: [0, -0.05, 0.02]
        outer.6: [0, -0.122, 0.042]
        outer.7: [0, -0.178, 0.058]
        outer.8: [0, -0.218, 0.07]
        outer.9: [0, -0.242, 0.078]
        outer.10: [~, -0.25, 0.08]
      inner:
        inner.0: [~, 0.05, 0.1]
        inner.1: [0, 0.048, 0.098]
        inner.2: [0, 0.042, 0.093]
        inner.3: [0, 0.032, 0.085]
        inner.4: [0, 0.017, 0.074]
        inner.5: [0, -0.001, 0.059]
        inner.6: [0, -0.023, 0.041]
        inner.7: [0, -0.05, 0.02]
        inner.8: [0, -0.138, 0.046]
        inner.9: [0, -0.2, 0.065]
        inner.10: [0, -0.237, 0.076]
        inner.11: [~, -0.25, 0.08]
      chin:
        chin.0: [~, -0.22, ~]
        chin.1: [~, ~, -0.02]
        chin.2: [~, ~, -0.024]
        chin.3: [~, ~, -0.035]
        chin.4: [~, ~, -0.066]
        chin.5: [~, ~, -0.101]
