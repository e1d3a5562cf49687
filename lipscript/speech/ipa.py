"""The IPA phone inventory: IPA phones -> script phones, for every language espeak-ng speaks.

The inventory is the ``ipa:`` section of the phoneme table (``visemes/phonemes.yaml``,
documented in its header and in docs/language.md, "The IPA inventory"): each base phone
with the ARPAbet or letter-sound entry it is (``as:``), or a viseme class, duration and
articulatory reason of its own. A phone as written is parsed, not looked up whole:

- stress marks before it (``ˈ`` primary, ``ˌ`` secondary), length marks (``ː`` long,
  ``ˑ`` half-long: the duration times 1.5 or 1.25);
- tones (tone letters ``˥˦˧˨˩``, digits; in a tonal language's espeak-ng output also its
  tone-3 letter ``ɜ`` after a vowel): read and dropped, a tone does not move the lips;
- every combining diacritic (nasal, syllabic, voiceless, dental, lowered, the tie bar ...)
  and the modifier letters of secondary articulation and release (``ʰ ʲ ʷ ˠ ˤ ⁿ ˡ ʱ ʼ ᵝ``):
  set aside, so a nasal vowel has its oral vowel's shape and ``tʲ`` is ``t``;
- espeak-ng's own marks in its phoneme names: ``.`` (retroflex or pharyngealised), ``-``
  (unreleased or shortened) and ``h`` after a stop (aspirated: ``kh``, ``tɕh``);
- what remains is split into the longest inventory keys it is made of (``iou`` -> i o u).

:func:`phones_from_espeak` turns espeak-ng's IPA (its phoneme events or
``TextToPhonemes`` output) into script phones: the ARPAbet symbol where the phone is an
ARPAbet phoneme (so English stays what it was), else the phone in the script's IPA syntax,
``/y/``, ``/ˈyː/``. This module is in the speech layer (the synthesiser uses it); the phoneme
table (:mod:`lipscript.language.phonemes`) reads scripts' ``/.../`` phones through it.
"""

from __future__ import annotations

import re
import unicodedata
from dataclasses import dataclass
from fractions import Fraction
from functools import lru_cache
from pathlib import Path

import yaml

from ..errors import LipscriptError
from .arpabet import Phone

#: Stress marks before a phone, and the stress digit each stands for.
STRESS_MARKS = {"ˈ": 1, "ˌ": 2}
#: Length marks after a phone, and the factor each puts on its default duration.
LENGTH_MARKS = {"ː": Fraction(3, 2), "ˑ": Fraction(5, 4)}
#: Tone letters (Chao's); tone digits are any decimal digit.
TONE_LETTERS = frozenset("˥˦˧˨˩꜒꜓꜔꜕꜖")
#: Modifier letters of secondary articulation and release, set aside like diacritics.
MODIFIERS = frozenset("ʰʲʷˠˤⁿˡʱʼˀᵝᶣᵊ˞")
#: espeak-ng's marks inside its phoneme names (not IPA): retroflex or pharyngealised '.',
#: unreleased or shortened '-', and '#'.
ESPEAK_MARKS = frozenset(".-#")
#: After these, espeak-ng's 'h' is aspiration (``kh``, ``ts.h``), not a phone of its own.
_ASPIRATED = frozenset("p t k c q ʈ ɖ b d ɡ g ɟ ts dz tʃ dʒ tɕ dʑ ʈʂ".split())
#: The languages whose espeak-ng IPA writes tone 3 as 'ɜ' after the vowel.
TONAL = frozenset(("cmn", "yue", "zh", "hak", "vi", "th", "lo", "my"))
#: A language switch inside espeak-ng's output: ``(en)``, ``(en-us)``.
_SWITCH = re.compile(r"^\([A-Za-z][\w-]*\)$")
_FIELDS = {"as", "viseme", "ms", "vowel", "state", "why"}


class IpaError(LipscriptError):
    """A phone with a piece the inventory lacks; ``piece`` is that piece."""

    def __init__(self, message: str, piece: str = ""):
        super().__init__(message)
        self.piece = piece


@dataclass(frozen=True)
class IpaEntry:
    """One base phone of the inventory: ``key`` (IPA), ``alias`` the table symbol it is
    (None for a phone of its own), else its ``viseme``, default ``ms``, ``vowel``, and
    ``state`` (``"end"``: the class's release pose); ``why`` its articulatory reason."""

    key: str
    alias: str | None
    viseme: str | None
    ms: int | None
    vowel: bool
    state: str | None
    why: str


