"""Quoted words -> phone tokens: read a string's words, pronounce them, time them.

``"Hello, world."`` becomes the words' phones as :class:`PoseToken` (each carrying its
word, as written, and the word's span) with a :class:`WordBoundary` after each word, and
a rest ``_`` for the punctuation. Three steps:

1. :func:`read_string` splits the string's text into words (optionally ``read(2)``: the
   dictionary's second pronunciation, ``hello(0.4)``: a duration), numbers and
   punctuation, with their positions in the script;
2. :class:`Pronouncer` gives each word its phones: an ``@pron``, a user lexicon, the CMU
   dictionary, numbers and abbreviations spelled out, then the letter-to-sound guess (a
   warning), else an error; every problem is a diagnostic pointing inside the string;
3. :func:`expand_words` times every string of the script at once with the duration model
   (phrases run across strings, up to punctuation or a rest), scales what has a written
   duration, lets each bilabial release into the next phone, and rounds the times to the
   10 ms grid.
"""

from __future__ import annotations

import math
import re
import unicodedata
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path

from ..diagnostics import Diagnostic, Source, Span, cut, did_you_mean
from ..options import WORD_TIME_STEP
from ..speech import durations as model
from ..speech.arpabet import BILABIALS, PhoneError, Phone, parse_phones, phones_text
from ..speech.lexicon import Lexicon, LexiconError, Pronunciation, UserLexicon
from ..speech.ipa import IpaError, is_english, phones_from_ipa, unreadable
from ..speech.lts import INSTALL_HINT, GuessError, letter_to_sound
from ..speech.numbers import (CLOCK, DATE, NumberError, abbreviation_words, number_words,
                              symbol_words)
from .ast import PoseToken, WordBoundary
from .durations import DurationError, decimal_text, parse_duration
from .phonemes import REST_SYMBOL, PhonemeTable

_LONG_PAUSE = set(".?!…。！？।॥؟")
_SHORT_PAUSE = set(",;:—–，、；：،؛·")
_QUOTES = set("'\"“”‘’«»")
#: A clock time or a date at the start of a number (not inside a longer one).
_CLOCK_OR_DATE = re.compile(rf"(?<![0-9])(?:{DATE.pattern}|{CLOCK.pattern})(?![0-9:/])")
_INITIALISM = re.compile(r"(?:[^\W\d_]\.){2,}")
_WORD_CHAR = re.compile(r"[^\W_]|['’\-]")
_STRING_HINT = ("a string holds words, numbers and punctuation (, ; : . ? ! and dashes); "
                "write read(2) for a word's second pronunciation and hello(0.4) for its "
                "duration")
_PRON_FORM = "@pron WORD = PHONEMES (ARPAbet, e.g. @pron lipscript = L IH1 P S K R IH2 P T)"


@dataclass
class WordPiece:
    """A word as written in a string: ``text`` without its suffixes, ``variant`` (1-based,
    from ``word(2)``), ``duration`` (s, from ``word(0.4)``), ``span`` the word's text."""

    text: str
    span: Span
    variant: int | None = None
    duration: Fraction | None = None
    kind: str = "word"   # "word", "number", "abbreviation", "symbol", "initialism"


@dataclass
class PausePiece:
    """Punctuation: ``kind`` ``"short"`` or ``"long"``."""

    kind: str
    span: Span


@dataclass
class Spoken:
    """A word as spoken: ``written`` (the plan's ``word``), its ``phones``, whether it is
    a function word, the piece it came from."""

    written: str
    phones: tuple[Phone, ...]
    function: bool
    piece: WordPiece
    #: Each phone's duration, ms, where the duration model does not time the word
    #: (espeak-ng's own for a word of another language, @lang; the table's defaults for an
    #: @pron in IPA); None: the model times it.
    durations: tuple[float, ...] | None = None


@dataclass
class PendingWords:
    """A string of the script between parsing and expansion."""

    token: object            # the STRING token
    duration: Fraction | None
    span: Span
    pieces: list = field(default_factory=list)
    spoken: list = field(default_factory=list)   # per piece: [Spoken] or a PausePiece
    ok: bool = True


# -- 1. reading a string ------------------------------------------------------------------


