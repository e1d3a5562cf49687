"""Letter to sound: a guessed pronunciation for a word the lexicon lacks.

The guesser is espeak-ng's English rules and exception lists, called through ctypes
(``espeak_TextToPhonemes``, IPA output with a phoneme separator); its IPA is mapped to
ARPAbet by ``data/ipa_arpabet.yaml``. The library comes from the ``espeakng-loader`` wheel
(the optional extra ``lipscript[speech]``: espeak-ng is GPL, so lipscript never needs it)
or else the system's ``libespeak-ng``; it is loaded only when a word needs a guess.
:func:`letter_to_sound` returns None when neither is there.

Anything with a ``name`` and a ``guess(word) -> tuple[Phone, ...]`` can stand in for it
(tests do), the way the rest of lipscript never calls espeak-ng directly.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import threading
from functools import lru_cache
from pathlib import Path

import yaml

from ..errors import LipscriptError
from .arpabet import Phone

DATA_FILE = Path(__file__).resolve().parent / "data" / "ipa_arpabet.yaml"

#: espeak-ng's constants (speak_lib.h). The library is initialised once per process for
#: both letter to sound and synthesis (:mod:`.synth`): synchronous output, with phoneme
#: events named in IPA.
_AUDIO_OUTPUT_SYNCHRONOUS = 2
_INITIALIZE_PHONEME_EVENTS = 0x0001
_INITIALIZE_PHONEME_IPA = 0x0002
_CHARS_UTF8 = 1
_PHONEMES_IPA = 0x02
_SEPARATOR = "_"
_PRIMARY, _SECONDARY, _LENGTH = "ˈ", "ˌ", "ː"
#: The voice whose rules guess: American English, as the dictionary is.
VOICE = b"en-us"

#: How to get the fallback, for hints.
INSTALL_HINT = "pip install 'lipscript[speech]'"


class GuessError(LipscriptError):
    """The guesser gave nothing usable for a word (the message says what)."""


@lru_cache(maxsize=1)
def ipa_table() -> dict[str, tuple[tuple[str, ...], bool]]:
    """IPA phoneme -> (ARPAbet symbols, whether it is a vowel)."""
    try:
        data = yaml.safe_load(DATA_FILE.read_text(encoding="utf-8"))
        table = {}
        for group, vowel in (("vowels", True), ("consonants", False)):
            for ipa, arpabet in data[group].items():
                table[str(ipa)] = (tuple(str(arpabet).split()), vowel)
        return table
    except (OSError, yaml.YAMLError, KeyError, TypeError, AttributeError) as error:
        raise LipscriptError(f"{DATA_FILE}: error: invalid IPA table: {error}") from None


def ipa_to_arpabet(ipa: str, separator: str = _SEPARATOR) -> tuple[Phone, ...]:
    """espeak-ng's IPA (phonemes joined by ``separator``, words by spaces) -> phones;
    :class:`GuessError` naming a phoneme the table lacks."""
    table = ipa_table()
    phones: list[Phone] = []
    for word in ipa.split():
        for token in word.split(separator):
            stress = 0
            while token[:1] in (_PRIMARY, _SECONDARY):
                stress = 1 if token[0] == _PRIMARY else 2
                token = token[1:]
            if not token:
                continue
            entry = table.get(token) or table.get(token.replace(_LENGTH, ""))
            if entry is None:
                raise GuessError(f"the sound '{token}' has no ARPAbet equivalent")
            symbols, vowel = entry
            for k, symbol in enumerate(symbols):
                # espeak-ng writes an r-coloured vowel and then the r again before a vowel
                # (/ɑːɹɹ/); the dictionary has one R, and none after ER.
                if symbol == "R" and phones and phones[-1].symbol in ("R", "ER"):
                    continue
                if symbol in ("AA", "AE", "AH", "AO", "AW", "AY", "EH", "ER", "EY", "IH",
                              "IY", "OW", "OY", "UH", "UW"):
                    phones.append(Phone(symbol, stress if k == 0 else 0))
                else:
                    phones.append(Phone(symbol))
    if not phones:
        raise GuessError("no sounds")
    # Before another vowel espeak-ng's unstressed /ɪ/ is the dictionary's IY0 (cardio-,
    # belly-aching: D IY0 OW, L IY0 EY).
    for i in range(len(phones) - 1):
        if phones[i] == Phone("IH", 0) and phones[i + 1].is_vowel:
            phones[i] = Phone("IY", 0)
    return tuple(phones)


class Espeak:
    """espeak-ng's letter-to-sound rules through its C library."""

    name = "espeak-ng"

    def __init__(self, library_path: str, data_path: str | None):
        self._lock = threading.Lock()
        lib = ctypes.CDLL(library_path)
        lib.espeak_Initialize.restype = ctypes.c_int
        lib.espeak_Initialize.argtypes = [ctypes.c_int, ctypes.c_int, ctypes.c_char_p,
                                          ctypes.c_int]
        lib.espeak_SetVoiceByName.restype = ctypes.c_int
        lib.espeak_SetVoiceByName.argtypes = [ctypes.c_char_p]
        lib.espeak_TextToPhonemes.restype = ctypes.c_char_p
        lib.espeak_TextToPhonemes.argtypes = [ctypes.POINTER(ctypes.c_void_p), ctypes.c_int,
                                              ctypes.c_int]
        rate = lib.espeak_Initialize(_AUDIO_OUTPUT_SYNCHRONOUS, 0,
                                     data_path.encode() if data_path else None,
                                     _INITIALIZE_PHONEME_EVENTS | _INITIALIZE_PHONEME_IPA)
        if rate <= 0:
            raise OSError(f"espeak_Initialize failed ({rate})")
        if lib.espeak_SetVoiceByName(VOICE) != 0:
            raise OSError(f"espeak-ng has no voice {VOICE.decode()}")
        self._lib = lib
        self.library_path = library_path
        #: The sample rate of the speech it synthesises (Hz; 22050 for its voices).
        self.sample_rate = rate
        lib.espeak_Info.restype = ctypes.c_char_p
        lib.espeak_Info.argtypes = [ctypes.c_void_p]
        #: espeak-ng's version, e.g. ``1.52.0``.
        self.version = (lib.espeak_Info(None) or b"unknown").decode("utf-8", "replace")

    def ipa(self, word: str, voice: str | None = None) -> str:
        """espeak-ng's IPA for ``word``, phonemes separated by ``_``, by the rules of
        ``voice`` (an espeak-ng voice or language: ``fr``; default American English).
        :class:`GuessError` when espeak-ng has no such voice."""
        mode = _PHONEMES_IPA | (ord(_SEPARATOR) << 8)
        text = ctypes.create_string_buffer(word.encode("utf-8"))
        pointer = ctypes.c_void_p(ctypes.addressof(text))
        clauses = []
        with self._lock:
            try:
                if voice is not None and self._lib.espeak_SetVoiceByName(
                        voice.encode("utf-8")) != 0:
                    raise GuessError(f"espeak-ng has no voice '{voice}'")
                while pointer.value:
                    out = self._lib.espeak_TextToPhonemes(ctypes.byref(pointer), _CHARS_UTF8,
                                                          mode)
                    if out:
                        clauses.append(out.decode("utf-8", errors="replace"))
            finally:
                if voice is not None:
                    self._lib.espeak_SetVoiceByName(VOICE)
        return " ".join(c.strip() for c in clauses if c.strip())

    def guess(self, word: str) -> tuple[Phone, ...]:
        ipa = self.ipa(word)
        try:
            return ipa_to_arpabet(ipa)
        except GuessError as error:
            raise GuessError(f"{self.name} guessed /{ipa.replace(_SEPARATOR, '')}/, but {error}"
                             ) from None


def _locations():
    """(library, data folder) candidates: the espeakng-loader wheel, then the system's."""
    try:
        import espeakng_loader
    except ImportError:
        pass
    else:
        try:
            yield espeakng_loader.get_library_path(), espeakng_loader.get_data_path()
        except (OSError, RuntimeError):
            pass
    system = ctypes.util.find_library("espeak-ng")
    if system:
        yield system, None


@lru_cache(maxsize=1)
def letter_to_sound():
    """The guesser (an :class:`Espeak`), or None when espeak-ng is not installed."""
    for library, data in _locations():
        try:
            return Espeak(library, data)
        except OSError:
            continue
    return None


