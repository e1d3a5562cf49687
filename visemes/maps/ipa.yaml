# IPA phone labels -> ARPAbet, for aligners that label phones in IPA (the Montreal Forced
# Aligner's english_us_mfa / english_mfa models; Praat TextGrids written by hand).
#
# A label is first normalised: length, stress and syllabicity marks and every combining
# diacritic (ː ˑ ˈ ˌ ◌̩ ◌̪ ◌̃ the tie bar ◌͡◌ ...) and the modifier letters of secondary
# articulation (ʰ ʲ ʷ ˠ ˤ) are removed, so `tʰ`, `t̪`, `dʲ`, `iː`, `ɫ̩`, `t͡ʃ` read as t, t, d,
# i, ɫ, tʃ. Then the whole label is looked up below; failing that it is split greedily
# into the longest symbols below (`aɪ`, `tʃ`, ...). A label that still has an unknown
# piece is an error naming the file, line and label.
#
# Values are ARPAbet symbols from visemes/phonemes.yaml. Choices: ɒ -> AA (the lips of the
# open back vowel are barely rounded); ɾ (flap) -> D; ʔ (glottal stop) -> HH (no lip
# gesture, the kk class); c ɟ (MFA's palatalised k g) -> K G; ç x -> HH; ɲ -> N; ʎ -> L;
# kp ɡb (MFA's labial-velars) -> K G.
name: IPA
symbols:
  # vowels
  i: IY
  y: IY
  ɪ: IH
  e: EY
  ɛ: EH
  æ: AE
  a: AA
  ɑ: AA
  ɒ: AA
  ɐ: AH
  ʌ: AH
  ə: AX
  ɚ: ER
  ɝ: ER
  ɜ: ER
  ɔ: AO
  o: OW
  ʊ: UH
  u: UW
  ʉ: UW
  ɯ: UW
  # diphthongs
  aɪ: AY
  aj: AY
  aʊ: AW
  aw: AW
  eɪ: EY
  ej: EY
  oʊ: OW
  ow: OW
  əʊ: OW
  əw: OW
  ɔɪ: OY
  ɔj: OY
  # consonants
  p: P
  b: B
  m: M
  ɱ: M
  f: F
  v: V
  θ: TH
  ð: DH
  t: T
  d: D
  ɾ: D
  n: N
  s: S
  z: Z
  ʃ: SH
  ʒ: ZH
  tʃ: CH
  dʒ: JH
  k: K
  ɡ: G
  g: G
  c: K
  ɟ: G
  kp: K
  ɡb: G
  ŋ: NG
  ɲ: N
  h: HH
  ɦ: HH
  ç: HH
  x: HH
  ʔ: HH
  ɹ: R
  r: R
  ɻ: R
  l: L
  ɫ: L
  ʎ: L
  j: Y
  w: W
  ʍ: W
