# The lipscript phoneme table: every phoneme symbol a script may use, its viseme class,
# whether it is a plosive, and its default duration.
#
# Format (docs/language.md, "The phoneme table"):
#   viseme_classes: the viseme classes, one file visemes/<class>.yaml each.
#   rest:           the rest pose `_` (viseme and default duration).
#   plosive_stages: default durations of a bare plosive's two states, in ms.
#   phonemes:       SYMBOL: {viseme, ms, plosive, vowel, example} or SYMBOL: {like: OTHER}.
#     ms       default duration in milliseconds (an integer, so timing stays exact);
#     plosive  true for phonemes with `.start` / `.end` states (bilabial closure, release);
#     vowel    true where ARPAbet stress digits 0/1/2 may follow the symbol (AA1 = AA);
#     like     copy every field not given from the named entry (letter sounds use this to
#              name the ARPAbet phoneme whose values they take).
#   Symbols are case-insensitive: `AA1`, `aa` and `Aa` are one phoneme. A letter consonant and
#   the ARPAbet consonant of the same name (p / P, th / TH) are one entry. Adding a phoneme is
#   adding a line here.
#
# Default durations: the MITalk inherent durations (Allen, Hunnicutt & Klatt 1987, after
# Klatt 1979) rounded to the nearest 10 ms, half
# up (IH 135 -> 140, IY 155 -> 160, NG 95 -> 100, S 105 -> 110, SH 105 -> 110, Z 75 -> 80,
# B 85 -> 90, T 75 -> 80, D 75 -> 80), so that scripts using only defaults plan on a 10 ms
# grid (at most 100 fps). These are a choice for readable defaults, not a model of speech
# rate; connected speech is faster (Klatt 1976: stressed vowels ~130 ms, consonants ~70 ms).
#
# Plosive stages: a bare p, b or m expands into p.start (the closure stage, 50 ms) and p.end
# (the release stage, 40 ms), rounded from Crystal & House 1988 (stop closure ~53 ms, release
# 18 ms voiced / 39 ms voiceless). The two stages sum to P's 90 ms.
#
# Viseme classes: the 15 Oculus/MPEG-4 classes plus lipscript's splits: `ll` (l, tongue tip
# up; the thesis tells l from n by the tongue) and `ww` (w, strong rounding). Mappings of
# ARPAbet phonemes the Oculus set does not list are choices: AE AH AX AW AY -> aa (open
# vowels and diphthongs starting open), ER -> RR (r-coloured), EY -> E, OY -> oh,
# HH -> kk (as Amazon Polly's k class), Y -> ih (Polly's i class), NG -> kk.

viseme_classes: [sil, PP, FF, TH, DD, kk, CH, SS, nn, ll, RR, ww, aa, E, ih, oh, ou]

# `_`: the rest pose. Its default duration (200 ms) is a choice: a short pause.
rest: {viseme: sil, ms: 200}

plosive_stages: {start_ms: 50, end_ms: 40}

phonemes:
  # ARPAbet vowels (CMU Pronouncing Dictionary; AX from MITalk)
  AA: {viseme: aa, ms: 240, vowel: true, example: "f-a-ther"}
  AE: {viseme: aa, ms: 230, vowel: true, example: "c-a-t"}
  AH: {viseme: aa, ms: 140, vowel: true, example: "b-u-t"}
  AO: {viseme: oh, ms: 240, vowel: true, example: "th-ough-t"}
  AW: {viseme: aa, ms: 260, vowel: true, example: "c-ow"}
  AX: {viseme: aa, ms: 120, vowel: true, example: "a-bout"}
  AY: {viseme: aa, ms: 250, vowel: true, example: "h-i-de"}
  EH: {viseme: E, ms: 150, vowel: true, example: "b-e-d"}
  ER: {viseme: RR, ms: 180, vowel: true, example: "h-ur-t"}
  EY: {viseme: E, ms: 190, vowel: true, example: "b-ai-t"}
  IH: {viseme: ih, ms: 140, vowel: true, example: "b-i-t"}
  IY: {viseme: ih, ms: 160, vowel: true, example: "b-ee-t"}
  OW: {viseme: oh, ms: 220, vowel: true, example: "t-oe"}
  OY: {viseme: oh, ms: 280, vowel: true, example: "t-oy"}
  UH: {viseme: ou, ms: 160, vowel: true, example: "b-oo-k"}
  UW: {viseme: ou, ms: 210, vowel: true, example: "l-oo-p"}

  # Consonants: letter sounds that are also ARPAbet names
  b:  {viseme: PP, ms: 90, plosive: true, example: "b-e"}
  ch: {viseme: CH, ms: 70, example: "ch-air"}
  d:  {viseme: DD, ms: 80, example: "d-ay"}
  f:  {viseme: FF, ms: 100, example: "f-ar"}
  g:  {viseme: kk, ms: 80, example: "g-o"}
  k:  {viseme: kk, ms: 80, example: "c-all"}
  l:  {viseme: ll, ms: 80, example: "l-ip"}
  m:  {viseme: PP, ms: 70, plosive: true, example: "m-e"}
  n:  {viseme: nn, ms: 60, example: "n-ot"}
  ng: {viseme: kk, ms: 100, example: "si-ng"}
  p:  {viseme: PP, ms: 90, plosive: true, example: "p-ut"}
  r:  {viseme: RR, ms: 80, example: "r-ed"}
  s:  {viseme: SS, ms: 110, example: "s-ir"}
  sh: {viseme: CH, ms: 110, example: "sh-e"}
  t:  {viseme: DD, ms: 80, example: "t-ip"}
  th: {viseme: TH, ms: 90, example: "th-ink"}
  v:  {viseme: FF, ms: 60, example: "v-ery"}
  w:  {viseme: ww, ms: 80, example: "w-e"}
  y:  {viseme: ih, ms: 80, example: "y-es"}
  z:  {viseme: SS, ms: 80, example: "z-oo"}
  zh: {viseme: CH, ms: 70, example: "mea-s-ure"}

  # ARPAbet-only consonants
  DH: {viseme: TH, ms: 50, example: "th-is"}
  HH: {viseme: kk, ms: 80, example: "h-at"}
  JH: {viseme: CH, ms: 70, example: "j-oy"}

  # Letter sounds that differ from an ARPAbet name: each takes the values of the ARPAbet
  # phoneme named by `like` (the thesis's five vowels a e i o u, and h, j).
  a: {like: AA, example: "the thesis's /a/ (l-u-ll)"}
  e: {like: EH}
  i: {like: IY, example: "the thesis's /i/ (l-i-p)"}
  o: {like: OW, example: "the thesis's /o/"}
  u: {like: UW, example: "the thesis's /u/ (l-oo-p)"}
  h: {like: HH}
  j: {like: JH}
