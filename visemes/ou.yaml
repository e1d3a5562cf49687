# The close back rounded vowel /u/: lips rounded to a small opening and pushed well
# forward (the MRI guide gives /u/ 0.80 cm of protrusion), corners drawn in, the jaw a little open.
# Parameters (cm, degrees): jaw = 3, U = 0.14, H = 0.46, W = -0.75, Wi = -1, C = -0.05, Pu = 0.72, Pl = 0.8, Pc = 0.35, Pi = 0.2, a = 0.62
# Authored with the recipe of docs/visemes.md ("How the library was authored"): lip
# targets are relative to the jaw, the opening's shape authored in place.
name: ou
phonemes: [UH, UW, u]
description: 'close back rounded vowel /u/ as in "loop": lips tightly rounded and pushed forward, small opening'
source: 'chosen, after an MRI-fitted articulatory model (one speaker; guide values: /u/ lip protrusion 0.80 cm vs 0.74 for /o/, vertical lip distance 0.27 cm like /o/''s 0.26) and the thesis''s /o/ (§4)'
mirror: true
method: min-energy
jaw: {angle: 3}
transition: {fraction: 0.5}
stages:
  outer:
    outer.0: [~, 0.112, 0.72]
    outer.1: [-0.055, 0.111, 0.718]
    outer.2: [-0.158, 0.105, 0.707]
    outer.3: [-0.31, 0.092, 0.728]
    outer.4: [-0.509, 0.093, 0.738]
    outer.5: [-0.75, 0.2, 0.524]
    outer.6: [-0.509, 0.126, 0.79]
    outer.7: [-0.311, 0.095, 0.801]
    outer.8: [-0.159, 0.084, 0.785]
    outer.9: [-0.055, 0.08, 0.798]
    outer.10: [~, 0.08, 0.8]
  inner:
    inner.0: [~, 0.14, 0.92]
    inner.1: [-0.046, 0.139, 0.919]
    inner.2: [-0.124, 0.135, 0.911]
    inner.3: [-0.236, 0.124, 0.892]
    inner.4: [-0.38, 0.096, 0.896]
    inner.5: [-0.556, 0.009, 0.905]
    inner.6: [-0.764, 0.058, 0.87]
    inner.7: [-1, 0.201, 0.701]
    inner.8: [-0.626, 0.396, 0.949]
    inner.9: [-0.308, 0.123, 0.962]
    inner.10: [-0.124, 0.079, 0.99]
    inner.11: [~, 0.072, 1]
