# IPA (as espeak-ng writes American English, voice en-us) -> ARPAbet, for the
# letter-to-sound fallback (lipscript/speech/lts.py). A key is one phoneme of espeak-ng's
# output (it separates them); the value is one or more ARPAbet symbols. The length mark is
# ignored when a key with it is missing; stress marks (primary, secondary) go on the first
# vowel of the phoneme they precede, and a vowel without one is unstressed (0).
# Choices: the flap and the glottal stop are T (the dictionary writes water W AO1 T ER0,
# button B AH1 T AH0 N); a syllabic n, m or l is AH0 and the consonant.
vowels:
  "ɑː": AA
  "ɑ": AA
  "ɒ": AA
  "æ": AE
  "a": AE
  "ʌ": AH
  "ə": AH
  "ɐ": AH
  "ɔː": AO
  "ɔ": AO
  "aʊ": AW
  "aɪ": AY
  "ɛ": EH
  "e": EH
  "ɜː": ER
  "ɜ": ER
  "ɝ": ER
  "ɚ": ER
  "eɪ": EY
  "ɪ": IH
  "ᵻ": IH
  "iː": IY
  "i": IY
  "oʊ": OW
  "o": OW
  "əʊ": OW
  "ɔɪ": OY
  "ʊ": UH
  "uː": UW
  "u": UW
  "aɪɚ": AY ER
  "aɪə": AY ER
  "aʊɚ": AW ER
  "ʊɹ": UH R
  "ʊə": UH R
  "ɔːɹ": AO R
  "ɔɹ": AO R
  "oːɹ": AO R
  "oɹ": AO R
  "ɑːɹ": AA R
  "ɑɹ": AA R
  "ɛɹ": EH R
  "ɛə": EH R
  "eə": EH R
  "ɪɹ": IH R
  "ɪə": IH R
  "iə": IY AH
  "n̩": AH N
  "m̩": AH M
  "l̩": AH L
  "əl": AH L
consonants:
  "b": B
  "tʃ": CH
  "d": D
  "ð": DH
  "f": F
  "ɡ": G
  "g": G
  "h": HH
  "ç": HH
  "dʒ": JH
  "k": K
  "x": K
  "l": L
  "ɫ": L
  "m": M
  "n": N
  "ŋ": NG
  "p": P
  "ɹ": R
  "r": R
  "ɾ": T
  "ʔ": T
  "s": S
  "ʃ": SH
  "t": T
  "θ": TH
  "v": V
  "w": W
  "ʍ": W
  "j": Y
  "z": Z
  "ʒ": ZH
