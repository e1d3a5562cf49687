"""Praat TextGrids (the Montreal Forced Aligner's output, praatio's, Praat's own): the phones
tier, and the words tier when there is one.

Both of Praat's text forms are read — the long one (``xmin = 0``, ``intervals [1]:``) and
the short one (bare values) — in UTF-8 or UTF-16, by one rule that is Praat's own: the
values are the numbers, the quoted strings (``""`` is a quote inside one) and the
``<exists>`` flag in order; names, ``=``, ``:`` and bracketed indices between them are
decoration. So every value has a line and column, and every problem is reported at it.

Phone labels are ARPAbet (``AH0``; MFA's english_us_arpa model) or IPA (``ə``, ``tʰ``;
``english_mfa``), decided per tier; silences (empty, ``sil``, ``sp``, ``spn``) become the rest
pose. Times are the file's decimal text, exact.
"""

from __future__ import annotations

import re
from bisect import bisect_right
from dataclasses import dataclass
from fractions import Fraction
from typing import NamedTuple

from ..diagnostics import Span, closest_names, did_you_mean
from ..language import load_table
from .located import NumberError, Problems, exact_number, read_text, span_of
from .maps import arpabet_token, is_arpabet, load_ipa_map
from .timing import Segment, Timing, Word, check_order

FORMAT = "Praat TextGrid"

#: Labels aligners give pauses: empty (Praat, MFA), sil / sp (MFA's and HTK's silence and
#: short pause), spn (MFA's spoken noise: no phones known), <sil> (some converters).
SILENCE_LABELS = {"", "sil", "sp", "spn", "<sil>", "silence", "#", "pau"}
#: Tier names that hold phones / words, after a ``SPEAKER - `` prefix (MFA's multi-speaker
#: output names tiers ``speaker - words`` and ``speaker - phones``).
PHONE_TIER_NAMES = ("phones", "phone", "phonemes", "phoneme", "segments", "segment")
WORD_TIER_NAMES = ("words", "word")

_TOKEN = re.compile(r'''
    (?P<string>"(?:[^"]|"")*"?)                              # "text", "" inside is a quote
  | (?P<number>[-+]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][-+]?[0-9]+)?)
  | (?P<flag><exists>|<absent>)
  | (?P<comment>![^\n]*)
  | (?P<skip>(?:\[[^\]\n]*\]|[A-Za-z_][A-Za-z0-9_ ]*|[=:?\s]+)+)  # names, indices, =, :, ?
  | (?P<other>.)
''', re.VERBOSE | re.DOTALL)


class Value(NamedTuple):
    """One value of the file (a tuple: a long file has hundreds of thousands)."""

    kind: str          # "string", "number", "flag"
    text: str          # a string's content, a number's spelling, the flag
    start: int
    end: int


@dataclass(frozen=True)
class Interval:
    start: Fraction
    end: Fraction
    label: str
    span: Span


@dataclass(frozen=True)
class Tier:
    name: str
    kind: str
    intervals: tuple
    span: Span


class _Reader:
    """The TextGrid's values in order, with positioned errors."""

    def __init__(self, problems: Problems):
        self.problems = problems
        self.text = problems.source.text
        self.values = []
        for match in _TOKEN.finditer(self.text):
            kind = match.lastgroup
            if kind == "string":
                literal = match.group()
                if len(literal) < 2 or not literal.endswith('"'):
                    self.fail_at(match.start(), match.end(), "unterminated string: the file "
                                 "ends inside it (truncated?)")
                    break
                self.values.append(Value("string", literal[1:-1].replace('""', '"'),
                                         match.start(), match.end()))
            elif kind in ("number", "flag"):
                self.values.append(Value(kind, match.group(), match.start(), match.end()))
            elif kind == "other":
                self.fail_at(match.start(), match.end(),
                             f"unexpected character {match.group()!r}")
                if problems.unshown:  # a binary or mis-encoded file: enough is said
                    break
        self.position = 0
        self.failed = False

    def span(self, value: Value) -> Span:
        return span_of(self.text, value.start, value.end)

    def fail_at(self, start: int, end: int, message: str, *hints: str) -> None:
        self.problems.error(span_of(self.text, start, end), message, *hints)

    def next(self, kind: str, what: str) -> Value | None:
        """The next value, which must be of ``kind``; None (after an error) otherwise."""
        if self.failed:
            return None
        if self.position >= len(self.values):
            end = len(self.text.rstrip())
            self.fail_at(max(end - 1, 0), max(end, 1),
                         f"the file ends where {what} should be (truncated?)")
            self.failed = True
            return None
        value = self.values[self.position]
        self.position += 1
        if value.kind != kind:
            found = {"string": f'the text "{value.text}"', "number": f"the number {value.text}",
                     "flag": value.text}[value.kind]
            self.fail_at(value.start, value.end, f"expected {what}, found {found}")
            self.failed = True
            return None
        return value

    def number(self, what: str) -> tuple:
        value = self.next("number", what)
        if value is None:
            return None, None
        try:
            return exact_number(value.text), value
        except NumberError as error:
            self.fail_at(value.start, value.end, f"{what}: {error}")
            self.failed = True
            return None, None

    def count(self, what: str) -> int | None:
        number, value = self.number(what)
        if number is None:
            return None
        if number.denominator != 1 or number < 0:
            self.fail_at(value.start, value.end, f"{what} must be a whole number, found {value.text}")
            self.failed = True
            return None
        return int(number)


