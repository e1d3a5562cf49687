"""The phoneme table (``visemes/phonemes.yaml``): symbol -> viseme class, plosive, duration.

Symbols are case-insensitive and ARPAbet stress digits (0, 1, 2) after a vowel are ignored,
so ``AA1``, ``aa`` and ``Aa`` look up one phoneme. A symbol between slashes is IPA (``/y/``,
``/ˈyː/``, ``/ʁ/``), read through the table's IPA inventory (its ``ipa:`` section,
:mod:`lipscript.speech.ipa`); IPA is case-sensitive. The table's format is documented in its
own header and in docs/language.md.
"""

from __future__ import annotations

import difflib
import re
from dataclasses import dataclass
from fractions import Fraction
from functools import lru_cache
from pathlib import Path

import yaml

from ..errors import LipscriptError
from ..resources import visemes_dir
from ..speech.ipa import Inventory, IpaError, inventory_from_data

#: The symbol of the rest pose.
REST_SYMBOL = "_"

#: An ARPAbet stress digit after a symbol: group 1 is the symbol without it.
STRESS_DIGIT = re.compile(r"^(.*[A-Za-z])([012])$")
_FIELDS = {"viseme", "ms", "plosive", "vowel", "example", "like"}


@dataclass(frozen=True)
class Phoneme:
    """One entry of the phoneme table.

    ``symbol`` is the table's spelling (letter sounds lower case, ARPAbet-only names upper
    case, ``_`` for rest); ``duration`` the default duration in seconds; ``plosive`` whether
    the phoneme has ``.start`` / ``.end`` states; ``vowel`` whether stress digits may follow;
    ``like`` the ARPAbet entry a letter sound takes its values from (None if its own).
    """

    symbol: str
    viseme: str
    plosive: bool
    duration: Fraction
    vowel: bool = False
    example: str = ""
    like: str | None = None
    #: The state of its class it shows when written bare (``"end"``: /β/ shows PP's
    #: release pose, the lips nearly closed); None for most phonemes.
    pose_state: str | None = None