@dataclass(frozen=True)
class IpaPhone:
    """One phone parsed: its inventory ``entry``, ``stress`` (1, 2 or None), ``length``
    (the factor on its duration: 1, 5/4 or 3/2) and ``nasal`` (a nasalised vowel)."""

    entry: IpaEntry
    stress: int | None = None
    length: Fraction = Fraction(1)
    nasal: bool = False

    def token(self) -> str:
        """The phone in the script's IPA syntax: ``/ˈyː/``."""
        mark = {1: "ˈ", 2: "ˌ"}.get(self.stress, "")
        length = {Fraction(3, 2): "ː", Fraction(5, 4): "ˑ"}.get(self.length, "")
        return f"/{mark}{self.entry.key}{length}/"


class Inventory:
    """The IPA inventory: base phones by key. Build with :func:`load_inventory`."""

    def __init__(self, entries: dict[str, IpaEntry], path: Path | None = None):
        self.entries = entries
        self.path = path
        self._longest = max((len(k) for k in entries), default=1)

    def keys(self) -> tuple[str, ...]:
        return tuple(self.entries)

    def split(self, core: str) -> list[IpaEntry]:
        """``core`` (marks removed) as the longest keys it is made of, left to right;
        :class:`IpaError` naming the first piece that is no key."""
        pieces, position = [], 0
        while position < len(core):
            for size in range(min(self._longest, len(core) - position), 0, -1):
                entry = self.entries.get(core[position:position + size])
                if entry is not None:
                    pieces.append(entry)
                    position += size
                    break
            else:
                piece = core[position]
                raise IpaError(f"'{piece}' (U+{ord(piece):04X}) is not in the IPA inventory",
                               piece)
        # espeak-ng writes aspiration as an 'h' after the stop.
        return [e for k, e in enumerate(pieces)
                if not (e.key == "h" and k and pieces[k - 1].key in _ASPIRATED)]

    def parse(self, text: str, tonal: bool = False) -> list[IpaPhone]:
        """The phones of one written phone (or of one espeak-ng phoneme name, which may be
        several: ``iou``); [] for a mark alone (``ʲ``) or a language switch (``(en)``).
        The stress goes on the first phone, the length and nasality on the last."""
        if _SWITCH.match(text):
            return []
        stress, length, nasal, core = None, Fraction(1), False, []
        for char in unicodedata.normalize("NFD", text):
            if char in STRESS_MARKS:
                stress = STRESS_MARKS[char]
            elif char in LENGTH_MARKS:
                length = LENGTH_MARKS[char]
            elif char == "\u0303":
                nasal = True
            elif (char in TONE_LETTERS or char in MODIFIERS or char in ESPEAK_MARKS
                  or char.isdigit() or unicodedata.category(char) == "Mn"):
                continue
            else:
                core.append(char)
        core = unicodedata.normalize("NFC", "".join(core))
        if tonal and len(core) > 1 and core.endswith("ɜ"):
            core = core[:-1]
        entries = self.split(core)
        phones = [IpaPhone(e) for e in entries]
        if phones:
            phones[0] = IpaPhone(phones[0].entry, stress)
            last = phones[-1]
            phones[-1] = IpaPhone(last.entry, last.stress, length, nasal)
        return phones


def default_path() -> Path:
    from ..resources import visemes_dir

    return visemes_dir() / "phonemes.yaml"


def load_inventory(path: str | Path | None = None) -> Inventory:
    """The ``ipa:`` section of the phoneme table at ``path`` (default: the built-in one);
    cached per path. :class:`LipscriptError` naming the file and key of a bad entry."""
    return _load(Path(path) if path is not None else default_path())


@lru_cache(maxsize=8)
def _load(path: Path) -> Inventory:
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (OSError, yaml.YAMLError, UnicodeDecodeError) as error:
        raise LipscriptError(f"{path}: error: cannot read the phoneme table: {error}")
    return inventory_from_data(data, path)


