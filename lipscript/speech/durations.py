"""The duration model: phone durations for read English from Klatt's rules (MITalk).

Each phone's duration is DUR = MINDUR + (INHDUR - MINDUR) x PRCNT / 100, where PRCNT
(from 100) is multiplied by every rule that applies: lengthening before a pause, shortening
away from a phrase's end, in non-final syllables and polysyllabic words, of consonants
after a word's start, of unstressed segments, by the consonant after a vowel, in clusters;
then 25 ms of aspiration after P, T, K. The numbers and their sources are in
``data/durations.yaml``; :func:`time_utterance` applies them.

An utterance is a sequence of :class:`Word` (phones, and whether it is a function word,
which is spoken unstressed), :class:`Pause` (punctuation: a model-timed silence that ends
a phrase), :class:`Silence` (a silence timed by the user: ends a phrase, no duration here)
and :class:`Break` (something else between words, a phoneme written by hand: the cluster
rules do not reach across it). Phrases are delimited by pauses and silences only: the
model knows no syntax.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import yaml

from ..errors import LipscriptError
from .arpabet import LIQUIDS, GLIDES, NASALS, VOICELESS, Phone, manner

DATA_FILE = Path(__file__).resolve().parent / "data" / "durations.yaml"

_SONORANT_CONSONANTS = frozenset(LIQUIDS + GLIDES + NASALS)
_OBSTRUENT_MANNERS = ("stop", "affricate", "fricative")


@dataclass(frozen=True)
class Word:
    """A word to time: its ``phones``; ``function`` for a function word (unstressed)."""

    phones: tuple[Phone, ...]
    function: bool = False


@dataclass(frozen=True)
class Pause:
    """Punctuation's silence: ``kind`` ``"short"`` (, ; : dashes) or ``"long"`` (. ? !)."""

    kind: str


@dataclass(frozen=True)
class Silence:
    """A silence the user timed (a rest pose): ends a phrase."""


@dataclass(frozen=True)
class Break:
    """A pose written by hand between words: the cluster rules stop at it."""


@dataclass(frozen=True)
class DurationModel:
    """The numbers of ``data/durations.yaml``. Build with :func:`load_model`."""

    segments: dict          # name -> (INHDUR, MINDUR) ms
    rules: dict
    pauses_ms: dict         # "short"/"long" -> ms
    bilabial_release_ms: dict
    function_words: frozenset


@lru_cache(maxsize=4)
def load_model(path: str | Path | None = None) -> DurationModel:
    """The duration model's data (default: the shipped file); LipscriptError naming the
    file and key for a bad one."""
    path = Path(path) if path is not None else DATA_FILE
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (OSError, yaml.YAMLError) as error:
        raise LipscriptError(f"{path}: error: cannot read the duration model: {error}")
    try:
        segments = {name: (float(v[0]), float(v[1])) for name, v in data["segments"].items()}
        for name, (inherent, minimum) in segments.items():
            if not 0 < minimum <= inherent:
                raise ValueError(f"segments.{name}: need 0 < MINDUR <= INHDUR")
        return DurationModel(segments, data["rules"],
                             {k: float(v) for k, v in data["pauses_ms"].items()},
                             {k: float(v) for k, v in data["bilabial_release_ms"].items()},
                             frozenset(str(w).lower() for w in data["function_words"]))
    except (KeyError, TypeError, ValueError, IndexError, AttributeError) as error:
        raise LipscriptError(f"{path}: error: invalid duration model: {error}") from None


@dataclass
class _Segment:
    """One phone in context (what the rules look at)."""

    phone: Phone
    word: int                 # index of the word in the utterance
    position: int             # index of the phone in its word
    syllable: int
    syllables: int            # in its word
    stress: int               # of its syllable, 0 for every segment of a function word
    initial: bool             # a consonant before the word's first vowel
    coda: bool                # a consonant after the word's last vowel
    phrase_final: bool        # in the last syllable of its phrase
    context: int              # cluster rules see neighbours of the same context only


def time_utterance(items, rate: float = 1.0, model: DurationModel | None = None) -> list:
    """Durations, ms, for ``items`` (:class:`Word`, :class:`Pause`, :class:`Silence`,
    :class:`Break`): per item, a list of one float per phone for a Word, a float for a
    Pause, None for the others. ``rate`` divides every duration (1.2 is 20 % faster)."""
    model = model or load_model()
    segments, owners = _segments(items)
    durations = [_duration(segments, i, model) / rate for i in range(len(segments))]
    result: list = [None] * len(items)
    for index, item in enumerate(items):
        if isinstance(item, Word):
            result[index] = []
        elif isinstance(item, Pause):
            result[index] = model.pauses_ms[item.kind] / rate
    for segment_index, item_index in enumerate(owners):
        result[item_index].append(durations[segment_index])
    return result


