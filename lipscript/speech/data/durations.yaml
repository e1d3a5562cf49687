# The duration model of lipscript/speech/durations.py: Klatt's segmental duration rules
# as used in MITalk.
#
# Sources:
#   D. H. Klatt (1979), "Synthesis by rule of segmental durations in English sentences",
#     in B. Lindblom & S. Ohman (eds.), Frontiers of Speech Communication Research,
#     Academic Press, 287-300.
#   J. Allen, M. S. Hunnicutt & D. H. Klatt (1987), From Text to Speech: The MITalk System,
#     Cambridge University Press, ch. 9 (Table 9-1 and rules 1-11, pp. 93-98).
#   D. H. Klatt (1987), "Review of text-to-speech conversion for English", JASA 82(3),
#     737-793, Table II.
#   T. H. Crystal & A. S. House (1988), "Segmental durations in connected-speech signals:
#     current results", JASA 83(4), 1553-1573 (stop releases).
#
# Each phone's duration, ms:  DUR = MINDUR + (INHDUR - MINDUR) * PRCNT / 100, where PRCNT
# starts at 100 and each rule that applies multiplies it by its factor; rule 11 then adds
# the aspiration. A stop's duration is its closure (its burst and aspiration belong to the
# next segment, as in MITalk). Values marked "choice" are lipscript's, not the sources'.

# segment: [INHDUR, MINDUR] ms (MITalk Table 9-1; ARPAbet names of the CMU dictionary).
segments:
  AA: [240, 100]
  AE: [230, 80]
  AH: [140, 60]
  AO: [240, 100]
  AW: [260, 100]
  AX: [120, 60]      # the reduced AH: AH0 and AX
  AY: [250, 150]
  EH: [150, 70]
  ER: [180, 80]
  EY: [190, 100]
  IH: [135, 40]
  IX: [110, 60]      # the reduced IH: IH0
  IY: [155, 55]
  OW: [220, 80]
  OY: [280, 150]
  UH: [160, 60]
  UW: [210, 70]
  HH: [80, 20]
  L: [80, 40]
  LX: [90, 70]       # a postvocalic L (after the vowel, in its syllable)
  R: [80, 30]
  RX: [80, 70]       # a postvocalic R
  W: [80, 60]
  Y: [80, 40]
  M: [70, 60]
  N: [60, 50]
  NG: [95, 60]
  DH: [50, 30]
  F: [100, 80]
  S: [105, 60]
  SH: [105, 80]
  TH: [90, 60]
  V: [60, 40]
  Z: [75, 40]
  ZH: [70, 40]
  B: [85, 60]
  D: [75, 50]
  DX: [20, 20]       # a flapped T or D (between a vowel and an unstressed vowel)
  G: [80, 60]
  K: [80, 60]
  P: [90, 50]
  T: [75, 50]
  CH: [70, 50]
  JH: [70, 50]

# The rules' factors (PRCNT1 / 100), MITalk ch. 9. Rule 1 is the pauses below; rule 8
# (emphasis) needs marked text and is not applied.
rules:
  clause_final_lengthening: 1.4        # 2: the vowel of the syllable before a pause, and the consonants after it
  non_phrase_final_shortening: 0.6     # 3: vowels not in a phrase's last syllable
  phrase_final_sonorant: 1.4           # 3: a phrase-final postvocalic liquid or nasal
  non_word_final_shortening: 0.85      # 4: vowels not in a word's last syllable
  polysyllabic_shortening: 0.8         # 5: vowels of a word of two syllables or more
  non_initial_consonant: 0.85          # 6: consonants after a word's first vowel
  unstressed:                          # 7: unstressed (MINDUR halved) and 2-stressed segments
    minimum_factor: 0.5
    medial_vowel: 0.5
    vowel: 0.7
    prevocalic_liquid_or_glide: 0.1
    other: 0.7
  postvocalic:                         # 9: a vowel, by the consonant after it in its word
    open_word_final: 1.2
    voiced_fricative: 1.6
    voiced_plosive: 1.2
    nasal: 0.85
    voiceless_plosive: 0.7
    other: 1.0
    non_phrase_final: [0.7, 0.3]       # 9b: factor = a + b * factor when not phrase-final
  clusters:                            # 10: consonants within a phrase, across words; vowels within a word
    vowel_before_vowel: 1.2
    vowel_after_vowel: 0.7
    consonant_between_consonants: 0.5
    consonant_after_consonant: 0.7
    consonant_before_consonant: 0.7
  aspiration_ms: 25                    # 11: a stressed vowel or sonorant after P, T or K

# Rule 1: a 200 ms pause at a comma; the 400 ms silence after a sentence is MITalk's
# (Figure 9-1). short: , ; : and dashes; long: . ? ! and an ellipsis.
pauses_ms:
  short: 200
  long: 400

# The lips' release after a bilabial closure, taken from the start of the next segment
# (the closure is the bilabial's own duration): Crystal & House (1988), 39 ms voiceless
# and 18 ms voiced, rounded to the 10 ms grid; M's is a choice.
bilabial_release_ms:
  P: 40
  B: 20
  M: 20

# Function words are spoken unstressed whatever the dictionary marks (MITalk treats them so
# in Figure 9-1; the list is a choice: articles, pronouns, prepositions, conjunctions,
# auxiliaries).
function_words: [
  a, an, the, and, or, but, nor, so, yet, if, as, than, that, of, to, in, on, at, by, for,
  from, with, into, onto, upon, about, over, under, up, out, off, through, i, me, my, we, us,
  our, you, your, he, him, his, she, her, it, its, they, them, their, this, these, those,
  who, whom, whose, which, there, is, am, are, was, were, be, been, being, has, have, had,
  do, does, did, will, would, shall, should, can, could, may, might, must
]