def inventory_from_data(data, path: Path | None) -> Inventory:
    """The inventory of a loaded phoneme table (``data``, its YAML); a table without an
    ``ipa:`` section has an empty one."""
    section = data.get("ipa") if isinstance(data, dict) else None
    if section is None:
        return Inventory({}, path)
    symbols = {str(s).lower() for s in (data.get("phonemes") or {})}

    def fail(key, message):
        raise LipscriptError(f"{path}: error: {key}: {message}")

    if not isinstance(section, dict):
        fail("ipa", "must be a mapping IPA: {as, why} or IPA: {viseme, ms, why}")
    entries = {}
    for key, entry in section.items():
        where = f"ipa.{key}"
        key = unicodedata.normalize("NFC", str(key))
        if not isinstance(entry, dict):
            fail(where, "must be a mapping {as, why} or {viseme, ms, why}")
        unknown = set(entry) - _FIELDS
        if unknown:
            fail(f"{where}.{sorted(unknown)[0]}", f"unknown field; fields are "
                 f"{', '.join(sorted(_FIELDS))}")
        if not str(entry.get("why", "")).strip():
            fail(f"{where}.why", "missing: say why the phone has its class")
        alias = entry.get("as")
        if alias is not None and str(alias).lower() not in symbols:
            fail(f"{where}.as", f"{alias!r} is not a symbol of the table's phonemes")
        if alias is None and (entry.get("viseme") is None or entry.get("ms") is None):
            fail(where, "needs 'as: SYMBOL' or its own 'viseme' and 'ms'")
        if entry.get("state") not in (None, "start", "end"):
            fail(f"{where}.state", "must be start or end")
        entries[key] = IpaEntry(key, None if alias is None else str(alias),
                                entry.get("viseme"), entry.get("ms"),
                                bool(entry.get("vowel", False)), entry.get("state"),
                                str(entry["why"]))
    return Inventory(entries, path)


# -- espeak-ng's IPA -> script phones ------------------------------------------------------


def language_of(voice: str) -> str:
    """The language code of an espeak-ng voice name: ``fr`` -> fr, ``en-us+f3`` -> en,
    ``cmn-latn-pinyin`` -> cmn."""
    return voice.split("+", 1)[0].split("-", 1)[0].lower()


def is_english(lang: str) -> bool:
    return language_of(lang) == "en"


def script_phone(phone: IpaPhone, english: bool) -> Phone:
    """The script phone of a parsed phone: its ARPAbet alias (a vowel with its stress digit:
    for English 0 where unmarked, as the dictionary; elsewhere no digit where unmarked, a
    full target, since espeak-ng marks no lexical stress in many languages), else its IPA
    token (``/y/``)."""
    entry = phone.entry
    if entry.alias is None:
        return Phone(phone.token())
    symbol = entry.alias.upper()
    if symbol in _ARPABET_VOWELS:
        return Phone(symbol, phone.stress if phone.stress else (0 if english else None))
    return Phone(symbol)


_ARPABET_VOWELS = frozenset(("AA", "AE", "AH", "AO", "AW", "AX", "AY", "EH", "ER", "EY",
                             "IH", "IY", "OW", "OY", "UH", "UW"))


def phones_from_espeak(ipa_text: str, lang: str, separator: str = "_",
                       inventory: Inventory | None = None) -> tuple[Phone, ...]:
    """espeak-ng's IPA for ``lang`` (a language code or voice name) -> script phones.

    ``ipa_text``: phonemes joined by ``separator``, words by spaces (``TextToPhonemes``
    output, or one PHONEME event's name). Returns a tuple of
    :class:`~lipscript.speech.arpabet.Phone` whose ``text`` is the phone as a script
    writes it: ``AA1``, ``M``, ``/y/``, ``/ʁ/``. An English voice's phones go through the
    letter-to-sound table first (``data/ipa_arpabet.yaml``: every English figure as it
    was). A mark alone or a language switch gives no phone; a phone with a piece the
    inventory lacks is an :class:`IpaError`."""
    from .lts import GuessError, ipa_to_arpabet

    inventory = inventory or load_inventory()
    english = is_english(lang)
    tonal = language_of(lang) in TONAL
    phones: list[Phone] = []
    for word in ipa_text.split():
        if english:
            try:
                phones.extend(ipa_to_arpabet(word, separator))
                continue
            except GuessError:
                pass
        for name in word.split(separator):
            if name:
                phones.extend(script_phone(p, english)
                              for p in inventory.parse(name, tonal))
    return tuple(phones)


