"""The planner: a checked script -> keyframes with exact rational times, and its frames.

Timing semantics (thesis §5.2, made exact; docs/language.md "Timing"):

- Keyframes are the script's pose tokens in order; a bare plosive (``p``) expands into its
  ``start`` and ``end`` states.
- A token's duration is the stage from its keyframe to the next. Tokens without one take
  ``@default`` if given, else their phoneme's default (a plosive's states, written or from
  a bare plosive: the table's closure and release stages). A duration written on a bare
  plosive covers both stages: the release keeps its default and the closure is the rest.
- A duration written on the last token is a hold on the final pose; without one the final
  pose is simply the last frame.
- Frame k is the pose at t_k = k / rate and is shown for one frame period, from t_k to
  t_(k+1); a video of n frames lasts n / rate (:attr:`Timeline.video_duration`). So that a
  video ends at the plan's duration D (the last keyframe's time plus the hold), the frames
  are the instants t_k < D when the script ends in a hold (the instant D itself would only
  repeat the held pose), and the instants t_k <= D when it does not (the final pose, at D,
  is the last frame and plays for one period after D).
- The frame period is the exact greatest common divisor of the stage durations (the hold
  included); span = duration / period, inserted = span - 1, frames = sum of spans, plus 1
  without a hold (the final pose's frame). A period shorter than 1/120 s is an error that
  suggests ``@fps``.
- With a fixed rate (``@fps`` or ``fps=``) frames are instead at k / fps by the same rule;
  a stage's span then counts the frames with t_i <= t < t_(i+1) and inserted the frames
  with t_i < t < t_(i+1); ``frame_period`` is None. Keyframes that no frame shows are
  listed by :meth:`Timeline.unshown_keyframes`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

from .diagnostics import Diagnostic, Source, sorted_diagnostics
from .errors import ScriptError
from .language.ast import PoseToken, Script, WordBoundary
from .language.durations import decimal_text
from .language.phonemes import STRESS_DIGIT, PhonemeTable, load_table
from .options import MAX_FPS, check_fps

#: The fastest frame rate a GCD period may imply; faster needs a fixed ``@fps``.
MAX_GCD_FPS = 120
#: The fastest fixed frame rate accepted (:data:`lipscript.options.MAX_FPS`).
MAX_FIXED_FPS = MAX_FPS
#: The longest script planned, s (a day: audiobook chapters and lectures are hours long),
#: and the most output frames (a day at 30 fps). Every stage after the plan holds a few
#: numbers per keyframe and evaluates frames in chunks, so time grows linearly with these
#: and memory not at all (docs/language.md, "Limits"); the limits keep a typing slip
#: (``a(99999)``) or an absurd ``@default`` from running for hours.
MAX_DURATION = Fraction(24 * 3600)
MAX_FRAMES = 24 * 3600 * 30


@dataclass(frozen=True)
class Keyframe:
    """One keyframe of the timeline.

    ``token`` the source token's text; ``phoneme`` the table symbol (``_`` for rest);
    ``viseme`` its class (``sil`` for rest); ``state`` None, ``"start"``, ``"end"`` or
    ``"transition"``; ``time`` seconds from the start; ``duration`` the stage to the next
    keyframe (for the last keyframe: the hold, or None without one); ``span`` and
    ``inserted`` that stage's frame counts (None where ``duration`` is None); ``line`` and
    ``column`` the token's position; ``word`` the word its phone belongs to, as written (a
    quoted word, an import, an alignment), None for a phoneme written by hand or a pause;
    ``word_index`` the 0-based word number (``|`` and the ends of quoted words separate
    words); ``stress`` a vowel's lexical stress as its token writes it (ARPAbet's digit:
    0 none, 1 primary, 2 secondary; quoted words carry the dictionary's), None for a vowel
    written without a digit, for consonants and for the rest pose.
    """

    token: str
    phoneme: str
    viseme: str
    state: str | None
    time: Fraction
    duration: Fraction | None
    span: int | None
    inserted: int | None
    line: int
    column: int
    word: str | None
    word_index: int
    stress: int | None = None


def stress_of(token: PoseToken) -> int | None:
    """The stress digit (0, 1, 2) written after a vowel's symbol, else None."""
    if not token.phoneme.vowel:
        return None
    if token.symbol.startswith("/"):   # IPA: its stress mark, /ˈy/ 1, /ˌy/ 2
        mark = token.symbol[1:2]
        return 1 if mark == "ˈ" else 2 if mark == "ˌ" else None
    match = STRESS_DIGIT.match(token.symbol)
    return int(match.group(2)) if match else None


