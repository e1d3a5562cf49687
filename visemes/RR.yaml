# /r/: lips a little rounded and forward (King & Ferragne 2020: protrusion +13.2 %,
# width -0.1 %, aperture +16 % against neutral), the jaw turned 2 degrees.
# Parameters (cm, degrees): jaw = 2, U = 0.06, H = 0.38, W = -0.1, Wi = -0.2, C = -0.05, Pu = 0.25, Pl = 0.25, Pc = 0.08, Pi = 0.05, a = 1.5
# Authored with the recipe of docs/visemes.md ("How the library was authored"): lip
# targets are relative to the jaw, the opening's shape authored in place.
name: RR
phonemes: [ER, r]
description: '/r/ as in "red" (and r-coloured ER): lips slightly rounded and forward'
source: chosen, after King & Ferragne 2020 (/r/ vs neutral protrusion +13.2 %, width -0.1 %, aperture +16.2 %)
mirror: true
method: min-energy
jaw: {angle: 2}
stages:
  outer:
    outer.0: [~, 0.048, 0.25]
    outer.1: [-0.007, 0.047, 0.249]
    outer.2: [-0.021, 0.044, 0.243]
    outer.3: [-0.041, 0.036, 0.232]
    outer.4: [-0.068, 0.04, 0.197]
    outer.5: [-0.1, 0.117, 0.085]
    outer.6: [-0.068, 0.037, 0.198]
    outer.7: [-0.041, 0.001, 0.233]
    outer.8: [-0.021, -0.014, 0.243]
    outer.9: [-0.007, -0.018, 0.249]
    outer.10: [~, -0.019, 0.25]
  inner:
    inner.0: [~, 0.06, 0.3]
    inner.1: [-0.009, 0.06, 0.3]
    inner.2: [-0.025, 0.058, 0.297]
    inner.3: [-0.047, 0.055, 0.291]
    inner.4: [-0.076, 0.048, 0.286]
    inner.5: [-0.111, 0.042, 0.273]
    inner.6: [-0.153, 0.029, 0.232]
    inner.7: [-0.2, 0.118, 0.131]
    inner.8: [-0.125, 0.04, 0.263]
    inner.9: [-0.062, -0.016, 0.289]
    inner.10: [-0.025, -0.023, 0.297]
    inner.11: [~, -0.024, 0.3]