def read_tiers(problems: Problems) -> list:
    """Every tier of the TextGrid in ``problems.source``, read with positioned errors."""
    reader = _Reader(problems)
    kind = reader.next("string", 'the file type "ooTextFile"')
    if kind is not None and kind.text != "ooTextFile":
        hint = ("save it in Praat as a text file (Save as text file...)"
                if kind.text.startswith("ooBinary") else "a TextGrid starts with "
                'File type = "ooTextFile"')
        reader.fail_at(kind.start, kind.end, f'not a Praat text file: the file type is '
                       f'"{kind.text}"', hint)
        return []
    object_class = reader.next("string", 'the object class "TextGrid"')
    if object_class is not None and object_class.text != "TextGrid":
        reader.fail_at(object_class.start, object_class.end,
                       f'not a TextGrid: the object class is "{object_class.text}"')
        return []
    reader.number("the grid's start time (xmin)")
    reader.number("the grid's end time (xmax)")
    flag = reader.next("flag", "<exists> (the grid's tiers)")
    if flag is not None and flag.text == "<absent>":
        reader.fail_at(flag.start, flag.end, "the TextGrid has no tiers")
        return []
    tier_count = reader.count("the number of tiers")
    tiers = []
    for index in range(tier_count or 0):
        tier = _read_tier(reader, index + 1)
        if tier is None:
            break
        tiers.append(tier)
    if not reader.failed and reader.position < len(reader.values):
        extra = reader.values[reader.position]
        reader.fail_at(extra.start, extra.end, f"unexpected value after the last of the "
                       f"{tier_count} tiers the file announces")
    return tiers


def _read_tier(reader: _Reader, number: int) -> Tier | None:
    tier_class = reader.next("string", f'tier {number}\'s class ("IntervalTier" or "TextTier")')
    if tier_class is None:
        return None
    if tier_class.text not in ("IntervalTier", "TextTier"):
        reader.fail_at(tier_class.start, tier_class.end, f'unknown tier class "{tier_class.text}"',
                       'a tier is an "IntervalTier" or a "TextTier"')
        reader.failed = True
        return None
    name = reader.next("string", f"tier {number}'s name")
    if name is None:
        return None
    where = f"tier '{name.text}'"
    reader.number(f"{where}'s start time")
    reader.number(f"{where}'s end time")
    is_intervals = tier_class.text == "IntervalTier"
    count = reader.count(f"{where}'s number of {'intervals' if is_intervals else 'points'}")
    intervals = []
    for k in range(count or 0):
        item = f"{'interval' if is_intervals else 'point'} {k + 1} of {count} in {where}"
        start, first = reader.number(f"the start time of {item}" if is_intervals
                                     else f"the time of {item}")
        end = start
        if is_intervals:
            end, _ = reader.number(f"the end time of {item}")
        label = reader.next("string", f"the label of {item}")
        if label is None or start is None or end is None:
            return None
        intervals.append(Interval(start, end, label.text,
                                  span_of(reader.text, label.start, label.end)))
    if count is None:
        return None
    return Tier(name.text, tier_class.text, tuple(intervals), reader.span(name))


def _tier_role(name: str) -> str:
    bare = name.rpartition(" - ")[2].strip().lower()
    if bare in PHONE_TIER_NAMES:
        return "phones"
    if bare in WORD_TIER_NAMES:
        return "words"
    return ""


