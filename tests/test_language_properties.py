"""Properties: random valid scripts plan on their period; any input gives a plan or
diagnostics, never an exception."""

from fractions import Fraction

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from lipscript.errors import ScriptError
from lipscript.language import load_table, parse, parse_bytes
from lipscript.timeline import plan

TABLE = load_table()
SYMBOLS = [s for s in TABLE.symbols()]
PLOSIVES = list(TABLE.plosives())
FAST = settings(max_examples=200, deadline=None,
                suppress_health_check=[HealthCheck.too_slow])

# Durations on a 10 ms grid from 10 ms to 1 s, written as seconds or milliseconds, so every
# period is at least 1/100 s.
durations = st.integers(min_value=1, max_value=100).flatmap(
    lambda centis: st.sampled_from([f"({centis / 100:g})", f"({centis * 10}ms)"])
)


@st.composite
def pose_tokens(draw, first: bool):
    if draw(st.booleans()) and PLOSIVES:
        symbol = draw(st.sampled_from(PLOSIVES))
        modifier = draw(st.sampled_from(["", ".start", ".end", "~"] if not first
                                        else ["", ".start", ".end"]))
    else:
        symbol = draw(st.sampled_from(SYMBOLS))
        modifier = "" if first else draw(st.sampled_from(["", "~"]))
    duration = draw(st.one_of(st.just(""), durations))
    if symbol in PLOSIVES and modifier == "" and duration:
        # A written duration on a bare plosive must exceed its release (40 ms, or
        # @default, at most 300 ms here).
        duration = "(0.4)"
    case = draw(st.sampled_from([str.lower, str.upper, lambda s: s]))
    return case(symbol) + modifier + duration


@st.composite
def valid_scripts(draw):
    count = draw(st.integers(min_value=2, max_value=12))
    parts = []
    if draw(st.booleans()):
        parts.append(f"@default {draw(st.integers(1, 30)) * 10}ms\n")
    for index in range(count):
        parts.append(draw(pose_tokens(first=index == 0)))
        parts.append(draw(st.sampled_from([" ", "\n", " | ", "  # note\n", "\t"])))
    return "".join(parts)


@FAST
@given(valid_scripts())
def test_keyframes_fall_on_the_period_and_frames_add_up(text):
    timeline = plan(parse(text, "random.lips"))
    period = timeline.frame_period
    assert period is not None and period >= Fraction(1, 120)
    for keyframe in timeline.keyframes:
        assert (keyframe.time / period).denominator == 1
        if keyframe.duration is not None:
            assert keyframe.span * period == keyframe.duration
            assert keyframe.inserted == keyframe.span - 1
    assert timeline.frame_count == (sum(k.span or 0 for k in timeline.keyframes)
                                    + (0 if timeline.hold else 1))
    # The video ends at the plan's duration with a hold; without one the final pose, at
    # the plan's end, is the last frame and plays one period.
    if timeline.hold:
        assert timeline.video_duration == timeline.duration
    else:
        assert timeline.frame_times()[-1] == timeline.duration
        assert timeline.video_duration == timeline.duration + period
    times = [k.time for k in timeline.keyframes]
    assert times == sorted(times)


@FAST
@given(valid_scripts(), st.sampled_from([10, 24, 25, 29.97, 30, 60]))
def test_fixed_rates_cover_the_same_duration(text, fps):
    exact = plan(parse(text))
    fixed = plan(parse(text), fps=fps)
    assert [k.time for k in fixed.keyframes] == [k.time for k in exact.keyframes]
    times = fixed.frame_times()
    step = 1 / fixed.frame_rate
    if fixed.hold:  # the frames before the end of the hold
        assert times[0] == 0 and times[-1] < fixed.duration <= times[-1] + step
    else:  # the frames up to the final pose
        assert times[0] == 0 and times[-1] <= fixed.duration < times[-1] + step


def plan_or_diagnostics(data: bytes):
    try:
        return plan(parse_bytes(data, "fuzz.lips"))
    except ScriptError as error:
        assert error.diagnostics
        for diagnostic in error.diagnostics:
            assert diagnostic.render().startswith("fuzz.lips")
        return error


@FAST
@given(st.binary(max_size=80))
def test_random_bytes_give_a_plan_or_diagnostics(data):
    plan_or_diagnostics(data)


ALPHABET = "abpmlu_~.()|#@0123456789 \n\tsmsx$%-.startend"


@FAST
@given(valid_scripts(), st.lists(st.tuples(st.integers(0, 200), st.sampled_from(
    ["insert", "delete", "replace"]), st.sampled_from(list(ALPHABET))), max_size=6))
def test_mutated_scripts_give_a_plan_or_diagnostics(text, mutations):
    for position, action, char in mutations:
        position = position % (len(text) + 1)
        if action == "insert":
            text = text[:position] + char + text[position:]
        elif action == "delete":
            text = text[:position] + text[position + 1:]
        else:
            text = text[:position] + char + text[position + 1:]
    plan_or_diagnostics(text.encode("utf-8"))


@FAST
@given(st.text(alphabet=st.characters(codec="utf-8"), max_size=60))
def test_random_text_gives_a_plan_or_diagnostics(text):
    plan_or_diagnostics(text.encode("utf-8"))