def read_string(token, source: Source) -> tuple[list, list[Diagnostic]]:
    """The pieces (:class:`WordPiece`, :class:`PausePiece`) of a STRING token, in order,
    and the diagnostics for text that is none of them."""
    text = str(token)[1:-1]
    line, first = token.line, token.column + 1
    pieces: list = []
    problems: list[Diagnostic] = []

    def span(start, end):
        return Span(line, first + start, line, first + end)

    position = 0
    while position < len(text):
        char = text[position]
        rest = text[position:]
        if char.isspace():
            position += 1
        elif (clock_or_date := _CLOCK_OR_DATE.match(text, position)) is not None:
            # Read whole, before the ':' or '/' could be taken for a pause or a typo.
            end = clock_or_date.end()
            pieces.append(WordPiece(text[position:end], span(position, end), kind="number"))
            position = end
        elif _starts_number(text, position):
            end = position + 1
            while end < len(text) and (text[end].isalnum() or text[end] in ",.%"):
                end += 1
            while end > position + 1 and text[end - 1] in ",." and \
                    not (end < len(text) and text[end].isdigit()):
                end -= 1
            pieces.append(WordPiece(text[position:end], span(position, end), kind="number"))
            position = end
        elif char.isalpha() or (char in "'’" and position + 1 < len(text)
                                and text[position + 1].isalpha()):
            position = _read_word(text, position, span, pieces, problems, source)
        elif char in _LONG_PAUSE or char in _SHORT_PAUSE or rest.startswith("-"):
            end = position
            while end < len(text) and (text[end] in _LONG_PAUSE or text[end] in _SHORT_PAUSE
                                       or text[end] == "-"):
                end += 1
            run = text[position:end]
            kind = "long" if any(c in _LONG_PAUSE for c in run) else "short"
            if pieces and isinstance(pieces[-1], PausePiece):
                previous = pieces[-1]
                kind = "long" if "long" in (kind, previous.kind) else "short"
                pieces[-1] = PausePiece(kind, Span(previous.span.line, previous.span.column,
                                                   line, first + end))
            else:
                pieces.append(PausePiece(kind, span(position, end)))
            position = end
        elif char in _QUOTES:
            position += 1
        elif symbol_words(char) is not None:
            pieces.append(WordPiece(char, span(position, position + 1), kind="symbol"))
            position += 1
        else:
            end = position + 1
            while end < len(text) and not text[end].isspace() and not text[end].isalnum():
                end += 1
            bad = text[position:end]
            what = "character" if len(bad) == 1 else "text"
            if char == "(":
                # Skip to its ')': the words inside are not read on their own.
                close = text.find(")", position)
                end = len(text) if close < 0 else close + 1
                message = "a '(' in a string must follow a word, with no space"
            else:
                message = f"unexpected {what} '{cut(bad)}' in a string"
            problems.append(source.error(span(position, end), message, (_STRING_HINT,)))
            position = end
    return pieces, problems


def _starts_number(text: str, position: int) -> bool:
    char = text[position]
    nxt = text[position + 1:position + 2]
    after = text[position + 2:position + 3]
    if char.isdigit():
        return True
    if char in "$£€" and nxt.isdigit():
        return True
    if char in "-+" and (nxt.isdigit() or (nxt in ("$", "£", "€", ".") and after.isdigit())):
        return position == 0 or text[position - 1].isspace()
    if char == "." and nxt.isdigit():
        return position == 0 or text[position - 1].isspace()
    return False


def _read_word(text, position, span, pieces, problems, source) -> int:
    """Read a word at ``position`` (with its ``(2)``/``(0.4)`` suffixes); returns the end."""
    initialism = _INITIALISM.match(text, position)
    if initialism:
        end = initialism.end()
        pieces.append(WordPiece(text[position:end], span(position, end), kind="initialism"))
        return end
    end = position + 1
    # A word's letters and its combining marks (Devanagari's vowel signs, ...).
    while end < len(text) and (_WORD_CHAR.match(text[end])
                               or unicodedata.category(text[end]).startswith("M")):
        end += 1
    while end > position + 1 and text[end - 1] in "-":
        end -= 1
    word = text[position:end]
    kind = "word"
    if end < len(text) and text[end] == "." and abbreviation_words(word + ".") is not None:
        word, end, kind = word + ".", end + 1, "abbreviation"
    elif abbreviation_words(word) is not None and not word.isalpha():
        kind = "abbreviation"
    piece = WordPiece(word.replace("’", "'"), span(position, end), kind=kind)
    while end < len(text) and text[end] == "(":
        close = text.find(")", end)
        if close < 0:
            problems.append(source.error(span(end, len(text)), "unclosed '(' after a word",
                                         (_STRING_HINT,)))
            return len(text)
        inner = text[end + 1:close].strip()
        inner_span = span(end, close + 1)
        # ASCII digits only: int() refuses '²' and over 4,300 digits.
        if inner.isascii() and inner.isdigit():
            if len(inner) > 6:
                problems.append(source.error(
                    inner_span, f"pronunciation number ({inner[:12]}...) is too large",
                    ("a word has a few pronunciations: read(2) is the second",)))
            elif piece.variant is not None or piece.duration is not None:
                problems.append(source.error(
                    inner_span, f"'{piece.text}' has its pronunciation already",
                    ("a word takes one pronunciation number, then its duration: read(2)(0.3)",)))
            elif int(inner) == 0:
                problems.append(source.error(
                    inner_span, "pronunciations are numbered from 1",
                    (f"'{piece.text}(1)' or '{piece.text}' is the first, '{piece.text}(2)' "
                     "the second", "a duration in seconds is written with a decimal point "
                     "or a unit: (2.0), (2s)")))
            else:
                piece.variant = int(inner)
        else:
            try:
                duration = parse_duration(inner)
            except DurationError as error:
                problems.append(source.error(inner_span, f"{error} after '{piece.text}'",
                                             ("a word's duration is (0.4) or (400ms); a "
                                              "number alone, read(2), picks a pronunciation",)))
            else:
                if piece.duration is not None:
                    problems.append(source.error(inner_span,
                                                 f"'{piece.text}' has a duration already"))
                else:
                    piece.duration = duration
        end = close + 1
    pieces.append(piece)
    return end