@dataclass(frozen=True)
class Timeline:
    """A planned script: keyframes and the output frame grid.

    ``frame_period`` the exact GCD period in seconds (None when sampled at a fixed rate);
    ``frame_rate`` frames per second, exactly; ``fps`` the same as a float; ``frame_count``
    the number of output frames; ``duration`` the time of the last keyframe plus the hold;
    ``hold`` the final hold (0 without one); ``interpolation`` the script's ``@interp``
    (None without one: the motion model's default applies); ``blink`` its ``@blink``
    (``on``, ``off`` or None: blinks on); ``head``, ``gaze``, ``brows`` its ``@head``,
    ``@gaze``, ``@brows`` (None: the defaults of :mod:`lipscript.options`); ``sound`` the
    recording whose pitch the head follows (the settings' ``@audio``; None: none). See the
    module docstring for which instants are frames and how long a video of them plays
    (:attr:`video_duration`).
    """

    keyframes: tuple[Keyframe, ...]
    frame_period: Fraction | None
    frame_rate: Fraction
    fps: float
    frame_count: int
    duration: Fraction
    hold: Fraction
    interpolation: str | None = None
    blink: str | None = None
    head: str | None = None
    gaze: str | None = None
    brows: str | None = None
    sound: Path | None = None

    def frame_times(self) -> list[Fraction]:
        """The exact time (s) of every output frame, in order."""
        return [Fraction(k) / self.frame_rate for k in range(self.frame_count)]

    @property
    def video_duration(self) -> Fraction:
        """How long the frames play, s: ``frame_count / frame_rate``. Equal to
        :attr:`duration` for a script that ends in a hold whose end lies on the frame grid
        (always with the GCD period); one frame period more without a hold (the final
        pose's frame); less than a period more at a fixed rate whose grid misses the end."""
        return Fraction(self.frame_count) / self.frame_rate

    def unshown_keyframes(self) -> tuple[Keyframe, ...]:
        """The keyframes that no frame shows, in order: those whose time is not a frame
        time and whose stage has no frame strictly inside it (the stage of keyframe i runs
        from its time to the next keyframe's; the last keyframe's to the end of the hold,
        or is its instant alone without one). Always empty with the GCD period; at a fixed
        rate, the poses that fall between frames."""
        rate = self.frame_rate
        last = self.frame_count - 1
        unshown = []
        for index, keyframe in enumerate(self.keyframes):
            if index + 1 < len(self.keyframes):
                end = self.keyframes[index + 1].time
            else:
                end = self.duration
            start = keyframe.time * rate
            if start.denominator == 1 and start <= last:
                continue  # a frame at the keyframe's own time
            inside = math.floor(start) + 1  # the first frame after the keyframe's time
            if inside < end * rate and inside <= last:
                continue
            unshown.append(keyframe)
        return tuple(unshown)

    def to_json(self) -> dict:
        """The plan as ``lipc plan --json`` prints it (docs/language.md): times and
        durations as float seconds, ``frame_period`` as ``"p/q"`` or null."""
        period = self.frame_period
        return {
            "frame_period": None if period is None else f"{period.numerator}/{period.denominator}",
            "fps": self.fps,
            "frame_count": self.frame_count,
            "duration": float(self.duration),
            "video_duration": float(self.video_duration),
            "keyframes": [
                {
                    "token": k.token,
                    "phoneme": k.phoneme,
                    "viseme": k.viseme,
                    "state": k.state,
                    "time": float(k.time),
                    "duration": None if k.duration is None else float(k.duration),
                    "span": k.span,
                    "inserted": k.inserted,
                    "line": k.line,
                    "column": k.column,
                    "word": k.word,
                    "word_index": k.word_index,
                    "stress": k.stress,
                }
                for k in self.keyframes
            ],
        }


