# Preston Blair's mouth shapes, as Papagayo-NG names them (phonemes_preston_blair.py: AI,
# E, etc, FV, L, MBP, O, rest, U, WQ) and as Moho switch layers and Rhubarb's
# `--datUsePrestonBlair` export spell them (Rhubarb's dat exporter: A MBP, B etc, C E,
# D AI, E O, F U, G FV, H L, X rest). Papagayo's conversion from CMU/ARPAbet:
#   AI = AA AE AH AY IH · O = AO AW OW · E = EH ER EY IY · U = UH UW · WQ = W OY
#   MBP = M B P · FV = F V · L = L N NG · etc = CH D DH G HH JH K R S SH T TH Y Z ZH
#
# labels:  a shape name -> the lipscript token it imports as. MBP is the closure
#          (`p.start`); etc is the generic consonant, imported as `s` (class SS, teeth
#          together, as Rhubarb's B, which it exports as etc).
# from_poses: a lipscript pose -> the shape it exports as (following Papagayo's table
#          above for the ARPAbet phonemes of each class; ih -> E as IY, the class's long
#          vowel; nn -> L as N).
name: Preston Blair (Papagayo, Moho)
case_sensitive: false
labels:
  AI: AA
  E: EH
  etc: s
  FV: f
  L: l
  MBP: p.start
  O: OW
  rest: _
  U: UW
  WQ: w
from_poses:
  sil: rest
  PP: MBP
  PP.start: MBP
  PP.end: etc
  FF: FV
  TH: etc
  DD: etc
  kk: etc
  CH: etc
  SS: etc
  nn: L
  ll: L
  RR: etc
  ww: WQ
  aa: AI
  E: E
  ih: E
  oh: O
  ou: U
