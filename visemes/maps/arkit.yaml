# Our poses as ARKit face blend shapes, for `lipc export --format arkit-csv|arkit-json`.
#
# names: Apple's 52 ARFaceAnchor.BlendShapeLocation coefficients in their documented
# (alphabetical) order; a value is 0 (neutral) to 1 (the full movement). Each frame's
# coefficient k is  clamp(Σ_j w_j · poses[j][k], 0, 1)  over the motion's pose weights w
# (the viseme classes and plosive states; the speech model's lip-contact columns, which
# are FE corrections of this face's own lips, have no ARKit counterpart). Only the names
# some pose uses are exported.
#
# poses: every value is a choice, made from Apple's description of each coefficient
# (jawOpen "opening of the lower jaw", mouthClose "closure of the lips independent of jaw
# position", mouthFunnel "contraction of both lips into an open shape", mouthPucker
# "contraction and compression of both closed lips", mouthRollLower "movement of the
# lower lip toward the inside of the mouth", mouthPress "upward compression of the lower
# lip", mouthStretch "leftward/rightward stretch of the mouth corners", mouthSmile
# "upward movement of the mouth corners", mouthLowerDown / mouthUpperUp "opening of the
# lower / upper lip", tongueOut "extension of the tongue") and from the jaw openings and
# lip shapes of PHONETICS (low vowels 10-15 mm incisor separation, high vowels and
# alveolars 2-6 mm; rounding for o u w, spreading for i e s). A bilabial closes the lips
# with mouthClose equal to its jawOpen, as ARKit rigs expect (the two cancel at the lips):
# 0.29, its 2 degrees over aa's 7 on the default face.
#
# jaw: the coefficient the face's own jaw gives, per frame: the jaw's angle (read from the
# motion as `lipc measure` reads it) over the widest jaw of the face's viseme poses,
# clamped to 0-1. No pose sets it.
name: ARKit
jaw: jawOpen
names: [browDownLeft, browDownRight, browInnerUp, browOuterUpLeft, browOuterUpRight,
        cheekPuff, cheekSquintLeft, cheekSquintRight, eyeBlinkLeft, eyeBlinkRight,
        eyeLookDownLeft, eyeLookDownRight, eyeLookInLeft, eyeLookInRight, eyeLookOutLeft,
        eyeLookOutRight, eyeLookUpLeft, eyeLookUpRight, eyeSquintLeft, eyeSquintRight,
        eyeWideLeft, eyeWideRight, jawForward, jawLeft, jawOpen, jawRight, mouthClose,
        mouthDimpleLeft, mouthDimpleRight, mouthFrownLeft, mouthFrownRight, mouthFunnel,
        mouthLeft, mouthLowerDownLeft, mouthLowerDownRight, mouthPressLeft, mouthPressRight,
        mouthPucker, mouthRight, mouthRollLower, mouthRollUpper, mouthShrugLower,
        mouthShrugUpper, mouthSmileLeft, mouthSmileRight, mouthStretchLeft,
        mouthStretchRight, mouthUpperUpLeft, mouthUpperUpRight, noseSneerLeft,
        noseSneerRight, tongueOut]
poses:
  sil: {}
  PP: {mouthClose: 0.29, mouthPressLeft: 0.35, mouthPressRight: 0.35}
  PP.start: {mouthClose: 0.29, mouthPressLeft: 0.5, mouthPressRight: 0.5,
             mouthRollLower: 0.1, mouthRollUpper: 0.1}
  PP.end: {mouthLowerDownLeft: 0.1, mouthLowerDownRight: 0.1}
  FF: {mouthRollLower: 0.6, mouthUpperUpLeft: 0.25, mouthUpperUpRight: 0.25,
       mouthShrugUpper: 0.1}
  TH: {tongueOut: 0.35, mouthLowerDownLeft: 0.1, mouthLowerDownRight: 0.1}
  DD: {mouthStretchLeft: 0.15, mouthStretchRight: 0.15}
  kk: {mouthStretchLeft: 0.1, mouthStretchRight: 0.1}
  CH: {mouthFunnel: 0.5, mouthPucker: 0.2, mouthShrugUpper: 0.2,
       mouthShrugLower: 0.15}
  SS: {mouthStretchLeft: 0.3, mouthStretchRight: 0.3, mouthSmileLeft: 0.1,
       mouthSmileRight: 0.1}
  nn: {mouthStretchLeft: 0.1, mouthStretchRight: 0.1}
  ll: {mouthStretchLeft: 0.1, mouthStretchRight: 0.1}
  RR: {mouthFunnel: 0.3, mouthPucker: 0.3}
  ww: {mouthPucker: 0.8, mouthFunnel: 0.3}
  aa: {mouthLowerDownLeft: 0.3, mouthLowerDownRight: 0.3,
       mouthUpperUpLeft: 0.1, mouthUpperUpRight: 0.1}
  E: {mouthStretchLeft: 0.3, mouthStretchRight: 0.3,
      mouthLowerDownLeft: 0.15, mouthLowerDownRight: 0.15}
  ih: {mouthSmileLeft: 0.3, mouthSmileRight: 0.3, mouthStretchLeft: 0.2,
       mouthStretchRight: 0.2}
  oh: {mouthFunnel: 0.6, mouthPucker: 0.2}
  ou: {mouthPucker: 0.8, mouthFunnel: 0.4}