@dataclass(frozen=True)
class _Stage:
    """A keyframe before timing: its pose, its stage duration and the token it came from."""

    token: PoseToken
    state: str | None
    duration: Fraction | None
    word_index: int


def fraction_gcd(a: Fraction, b: Fraction) -> Fraction:
    """The greatest common divisor of two positive rationals: the largest g with a/g and
    b/g both whole."""
    return Fraction(math.gcd(a.numerator * b.denominator, b.numerator * a.denominator),
                    a.denominator * b.denominator)


def plan(script: Script, fps=None, table: PhonemeTable | None = None) -> Timeline:
    """Plan ``script``'s timeline. ``fps`` (a number; overrides ``@fps``) samples it at a
    fixed rate instead of the GCD period.

    Raises :class:`ScriptError` for timing problems in the script (a single pose with
    nothing to show, a bare plosive too short to split, a period faster than 120 fps) and
    :class:`LipscriptError` for an invalid ``fps``.
    """
    table = table if table is not None else load_table()
    source = Source(script.source, script.filename)
    rate = _fixed_rate(fps) if fps is not None else script.directives.fps
    stages, diagnostics = _stages(script, table, source)
    if not diagnostics and len(stages) == 1 and stages[0].duration is None:
        token = stages[0].token
        diagnostics.append(source.error(
            token.span, f"a single pose needs a duration: '{token.text}' has nothing to show",
            (f"write '{token.symbol}({decimal_text(token.phoneme.duration)})' to hold it for "
             f"{decimal_text(token.phoneme.duration)} s, or add more poses",),
        ))
    if diagnostics:
        raise ScriptError(diagnostics)

    durations = [s.duration for s in stages if s.duration is not None]
    times = [Fraction(0)]
    for stage in stages[:-1]:
        times.append(times[-1] + stage.duration)
    hold = stages[-1].duration or Fraction(0)
    total = times[-1] + hold
    ends = [t + (s.duration or 0) for t, s in zip(times, stages)]
    if total > MAX_DURATION:
        raise ScriptError([_too_long(stages, ends, total, rate, source)])

    if rate is None:
        period = durations[0]
        for duration in durations[1:]:
            period = fraction_gcd(period, duration)
        if period < Fraction(1, MAX_GCD_FPS):
            raise ScriptError([_period_too_fast(stages, period, source)])
        frame_rate = 1 / period
        spans = [None if s.duration is None else int(s.duration / period) for s in stages]
        inserted = [None if n is None else n - 1 for n in spans]
        frame_count = sum(n for n in spans if n is not None) + (0 if hold else 1)
    else:
        period = None
        frame_rate = rate
        spans, inserted = [], []
        for start, end, stage in zip(times, ends, stages):
            if stage.duration is None:
                spans.append(None)
                inserted.append(None)
                continue
            count = math.ceil(end * rate) - math.ceil(start * rate)
            spans.append(count)
            inserted.append(count - ((start * rate).denominator == 1))
        # The instants k / rate before the end of the hold, or up to the final pose.
        frame_count = math.ceil(total * rate) if hold else math.floor(total * rate) + 1
    if frame_count > MAX_FRAMES:
        raise ScriptError([_too_long(stages, ends, total, frame_rate, source, frame_count)])

    keyframes = tuple(
        Keyframe(
            token=stage.token.text,
            phoneme=stage.token.phoneme.symbol,
            viseme=stage.token.phoneme.viseme,
            state=stage.state,
            time=time,
            duration=stage.duration,
            span=span,
            inserted=extra,
            line=stage.token.span.line,
            column=stage.token.span.column,
            word=stage.token.word,
            word_index=stage.word_index,
            stress=stress_of(stage.token),
        )
        for stage, time, span, extra in zip(stages, times, spans, inserted)
    )
    return Timeline(keyframes, period, frame_rate, float(frame_rate), frame_count, total, hold,
                    script.directives.interp, getattr(script.directives, "blink", None),
                    *(getattr(script.directives, name, None) for name in ("head", "gaze", "brows")))


