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
# with mouthClose equal to its jawOpen, as ARKit rigs expect (the two cancel at the lips).
name: ARKit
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
  PP: {jawOpen: 0.08, mouthClose: 0.08, mouthPressLeft: 0.35, mouthPressRight: 0.35}
  PP.start: {jawOpen: 0.08, mouthClose: 0.08, mouthPressLeft: 0.5, mouthPressRight: 0.5,
             mouthRollLower: 0.1, mouthRollUpper: 0.1}
  PP.end: {jawOpen: 0.12, mouthLowerDownLeft: 0.1, mouthLowerDownRight: 0.1}
  FF: {jawOpen: 0.08, mouthRollLower: 0.6, mouthUpperUpLeft: 0.25, mouthUpperUpRight: 0.25,
       mouthShrugUpper: 0.1}
  TH: {jawOpen: 0.15, tongueOut: 0.35, mouthLowerDownLeft: 0.1, mouthLowerDownRight: 0.1}
  DD: {jawOpen: 0.15, mouthStretchLeft: 0.15, mouthStretchRight: 0.15}
  kk: {jawOpen: 0.2, mouthStretchLeft: 0.1, mouthStretchRight: 0.1}
  CH: {jawOpen: 0.1, mouthFunnel: 0.5, mouthPucker: 0.2, mouthShrugUpper: 0.2,
       mouthShrugLower: 0.15}
  SS: {jawOpen: 0.05, mouthStretchLeft: 0.3, mouthStretchRight: 0.3, mouthSmileLeft: 0.1,
       mouthSmileRight: 0.1}
  nn: {jawOpen: 0.15, mouthStretchLeft: 0.1, mouthStretchRight: 0.1}
  ll: {jawOpen: 0.22, mouthStretchLeft: 0.1, mouthStretchRight: 0.1}
  RR: {jawOpen: 0.1, mouthFunnel: 0.3, mouthPucker: 0.3}
  ww: {jawOpen: 0.05, mouthPucker: 0.8, mouthFunnel: 0.3}
  aa: {jawOpen: 0.6, mouthLowerDownLeft: 0.3, mouthLowerDownRight: 0.3,
       mouthUpperUpLeft: 0.1, mouthUpperUpRight: 0.1}
  E: {jawOpen: 0.35, mouthStretchLeft: 0.3, mouthStretchRight: 0.3,
      mouthLowerDownLeft: 0.15, mouthLowerDownRight: 0.15}
  ih: {jawOpen: 0.18, mouthSmileLeft: 0.3, mouthSmileRight: 0.3, mouthStretchLeft: 0.2,
       mouthStretchRight: 0.2}
  oh: {jawOpen: 0.4, mouthFunnel: 0.6, mouthPucker: 0.2}
  ou: {jawOpen: 0.15, mouthPucker: 0.8, mouthFunnel: 0.4}
