"""Pronunciations: the CMU Pronouncing Dictionary, user lexicons and ``@pron`` entries.

- :class:`Dictionary` reads the shipped compact dictionary (``data/cmudict.gz``, built by
  :mod:`.regenerate`): about 126,000 words with stress digits, decompressed once per
  process (about 20 ms) and searched by bisection over its sorted bytes, so a sentence's
  first lookup in a fresh process takes tens of milliseconds, not the seconds that
  building Python dicts of every entry would.
- :class:`UserLexicon` is a file in the dictionary's own format (``word PH PH ...``,
  variants ``word(2) ...``, comments after ``#`` or on ``;;;`` lines); its problems are
  diagnostics naming the file, line and column.
- :class:`Lexicon` chains them: ``@pron`` entries first, then the user lexicons (a later
  one before an earlier one), then the dictionary. Each lookup says where the
  pronunciation came from (:attr:`Pronunciation.source`).
"""

from __future__ import annotations

import difflib
import gzip
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

from ..diagnostics import Diagnostic, Source, Span
from ..errors import LipscriptError
from ..reading import UnreadableInput, read_bounded
from .arpabet import Phone, PhoneError, parse_phones, phones_text

DATA_FILE = Path(__file__).resolve().parent / "data" / "cmudict.gz"

#: Where a pronunciation came from (:attr:`Pronunciation.source`).
SOURCES = ("@pron", "user lexicon", "dictionary", "guessed", "spelled")

_LETTERS = "abcdefghijklmnopqrstuvwxyz'"


@dataclass(frozen=True)
class Pronunciation:
    """One pronunciation of a word: its ``phones``; ``source`` one of :data:`SOURCES`;
    ``origin`` where exactly (``names.dict:3`` for a user lexicon, ``line 2`` for an
    ``@pron``, the guesser's name for a guess), or None for the dictionary."""

    phones: tuple[Phone, ...]
    source: str
    origin: str | None = None

    @property
    def text(self) -> str:
        return phones_text(self.phones)


class LexiconError(LipscriptError):
    """A user lexicon file with problems; ``diagnostics`` holds every one of them."""

    def __init__(self, diagnostics):
        self.diagnostics = tuple(diagnostics)
        super().__init__("\n".join(d.render() for d in self.diagnostics))