def with_stage_errors(error: ScriptError, table: PhonemeTable | None = None) -> ScriptError:
    """``error`` from the loader with the planner's stage errors (a bare plosive too short to
    split) of the tokens that did check added, in source order, so that every mistake in a
    script is reported in one run. Returns ``error`` itself when there is nothing to add."""
    script = getattr(error, "script", None)
    if script is None or not script.poses:
        return error
    table = table if table is not None else load_table()
    _, extra = _stages(script, table, Source(script.source, script.filename))
    if not extra:
        return error
    return ScriptError(sorted_diagnostics([*error.diagnostics, *extra]), script,
                       error.warnings)


def _fixed_rate(fps) -> Fraction:
    return check_fps(fps)


# -- the plosive stage rules -------------------------------------------------------------


def plosive_stages(token: PoseToken, default: Fraction | None, table: PhonemeTable
                   ) -> tuple[Fraction, Fraction]:
    """A bare plosive's (closure, release) stage durations, s. Without a written duration
    both take ``@default`` if given, else the table's stages; a written duration covers
    both stages: the release keeps its default and the closure is the rest (which may come
    out non-positive: see :func:`plosive_split_error`)."""
    release = default if default is not None else table.plosive_end
    if token.duration is None:
        return (default if default is not None else table.plosive_start), release
    return token.duration - release, release


def plosive_split_error(token: PoseToken, default: Fraction | None, table: PhonemeTable,
                        source: Source) -> Diagnostic | None:
    """The diagnostic for a bare plosive whose written duration leaves no closure."""
    closure, release = plosive_stages(token, default, table)
    if closure > 0:
        return None
    return source.error(
        token.span, f"'{token.text}' is too short to split into a closure and a release",
        (f"a bare plosive's duration covers its closure and its {decimal_text(release)} s "
         f"release, so it must be longer than {decimal_text(release)} s; or time the states "
         f"yourself: {token.symbol}.start(...) {token.symbol}.end(...)",),
    )


def _stages(script: Script, table: PhonemeTable, source: Source):
    """Expand the tokens into keyframes with their stage durations (None: the last
    keyframe without a hold)."""
    default = script.directives.default
    poses = script.poses
    stages: list[_Stage] = []
    diagnostics = []
    word = 0
    seen_pose_in_word = False
    for token in script.tokens:
        if isinstance(token, WordBoundary):
            if seen_pose_in_word:
                word += 1
                seen_pose_in_word = False
            continue
        seen_pose_in_word = True
        is_last = token is poses[-1]
        if token.is_bare_plosive:
            problem = plosive_split_error(token, default, table, source)
            if problem is not None:
                diagnostics.append(problem)
                continue
            closure, release = plosive_stages(token, default, table)
            if is_last and token.duration is None:
                release = None
            stages.append(_Stage(token, "start", closure, word))
            stages.append(_Stage(token, "end", release, word))
            continue
        if token.duration is not None:
            duration = token.duration
        elif is_last:
            duration = None
        else:
            duration = default if default is not None else _default_duration(token, table)
        state = "transition" if token.transition else token.state
        stages.append(_Stage(token, state, duration, word))
    return stages, diagnostics


def _default_duration(token: PoseToken, table: PhonemeTable) -> Fraction:
    """A token's duration when none is written and there is no ``@default``: a plosive
    state lasts its stage's default (closure or release), anything else its phoneme's
    (a phone that shows a state of its own, /β/, too)."""
    if token.phoneme.pose_state is not None and token.state == token.phoneme.pose_state:
        return token.phoneme.duration
    if token.state == "start":
        return table.plosive_start
    if token.state == "end":
        return table.plosive_end
    return token.phoneme.duration