# -- 2. pronouncing -----------------------------------------------------------------------


class Pronouncer:
    """Gives the words of a script their phones, collecting diagnostics and warnings.

    ``lexicon`` the chain of ``@pron``, user lexicons and the dictionary; ``guesser`` the
    letter-to-sound fallback (None: unknown words are errors), by default espeak-ng when
    installed."""

    def __init__(self, lexicon: Lexicon, source: Source, guesser="default",
                 lang: str | None = None, table: PhonemeTable | None = None):
        self.lexicon = lexicon
        self.source = source
        self._guesser = guesser
        #: The words' language (``@lang``): None or English reads them by the dictionary.
        self.lang = lang
        self.table = table
        self.problems: list[Diagnostic] = []
        self.warnings: list[Diagnostic] = []
        self._guessed: dict[str, tuple[Phone, ...] | None] = {}
        self._spoken_as: dict[str, tuple | None] = {}
        self._unreadable_reported = False
        self._connected: dict[int, tuple] = {}   # id(piece) -> (phones, ms) of its string

    @property
    def guesser(self):
        if self._guesser == "default":
            self._guesser = letter_to_sound()
        return self._guesser

    def spoken(self, piece: WordPiece) -> list[Spoken] | None:
        """The spoken words of ``piece``, or None after reporting why it has none."""
        if not self._readable(piece):
            return None
        pinned = self.lexicon.prons.get(piece.text.lower())
        if pinned is not None and _is_ipa(pinned):
            return [self._timed_by_table(piece, pinned.phones)]
        if self.lang is not None and not is_english(self.lang):
            return self._foreign(piece)
        if piece.kind == "number":
            try:
                words = number_words(piece.text)
            except NumberError as error:
                self._error(piece, str(error), ("write the number out in words",))
                return None
            if words is None:
                self._error(piece, f"cannot read '{cut(piece.text)}' as a number or a word",
                            ("write it out in words, e.g. '3D' as 'three D'",))
                return None
            return self._words_of(piece, words)
        if piece.kind == "abbreviation":
            return self._words_of(piece, abbreviation_words(piece.text))
        if piece.kind == "symbol":
            return self._words_of(piece, symbol_words(piece.text))
        if piece.kind == "initialism":
            found = self.lexicon.variants(piece.text)
            if found:
                return [self._one(piece, piece.text, found)]
            return self._words_of(piece, [f"{c}." for c in piece.text.split(".") if c])
        return self._word(piece)

    def prepare(self, pieces) -> None:
        """For words of another language (``@lang``): speak a string's words together, so
        that each word has the phones and durations espeak-ng gives it in connected speech
        (stress and phrase-final lengthening where the phrase puts them). Where espeak-ng's
        words are not the string's (it joined or split some), each word is spoken alone
        instead (:meth:`_foreign`)."""
        if self.lang is None or is_english(self.lang):
            return
        words = [p for p in pieces if isinstance(p, WordPiece)]
        if not words or any(unreadable(p.text, self.lang) for p in words):
            return
        from ..speech.synth import DEFAULT_WPM, SynthError, synthesizer

        text = " ".join(p.text if isinstance(p, WordPiece) else
                        ("." if p.kind == "long" else ",") for p in pieces)
        try:
            speech = synthesizer().synthesize(text, self.lang, DEFAULT_WPM)
        except SynthError:
            return
        if [w.text.lower() for w in speech.words] != [p.text.lower() for p in words]:
            return
        for index, piece in enumerate(words):
            said = [p for p in speech.phones if p.word == index and p.phone is not None]
            self._connected[id(piece)] = (tuple(p.phone for p in said),
                                          tuple((p.end - p.start) * 1000.0 for p in said))

    def _readable(self, piece: WordPiece) -> bool:
        """Whether the words' language reads the letters ``piece`` is written in (else one
        error naming the word and the @lang that reads it)."""
        found = unreadable(piece.text, self.lang or "en")
        if found is None:
            return True
        if self._unreadable_reported:   # one error: the first word, and what reads it
            return False
        self._unreadable_reported = True
        language = self.lang or "en"
        hint = (f"write @lang {found.reader} at the top of the script to read its words "
                f"as {found.reader} (lipc say --voice {found.reader} speaks them)"
                if found.reader else "none of espeak-ng's voices lipscript knows reads it")
        self._error(piece, f"'{cut(found.word)}' is written in {found.writing}, which the "
                    f"script's language ({language}) cannot read", (hint,))
        return False

    def _timed_by_table(self, piece: WordPiece, phones) -> Spoken:
        """A word whose phones are pinned in IPA: timed by the table's default durations."""
        table = self.table
        ms = tuple(float(table.lookup(p.text).duration * 1000) if table is not None
                   else 100.0 for p in phones)
        return Spoken(piece.text, tuple(phones), False, piece, ms)

    def _foreign(self, piece: WordPiece) -> list[Spoken] | None:
        """A word of the script's language (``@lang``) as espeak-ng speaks it: its phones
        and their durations from the synthesiser's events, at its default rate (the
        script's @rate scales them): in its string (:meth:`prepare`), else alone."""
        from ..speech.synth import DEFAULT_WPM, SynthError, synthesizer

        connected = self._connected.get(id(piece))
        if connected is not None and connected[0]:
            return [Spoken(piece.text, connected[0], False, piece, connected[1])]
        key = piece.text.lower()
        if key not in self._spoken_as:
            try:
                speech = synthesizer().synthesize(piece.text, self.lang, DEFAULT_WPM)
            except SynthError as error:
                message = str(error).removeprefix("error: ").split("\n")[0]
                self._spoken_as[key] = None
                self._error(piece, f"cannot speak '{cut(piece.text)}' as {self.lang}: "
                            f"{message}", (f"@lang names an espeak-ng language ({INSTALL_HINT})",))
                return None
            said = [p for p in speech.phones if p.phone is not None]   # the word alone
            self._spoken_as[key] = (tuple(p.phone for p in said),
                                    tuple((p.end - p.start) * 1000.0 for p in said))
        found = self._spoken_as[key]
        if found is None:
            return None
        if not found[0]:
            self._error(piece, f"espeak-ng's {self.lang} voice says nothing for "
                        f"'{cut(piece.text)}'", (_pron_hint(key),))
            return None
        return [Spoken(piece.text, found[0], False, piece, found[1])]

    def _words_of(self, piece: WordPiece, words) -> list[Spoken] | None:
        spoken = []
        for word in words:
            found = self.lexicon.variants(word)
            if not found:
                self._error(piece, f"'{piece.text}' is spoken '{' '.join(words)}', but "
                            f"'{word}' has no pronunciation", (_pron_hint(word),))
                return None
            spoken.append(Spoken(piece.text, found[0].phones, model.is_function_word(word),
                                 piece))
        if piece.variant is not None:
            self._error(piece, f"'{piece.text}' has one pronunciation: ({piece.variant}) "
                        "is not one of them")
            return None
        return spoken

    def _one(self, piece, word, found) -> Spoken | None:
        index = piece.variant or 1
        if index > len(found):
            listing = ", ".join(
                f"{piece.text if i == 0 else f'{piece.text}({i + 1})'} is {p.text}"
                for i, p in enumerate(found))
            count = f"{len(found)} pronunciation{'s' if len(found) > 1 else ''}"
            self._error(piece, f"'{piece.text}' has {count} in the {_where(found[0])}: "
                        f"({index}) is not one of them", (listing,))
            return None
        return Spoken(piece.text, found[index - 1].phones, model.is_function_word(word), piece)

    def _word(self, piece: WordPiece) -> list[Spoken] | None:
        text = piece.text
        for candidate in _spellings(text):
            found = self.lexicon.variants(candidate)
            if found:
                spoken = self._one(piece, candidate, found)
                return None if spoken is None else [spoken]
        bare = text.strip("'")
        if bare.lower().endswith("'s") and len(bare) > 2:
            found = self.lexicon.variants(bare[:-2])
            if found and piece.variant is None:
                phones = found[0].phones
                return [Spoken(piece.text, phones + _possessive(phones), False, piece)]
        if "-" in bare.strip("-"):
            return self._hyphenated(piece)
        spelled = abbreviation_words(bare)
        if spelled is not None and piece.variant is None:
            return self._words_of(piece, spelled)
        if bare.isupper() and 2 <= len(bare) <= 5 and bare.isalpha():
            letters = [self.lexicon.variants(f"{c}.") for c in bare.lower()]
            if all(letters):
                phones = tuple(p for found in letters for p in found[0].phones)
                self.warnings.append(self.source.warning(
                    piece.span, f"'{bare}' is not in the pronouncing dictionary; spelled out "
                    f"as letters: {phones_text(phones)}",
                    (f"if that is wrong, pin it at the top of the script: "
                     f"@pron {bare.lower()} = <ARPAbet phonemes>",)))
                return [Spoken(piece.text, phones, False, piece)]
        return self._guess(piece, bare)

    def _hyphenated(self, piece: WordPiece) -> list[Spoken] | None:
        spoken = []
        offset = 0
        parts = piece.text.split("-")
        for part in parts:
            start = piece.text.index(part, offset) if part else offset
            offset = start + len(part) + 1
            if not part:
                continue
            span = Span(piece.span.line, piece.span.column + start, piece.span.line,
                        piece.span.column + start + len(part))
            sub = WordPiece(part, span, None, None, "word")
            result = self._word(sub)
            if result is None:
                return None
            spoken.extend(result)
        if piece.variant is not None:
            self._error(piece, f"'{piece.text}' is several words: a pronunciation number "
                        "applies to one word")
            return None
        for item in spoken:
            item.piece = piece
        return spoken

    def _guess(self, piece: WordPiece, word: str) -> list[Spoken] | None:
        key = word.lower()
        near = self.lexicon.dictionary.near(key)
        if key in self._guessed:
            phones = self._guessed[key]
            return None if phones is None else [Spoken(piece.text, phones, False, piece)]
        guesser = self.guesser
        if guesser is None:
            self._guessed[key] = None
            self._error(piece, f"unknown word '{word}': it is not in the pronouncing "
                        "dictionary", (*did_you_mean(near), _pron_hint(key),
                                       f"or install the letter-to-sound fallback to guess "
                                       f"it: {INSTALL_HINT}"))
            return None
        try:
            phones = guesser.guess(word)
        except GuessError as error:
            self._guessed[key] = None
            self._error(piece, f"cannot pronounce '{word}': {error}",
                        (*did_you_mean(near), _pron_hint(key)))
            return None
        self._guessed[key] = phones
        self.warnings.append(self.source.warning(
            piece.span, f"'{word}' is not in the pronouncing dictionary; guessed "
            f"{phones_text(phones)} ({guesser.name})",
            (*did_you_mean(near), f"if that is wrong, pin it at the top of the script: "
             f"@pron {key} = {phones_text(phones)}")))
        if piece.variant not in (None, 1):
            self._error(piece, f"'{word}' has one (guessed) pronunciation: "
                        f"({piece.variant}) is not one of them")
            return None
        return [Spoken(piece.text, phones, False, piece)]

    def _error(self, piece: WordPiece, message: str, hints=()) -> None:
        self.problems.append(self.source.error(piece.span, message, hints))