class Dictionary:
    """The CMU Pronouncing Dictionary, as shipped. Build with :func:`cmudict`."""

    def __init__(self, data: bytes):
        header_end = data.index(b"\n") + 1
        #: The header's note (source and licence).
        self.note = data[2:header_end - 1].decode("utf-8")
        self._data = data
        self._first = header_end

    def _line(self, word: str) -> bytes | None:
        key = word.encode("utf-8") + b"\t"
        data = self._data
        lo, hi = self._first, len(data)  # both are line starts; the key's line is in [lo, hi)
        while hi - lo > 256:
            mid = data.find(b"\n", (lo + hi) // 2, hi) + 1
            if mid <= 0 or mid >= hi:
                break
            tab = data.find(b"\t", mid)
            if data[mid:tab + 1] <= key:
                lo = mid
            else:
                hi = mid
        while lo < hi:
            end = data.find(b"\n", lo, hi)
            end = hi if end < 0 else end
            if data.startswith(key, lo):
                return data[lo + len(key):end]
            lo = end + 1
        return None

    def variants(self, word: str) -> tuple[tuple[Phone, ...], ...]:
        """The word's pronunciations in the dictionary's order (``word``, ``word(2)``, ...);
        empty when the dictionary lacks it. Case does not matter."""
        line = self._line(word.lower())
        if line is None:
            return ()
        return tuple(parse_phones(pron.split(), default_stress=None)
                     for pron in line.decode("utf-8").split("\t"))

    def __contains__(self, word: str) -> bool:
        return self._line(word.lower()) is not None

    def near(self, word: str, most: int = 3) -> list[str]:
        """Up to ``most`` dictionary words one edit (a letter deleted, inserted, replaced,
        or two neighbours swapped) from ``word``, for "did you mean" hints; the ones that
        keep the first letter first, then by similarity (difflib), then alphabetical."""
        key = word.lower()
        splits = [(key[:i], key[i:]) for i in range(len(key) + 1)]
        candidates = set()
        for left, right in splits:
            if right:
                candidates.add(left + right[1:])
            if len(right) > 1:
                candidates.add(left + right[1] + right[0] + right[2:])
            for letter in _LETTERS:
                if right:
                    candidates.add(left + letter + right[1:])
                candidates.add(left + letter + right)
        candidates.discard(key)
        found = [c for c in candidates if c and c in self]
        found.sort(key=lambda c: (c[:1] != key[:1],
                                  -difflib.SequenceMatcher(None, key, c).ratio(), c))
        return found[:most]


@lru_cache(maxsize=1)
def cmudict() -> Dictionary:
    """The shipped dictionary, loaded once per process."""
    try:
        data = gzip.decompress(DATA_FILE.read_bytes())
    except (OSError, EOFError) as error:
        raise LipscriptError(f"{DATA_FILE}: error: cannot read the pronouncing dictionary: "
                             f"{error}; reinstall lipscript") from None
    return Dictionary(data)


class UserLexicon:
    """Pronunciations from a file in the CMU dictionary's format. Build with
    :meth:`load` (a file) or :meth:`parse` (text)."""

    def __init__(self, entries: dict[str, list[tuple[int, Pronunciation]]], name: str):
        self._entries = entries
        self.name = name

    @classmethod
    def load(cls, path) -> "UserLexicon":
        """Read ``path``; a :class:`LexiconError` carries every problem found (missing
        file, not UTF-8, a line without phonemes, a phoneme that is not ARPAbet)."""
        name = str(path)
        try:
            data = read_bounded(path)
        except UnreadableInput as error:
            reason = str(error)
            if reason.startswith("cannot read the file"):
                reason = "cannot read the lexicon" + reason[len("cannot read the file"):]
            raise LexiconError([Source("", name).error(None, reason)]) from None
        try:
            text = data.decode("utf-8-sig")
        except UnicodeDecodeError as error:
            good = data[:error.start].decode("utf-8-sig")
            line = good.count("\n") + 1
            column = len(good) - (good.rfind("\n") + 1) + 1
            source = Source(data.decode("utf-8-sig", errors="backslashreplace"), name)
            raise LexiconError([source.error(
                Span(line, column, line, column + 1),
                f"the lexicon is not UTF-8 text (byte 0x{data[error.start]:02x} at offset "
                f"{error.start})", ("save the lexicon as UTF-8",))]) from None
        return cls.parse(text, name)

    @classmethod
    def parse(cls, text: str, name: str = "<lexicon>") -> "UserLexicon":
        source = Source(text, name)
        entries: dict[str, list[tuple[int, Pronunciation]]] = {}
        problems: list[Diagnostic] = []
        for number, raw in enumerate(source.lines, 1):
            body = raw.split("#", 1)[0]
            if not body.strip() or raw.lstrip().startswith(";;;"):
                continue
            fields = _fields(body)
            (word, word_column), rest = fields[0], fields[1:]
            index = 1
            if word.endswith(")") and "(" in word:
                stem, _, digits = word[:-1].rpartition("(")
                # ASCII and short: int() refuses '²' and over 4,300 digits.
                if digits.isascii() and digits.isdigit() and len(digits) <= 6 and stem \
                        and int(digits) >= 1:
                    word, index = stem, int(digits)
            if not rest:
                problems.append(source.error(
                    Span(number, word_column, number, word_column + len(fields[0][0])),
                    f"'{word}' has no pronunciation",
                    ("a lexicon line is a word and its ARPAbet phonemes, e.g. "
                     "'lipscript L IH1 P S K R IH2 P T'",)))
                continue
            try:
                phones = parse_phones([t for t, _ in rest])
            except PhoneError as error:
                bad, column = rest[error.index]
                problems.append(source.error(Span(number, column, number, column + len(bad)),
                                             str(error), (_ARPABET_HINT,)))
                continue
            entries.setdefault(word.lower(), []).append(
                (index, Pronunciation(phones, "user lexicon", f"{name}:{number}")))
        if problems:
            raise LexiconError(problems)
        for word in entries:
            entries[word].sort(key=lambda pair: pair[0])
        return cls(entries, name)

    def variants(self, word: str) -> tuple[Pronunciation, ...]:
        return tuple(p for _, p in self._entries.get(word.lower(), ()))

    def words(self) -> tuple[str, ...]:
        return tuple(self._entries)


_ARPABET_HINT = ("phonemes are ARPAbet symbols (AA AE AH AO AW AY B CH D DH EH ER EY F G "
                 "HH IH IY JH K L M N NG OW OY P R S SH T TH UH UW V W Y Z ZH), a vowel "
                 "optionally with a stress digit 0, 1 or 2")


def _fields(line: str) -> list[tuple[str, int]]:
    """The whitespace-separated fields of ``line`` with their 1-based columns."""
    fields = []
    column = 0
    for part in line.split():
        column = line.index(part, column)
        fields.append((part, column + 1))
        column += len(part)
    return fields


class Lexicon:
    """Where words get their pronunciations: ``prons`` (word -> Pronunciation, the
    ``@pron`` entries), then ``lexicons`` (the last one first), then the dictionary."""

    def __init__(self, prons: dict[str, Pronunciation] | None = None,
                 lexicons: tuple[UserLexicon, ...] = (), dictionary: Dictionary | None = None):
        self.prons = {w.lower(): p for w, p in (prons or {}).items()}
        self.lexicons = tuple(lexicons)
        self._dictionary = dictionary
        # word -> its variants: a long text says the same words again and again, and a
        # dictionary lookup parses the word's line each time.
        self._found: dict[str, tuple[Pronunciation, ...]] = {}

    @property
    def dictionary(self) -> Dictionary:
        if self._dictionary is None:
            self._dictionary = cmudict()
        return self._dictionary

    def variants(self, word: str) -> tuple[Pronunciation, ...]:
        """Every pronunciation of ``word`` from the first source that has it, in variant
        order; empty when none has it."""
        key = word.lower()
        found = self._found.get(key)
        if found is None:
            if len(self._found) > 65536:   # bounded, for a text of very many words
                self._found.clear()
            found = self._found[key] = self._lookup(key)
        return found

    def _lookup(self, key: str) -> tuple[Pronunciation, ...]:
        if key in self.prons:
            return (self.prons[key],)
        for lexicon in reversed(self.lexicons):
            found = lexicon.variants(key)
            if found:
                return found
        return tuple(Pronunciation(phones, "dictionary")
                     for phones in self.dictionary.variants(key))

    def __contains__(self, word: str) -> bool:
        return bool(self.variants(word))