def _segments(items) -> tuple[list[_Segment], list[int]]:
    segments: list[_Segment] = []
    owners: list[int] = []
    context = 0
    # (first, end) segment indices of the words of the current phrase: a word's segments
    # are contiguous, so closing a phrase looks at its last word only (linear in the
    # utterance, where scanning every segment at each phrase end was quadratic).
    phrase: list[tuple[int, int]] = []

    def close_phrase():
        # The phrase's last syllable: the last word's last vowel and what follows it.
        for first, end in reversed(phrase):
            word_segments = segments[first:end]
            if not word_segments:
                continue
            last = word_segments[0].syllables - 1
            for segment in word_segments:
                if segment.syllable == last:
                    segment.phrase_final = True
            break
        phrase.clear()

    for item_index, item in enumerate(items):
        if isinstance(item, (Pause, Silence)):
            close_phrase()
            context += 1
            continue
        if isinstance(item, Break):
            context += 1
            continue
        phones = item.phones
        first_segment = len(segments)
        vowels = [i for i, p in enumerate(phones) if p.is_vowel]
        syllables = max(1, len(vowels))
        syllable_of = _syllables(phones, vowels)
        for position, phone in enumerate(phones):
            syllable = syllable_of[position]
            stress = 1
            if vowels:
                stress = phones[vowels[syllable]].stress
                stress = 1 if stress is None else stress
            if item.function:
                stress = 0
            segments.append(_Segment(
                phone, item_index, position, syllable, syllables, stress,
                initial=not phone.is_vowel and (not vowels or position < vowels[0]),
                coda=not phone.is_vowel and bool(vowels) and position > vowels[-1],
                phrase_final=False, context=context))
            owners.append(item_index)
        phrase.append((first_segment, len(segments)))
    close_phrase()
    return segments, owners


def _syllables(phones, vowels) -> list[int]:
    """The syllable of each phone: consonants before the first vowel and after the last
    belong to the first and last syllables; between two vowels a single consonant opens
    the next syllable, and of a cluster the first closes the previous one."""
    if not vowels:
        return [0] * len(phones)
    syllable_of = [0] * len(phones)
    for order, index in enumerate(vowels):
        syllable_of[index] = order
    for i in range(vowels[-1] + 1, len(phones)):
        syllable_of[i] = len(vowels) - 1
    for order in range(len(vowels) - 1):
        between = list(range(vowels[order] + 1, vowels[order + 1]))
        for k, i in enumerate(between):
            syllable_of[i] = order if (len(between) > 1 and k == 0) else order + 1
    return syllable_of


def _neighbour(segments, index, step):
    other = index + step
    if 0 <= other < len(segments) and segments[other].context == segments[index].context:
        return segments[other]
    return None


def _segment_name(segments, index) -> str:
    """The Table 9-1 entry: reduced AH and IH, postvocalic L and R, flapped T and D."""
    segment = segments[index]
    symbol = segment.phone.symbol
    if symbol == "AH" and segment.phone.stress == 0:
        return "AX"
    if symbol == "IH" and segment.phone.stress == 0:
        return "IX"
    if symbol in ("L", "R") and segment.coda:
        return symbol + "X"
    if symbol in ("T", "D"):
        before, after = _neighbour(segments, index, -1), _neighbour(segments, index, 1)
        if (before is not None and after is not None and before.word == segment.word ==
                after.word and before.phone.is_vowel and after.phone.is_vowel
                and after.phone.stress == 0):
            return "DX"
    return symbol


def _postvocalic_factor(segments, index, rules) -> float:
    """Rule 9 for the vowel at ``index``: by the consonant after it in its word (for a
    sonorant then an obstruent, the obstruent)."""
    table = rules["postvocalic"]
    segment = segments[index]
    following = [s for s in segments[index + 1:index + 3] if s.word == segment.word]
    if not following:
        factor = table["open_word_final"]
    else:
        consonant = following[0].phone
        if (consonant.symbol in _SONORANT_CONSONANTS and len(following) > 1
                and not following[1].phone.is_vowel
                and manner(following[1].phone.symbol) in _OBSTRUENT_MANNERS):
            consonant = following[1].phone
        factor = _consonant_class_factor(consonant, table)
    if not segment.phrase_final:
        a, b = table["non_phrase_final"]
        factor = a + b * factor
    return factor


