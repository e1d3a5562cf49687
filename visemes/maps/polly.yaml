# Amazon Polly's viseme letters for US English (Amazon Polly Developer Guide, "Viseme
# tables", English (US)): each letter and the phonemes it shows.
#
#   p: b m p · t: d n t · S: dʒ ʃ tʃ ʒ · T: ð θ · f: f v · k: g h k ŋ · i: j i ɪ · r: ɹ
#   s: s z · u: w u ʊ · @: ə ɚ · a: æ aɪ aʊ ɑ · e: eɪ · E: ɝ ɛ ʌ · o: oʊ · O: ɔ ɔɪ
#   sil: silence
#
# The letters are case-sensitive (S and s, T and t, E and e, O and o differ).
# labels: a letter -> the lipscript token it imports as: the ARPAbet phoneme of its first
# IPA symbol, except E -> EH (ɛ, the commonest of ɝ ɛ ʌ; ER has its own r-coloured class);
# p is the closure `p.start`; @ -> AX, the schwa. There is no export to Polly letters.
name: Amazon Polly viseme
case_sensitive: true
labels:
  p: p.start
  t: t
  S: JH
  T: DH
  f: f
  k: k
  i: IY
  r: r
  s: s
  u: UW
  "@": AX
  a: AA
  e: EY
  E: EH
  o: OW
  O: AO
  sil: _
