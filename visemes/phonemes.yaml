# The lipscript phoneme table: every phoneme symbol a script may use, its viseme class,
# whether it is a plosive, and its default duration.
#
# Format (docs/language.md, "The phoneme table"):
#   viseme_classes: the viseme classes, one file visemes/<class>.yaml each.
#   rest:           the rest pose `_` (viseme and default duration).
#   plosive_stages: default durations of a bare plosive's two states, in ms.
#   ipa:            the IPA inventory, IPA: {as, why} or IPA: {viseme, ms, why} (below).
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

# -- The IPA inventory ----------------------------------------------------------------------
# Every phone a script may write in IPA (`/y/`, `/ˈyː/`, `/ʁ/`: docs/language.md, "IPA in
# scripts") and every phone espeak-ng's voices speak for the 20 languages of
# tests/data/languages/ (the coverage set: tests/data/languages/phones.yaml), keyed by IPA:
#   IPA: {as: SYMBOL, why}                    the phone IS an entry above (ARPAbet or letter
#                                             sound): it takes that entry's viseme, duration
#                                             and plosive flag, and a generated script writes
#                                             that symbol (so English stays ARPAbet);
#   IPA: {viseme, ms, vowel, state, why}      a phone of its own; `state: end` shows the
#                                             plosive class's release pose (lips parted).
#   why: the articulatory reason for the class (what the lips, jaw and tongue do).
# Only base symbols are listed. A phone as written is parsed, not enumerated: stress marks
# (ˈ ˌ) before it, length marks (ː long: 1.5 x the duration, ˑ half-long: 1.25 x), tones
# (tone letters ˥˦˧˨˩ and digits; a tone does not move the lips), every combining diacritic
# (nasal ◌̃, syllabic ◌̩, voiceless ◌̥, dental ◌̪, lowered ◌̞, the tie bar ◌͡◌ ...) and the
# modifier letters of secondary articulation and release (ʰ ʲ ʷ ˠ ˤ ⁿ ˡ ʱ ʼ ᵝ) are read and
# set aside: nasal vowels take their oral shapes, palatalised and aspirated consonants their
# plain ones. A phone that is no key here is split into the longest keys it is made of
# (espeak-ng's /iou/ -> i o u, /ts/ is a key of its own).
# Sources: the IPA chart (International Phonetic Association 2015) for the places and
# manners; Ladefoged & Maddieson 1996 (The Sounds of the World's Languages) for front
# rounded vowels (rounded and protruded lips, the tongue of the unrounded front vowel),
# uvular and pharyngeal articulations (no lip gesture), trills and taps (the tongue tip at
# the alveolar ridge) and bilabial fricatives (the lips approximated, not closed); the
# espeak-ng phoneme tables (phsource/ph_*) for the names espeak-ng writes. Viseme classes
# are choices within those descriptions. Uvular and pharyngeal sounds take `kk`, the class
# of /h/ and the velars, whose lip dominance is 0.25 (coarticulation.yaml): they have no lip
# target of their own and their neighbours' lips prevail, their tongue body raised or
# retracted as kk's is.
ipa:
  # vowels that are ARPAbet vowels
  "i": {as: IY, why: "close front unrounded: spread lips, jaw nearly closed"}
  "ɪ": {as: IH, why: "near-close front unrounded: spread lips"}
  "e": {as: EY, why: "close-mid front unrounded: spread lips, half open"}
  "ɛ": {as: EH, why: "open-mid front unrounded: spread lips, half open"}
  "æ": {as: AE, why: "near-open front unrounded: jaw open"}
  "a": {as: AA, why: "open front unrounded: jaw open, lips neutral"}
  "ɑ": {as: AA, why: "open back unrounded: jaw open, lips neutral"}
  "ɒ": {as: AA, why: "open back, barely rounded: jaw open"}
  "ɐ": {as: AH, why: "near-open central: jaw open, lips neutral"}
  "ʌ": {as: AH, why: "open-mid back unrounded: jaw open, lips neutral"}
  "ə": {as: AX, why: "mid central (schwa): lips and jaw neutral"}
  "ɚ": {as: ER, why: "r-coloured schwa: lips a little rounded"}
  "ɝ": {as: ER, why: "r-coloured open-mid central: lips a little rounded"}
  "ɔ": {as: AO, why: "open-mid back rounded: lips rounded, jaw open"}
  "o": {as: OW, why: "close-mid back rounded: lips rounded and forward"}
  "ʊ": {as: UH, why: "near-close back rounded: lips rounded"}
  "u": {as: UW, why: "close back rounded: lips rounded, protruded, small opening"}
  "aɪ": {as: AY, why: "diphthong from open to close front: starts open"}
  "aʊ": {as: AW, why: "diphthong from open to close back: starts open"}
  "eɪ": {as: EY, why: "diphthong, mid to close front: spread lips"}
  "oʊ": {as: OW, why: "diphthong, mid to close back: rounded lips"}
  "əʊ": {as: OW, why: "diphthong, mid to close back: rounded lips"}
  "ɔɪ": {as: OY, why: "diphthong from open-mid back rounded: rounded lips first"}
  # vowels of their own
  "y": {viseme: ww, ms: 160, vowel: true, why: "close front rounded: /u/'s rounded, protruded lips; the tongue front as for /i/ (the library's vowels carry no tongue target of their own, so ou's tongue is ih's)"}
  "ʏ": {viseme: ww, ms: 140, vowel: true, why: "near-close front rounded: /ʊ/'s rounded lips, the tongue front"}
  "ʉ": {viseme: ou, ms: 160, vowel: true, why: "close central rounded: rounded, protruded lips"}
  "ø": {viseme: oh, ms: 180, vowel: true, why: "close-mid front rounded: /o/'s rounded lips, the tongue front"}
  "ɵ": {viseme: oh, ms: 150, vowel: true, why: "close-mid central rounded: rounded lips"}
  "œ": {viseme: oh, ms: 160, vowel: true, why: "open-mid front rounded: rounded lips, jaw half open"}
  "ɶ": {viseme: oh, ms: 180, vowel: true, why: "open front rounded: rounded lips, jaw open"}
  "ɞ": {viseme: oh, ms: 160, vowel: true, why: "open-mid central rounded: rounded lips"}
  "ɨ": {viseme: ih, ms: 130, vowel: true, why: "close central unrounded: spread lips, jaw nearly closed"}
  "ɯ": {viseme: ih, ms: 140, vowel: true, why: "close back unrounded: unrounded lips, jaw nearly closed"}
  "ɤ": {viseme: E, ms: 150, vowel: true, why: "close-mid back unrounded: unrounded lips, half open"}
  "ɘ": {viseme: E, ms: 130, vowel: true, why: "close-mid central unrounded: lips neutral, half open"}
  "ɜ": {viseme: E, ms: 160, vowel: true, why: "open-mid central unrounded (not r-coloured): lips neutral, half open"}
  # consonants that are ARPAbet consonants (bilabials close as in English)
  "p": {as: P, why: "voiceless bilabial stop: the lips closed, then released"}
  "b": {as: B, why: "voiced bilabial stop: the lips closed, then released"}
  "ɓ": {as: B, why: "bilabial implosive: the lips closed, then released"}
  "m": {as: M, why: "bilabial nasal: the lips closed"}
  "f": {as: F, why: "labiodental fricative: the lower lip against the upper incisors"}
  "v": {as: V, why: "labiodental fricative: the lower lip against the upper incisors"}
  "θ": {as: TH, why: "dental fricative: the tongue tip between the teeth"}
  "ð": {as: DH, why: "dental fricative: the tongue tip between the teeth"}
  "t": {as: T, why: "alveolar stop: the tongue tip at the ridge, lips free"}
  "d": {as: D, why: "alveolar stop: the tongue tip at the ridge, lips free"}
  "n": {as: N, why: "alveolar nasal: the tongue tip at the ridge"}
  "s": {as: S, why: "alveolar sibilant: teeth nearly together"}
  "z": {as: Z, why: "alveolar sibilant: teeth nearly together"}
  "ʃ": {as: SH, why: "postalveolar sibilant: lips forward and flared"}
  "ʒ": {as: ZH, why: "postalveolar sibilant: lips forward and flared"}
  "tʃ": {as: CH, why: "postalveolar affricate: lips forward and flared"}
  "dʒ": {as: JH, why: "postalveolar affricate: lips forward and flared"}
  "k": {as: K, why: "velar stop: the back of the tongue raised, lips free"}
  "ɡ": {as: G, why: "velar stop: the back of the tongue raised, lips free"}
  "g": {as: G, why: "velar stop (the Latin letter for ɡ)"}
  "ŋ": {as: NG, why: "velar nasal: the back of the tongue raised"}
  "h": {as: HH, why: "glottal fricative: no articulation above the larynx; lips free"}
  "l": {as: L, why: "alveolar lateral: the tongue tip up at the ridge"}
  "ɫ": {as: L, why: "velarised lateral: the tongue tip up at the ridge"}
  "ɹ": {as: R, why: "alveolar approximant (English r): lips a little rounded"}
  "w": {as: W, why: "labial-velar approximant: strongly rounded lips"}
  "ɥ": {as: W, why: "labial-palatal approximant: rounded lips like /w/, the tongue front"}
  "j": {as: Y, why: "palatal approximant: spread lips, the tongue front"}
  # consonants of their own
  "ɸ": {viseme: PP, state: end, ms: 80, why: "bilabial fricative: the lips nearly closed, not sealed (PP's release pose)"}
  "β": {viseme: PP, state: end, ms: 60, why: "bilabial fricative or approximant: the lips nearly closed, not sealed (PP's release pose)"}
  "ʋ": {viseme: FF, ms: 60, why: "labiodental approximant: the lower lip toward the upper incisors"}
  "ɱ": {viseme: FF, ms: 70, why: "labiodental nasal: the lower lip against the upper incisors"}
  "ʍ": {viseme: ww, ms: 80, why: "voiceless labial-velar: strongly rounded lips"}
  "r": {viseme: DD, ms: 80, why: "alveolar trill: the tongue tip against the ridge, lips neutral"}
  "ɾ": {viseme: DD, ms: 40, why: "alveolar tap: the tongue tip strikes the ridge, lips neutral"}
  "ɽ": {viseme: DD, ms: 40, why: "retroflex flap: the tongue tip behind the ridge, lips neutral"}
  "ʀ": {viseme: kk, ms: 80, why: "uvular trill: the back of the tongue at the uvula; no lip target"}
  "ʁ": {viseme: kk, ms: 80, why: "uvular fricative: the back of the tongue at the uvula; no lip target (kk's low lip dominance: the neighbours' lips)"}
  "χ": {viseme: kk, ms: 90, why: "uvular fricative: the back of the tongue at the uvula; no lip target"}
  "q": {viseme: kk, ms: 80, why: "uvular stop: the back of the tongue at the uvula; no lip target"}
  "ɢ": {viseme: kk, ms: 80, why: "uvular stop: the back of the tongue at the uvula; no lip target"}
  "ɴ": {viseme: kk, ms: 80, why: "uvular nasal: the back of the tongue at the uvula; no lip target"}
  "ħ": {viseme: kk, ms: 90, why: "pharyngeal fricative: the tongue root retracted; no lip target"}
  "ʕ": {viseme: kk, ms: 80, why: "pharyngeal fricative: the tongue root retracted; no lip target"}
  "ʔ": {viseme: kk, ms: 50, why: "glottal stop: no articulation above the larynx; no lip target"}
  "x": {viseme: kk, ms: 90, why: "velar fricative: the back of the tongue raised, lips free"}
  "ɣ": {viseme: kk, ms: 70, why: "velar fricative: the back of the tongue raised, lips free"}
  "ɰ": {viseme: kk, ms: 70, why: "velar approximant: the back of the tongue raised, lips unrounded"}
  "c": {viseme: kk, ms: 80, why: "palatal stop: the tongue body against the hard palate, lips free"}
  "ɟ": {viseme: kk, ms: 80, why: "palatal stop: the tongue body against the hard palate, lips free"}
  "ç": {viseme: kk, ms: 90, why: "palatal fricative: the tongue body near the hard palate, lips free"}
  "ʝ": {viseme: kk, ms: 70, why: "palatal fricative: the tongue body near the hard palate, lips free"}
  "ɲ": {viseme: nn, ms: 70, why: "palatal nasal: the tongue body against the palate, the jaw as for /n/"}
  "ɳ": {viseme: nn, ms: 60, why: "retroflex nasal: the tongue tip behind the ridge"}
  "ʈ": {viseme: DD, ms: 80, why: "retroflex stop: the tongue tip behind the ridge, lips free"}
  "ɖ": {viseme: DD, ms: 80, why: "retroflex stop: the tongue tip behind the ridge, lips free"}
  "ɗ": {viseme: DD, ms: 80, why: "alveolar implosive: the tongue tip at the ridge, lips free"}
  "ʎ": {viseme: ll, ms: 80, why: "palatal lateral: the tongue raised, lips as for /l/"}
  "ɭ": {viseme: ll, ms: 80, why: "retroflex lateral: the tongue tip up, lips as for /l/"}
  "ɬ": {viseme: ll, ms: 90, why: "lateral fricative: the tongue tip up at the ridge"}
  "ɮ": {viseme: ll, ms: 80, why: "lateral fricative: the tongue tip up at the ridge"}
  "ɻ": {viseme: RR, ms: 80, why: "retroflex approximant: lips a little rounded, as English r"}
  "ts": {viseme: SS, ms: 100, why: "alveolar affricate: teeth nearly together, lips spread"}
  "dz": {viseme: SS, ms: 90, why: "alveolar affricate: teeth nearly together, lips spread"}
  "ɕ": {viseme: CH, ms: 110, why: "alveolo-palatal sibilant: lips forward, teeth nearly together"}
  "ʑ": {viseme: CH, ms: 80, why: "alveolo-palatal sibilant: lips forward, teeth nearly together"}
  "tɕ": {viseme: CH, ms: 90, why: "alveolo-palatal affricate: lips forward, teeth nearly together"}
  "dʑ": {viseme: CH, ms: 80, why: "alveolo-palatal affricate: lips forward, teeth nearly together"}
  "ʂ": {viseme: CH, ms: 110, why: "retroflex sibilant: lips forward, teeth nearly together"}
  "ʐ": {viseme: CH, ms: 80, why: "retroflex sibilant: lips forward, teeth nearly together"}
  "ɧ": {viseme: CH, ms: 110, why: "the Swedish sj sound: lips rounded and forward"}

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