def _consonant_class_factor(consonant: Phone, table) -> float:
    if consonant.is_vowel:
        return table["other"]
    kind = manner(consonant.symbol)
    voiced = consonant.symbol not in VOICELESS
    if kind == "fricative" and voiced:
        return table["voiced_fricative"]
    if kind in ("stop", "affricate"):
        return table["voiced_plosive"] if voiced else table["voiceless_plosive"]
    if kind == "nasal":
        return table["nasal"]
    return table["other"]


def _duration(segments, index, model: DurationModel) -> float:
    rules = model.rules
    segment = segments[index]
    phone = segment.phone
    inherent, minimum = model.segments[_segment_name(segments, index)]
    vowel = phone.is_vowel
    percent = 1.0
    # 2: clause-final lengthening (every phrase here ends at a pause or the end).
    if segment.phrase_final and (vowel or segment.coda):
        percent *= rules["clause_final_lengthening"]
    # 3: non-phrase-final shortening; a phrase-final postvocalic liquid or nasal lengthens.
    if vowel and not segment.phrase_final:
        percent *= rules["non_phrase_final_shortening"]
    if (segment.phrase_final and segment.coda
            and phone.symbol in ("L", "R", "M", "N", "NG")):
        percent *= rules["phrase_final_sonorant"]
    # 4 and 5: non-word-final and polysyllabic shortening of vowels.
    if vowel and segment.syllable < segment.syllables - 1:
        percent *= rules["non_word_final_shortening"]
    if vowel and segment.syllables > 1:
        percent *= rules["polysyllabic_shortening"]
    # 6: consonants after the word's start.
    if not vowel and not segment.initial:
        percent *= rules["non_initial_consonant"]
    # 7: unstressed (and 2-stressed) segments.
    unstressed = rules["unstressed"]
    after = _neighbour(segments, index, 1)
    if segment.stress == 0:
        minimum *= unstressed["minimum_factor"]
    if segment.stress in (0, 2):
        if vowel:
            medial = 0 < segment.syllable < segment.syllables - 1
            percent *= unstressed["medial_vowel"] if medial else unstressed["vowel"]
        elif (phone.symbol in LIQUIDS + GLIDES and after is not None
              and after.phone.is_vowel):
            percent *= unstressed["prevocalic_liquid_or_glide"]
        else:
            percent *= unstressed["other"]
    # 9: the consonant after a vowel; the sonorant of a sonorant-obstruent cluster too.
    if vowel:
        percent *= _postvocalic_factor(segments, index, rules)
    elif phone.symbol in _SONORANT_CONSONANTS:
        before = _neighbour(segments, index, -1)
        if (before is not None and before.word == segment.word and before.phone.is_vowel
                and after is not None and after.word == segment.word
                and not after.phone.is_vowel
                and manner(after.phone.symbol) in _OBSTRUENT_MANNERS):
            percent *= _postvocalic_factor(segments, index - 1, rules)
    # 10: consonant clusters within a phrase, across words; vowel sequences within a
    # word (MITalk's own example, "the old man", keeps OW unshortened after "the").
    clusters = rules["clusters"]
    before = _neighbour(segments, index, -1)
    if vowel:
        if after is not None and after.phone.is_vowel and after.word == segment.word:
            percent *= clusters["vowel_before_vowel"]
        if before is not None and before.phone.is_vowel and before.word == segment.word:
            percent *= clusters["vowel_after_vowel"]
    else:
        consonant_before = before is not None and not before.phone.is_vowel
        consonant_after = after is not None and not after.phone.is_vowel
        if consonant_before and consonant_after:
            percent *= clusters["consonant_between_consonants"]
        elif consonant_before:
            percent *= clusters["consonant_after_consonant"]
        elif consonant_after:
            percent *= clusters["consonant_before_consonant"]
    duration = minimum + (inherent - minimum) * percent
    # 11: aspiration after a voiceless plosive.
    if (segment.stress in (1, 2) and (vowel or phone.symbol in _SONORANT_CONSONANTS)
            and before is not None and before.phone.symbol in ("P", "T", "K")):
        duration += rules["aspiration_ms"]
    return duration


def is_function_word(word: str, model: DurationModel | None = None) -> bool:
    return word.lower() in (model or load_model()).function_words
