# /ʃ/: the lips protrude (0.3 cm here, below the vowels /o/ /u/ of this face) and flare
# apart, corners drawn in a little; the jaw nearly closed so the teeth show close together.
# J = 0.2, L = 0.4, U = 0.18, W = -0.2, C = -0.08, Pu = 0.3, Pl = 0.28, Pc = 0.08.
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
name: CH
phonemes: [ch, sh, zh, JH]
description: "postalveolars /tʃ ʃ ʒ dʒ/ as in \"chair\": lips pushed forward and flared, teeth nearly closed"
source: "chosen, after an MRI-fitted articulatory model (one speaker; guide values: /ʃ/ jaw angle -2.0 deg, lip protrusion 0.45 cm, vertical lip distance 0.5-1.1 cm)"
mirror: true
method: min-energy
stages:
  outer:
    outer.0: [~, 0.144, 0.3]
    outer.1: [-0.04, 0.135, 0.291]
    outer.2: [-0.08, 0.108, 0.265]
    outer.3: [-0.12, 0.063, 0.221]
    outer.4: [-0.16, 0.001, 0.159]
    outer.5: [-0.2, -0.08, 0.08]
    outer.6: [-0.16, -0.195, 0.152]
    outer.7: [-0.12, -0.285, 0.208]
    outer.8: [-0.08, -0.349, 0.248]
    outer.9: [-0.04, -0.387, 0.272]
    outer.10: [~, -0.4, 0.28]
  inner:
    inner.0: [~, 0.18, 0.3]
    inner.1: [-0.029, 0.175, 0.296]
    inner.2: [-0.057, 0.159, 0.282]
    inner.3: [-0.086, 0.132, 0.26]
    inner.4: [-0.114, 0.095, 0.228]
    inner.5: [-0.143, 0.047, 0.188]
    inner.6: [-0.171, -0.011, 0.138]
    inner.7: [-0.2, -0.08, 0.08]
    inner.8: [-0.15, -0.22, 0.168]
    inner.9: [-0.1, -0.32, 0.23]
    inner.10: [-0.05, -0.38, 0.268]
    inner.11: [~, -0.4, 0.28]
  chin:
    chin.0: [~, -0.2, ~]
    chin.1: [~, ~, -0.018]
    chin.2: [~, ~, -0.022]
    chin.3: [~, ~, -0.032]
    chin.4: [~, ~, -0.06]
    chin.5: [~, ~, -0.092]
