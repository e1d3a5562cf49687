# /tʃ ʃ ʒ dʒ/: the lips pushed forward and flared apart (the MRI guide: /ʃ/ 0.45 cm of
# protrusion), corners drawn in a little, the teeth nearly together (the jaw turned 1.5 degrees).
# Parameters (cm, degrees): jaw = 1.5, U = 0.2, H = 0.42, W = -0.25, Wi = -0.3, C = -0.06, Pu = 0.38, Pl = 0.42, Pc = 0.1, Pi = 0.05
# Authored with the recipe of docs/visemes.md ("How the library was authored"): lip
# targets are relative to the jaw, the opening's shape authored in place.
name: CH
phonemes: [ch, sh, zh, JH]
description: 'postalveolars /tʃ ʃ ʒ dʒ/ as in "chair": lips pushed forward and flared, teeth nearly closed'
source: 'chosen, after an MRI-fitted articulatory model (one speaker; guide values: /ʃ/ jaw angle -2.0 deg, lip protrusion 0.45 cm, vertical lip distance 0.5-1.1 cm)'
mirror: true
method: min-energy
jaw: {angle: 1.5}
stages:
  outer:
    outer.0: [~, 0.16, 0.38]
    outer.1: [-0.018, 0.159, 0.378]
    outer.2: [-0.053, 0.15, 0.37]
    outer.3: [-0.103, 0.126, 0.359]
    outer.4: [-0.17, 0.086, 0.314]
    outer.5: [-0.25, 0.065, 0.125]
    outer.6: [-0.17, -0.055, 0.338]
    outer.7: [-0.104, -0.115, 0.395]
    outer.8: [-0.053, -0.14, 0.409]
    outer.9: [-0.018, -0.148, 0.418]
    outer.10: [~, -0.149, 0.42]
  inner:
    inner.0: [~, 0.2, 0.43]
    inner.1: [-0.014, 0.199, 0.429]
    inner.2: [-0.037, 0.196, 0.425]
    inner.3: [-0.071, 0.186, 0.416]
    inner.4: [-0.114, 0.165, 0.408]
    inner.5: [-0.167, 0.132, 0.388]
    inner.6: [-0.229, 0.092, 0.329]
    inner.7: [-0.3, 0.066, 0.183]
    inner.8: [-0.188, -0.071, 0.397]
    inner.9: [-0.092, -0.134, 0.449]
    inner.10: [-0.037, -0.15, 0.464]
    inner.11: [~, -0.153, 0.47]