def _spellings(text: str):
    """The forms of a written word to look up: as written, then without quotes."""
    yield text
    stripped = text.strip("'")
    if stripped != text and stripped:
        yield stripped


def _possessive(phones) -> tuple[Phone, ...]:
    """The 's of a possessive: IH0 Z after a sibilant, S after a voiceless sound, else Z."""
    last = phones[-1].symbol
    if last in ("S", "Z", "SH", "ZH", "CH", "JH"):
        return (Phone("IH", 0), Phone("Z"))
    if last in ("P", "T", "K", "F", "TH"):
        return (Phone("S"),)
    return (Phone("Z"),)


def _where(pronunciation: Pronunciation) -> str:
    if pronunciation.source == "dictionary":
        return "dictionary"
    if pronunciation.source == "user lexicon":
        return f"lexicon {pronunciation.origin.rsplit(':', 1)[0]}"
    return "script's @pron"


def _pron_hint(word: str) -> str:
    return (f"give its pronunciation at the top of the script, in ARPAbet: "
            f"@pron {word} = PHONEMES (e.g. @pron tomato = T AH0 M EY1 T OW2)")


# -- @pron and @lexicon -------------------------------------------------------------------


def parse_pron(argument: str, line: int, column: int, source: Source
               ) -> tuple[tuple[str, Pronunciation] | None, list[Diagnostic]]:
    """``WORD = PHONEMES`` (the argument of ``@pron``, starting at ``column``) -> (word,
    pronunciation), or None and the diagnostics (each at its place in the line)."""
    word, equals, phones_part = argument.partition("=")
    word = word.strip()
    if not equals or not word or len(word.split()) != 1:
        return None, [source.error(Span(line, column, line, column + len(argument)),
                                   f"cannot read '@pron {argument}'", (f"write {_PRON_FORM}",))]
    texts = phones_part.split()
    start = column + argument.index("=") + 1
    if not texts:
        return None, [source.error(Span(line, start - 1, line, start),
                                   f"'@pron {word}' has no phonemes", (f"write {_PRON_FORM}",))]
    positions = []
    offset = 0
    for text in texts:
        offset = phones_part.index(text, offset)
        positions.append(start + offset)
        offset += len(text)
    ipa = phones_part.strip()
    if ipa.startswith("/"):
        at = start + phones_part.index("/")
        if len(ipa) < 3 or not ipa.endswith("/"):
            return None, [source.error(Span(line, at, line, at + len(ipa)),
                                       f"'{cut(ipa)}' is not IPA between slashes",
                                       ("write @pron WORD = /IPA/, e.g. @pron bonjour = "
                                        "/bɔ̃ˈʒuʁ/",))]
        try:
            phones = phones_from_ipa(ipa[1:-1])
        except IpaError as error:
            return None, [source.error(Span(line, at, line, at + len(ipa)),
                                       f"cannot read the IPA '{cut(ipa)}': {error}",
                                       ("the phoneme table's ipa: section lists the IPA "
                                        "phones (docs/language.md, \"The IPA inventory\")",))]
        return (word.lower(), Pronunciation(phones, "@pron", f"line {line}")), []
    try:
        phones = parse_phones(texts)
    except PhoneError as error:
        bad = texts[error.index]
        at = positions[error.index]
        hints = ["phonemes are ARPAbet symbols (AA AE AH AO AW AY B CH D DH EH ER EY F G HH "
                 "IH IY JH K L M N NG OW OY P R S SH T TH UH UW V W Y Z ZH); a vowel may "
                 "carry a stress digit 0, 1 or 2"]
        return None, [source.error(Span(line, at, line, at + len(bad)), str(error), hints)]
    return (word.lower(), Pronunciation(phones, "@pron", f"line {line}")), []


