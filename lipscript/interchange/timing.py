"""The one data model every importer produces, and the readable ``.lips`` text made from it.

An importer reads its format into a :class:`Timing` — timed segments (each a lipscript
token: a phoneme, a plosive state or the rest ``_``), the words they belong to, the
source's frame rate and audio file — checking the source as it goes. :func:`lips_text`
writes the script: a header saying where it came from, ``@fps`` (the source's, else
:data:`DEFAULT_FPS`: exact times would make the common-divisor frame period absurdly fine),
the audio, then one line per word with the word as a comment and ``|`` after it. The
script is then parsed like any other, so diagnostics, planning and goldens all apply.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, fields
from fractions import Fraction
from math import floor

from ..diagnostics import Span
from ..language import Directives, PhonemeTable, load_table
from ..language.ast import Script

#: The frame rate of an import whose source names none (the common video rate).
DEFAULT_FPS = Fraction(30)
#: Times that are not whole decimals (frame numbers at 24 fps) are rounded down to this
#: step, so every frame still falls in the stage it belongs to.
TIME_STEP = Fraction(1, 1_000_000)
#: Tokens per line when the source has no words to break lines at.
TOKENS_PER_LINE = 12
#: The latest time an import may hold (s): a million seconds, 11.6 days of speech. A time
#: past it is an error at its position (a mistyped or corrupt value, not speech to render).
MAX_SECONDS = 1_000_000


@dataclass(frozen=True)
class Segment:
    """One timed pose of the source.

    start : s, exact.
    end : s, exact; None when it lasts until the next segment (event streams).
    token : the lipscript token without a duration (``AH0``, ``p.start``, ``_``); None
        while its label is unknown (it still takes part in the order checks).
    label : the source's label as written (for messages).
    span : where the source gives it (for errors found later), or None.
    word : index into :attr:`Timing.words`, or None (a pause, or no words known).
    """

    start: Fraction
    end: Fraction | None
    token: str | None
    label: str = ""
    span: Span | None = None
    word: int | None = None


@dataclass(frozen=True)
class Word:
    """A word of the source with its time range (s), when the source gives one."""

    text: str
    start: Fraction | None = None
    end: Fraction | None = None


@dataclass(frozen=True)
class Timing:
    """What an importer read: segments in time order, words, and the source's facts.

    filename : the source file; format : its format's name (``Praat TextGrid``).
    fps : the source's frame rate, or None; audio : the audio file it names, or None.
    details : lines for the script's header (the tier used, a voice skipped...).
    warnings : :class:`~lipscript.diagnostics.Diagnostic` warnings of the source (a sound
        file outside its folder, not used).
    """

    filename: str
    format: str
    segments: tuple
    words: tuple = ()
    fps: Fraction | None = None
    audio: str | None = None
    details: tuple = ()
    warnings: tuple = ()


def check_order(problems, segments, what: str = "interval") -> None:
    """Record an error for every segment that starts before the previous one, overlaps
    it, is empty (end not after start), lasts less than :data:`TIME_STEP` once its times
    are on that grid (or starts so soon after the previous event) or ends past
    :data:`MAX_SECONDS`."""
    previous = None
    for segment in segments:
        if max(segment.start, segment.end or 0) > MAX_SECONDS:
            problems.error(segment.span, f"this {what} lasts past {MAX_SECONDS:,} s, the "
                           "latest time an import holds (11.6 days)")
            continue
        if segment.end is not None and segment.end <= segment.start:
            problems.error(segment.span, f"empty or reversed {what}: it ends at "
                           f"{seconds_text(segment.end)} s, not after its start "
                           f"{seconds_text(segment.start)} s")
        elif segment.end is not None and on_grid(segment.end) == on_grid(segment.start):
            # The script keeps times to the microsecond: this one would last 0 s there, an
            # error at a line of the script that the source does not have.
            problems.error(segment.span, f"this {what} lasts less than a microsecond, the "
                           "finest time step an import keeps")
        if previous is not None and previous.end is None and previous.start < segment.start \
                and on_grid(segment.start) == on_grid(previous.start):
            problems.error(segment.span, f"this {what} starts less than a microsecond after "
                           "the previous one, the finest time step an import keeps")
        elif previous is not None:
            if segment.start < previous.start or (
                    previous.end is None and segment.start == previous.start):
                problems.error(segment.span, f"{what}s are not in time order: this one "
                               f"starts at {seconds_text(segment.start)} s, the previous one at "
                               f"{seconds_text(previous.start)} s",
                               "sort them by start time")
            elif previous.end is not None and segment.start < previous.end:
                problems.error(segment.span, f"overlapping {what}s: this one starts at "
                               f"{seconds_text(segment.start)} s, before the previous one ends "
                               f"({seconds_text(previous.end)} s)")
        previous = segment


def check_lasting(problems, segments, what: str, hint: str) -> None:
    """Record an error when ``segments`` (known ones, in order) give no length of time: a
    single event that holds "until the next" has nothing to hold until, and the script
    made of it would be refused by ``lipc check`` at a line the source lacks."""
    if len(segments) == 1 and segments[0].end is None:
        problems.error(segments[0].span, f"the file has one {what} and no end time: "
                       "nothing says how long it lasts", hint)


def checked_events(problems, segments, what: str, empty: str, lasting_hint: str,
                   empty_hints=(), lasting_what: str | None = None) -> list:
    """The checks every importer of events (a start each, held until the next) makes, in
    order: :func:`check_order` (``what`` names a segment); then, of the :func:`known`
    segments, none at all is the error ``the file has no <empty>`` (with ``empty_hints``)
    and one that gives no length of time is :func:`check_lasting`'s (naming it
    ``lasting_what``, default ``what``). Raises the problems found (``problems``: a
    :class:`~lipscript.interchange.located.Problems`); returns the known segments."""
    check_order(problems, segments, what)
    segments = known(segments)
    if not segments and not problems.diagnostics:
        problems.error(None, f"the file has no {empty}", *empty_hints)
    if not problems.diagnostics:
        check_lasting(problems, segments, lasting_what or what, lasting_hint)
    problems.raise_if_any()
    return segments


def known(segments) -> list:
    """The segments whose label mapped to a token (the others have had their error)."""
    return [s for s in segments if s.token is not None]


def seconds_text(value: Fraction) -> str:
    """A time in seconds as the shortest exact decimal (``0.061``, ``2``); a time that is
    no whole decimal (1/24) is rounded down to :data:`TIME_STEP` first."""
    value = on_grid(value)
    sign = "-" if value < 0 else ""
    value = abs(value)
    whole, rest = divmod(value, 1)
    digits = ""
    while rest:
        rest *= 10
        digit, rest = divmod(rest, 1)
        digits += str(int(digit))
    return f"{sign}{int(whole)}" + (f".{digits}" if digits else "")


def on_grid(value: Fraction) -> Fraction:
    """``value`` itself when it is a whole decimal of at most 6 places, else rounded down to
    :data:`TIME_STEP`."""
    value = Fraction(value)
    scaled = value / TIME_STEP
    if scaled.denominator == 1:
        return value
    return floor(scaled) * TIME_STEP


def supports_directive(name: str) -> bool:
    """Whether the language has the directive ``@name`` (``@audio`` is being added)."""
    return name in {f.name for f in fields(Directives)}


def lips_text(timing: Timing, fps=None, table: PhonemeTable | None = None,
              output_name: str | None = None, audio_found: bool = True,
              labels: bool = False, audio_note: str | None = None) -> str:
    """The readable ``.lips`` script of ``timing``; ``fps`` overrides the source's rate. The
    source's audio is an ``@audio`` line where the language has the directive and the file
    exists (``audio_found``), else a comment (a path from another machine, say);
    ``audio_note``: why it is only a comment (it is then never an ``@audio`` line).
    ``labels``: each word's poses follow its word label (``"hello": HH AH0 L OW1 |``, so
    the plan names every keyframe's word) instead of a comment naming it."""
    table = table if table is not None else load_table()
    rate = Fraction(fps) if fps is not None else (timing.fps or DEFAULT_FPS)
    why = ("given on the command line" if fps is not None
           else "the source's" if timing.fps is not None
           else "the source names none, so the usual video rate")
    header = [f"# {_comment_safe(output_name or 'Imported')}: {timing.format} from "
              f"{_comment_safe(timing.filename)}, by lipc import."]
    header += [f"# {_comment_safe(line)}" for line in timing.details]
    exact = all(on_grid(t) == t for s in timing.segments for t in (s.start, s.end)
                if t is not None)
    times = ("Times are the source's, exact" if exact else
             "Times are the source's, rounded down to the microsecond where not decimal")
    header.append(f"# {times}; @fps {rate_text(rate)} ({why}) samples them.")
    lines = header + [f"@fps {rate_text(rate)}"]
    if timing.audio:
        if supports_directive("audio") and audio_found and audio_note is None:
            lines.append(f"@audio {timing.audio}")
        else:
            note = audio_note or ("" if audio_found else "not found")
            lines.append(f"# audio: {_comment_safe(timing.audio)}"
                         + (f" (named by the source; {note})" if note else ""))
    lines.append("")
    lines.extend(_body(timing, table, labels))
    return "\n".join(lines) + "\n"


