"""The ARPAbet phoneme set of the CMU Pronouncing Dictionary: symbols, classes, stress.

A pronunciation is a tuple of :class:`Phone` (``HH AH0 L OW1`` is four phones; the digit is
the vowel's lexical stress: 1 primary, 2 secondary, 0 none). The classes are the ones the
duration rules need (Allen, Hunnicutt & Klatt 1987, ch. 9): vowel, stop, affricate,
fricative, nasal, liquid, glide, and voicing.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

#: The 15 vowels of the CMU dictionary (the phoneme table also has AX, the reduced AH).
VOWELS = ("AA", "AE", "AH", "AO", "AW", "AY", "EH", "ER", "EY", "IH", "IY", "OW", "OY",
          "UH", "UW")
#: The 24 consonants, by manner.
STOPS = ("P", "B", "T", "D", "K", "G")
AFFRICATES = ("CH", "JH")
FRICATIVES = ("F", "V", "TH", "DH", "S", "Z", "SH", "ZH", "HH")
NASALS = ("M", "N", "NG")
LIQUIDS = ("L", "R")
GLIDES = ("W", "Y")
CONSONANTS = STOPS + AFFRICATES + FRICATIVES + NASALS + LIQUIDS + GLIDES
#: Every ARPAbet symbol a pronunciation may use (AX is accepted as the reduced AH).
SYMBOLS = VOWELS + ("AX",) + CONSONANTS
VOICELESS = frozenset(("P", "T", "K", "CH", "F", "TH", "S", "SH", "HH"))
#: The bilabials: the lips close for them (the phoneme table's plosives).
BILABIALS = frozenset(("P", "B", "M"))

_PHONE = re.compile(r"^([A-Za-z]+)([012])?$")


@dataclass(frozen=True)
class Phone:
    """One phone of a pronunciation: ``symbol`` (upper-case ARPAbet, no digit) and, for a
    vowel, ``stress`` 0, 1 or 2 (None for consonants)."""

    symbol: str
    stress: int | None = None

    @property
    def is_vowel(self) -> bool:
        return self.symbol in VOWELS or self.symbol == "AX"

    @property
    def text(self) -> str:
        """The phone as the dictionary writes it: ``OW1``, ``HH``."""
        return self.symbol if self.stress is None else f"{self.symbol}{self.stress}"

    def __str__(self) -> str:
        return self.text


def manner(symbol: str) -> str:
    """``vowel``, ``stop``, ``affricate``, ``fricative``, ``nasal``, ``liquid`` or ``glide``."""
    for name, members in (("stop", STOPS), ("affricate", AFFRICATES),
                          ("fricative", FRICATIVES), ("nasal", NASALS),
                          ("liquid", LIQUIDS), ("glide", GLIDES)):
        if symbol in members:
            return name
    if symbol in VOWELS or symbol == "AX":
        return "vowel"
    raise KeyError(symbol)


class PhoneError(ValueError):
    """A phone that is not ARPAbet; ``index`` is its position in the list parsed."""

    def __init__(self, message: str, index: int):
        super().__init__(message)
        self.index = index


def parse_phone(text: str, default_stress: int | None = 1) -> Phone:
    """``"OW1"`` -> Phone("OW", 1). Any case. A vowel written without a digit gets
    ``default_stress``; a digit after a consonant is an error (ValueError)."""
    match = _PHONE.match(text)
    symbol = match.group(1).upper() if match else ""
    if not match or symbol not in SYMBOLS:
        raise ValueError(f"'{text}' is not an ARPAbet phoneme")
    digit = match.group(2)
    if symbol in CONSONANTS:
        if digit is not None:
            raise ValueError(f"'{text}': stress digits follow vowels only")
        return Phone(symbol)
    return Phone(symbol, int(digit) if digit is not None else default_stress)


def parse_phones(texts, default_stress: int | None = 1) -> tuple[Phone, ...]:
    """Phones from their texts; raises :class:`PhoneError` at the first bad one."""
    phones = []
    for index, text in enumerate(texts):
        try:
            phones.append(parse_phone(text, default_stress))
        except ValueError as error:
            raise PhoneError(str(error), index) from None
    return tuple(phones)


def phones_text(phones) -> str:
    """``HH AH0 L OW1``."""
    return " ".join(p.text for p in phones)
