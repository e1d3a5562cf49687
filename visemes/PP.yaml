# /p/ /b/ /m/: the base shape and the start state are the closure: the inner lip edges stay
# together where they are at rest while the jaw turns 2 degrees (the MRI guide: 3.1 for
# bilabials), so the lips are pressed: each vermilion border moves 0.16 cm toward the slit
# (the lips' height 16 % less) and the lips bulge a little forward.
# Parameters (cm, degrees): jaw = 2, U = 0, H = 0, Uo = -0.16, Ho = -0.16, W = 0, C = 0, Pu = 0.07, Pl = 0.1, Pc = 0.02
# Authored with the recipe of docs/visemes.md ("How the library was authored"): lip
# targets are relative to the jaw, the opening's shape authored in place.
name: PP
phonemes: [b, m, p]
description: 'bilabials /p b m/: the lips pressed together (start), then parted by the release (end)'
source: 'chosen, after the thesis (§5: /p/ starts with the lips pressed, then the air burst parts them, the lips moving slightly forward and apart) and an MRI-fitted articulatory model (one speaker; guide values: bilabial jaw angle -3.1 deg, protrusion 0.07 cm, lips compressed)'
mirror: true
method: min-energy
jaw: {angle: 2}
stages:
  outer:
    outer.0: [~, -0.16, 0.07]
    outer.1: [0, -0.159, 0.07]
    outer.2: [0, -0.152, 0.068]
    outer.3: [0, -0.127, 0.061]
    outer.4: [0, -0.049, 0.047]
    outer.5: [0, 0.167, 0.02]
    outer.6: [0, 0.352, 0.063]
    outer.7: [0, 0.457, 0.086]
    outer.8: [0, 0.504, 0.096]
    outer.9: [0, 0.519, 0.1]
    outer.10: [~, 0.521, 0.1]
  inner:
    inner.0: [~, 0, 0.07]
    inner.1: [0, 0, 0.07]
    inner.2: [0, 0, 0.069]
    inner.3: [0, 0.001, 0.067]
    inner.4: [0, 0.004, 0.063]
    inner.5: [0, 0.017, 0.055]
    inner.6: [0, 0.058, 0.041]
    inner.7: [0, 0.168, 0.02]
    inner.8: [0, 0.278, 0.069]
    inner.9: [0, 0.336, 0.092]
    inner.10: [0, 0.352, 0.099]
    inner.11: [~, 0.356, 0.1]
states:
  start:
    description: lips pressed together, slightly forward (the closure)
    stages: {}   # the base pose as it is
  end:
    description: 'the release: lips parted by the burst, slightly forward'
    jaw: {angle: 2.5}
    stages:
      outer:
        outer.0: [~, 0.04, 0.1]
        outer.1: [0, 0.04, 0.1]
        outer.2: [0, 0.038, 0.096]
        outer.3: [0, 0.036, 0.086]
        outer.4: [0, 0.058, 0.063]
        outer.5: [0, 0.189, 0.02]
        outer.6: [0, 0.16, 0.063]
        outer.7: [0, 0.152, 0.086]
        outer.8: [0, 0.151, 0.096]
        outer.9: [0, 0.151, 0.1]
        outer.10: [~, 0.151, 0.1]
      inner:
        inner.0: [~, 0.05, 0.1]
        inner.1: [0, 0.05, 0.1]
        inner.2: [0, 0.049, 0.099]
        inner.3: [0, 0.047, 0.096]
        inner.4: [0, 0.044, 0.088]
        inner.5: [0, 0.049, 0.075]
        inner.6: [0, 0.082, 0.053]
        inner.7: [0, 0.189, 0.02]
        inner.8: [0, 0.156, 0.069]
        inner.9: [0, 0.146, 0.092]
        inner.10: [0, 0.144, 0.099]
        inner.11: [~, 0.144, 0.1]