def _is_ipa(pronunciation: Pronunciation) -> bool:
    """Whether a pinned pronunciation has IPA phones (``/y/``), which the duration model
    cannot time."""
    return any(p.symbol.startswith("/") for p in pronunciation.phones)


def build_lexicon(prons, lexicons, source: Source, folder: Path | None
                  ) -> tuple[Lexicon, list[Diagnostic]]:
    """The script's lexicon from its ``@pron`` entries ((word, Pronunciation, span)) and
    ``@lexicon`` paths ((path text, span)); paths are relative to ``folder`` (else the
    working directory)."""
    problems: list[Diagnostic] = []
    loaded = []
    for path_text, span in lexicons:
        path = (folder / path_text) if folder is not None else Path(path_text)
        if not path.exists() or path.is_dir():
            problems.append(source.error(
                span, f"lexicon '{path_text}' not found" if not path.is_dir()
                else f"lexicon '{path_text}' is a folder, not a file",
                (f"@lexicon is relative to the script's folder: there is no file {path}",)))
            continue
        try:
            loaded.append(UserLexicon.load(path))
        except LexiconError as error:
            # A lexicon that cannot be read at all (a device, a FIFO, too large) is an
            # error at its @lexicon; one with bad lines points into the lexicon itself.
            problems.extend(
                source.error(span, f"lexicon '{path_text}'"
                             + (": " if d.message.startswith("cannot") else " ") + d.message)
                if d.span is None else d for d in error.diagnostics)
    return Lexicon({w: p for w, p, _ in prons}, tuple(loaded)), problems


