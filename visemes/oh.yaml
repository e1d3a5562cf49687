# The thesis's /o/, literally: Liu (2005), "A Study and Application of a Model-based Speech
# Synthesis System", §4.1-4.4 (outer contour, inner contour, chin, face shape), right half,
# cm. The thesis writes every target as (u, v, w) and says that the fine-tuning stages
# (inner contour, chin) "need not give all three directions: front-view corrections give
# only (u, v), side-view corrections only w", and measures (u, v) from the front photograph
# and (v, w) from the side one (§3.3). Our reading: in those two stages a zero component
# is a direction that was not given, so
#   - (0, 0, w) constrains w only (a side-view correction);
#   - (u, v, 0) constrains u and v only (a front-view correction);
#   - (0, v, w) constrains v and w only (a side-view measurement);
#   - a target with no zero is a full (u, v, w) target;
#   - the face-shape stage's "(-0.05, 0, 0)" constrains x only, as the thesis says
#     ("the constraint is limited to a small displacement in the X direction").
# Midline nodes stay at x = 0 by symmetry whether or not their x is given.
# The outer contour comes from photographs (front and side), so every outer target is full.
name: oh
phonemes: [AO, OW, OY, o]
description: >
  /o/ as in "toe": lips rounded and pushed forward, corners drawn in about 0.5 cm, the
  lower lip and the jaw down about 1 cm.
source: Liu 2005, §4 (the thesis's worked example, numbers used literally)
mirror: true
method: min-energy
stages:
  outer:   # §4.1, clockwise from the top centre of the upper lip to the bottom centre
    outer.0:  [0, 0.02, 0.23]
    outer.1:  [-0.0001, -0.007, 0.23]
    outer.2:  [-0.08, -0.07, 0.23]
    outer.3:  [-0.17, -0.2, 0.2]
    outer.4:  [-0.32, -0.33, 0.2]
    outer.5:  [-0.48, -0.48, 0.2]     # the mouth corner
    outer.6:  [-0.33, -0.61, 0.04]
    outer.7:  [-0.25, -0.74, -0.06]
    outer.8:  [-0.14, -0.86, -0.13]
    outer.9:  [-0.08, -0.97, -0.08]
    outer.10: [0, -0.98, -0.08]
  inner:   # §4.2, top to bottom
    inner.0:  [~, ~, 0.27]            # (0, 0, 0.27): w only
    inner.1:  [~, 0.01, 0.24]          # (0, 0.01, 0.24): v, w only
    inner.2:  [-0.02, 0, ~]           # (-0.02, 0, 0): u, v only
    inner.3:  [-0.17, -0.18, ~]
    inner.4:  [~, -0.25, 0.35]
    inner.5:  [-0.36, -0.31, ~]
    inner.6:  [~, ~, 0.19]
    inner.7:  [-0.82, -0.48, 0.62]    # the inner mouth corner
    inner.8:  [~, ~, 0.11]
    inner.9:  [~, -0.96, 0.023]
    inner.10: [~, -1, 0.028]
    inner.11: [~, -0.98, -0.02]
  chin:    # §4.3, midline nodes top to bottom
    chin.0: [~, -0.89, ~]             # (0, -0.89, 0): v only (a midline node)
    chin.1: [~, ~, -0.08]
    chin.2: [~, ~, -0.1]
    chin.3: [~, ~, -0.14]
    chin.4: [~, ~, -0.27]
    chin.5: [~, ~, -0.41]
  face:    # §4.4, the lower-face outline, x only: /o/ makes the lower face too wide
    jaw.0: [-0.05, ~, ~]
    jaw.1: [-0.05, ~, ~]
    jaw.2: [-0.05, ~, ~]
    jaw.3: [-0.05, ~, ~]
    jaw.4: [-0.05, ~, ~]
    jaw.5: [-0.05, ~, ~]