def unmapped(names, lang: str, inventory: Inventory | None = None) -> list[str]:
    """The espeak-ng phoneme ``names`` that do not map, in order, once each."""
    missing = []
    for name in dict.fromkeys(names):
        try:
            phones_from_espeak(name, lang, inventory=inventory)
        except IpaError:
            missing.append(name)
    return missing


# -- which writing a voice reads ------------------------------------------------------------

#: The writing systems (Unicode script names) each language's voice reads besides Latin
#: letters, which every voice reads (espeak-ng switches to English or spells them).
WRITINGS = {"ru": {"CYRILLIC"}, "el": {"GREEK"}, "ar": {"ARABIC"}, "hi": {"DEVANAGARI"},
            "cmn": {"CJK"}, "ja": {"HIRAGANA", "KATAKANA", "KATAKANA-HIRAGANA"},
            "ko": {"HANGUL"}}
#: The language that reads each writing system, and its name for messages.
READERS = {"CYRILLIC": ("ru", "Cyrillic letters"), "GREEK": ("el", "Greek letters"),
           "ARABIC": ("ar", "Arabic letters"), "DEVANAGARI": ("hi", "Devanagari letters"),
           "CJK": ("cmn", "Han characters"), "HIRAGANA": ("ja", "Japanese kana"),
           "KATAKANA": ("ja", "Japanese kana"), "KATAKANA-HIRAGANA": ("ja", "Japanese kana"),
           "HANGUL": ("ko", "Hangul")}
_WRITTEN = re.compile(r"\w+")


def writing_of(char: str) -> str:
    """The Unicode script of a letter, as the first word of its name (LATIN, CJK, ...)."""
    return unicodedata.name(char, "UNKNOWN").split(" ", 1)[0]


@dataclass(frozen=True)
class Unreadable:
    """A word a voice cannot read: the ``word``, its ``start`` in the text, what it is
    written in (``writing``, e.g. "Japanese kana") and the language that reads it
    (``reader``, e.g. ``ja``; None when none of the 20 does)."""

    word: str
    start: int
    writing: str
    reader: str | None


def unreadable(text: str, lang: str) -> Unreadable | None:
    """The first word of ``text`` written in letters the ``lang`` voice (a language code or
    voice name) cannot read, or None. Latin letters and the voice's own writing are read;
    a language outside the 20 known ones reads anything (it is not checked)."""
    lang = language_of(lang)
    known = set(WRITINGS) | {"en", "de", "fr", "es", "it", "pt", "nl", "sv", "pl", "cs",
                             "tr", "fi", "vi"}
    if lang not in known:
        return None
    own = WRITINGS.get(lang, set()) | {"LATIN"}
    for match in _WRITTEN.finditer(text):
        for char in match.group():
            if not char.isalpha():
                continue
            writing = writing_of(char)
            if writing not in own:
                reader, name = READERS.get(writing, (None, writing.lower() + " letters"))
                return Unreadable(match.group(), match.start(), name, reader)
    return None


def _is_vowel(entry: IpaEntry) -> bool:
    return entry.vowel or (entry.alias is not None and entry.alias.upper() in _ARPABET_VOWELS)


def phones_from_ipa(text: str, lang: str = "", inventory: Inventory | None = None
                    ) -> tuple[Phone, ...]:
    """A word written in IPA (``@pron bonjour = /bɔ̃ˈʒuʁ/``: phones run together or apart,
    syllable dots and stress marks where IPA puts them, before the syllable) -> script
    phones; a stress mark goes on its syllable's vowel. :class:`IpaError` for a piece the
    inventory lacks."""
    inventory = inventory or load_inventory()
    english = is_english(lang) if lang else False
    phones: list[Phone] = []
    for chunk in re.split(r"[\s.]+|(?=[ˈˌ])", text):
        if not chunk:
            continue
        parsed = inventory.parse(chunk)
        stress = parsed[0].stress if parsed else None
        if stress is not None:
            parsed[0] = IpaPhone(parsed[0].entry, None, parsed[0].length, parsed[0].nasal)
            vowel = next((k for k, p in enumerate(parsed) if _is_vowel(p.entry)), None)
            if vowel is not None:
                p = parsed[vowel]
                parsed[vowel] = IpaPhone(p.entry, stress, p.length, p.nasal)
        phones.extend(script_phone(p, english) for p in parsed)
    return tuple(phones)