# -- 3. timing ----------------------------------------------------------------------------


@dataclass
class _Keyframe:
    symbol: str        # the phone as the dictionary writes it (OW1), or _ for a pause
    state: str | None
    ms: float
    word: str | None
    span: Span
    block: int         # keyframes of one block are scaled together to a written duration
    unit: int = 0      # the spoken word (or pause) it belongs to


def expand_words(tokens, source: Source, table: PhonemeTable, rate
                 ) -> tuple[list, list[Diagnostic]]:
    """Replace every resolved :class:`PendingWords` in ``tokens`` by its timed phone
    tokens (unresolved ones are dropped: their errors are reported). ``rate`` is the
    ``@rate`` value (None, a factor, or (wpm, "wpm"))."""
    items, owners = [], []
    for token in tokens:
        if isinstance(token, PendingWords):
            if not token.ok:
                items.append(model.Break())
                owners.append(None)
                continue
            for entry in token.spoken:
                if isinstance(entry, PausePiece):
                    items.append(model.Pause(entry.kind))
                    owners.append((token, entry))
                else:
                    for spoken in entry:
                        # A word timed already (espeak-ng's durations) is a break in the
                        # model's phrase: its neighbours are timed without it.
                        items.append(model.Word(spoken.phones, spoken.function)
                                     if spoken.durations is None else model.Break())
                        owners.append((token, spoken))
        elif isinstance(token, PoseToken):
            items.append(model.Silence() if token.phoneme.symbol == REST_SYMBOL
                         else model.Break())
            owners.append(None)
    timed = model.time_utterance(items)
    for index, owner in enumerate(owners):
        durations = getattr(owner[1], "durations", None) if owner is not None else None
        if durations is not None:
            timed[index] = list(durations)
    factor = _rate_factor(rate, items, timed, owners)
    ms_of = {}
    for owner, value in zip(owners, timed):
        if owner is not None:
            ms_of[id(owner[1])] = [v / factor for v in value] if isinstance(value, list) \
                else value / factor
    release = {s: ms / factor for s, ms in model.load_model().bilabial_release_ms.items()}
    problems: list[Diagnostic] = []
    out = []
    for token in tokens:
        if not isinstance(token, PendingWords):
            out.append(token)
            continue
        if not token.ok:
            continue
        keyframes = _keyframes(token, ms_of, release)
        timed_tokens = _grid(token, keyframes, source, table, problems)
        out.extend(timed_tokens)
    return out, problems