_CONTROL = re.compile("[\x00-\x08\x0a-\x1f\x7f\x85\u2028\u2029]")


def _comment_safe(text: str) -> str:
    """``text`` on one comment line, control characters escaped (``\\n``, ``\\x00``): a
    line break in a sound file's or a word's name would end the comment and make the rest
    script text."""
    return _CONTROL.sub(lambda m: repr(m.group())[1:-1], text)


def rate_text(rate: Fraction) -> str:
    rate = Fraction(rate)
    if rate.denominator == 1:
        return str(rate.numerator)
    return seconds_text(rate)


def _timed(segments) -> list:
    """(start, duration or None, segment) for each pose, with ``_`` filling the gaps
    before the first segment and between a segment's end and the next start."""
    timed = []
    clock = Fraction(0)
    for index, segment in enumerate(segments):
        start = on_grid(segment.start)
        if start > clock:
            timed.append((clock, start - clock, None))
        following = segments[index + 1] if index + 1 < len(segments) else None
        end = segment.end
        if following is not None:
            next_start = on_grid(following.start)
            end = next_start if end is None else min(on_grid(end), next_start)
        elif end is not None:
            end = on_grid(end)
        timed.append((start, None if end is None else end - start, segment))
        clock = end if end is not None else start
    return _rests_joined(timed)