def _period_too_fast(stages, period: Fraction, source: Source):
    """The diagnostic for a GCD period above 120 fps: at the stage that first pushes the
    common period below 1/120 s, naming its duration and one it clashes with."""
    slowest = Fraction(1, MAX_GCD_FPS)
    timed = [s for s in stages if s.duration is not None]
    running = timed[0].duration
    culprit = timed[0]
    for stage in timed[1:]:
        running = fraction_gcd(running, stage.duration)
        if running < slowest:
            culprit = stage
            break
    earlier = timed[: timed.index(culprit)]
    partner = next((s for s in earlier if fraction_gcd(s.duration, culprit.duration) < slowest),
                   None)

    def described(stage: _Stage) -> str:
        where = f"line {stage.token.span.line}, column {stage.token.span.column}"
        what = stage.token.text if stage.state not in ("start", "end") or \
            not stage.token.is_bare_plosive else f"{stage.token.text} ({stage.state} stage)"
        return f"'{what}' ({where}) lasts {decimal_text(stage.duration)} s"

    if partner is not None:
        clash = (f"{described(partner)} and {described(culprit)}: their common step is "
                 f"{decimal_text(fraction_gcd(partner.duration, culprit.duration))} s")
    elif earlier:
        common = earlier[0].duration
        for stage in earlier[1:]:
            common = fraction_gcd(common, stage.duration)
        clash = (f"{described(culprit)}, and the durations before it have a common step of "
                 f"{decimal_text(common)} s")
    else:
        clash = described(culprit)
    rate = 1 / period
    rate_text = decimal_text(rate) if rate.denominator == 1 else f"{float(rate):.1f}"
    return source.error(
        culprit.token.span,
        f"the frame period would be {decimal_text(period)} s ({rate_text} fps), faster than "
        f"{MAX_GCD_FPS} fps",
        (clash,
         "round the durations to a common step (e.g. 10 ms), or sample at a fixed rate "
         "with '@fps 30' at the top of the script (or lipc --fps 30)"),
    )


def _hours_text(seconds: Fraction) -> str:
    """A length of time for a message: ``27.8 h``, ``45 min``, ``12.5 s`` (exact arithmetic:
    a script's duration may be too large for a float)."""
    from decimal import Decimal

    value = Decimal(seconds.numerator) / Decimal(seconds.denominator)
    for unit, size in (("h", 3600), ("min", 60), ("s", 1)):
        if value >= size or unit == "s":
            amount = value / size
            if amount >= 10**9:
                return f"{amount:.3g} {unit}"
            return f"{amount:,.1f}".removesuffix(".0") + f" {unit}"
    raise AssertionError("unreachable")


def _count_text(count: int) -> str:
    return f"{count:,}" if count < 10**12 else f"{count:.3g}"


def _too_long(stages, ends, total: Fraction, rate: Fraction | None, source: Source,
              frame_count: int | None = None) -> Diagnostic:
    """The diagnostic for a script longer than :data:`MAX_DURATION` or with more frames
    than :data:`MAX_FRAMES`: at the token whose stage crosses the limit, naming the
    script's length, its frames, the limits and the fix."""
    # The first stage whose end passes the limit (in time, or in frames at the rate).
    limit_time = MAX_DURATION if rate is None else min(MAX_DURATION, Fraction(MAX_FRAMES) / rate)
    at = next((i for i, end in enumerate(ends) if end > limit_time), len(stages) - 1)
    culprit = stages[at]
    if frame_count is None and rate is not None:  # the frames rule of :func:`plan`
        hold = stages[-1].duration
        frame_count = math.ceil(total * rate) if hold else math.floor(total * rate) + 1
    day = _hours_text(MAX_DURATION)
    frames = ""
    if frame_count is not None and rate is not None:
        rate_text = decimal_text(rate) if rate.denominator == 1 else f"{float(rate):.3f}"
        frames = f" ({_count_text(frame_count)} frames at {rate_text} fps)"
    message = (f"the script lasts {_hours_text(total)}{frames}; the limit is {day} and "
               f"{MAX_FRAMES:,} frames")
    text = culprit.token.text if len(culprit.token.text) <= 24 else culprit.token.text[:20] + "..."
    hints = [f"'{text}' ends at {_hours_text(ends[at])}: "
             f"shorten it, or split the script into parts of under {day}"]
    if total <= MAX_DURATION:
        hints.append(f"or sample it at a lower rate: at most "
                     f"{float(Fraction(MAX_FRAMES) / total):.3g} fps keeps it under "
                     f"{MAX_FRAMES:,} frames (@fps or lipc --fps)")
    return source.error(culprit.token.span, message, hints)