def choose_tiers(problems: Problems, tiers: list, tier: str | None = None):
    """(phones tier, words tier or None, details) — by ``tier`` (a name) if given, else by
    the tiers' names; a grid of one interval tier is its phones."""
    intervals = [t for t in tiers if t.kind == "IntervalTier"]
    names = ", ".join(f"'{t.name}'" for t in tiers) or "none"
    if tier is not None:
        chosen = [t for t in intervals if t.name == tier]
        if not chosen:
            problems.error(None, f"no interval tier named '{tier}' (the tiers: {names})",
                           *did_you_mean(closest_names(tier, [t.name for t in intervals])))
            return None, None, ()
        phones = chosen[0]
    else:
        candidates = [t for t in intervals if _tier_role(t.name) == "phones"]
        if not candidates and len(intervals) == 1:
            candidates = intervals
        if not candidates:
            problems.error(None, f"no phones tier (the tiers: {names})",
                           "name the tier with --tier NAME, or call it 'phones'")
            return None, None, ()
        phones = candidates[0]
    prefix = phones.name.rpartition(" - ")[0]
    words = next((t for t in intervals if _tier_role(t.name) == "words"
                  and t.name.rpartition(" - ")[0] == prefix), None)
    details = [f"phones from tier '{phones.name}'"
               + (f", words from tier '{words.name}'" if words else ", no words tier")]
    others = [t.name for t in intervals if _tier_role(t.name) == "phones" and t is not phones]
    if others:
        details.append("other phone tiers not imported: " + ", ".join(f"'{n}'" for n in others)
                       + " (choose one with --tier NAME)")
    return phones, words, tuple(details)


def phone_tokens(problems: Problems, tier: Tier) -> list:
    """For each interval of ``tier``: a list of tokens (``['_']`` for a pause), or None for
    a label that maps nowhere (an error is recorded)."""
    labels = [i.label.strip() for i in tier.intervals if i.label.strip().lower()
              not in SILENCE_LABELS]
    arpabet = sum(map(is_arpabet, labels)) * 2 >= len(labels)
    ipa = load_ipa_map()
    table = load_table()
    tokens = []
    for interval in tier.intervals:
        label = interval.label.strip()
        if label.lower() in SILENCE_LABELS:
            tokens.append(["_"])
        elif arpabet and is_arpabet(label):
            tokens.append([arpabet_token(label, table)])
        elif not arpabet and ipa.phonemes(label):
            tokens.append(ipa.phonemes(label))
        else:
            tokens.append(None)
            if arpabet:
                hints = did_you_mean([s for s in table.closest(label) if is_arpabet(s)])
                problems.error(interval.span, f"unknown phone label '{label}' in tier "
                               f"'{tier.name}' (an ARPAbet tier)", *hints)
            else:
                problems.error(interval.span, f"unknown phone label '{label}' in tier "
                               f"'{tier.name}' (an IPA tier; {ipa.path.parent.name}/"
                               f"{ipa.path.name} lists the symbols)")
    return tokens


def read(path, tier: str | None = None) -> Timing:
    """The phones (and words) of the TextGrid at ``path`` as a :class:`Timing`."""
    source = read_text(path)
    problems = Problems(source)
    tiers = read_tiers(problems)
    problems.raise_if_any()
    phones, words_tier, details = choose_tiers(problems, tiers, tier)
    problems.raise_if_any()
    words = []
    words_ordered = True
    if words_tier is not None:
        before = len(problems.diagnostics)
        check_order(problems, [Segment(i.start, i.end, "", span=i.span)
                               for i in words_tier.intervals])
        words_ordered = len(problems.diagnostics) == before
        words = [Word(i.label.strip(), i.start, i.end) for i in words_tier.intervals
                 if i.label.strip().lower() not in SILENCE_LABELS]
    check_order(problems, [Segment(i.start, i.end, "", span=i.span) for i in phones.intervals])
    segments = []
    # The words' starts for bisection; words out of order are an error already (raised
    # below, with the phones' errors), so their phones need no word.
    starts = [w.start for w in words]
    for interval, tokens in zip(phones.intervals, phone_tokens(problems, phones)):
        if tokens is None:
            continue
        step = (interval.end - interval.start) / len(tokens)
        for k, token in enumerate(tokens):
            start = interval.start + k * step
            end = interval.end if k == len(tokens) - 1 else start + step
            word = _word_at(words, start, end, starts) \
                if token != "_" and words_ordered else None
            segments.append(Segment(start, end, token, interval.label, interval.span, word))
    if not segments:
        problems.error(None, f"tier '{phones.name}' has no intervals")
    problems.raise_if_any()
    return Timing(str(path), FORMAT, tuple(merge_rests(segments)), tuple(words),
                  details=details)


def _word_at(words, start, end, starts=None):
    """The index of the word of ``words`` (in time order, not overlapping: checked) whose
    time holds the middle of ``start``..``end``, or None; ``starts``: the words' start
    times, for bisection (one lookup per phone stays O(log n))."""
    middle = (start + end) / 2
    starts = [w.start for w in words] if starts is None else starts
    index = bisect_right(starts, middle) - 1
    if index >= 0 and words[index].start <= middle < words[index].end:
        return index
    return None


def merge_rests(segments) -> list:
    """Segments with runs of adjacent rest poses joined into one."""
    merged = []
    for segment in segments:
        if merged and segment.token == "_" and merged[-1].token == "_" \
                and merged[-1].end == segment.start:
            previous = merged.pop()
            segment = Segment(previous.start, segment.end, "_", previous.label, previous.span)
        merged.append(segment)
    return merged
