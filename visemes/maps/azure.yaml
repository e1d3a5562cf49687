# Microsoft Azure Speech viseme IDs (Azure AI Speech documentation, "Get facial position
# with viseme": the 22 IDs of en-US and the IPA phonemes each one shows).
#
#   0 silence · 1 æ ə ʌ · 2 ɑ · 3 ɔ · 4 ɛ ʊ · 5 ɝ · 6 j i ɪ · 7 w u · 8 o · 9 aʊ · 10 ɔɪ
#   11 aɪ · 12 h · 13 ɹ · 14 l · 15 s z · 16 ʃ tʃ dʒ ʒ · 17 ð · 18 f v · 19 d t n θ
#   20 k g ŋ · 21 p b m
#
# labels: an ID -> the lipscript token it imports as: the ARPAbet phoneme of the ID's first
# IPA symbol (1 -> AH for ʌ, its stressed member; 4 -> EH; 6 -> IY; 7 -> UW, the vowel,
# which lasts longer than the glide w). 21 is the closure, `p.start`. There is no export
# to Azure IDs, so there is no from_poses.
name: Azure viseme ID
case_sensitive: true
labels:
  0: _
  1: AH
  2: AA
  3: AO
  4: EH
  5: ER
  6: IY
  7: UW
  8: OW
  9: AW
  10: OY
  11: AY
  12: HH
  13: r
  14: l
  15: s
  16: sh
  17: DH
  18: f
  19: t
  20: k
  21: p.start