class PhonemeTable:
    """The phonemes a script may use. Build with :func:`load_table`."""

    def __init__(
        self,
        phonemes: dict[str, Phoneme],
        viseme_classes: tuple[str, ...],
        plosive_start: Fraction,
        plosive_end: Fraction,
        path: Path | None = None,
        inventory: Inventory | None = None,
    ):
        self._by_key = {symbol.lower(): phoneme for symbol, phoneme in phonemes.items()}
        self._symbols = tuple(phonemes)
        self._viseme_classes = viseme_classes
        #: Default duration of a bare plosive's closure (``.start``) stage, seconds.
        self.plosive_start = plosive_start
        #: Default duration of a bare plosive's release (``.end``) stage, seconds.
        self.plosive_end = plosive_end
        self.path = path
        # closest() per (symbol, n): a script repeating a typo asks for the same hint often.
        self._closest: dict = {}
        #: The IPA inventory (the table's ``ipa:`` section); ``/.../`` symbols read by it.
        self.inventory = inventory if inventory is not None else Inventory({}, path)
        self._ipa: dict[str, Phoneme | None] = {}

    def get(self, symbol: str) -> Phoneme | None:
        """The phoneme written ``symbol`` (any case, stress digit allowed; IPA between
        slashes), or None."""
        if is_ipa_symbol(symbol):
            if symbol not in self._ipa:
                if len(self._ipa) > 4096:   # bounded: a script of random symbols
                    self._ipa.clear()
                self._ipa[symbol] = self._ipa_phoneme(symbol)
            return self._ipa[symbol]
        key = symbol.lower()
        phoneme = self._by_key.get(key)
        if phoneme is not None:
            return phoneme
        stressed = STRESS_DIGIT.match(key)
        if stressed:
            phoneme = self._by_key.get(stressed.group(1))
            if phoneme is not None and phoneme.vowel:
                return phoneme
        return None

    def _ipa_phoneme(self, symbol: str) -> Phoneme | None:
        """The phoneme of an IPA symbol ``/.../``: one phone of the inventory, its values
        those of the entry it is (``as:``) or its own, the length mark's factor on its
        duration (rounded to 10 ms)."""
        try:
            phones = self.inventory.parse(symbol[1:-1])
        except IpaError:
            return None
        if len(phones) != 1:
            return None
        phone = phones[0]
        entry = phone.entry
        if entry.alias is not None:
            base = self.get(entry.alias)
            viseme, plosive, ms, vowel = (base.viseme, base.plosive,
                                          base.duration * 1000, base.vowel)
        else:
            viseme, plosive, ms, vowel = entry.viseme, False, Fraction(entry.ms), entry.vowel
        ms = Fraction(round(ms * phone.length / 10) * 10)
        return Phoneme(symbol, viseme, plosive, ms / 1000, vowel, entry.why, entry.alias,
                       None if entry.alias is not None else entry.state)

    def lookup(self, symbol: str) -> Phoneme:
        """The phoneme written ``symbol``; KeyError if the table has none."""
        phoneme = self.get(symbol)
        if phoneme is None:
            raise KeyError(symbol)
        return phoneme

    def __contains__(self, symbol: str) -> bool:
        return self.get(symbol) is not None

    def symbols(self) -> tuple[str, ...]:
        """Every symbol in table order, the rest pose ``_`` first."""
        return self._symbols

    def phonemes(self) -> tuple[Phoneme, ...]:
        """Every entry in table order."""
        return tuple(self._by_key[symbol.lower()] for symbol in self._symbols)

    def viseme_classes(self) -> tuple[str, ...]:
        """The viseme classes (one ``visemes/<class>.yaml`` each), ``sil`` first."""
        return self._viseme_classes

    def plosives(self) -> tuple[str, ...]:
        """The symbols of the phonemes that have ``.start`` / ``.end`` states."""
        return tuple(p.symbol for p in self.phonemes() if p.plosive)

    def closest(self, symbol: str, n: int = 3) -> list[str]:
        """Up to ``n`` table symbols spelled most like ``symbol``, best first (for hints).

        Ranked by edit distance, then by difflib similarity, then table order; only
        symbols within one edit (two or more for longer symbols) are offered.
        """
        found = self._closest.get((symbol, n))
        if found is None:
            if len(self._closest) > 4096:   # bounded: a script of random symbols
                self._closest.clear()
            found = self._closest[(symbol, n)] = self._rank(symbol, n)
        return list(found)

    def _rank(self, symbol: str, n: int) -> list[str]:
        if symbol.startswith("/"):
            return self._rank_ipa(symbol, n)
        key = symbol.lower()
        stressed = STRESS_DIGIT.match(key)
        if stressed:
            key = stressed.group(1)
        limit = 1 if len(key) <= 2 else len(key) // 2
        ranked = []
        for order, candidate in enumerate(self._symbols):
            lowered = candidate.lower()
            if candidate == REST_SYMBOL or lowered == key:
                continue
            if len(key) == 1 and not lowered.startswith(key):
                # Any letter is one edit from any other: offer only longer spellings.
                continue
            distance = _edit_distance(key, lowered)
            if distance <= limit:
                similarity = difflib.SequenceMatcher(None, key, lowered).ratio()
                ranked.append((distance, -similarity, order, candidate))
        return [candidate for *_, candidate in sorted(ranked)[:n]]


    def _rank_ipa(self, symbol: str, n: int) -> list[str]:
        """IPA symbols like ``symbol``: inventory keys one edit from what is between its
        slashes (a letter of the same base letter first: /Y/ -> /y/ /ʏ/), and the table
        symbol it spells without its slashes (/sh/ -> sh)."""
        inner = symbol.strip("/")
        marks = "".join(c for c in inner[:1] if c in "ˈˌ")
        core = inner[len(marks):]
        folded = _fold(core)
        ranked = []
        for order, key in enumerate(self.inventory.keys()):
            if key == core:
                continue
            distance = 0 if _fold(key) == folded else _edit_distance(core, key)
            if distance <= 1 and not (len(core) == 1 and distance == 1
                                      and _fold(key)[:1] != folded[:1]):
                ranked.append((distance, order, f"/{marks}{key}/"))
        found = [candidate for *_, candidate in sorted(ranked)]
        plain = self._by_key.get(core.lower())
        if plain is not None and plain.symbol != REST_SYMBOL:
            # A table symbol between slashes: that symbol, and the IPA phones it is.
            found = [core] + [f"/{marks}{e.key}/" for e in self.inventory.entries.values()
                              if e.alias is not None and self.get(e.alias) is plain] + found
        return list(dict.fromkeys(found))[:n] if core else []

    def ipa_problem(self, symbol: str) -> str | None:
        """Why an IPA symbol ``/.../`` is no phone of the table (a hint), or None."""
        try:
            phones = self.inventory.parse(symbol[1:-1])
        except IpaError as error:
            import unicodedata

            name = unicodedata.name(error.piece, "").lower()
            return (f"the IPA inventory (the phoneme table's ipa: section) has no "
                    f"'{error.piece}'" + (f" ({name})" if name else ""))
        if len(phones) > 1:
            return (f"'{symbol}' is {len(phones)} phones ("
                    + " ".join(p.token() for p in phones)
                    + "): write one phone between slashes")
        if not phones:
            return "there is no phone between the slashes, only marks"
        return None