def _rate_factor(rate, items, timed, owners) -> float:
    """The factor that divides the model's durations: the ``@rate`` factor, or for words
    per minute the factor that makes the words timed by the model (not by a written
    duration) take that many words a minute, their punctuation's pauses included."""
    if rate is None:
        return 1.0
    if not isinstance(rate, tuple):
        return float(rate)
    words, total_ms = 0, 0.0
    for owner, value in zip(owners, timed):
        if owner is None:
            continue
        token, entry = owner
        if token.duration is not None:
            continue
        if isinstance(entry, PausePiece):
            total_ms += value
        elif entry.piece.duration is None:
            words += 1
            total_ms += sum(value)
    if not words:
        return 1.0
    target_ms = words / float(rate[0]) * 60000.0
    return total_ms / target_ms


def _keyframes(token: PendingWords, ms_of, release) -> list[_Keyframe]:
    """The string's keyframes with model durations (ms): bilabials as a closure and a
    release; written durations applied by block scaling in :func:`_grid`."""
    keyframes: list[_Keyframe] = []
    block = 0
    for entry in token.spoken:
        if isinstance(entry, PausePiece):
            block += 1
            keyframes.append(_Keyframe(REST_SYMBOL, None, ms_of[id(entry)], None, entry.span,
                                       block, block))
            continue
        for spoken in entry:
            block += 1
            for phone, ms in zip(spoken.phones, ms_of[id(spoken)]):
                keyframes.append(_Keyframe(phone.text, None, ms, spoken.written,
                                           spoken.piece.span, block, block))
    # Bilabials: the phone's duration is its closure; the lips release into the next phone
    # of the same word (taking its first part), or at the end of the word's own closure;
    # before another bilabial they stay closed (no release).
    result: list[_Keyframe] = []
    for index, keyframe in enumerate(keyframes):
        symbol = keyframe.symbol.rstrip("012")
        if keyframe.word is None or symbol not in BILABIALS:
            result.append(keyframe)
            continue
        nxt = keyframes[index + 1] if index + 1 < len(keyframes) else None
        keyframe.state = "start"
        result.append(keyframe)
        if nxt is not None and nxt.word is not None and nxt.symbol.rstrip("012") in BILABIALS:
            continue
        release_ms = release[symbol]
        if nxt is not None and nxt.block == keyframe.block:
            release_ms = min(release_ms, nxt.ms / 2)
            nxt.ms -= release_ms
        else:
            release_ms = min(release_ms, keyframe.ms / 2)
            keyframe.ms -= release_ms
        result.append(_Keyframe(keyframe.symbol, "end", release_ms, keyframe.word,
                                keyframe.span, keyframe.block, keyframe.unit))
    return result