def _rests_joined(timed) -> list:
    """Adjacent rest poses (a gap and a silence of the source) joined into one; a rest
    that ends the source after another (Rhubarb's and Moho's end line) makes it a hold."""
    joined = []
    for start, duration, segment in timed:
        rest = segment is None or (segment.token == "_" and segment.word is None)
        if joined and rest and joined[-1][3] and joined[-1][1] is not None:
            previous = joined.pop()
            # A final rest pose after a rest only marks the end: the first one holds to it.
            duration = previous[1] + (duration or 0)
            start, segment = previous[0], previous[2] if segment is None else segment
        joined.append((start, duration, segment, rest))
    return [(start, duration, segment) for start, duration, segment, _ in joined]


def _body(timing: Timing, table: PhonemeTable, labels: bool = False) -> list:
    lines, current, current_word = [], [], None

    def flush(word_index):
        if not current:
            return
        if word_index is not None and labels:
            word = timing.words[word_index].text.replace('"', "'")
            lines.append(f'"{word}": ' + " ".join(current) + " |")
        elif word_index is not None:
            lines.append(f"# {_comment_safe(timing.words[word_index].text)}")
            lines.append(" ".join(current) + " |")
        else:
            for start in range(0, len(current), TOKENS_PER_LINE):
                lines.append(" ".join(current[start:start + TOKENS_PER_LINE]))
        current.clear()

    timed = _timed(timing.segments)
    for position, (start, duration, segment) in enumerate(timed):
        word = None if segment is None else segment.word
        if word != current_word:
            flush(current_word)
            current_word = word
        last = position == len(timed) - 1
        token = "_" if segment is None else segment.token
        current.extend(_written(token, duration, last, table))
    flush(current_word)
    return lines


def _written(token: str, duration, last: bool, table: PhonemeTable) -> list:
    """The token(s) that show ``token`` for ``duration`` s (None: until the next one, or
    the final pose). A bare plosive splits into its closure and release as the planner
    does (the release keeps its default) when it is longer than the release and not
    last; otherwise its two states are written out, so no stage rule can reject it and
    the last pose's hold is exactly the source's."""
    if duration is None:
        return [token]
    symbol, _, state = token.partition(".")
    phoneme = table.get(symbol)
    if phoneme is not None and phoneme.plosive and not state:
        release = table.plosive_end
        if duration > release and not last:
            return [f"{token}({seconds_text(duration)})"]
        closure, release = ((duration - release, release) if duration > release
                            else (duration / 2, duration / 2))
        return [f"{token}.start({seconds_text(closure)})", f"{token}.end({seconds_text(release)})"]
    return [f"{token}({seconds_text(duration)})"]


def imported_script(timing: Timing, fps=None, output_name: str | None = None,
                    audio_found: bool = True, audio_note: str | None = None) -> tuple:
    """(text, Script): the script of ``timing`` and its parse. The Script is named by the
    source file, so that paths in it resolve beside the source."""
    from ..language import parse

    text = lips_text(timing, fps=fps, output_name=output_name, audio_found=audio_found,
                     audio_note=audio_note)
    script: Script = parse(text, filename=timing.filename)
    return text, script