def is_ipa_symbol(symbol: str) -> bool:
    """Whether a script symbol is written in IPA, between slashes: ``/y/``."""
    return len(symbol) > 2 and symbol.startswith("/") and symbol.endswith("/")


def _fold(text: str) -> str:
    """``text`` lower case without diacritics, small capitals read as their letters (for
    hints: Y, ʏ and y fold alike)."""
    import unicodedata

    letters = []
    for char in unicodedata.normalize("NFD", text.lower()):
        if unicodedata.category(char) == "Mn":
            continue
        name = unicodedata.name(char, "")
        if name.startswith("LATIN LETTER SMALL CAPITAL "):
            char = name.rsplit(" ", 1)[-1].lower()
        letters.append(char)
    return "".join(letters)


def _edit_distance(a: str, b: str) -> int:
    """Levenshtein distance (insertions, deletions, substitutions) of two short strings."""
    previous = list(range(len(b) + 1))
    for i, char_a in enumerate(a, 1):
        current = [i]
        for j, char_b in enumerate(b, 1):
            current.append(min(previous[j] + 1, current[j - 1] + 1,
                               previous[j - 1] + (char_a != char_b)))
        previous = current
    return previous[-1]


def default_table_path() -> Path:
    """The built-in table shipped with lipscript."""
    return visemes_dir() / "phonemes.yaml"


def load_table(path: str | Path | None = None) -> PhonemeTable:
    """Load and validate a phoneme table (default: the built-in one); cached per path, so
    the default and the same file named explicitly (the viseme library's) are one table.

    Raises :class:`LipscriptError` naming the file and key for any invalid entry.
    """
    return _load_table(Path(path) if path is not None else default_table_path())


@lru_cache(maxsize=8)
def _load_table(path: Path) -> PhonemeTable:
    try:
        text = path.read_text(encoding="utf-8")
        data = _parse_yaml(text, built_in=path == default_table_path())
    except OSError as error:
        raise LipscriptError(f"{path}: error: cannot read the phoneme table: {error.strerror}")
    except (yaml.YAMLError, UnicodeDecodeError) as error:
        raise LipscriptError(f"{path}: error: the phoneme table is not valid YAML: {error}")
    return _build_table(data, path)



def _parse_yaml(text: str, built_in: bool):
    """The YAML document of ``text``. The built-in table (``built_in``) is parsed by libyaml
    where PyYAML has it: 10 ms instead of the pure-Python parser's 50, paid by every
    ``lipc`` run that reads a script. Any other table keeps the pure-Python parser, whose
    errors (and its refusal of a NUL or a control character, where libyaml may stop
    instead) are the ones a user is shown."""
    fast = getattr(yaml, "CSafeLoader", None) if built_in else None
    if fast is not None:
        try:
            return yaml.load(text, Loader=fast)
        except yaml.YAMLError:  # not expected of the shipped file: say what the other says
            pass
    return yaml.safe_load(text)

def _fail(path: Path, key: str, message: str):
    raise LipscriptError(f"{path}: error: {key}: {message}")


def _milliseconds(path: Path, key: str, value) -> Fraction:
    if isinstance(value, bool) or not isinstance(value, int) or value <= 0:
        _fail(path, key, f"must be a positive whole number of milliseconds, not {value!r}")
    return Fraction(value, 1000)


