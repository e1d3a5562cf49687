# Rhubarb Lip Sync's mouth shapes (Daniel Wolf, Rhubarb Lip Sync README, "Mouth shapes";
# the phone-to-shape rules of rhubarb/src/animation/animation-rules.cpp).
#
#   A  closed mouth: P B M            B  slightly open, clenched teeth: most consonants, EE
#   C  open mouth: EH AE              D  wide open: AA
#   E  slightly rounded: AO ER        F  puckered: UW OW W
#   G  upper teeth on the lower lip: F V (extended shape)
#   H  tongue raised behind the upper teeth: long L (extended shape)
#   X  idle, the mouth at rest (extended shape)
#
# labels:  a cue's shape -> the lipscript token it imports as (a phoneme symbol, with a
#          plosive state where one is meant). A is the closure itself, so `p.start`: the
#          lips stay pressed for the whole cue. B takes `s` (the clenched-teeth consonant
#          class SS), as Rhubarb gives B to S, Z, T, D and most consonants.
# from_poses: a lipscript pose (viseme class or plosive state) -> the shape it exports as;
#          every pose of the library has one. Choices follow Rhubarb's own rules for the
#          phones of each class (animation-rules.cpp): T D S Z TH DH SH CH JH -> B (of
#          their shape sets {B, F} B is the basic one); K G N NG -> B; L -> H; R -> E (as
#          ER); W -> F; IY IH -> B; a plosive's release opens to B (Rhubarb gives the
#          release to the next phone; B is the least committed open shape).
name: Rhubarb Lip Sync
case_sensitive: false
labels:
  A: p.start
  B: s
  C: EH
  D: AA
  E: AO
  F: UW
  G: f
  H: l
  X: _
from_poses:
  sil: X
  PP: A
  PP.start: A
  PP.end: B
  FF: G
  TH: B
  DD: B
  kk: B
  CH: B
  SS: B
  nn: B
  ll: H
  RR: E
  ww: F
  aa: D
  E: C
  ih: B
  oh: E
  ou: F