def _grid(token: PendingWords, keyframes: list[_Keyframe], source: Source,
          table: PhonemeTable, problems: list[Diagnostic]) -> list:
    """The keyframes as tokens with durations on the grid: cumulative times rounded to
    :data:`WORD_TIME_STEP`, each keyframe at least one step; a written duration (on the
    string, or on a word) is met exactly."""
    step = WORD_TIME_STEP
    # Blocks with a written duration: the string's, or a word's.
    pinned: dict[int, tuple[Fraction, Span, str]] = {}
    if token.duration is not None:
        for keyframe in keyframes:
            keyframe.block = 0
        pinned[0] = (token.duration, token.span, str(token.token))
    else:
        for entry in token.spoken:
            if isinstance(entry, PausePiece) or entry[0].piece.duration is None:
                continue
            piece = entry[0].piece
            blocks = {k.block for k in keyframes if k.word is not None and k.span == piece.span}
            for keyframe in keyframes:
                if keyframe.block in blocks:
                    keyframe.block = min(blocks)
            pinned[min(blocks)] = (piece.duration, piece.span, piece.text)
    durations: list[Fraction] = []
    start = Fraction(0)
    index = 0
    while index < len(keyframes):
        block = keyframes[index].block
        end = index
        while end < len(keyframes) and (keyframes[end].block == block
                                        or (block not in pinned
                                            and keyframes[end].block not in pinned)):
            end += 1
        group = keyframes[index:end]
        ms = [max(k.ms, 0.0) for k in group]
        if block in pinned:
            total, span, text = pinned[block]
            if total < len(group) * step:
                problems.append(source.error(
                    span, f"{decimal_text(total)} s is too short for '{text}': its "
                    f"{len(group)} keyframes take at least {decimal_text(len(group) * step)} s",
                    (f"each keyframe of a quoted word lasts at least {decimal_text(step)} s",)))
                return []
            scale = float(total) * 1000 / sum(ms) if sum(ms) > 0 else 1.0
            targets = _cumulative([m * scale for m in ms])
            durations.extend(_rounded(start, targets, step, exact_end=start + total))
            start += total
        else:
            targets = _cumulative(ms)
            rounded = _rounded(start, targets, step, exact_end=None)
            durations.extend(rounded)
            start += sum(rounded)
        index = end
    tokens = []
    for index, (keyframe, duration) in enumerate(zip(keyframes, durations)):
        phoneme = table.get(keyframe.symbol)
        if phoneme is None:
            problems.append(source.error(keyframe.span, f"'{keyframe.word}' has the phoneme "
                                         f"'{keyframe.symbol}', which is not in the phoneme "
                                         "table"))
            return []
        state = keyframe.state
        text = keyframe.symbol if state is None else f"{keyframe.symbol}.{state}"
        tokens.append(PoseToken(text, keyframe.symbol, phoneme, False, state, duration,
                                keyframe.span, keyframe.word))
        nxt = keyframes[index + 1] if index + 1 < len(keyframes) else None
        if keyframe.word is not None and (nxt is None or nxt.unit != keyframe.unit):
            tokens.append(WordBoundary(keyframe.span))
    return tokens


def _cumulative(ms) -> list[int]:
    """Cumulative ends, µs (integers), of durations in ms."""
    ends, total = [], 0.0
    for value in ms:
        total += value
        ends.append(round(total * 1000))
    return ends


def _rounded(start: Fraction, ends: list[int], step: Fraction,
             exact_end: Fraction | None) -> list[Fraction]:
    """Durations whose cumulative ends are ``start + ends`` (``ends`` in µs) rounded to the
    grid, each at least ``step``; with ``exact_end`` the last end is exactly it (and the
    others leave a step for each keyframe after them).

    Exact, in integers: every time is counted in units of 1/D s, D the common denominator
    of the start, the step, a µs and the exact end (Fraction arithmetic per keyframe made
    planning a long text slow)."""
    count = len(ends)
    unit = math.lcm(start.denominator, step.denominator, 1_000_000,
                    1 if exact_end is None else exact_end.denominator)
    first = start.numerator * (unit // start.denominator)
    width = step.numerator * (unit // step.denominator)
    per_us = unit // 1_000_000
    # floor(t / step + 1/2) * step, for t = start + end.
    bounds = [(2 * (first + e * per_us) + width) // (2 * width) * width for e in ends]
    if exact_end is not None:
        bounds[-1] = exact_end.numerator * (unit // exact_end.denominator)
    previous = first
    for i in range(count - (exact_end is not None)):
        bounds[i] = max(bounds[i], previous + width)
        previous = bounds[i]
    if exact_end is not None:
        for i in range(count - 2, -1, -1):
            bounds[i] = min(bounds[i], bounds[i + 1] - width)
    durations, previous = [], first
    for bound in bounds:
        durations.append(Fraction(bound - previous, unit))
        previous = bound
    return durations