def _build_table(data, path: Path) -> PhonemeTable:
    if not isinstance(data, dict):
        _fail(path, "(top level)", "must be a mapping with keys viseme_classes, rest, "
              "plosive_stages, phonemes")
    for key in ("viseme_classes", "rest", "plosive_stages", "phonemes"):
        if key not in data:
            _fail(path, key, "missing")
    classes = data["viseme_classes"]
    if not isinstance(classes, list) or not all(isinstance(c, str) for c in classes):
        _fail(path, "viseme_classes", "must be a list of class names")
    classes = tuple(classes)

    stages = data["plosive_stages"]
    if not isinstance(stages, dict):
        _fail(path, "plosive_stages", "must be a mapping with start_ms and end_ms")
    plosive_start = _milliseconds(path, "plosive_stages.start_ms", stages.get("start_ms"))
    plosive_end = _milliseconds(path, "plosive_stages.end_ms", stages.get("end_ms"))

    rest = data["rest"]
    if not isinstance(rest, dict):
        _fail(path, "rest", "must be a mapping with viseme and ms")
    if rest.get("viseme") not in classes:
        _fail(path, "rest.viseme", f"unknown viseme class {rest.get('viseme')!r}")
    phonemes = {
        REST_SYMBOL: Phoneme(
            REST_SYMBOL, rest["viseme"], False, _milliseconds(path, "rest.ms", rest.get("ms")),
            example="rest",
        )
    }

    entries = data["phonemes"]
    if not isinstance(entries, dict):
        _fail(path, "phonemes", "must be a mapping SYMBOL: {viseme, ms, ...}")
    lower_seen: dict[str, str] = {}
    for symbol, entry in entries.items():
        key = f"phonemes.{symbol}"
        if not isinstance(symbol, str) or not re.fullmatch(r"[A-Za-z][A-Za-z]*", symbol):
            _fail(path, key, "a symbol is letters only (stress digits are added by scripts)")
        if symbol.lower() in lower_seen:
            _fail(path, key, f"repeats {lower_seen[symbol.lower()]!r} (symbols ignore case)")
        lower_seen[symbol.lower()] = symbol
        if not isinstance(entry, dict):
            _fail(path, key, "must be a mapping {viseme, ms, ...} or {like: SYMBOL}")
        unknown = set(entry) - _FIELDS
        if unknown:
            _fail(path, f"{key}.{sorted(unknown)[0]}", f"unknown field; fields are "
                  f"{', '.join(sorted(_FIELDS))}")
        base: dict = {}
        like = entry.get("like")
        if like is not None:
            original = next((v for s, v in entries.items() if str(s).lower() == str(like).lower()
                             and "like" not in v), None) if isinstance(like, str) else None
            if original is None:
                _fail(path, f"{key}.like", f"{like!r} is not an entry of its own in the table")
            base = dict(original)
        merged = {**base, **{k: v for k, v in entry.items() if k != "like"}}
        if merged.get("viseme") not in classes:
            _fail(path, f"{key}.viseme", f"unknown viseme class {merged.get('viseme')!r}; "
                  f"classes are {', '.join(classes)}")
        for flag in ("plosive", "vowel"):
            if not isinstance(merged.get(flag, False), bool):
                _fail(path, f"{key}.{flag}", "must be true or false")
        phonemes[symbol] = Phoneme(
            symbol=symbol,
            viseme=merged["viseme"],
            plosive=merged.get("plosive", False),
            duration=_milliseconds(path, f"{key}.ms", merged.get("ms")),
            vowel=merged.get("vowel", False),
            example=str(merged.get("example", "")),
            like=like,
        )
    inventory = inventory_from_data(data, path)
    for entry in inventory.entries.values():
        if entry.alias is None and entry.viseme not in classes:
            _fail(path, f"ipa.{entry.key}.viseme", f"unknown viseme class {entry.viseme!r}; "
                  f"classes are {', '.join(classes)}")
        if entry.alias is None:
            _milliseconds(path, f"ipa.{entry.key}.ms", entry.ms)
    return PhonemeTable(phonemes, classes, plosive_start, plosive_end, path, inventory)
