# /w/: the most rounded English sound: a smaller round opening than /u/, lips as far
# forward, corners drawn in further.
# Parameters (cm, degrees): jaw = 1.5, U = 0.1, H = 0.32, W = -0.85, Wi = -1.1, C = -0.04, Pu = 0.68, Pl = 0.75, Pc = 0.35, Pi = 0.2, a = 0.48
# Authored with the recipe of docs/visemes.md ("How the library was authored"): lip
# targets are relative to the jaw, the opening's shape authored in place.
name: ww
phonemes: [w]
description: 'glide /w/: strong rounding, lips forward, a small round opening'
source: chosen, after King & Ferragne 2020 (/w/ vs neutral protrusion +18.7 %, width -11.9 %, aperture +24.5 %)
mirror: true
method: min-energy
jaw: {angle: 1.5}
stages:
  outer:
    outer.0: [~, 0.08, 0.68]
    outer.1: [-0.062, 0.079, 0.678]
    outer.2: [-0.18, 0.075, 0.669]
    outer.3: [-0.352, 0.063, 0.7]
    outer.4: [-0.577, 0.052, 0.74]
    outer.5: [-0.85, 0.085, 0.562]
    outer.6: [-0.577, 0.008, 0.787]
    outer.7: [-0.352, -0.029, 0.767]
    outer.8: [-0.18, -0.044, 0.737]
    outer.9: [-0.062, -0.048, 0.748]
    outer.10: [~, -0.049, 0.75]
  inner:
    inner.0: [~, 0.1, 0.88]
    inner.1: [-0.05, 0.099, 0.879]
    inner.2: [-0.137, 0.096, 0.872]
    inner.3: [-0.259, 0.083, 0.855]
    inner.4: [-0.418, 0.051, 0.861]
    inner.5: [-0.612, 0, 0.885]
    inner.6: [-0.84, 0.02, 0.874]
    inner.7: [-1.1, 0.086, 0.737]
    inner.8: [-0.688, 0.193, 0.931]
    inner.9: [-0.339, 0.015, 0.917]
    inner.10: [-0.137, -0.044, 0.941]
    inner.11: [~, -0.053, 0.95]
