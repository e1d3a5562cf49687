"""The planner: thesis §5.2 timing made exact, plosive expansion, holds, fixed rates."""

import json
from fractions import Fraction as F
from pathlib import Path

import pytest

from lipscript.errors import LipscriptError, ScriptError
from lipscript.language import load_script, parse
from lipscript.timeline import fraction_gcd, plan

SAMPLES = Path(__file__).resolve().parent.parent / "samples"


def planned(text, **options):
    return plan(parse(text, "t.lips"), **options)


def test_thesis_timing_example():
    # Stages of 1.0, 0.3, 0.5 s: hold time 0.1 s, spans 10 3 5, inserted 9 2 4 (§5.2).
    timeline = planned("l(1.0) i(0.3) p.start(0.5) p.end")
    assert timeline.frame_period == F(1, 10)
    assert [k.span for k in timeline.keyframes] == [10, 3, 5, None]
    assert [k.inserted for k in timeline.keyframes] == [9, 2, 4, None]
    assert timeline.frame_count == 19
    assert timeline.duration == F(18, 10)
    assert timeline.hold == 0
    assert [k.time for k in timeline.keyframes] == [0, 1, F(13, 10), F(18, 10)]
    assert timeline.frame_times() == [F(k, 10) for k in range(19)]


def test_plan_json_is_the_documented_shape():
    document = planned("l(1.0) i(0.3) p.start(0.5) p.end").to_json()
    assert list(document) == ["frame_period", "fps", "frame_count", "duration", "video_duration",
                              "keyframes"]
    assert document["frame_period"] == "1/10"
    assert document["fps"] == 10.0 and document["frame_count"] == 19
    assert document["duration"] == 1.8
    assert document["video_duration"] == 1.9  # no hold: the final pose's frame plays 0.1 s
    assert document["keyframes"][0] == {
        "token": "l(1.0)", "phoneme": "l", "viseme": "ll", "state": None, "time": 0.0,
        "duration": 1.0, "span": 10, "inserted": 9, "line": 1, "column": 1,
        "word": None, "word_index": 0, "stress": None,
    }
    assert document["keyframes"][3] == {
        "token": "p.end", "phoneme": "p", "viseme": "PP", "state": "end", "time": 1.8,
        "duration": None, "span": None, "inserted": None, "line": 1, "column": 28,
        "word": None, "word_index": 0, "stress": None,
    }
    json.dumps(document)


@pytest.mark.parametrize(
    "sample, keyframes, frames",
    [
        ("lip", [("l", None), ("i", None), ("p", "start"), ("p", "end")], 4),
        ("loop", [("l", None), ("u", "transition"), ("u", None), ("p", "start"),
                  ("p", "end")], 8),
        ("lull", [("l", None), ("a", None), ("l", None)], 3),  # 0.3 s with a hold: 3 frames
    ],
)
def test_the_thesis_words_plan_on_a_tenth_of_a_second(sample, keyframes, frames):
    timeline = plan(load_script(SAMPLES / f"{sample}.lips"))
    assert [(k.phoneme, k.state) for k in timeline.keyframes] == keyframes
    assert timeline.frame_period == F(1, 10)
    assert timeline.frame_count == frames
    assert all(k.time % F(1, 10) == 0 for k in timeline.keyframes)


def test_loop_sample_contains_the_mission_line():
    lines = (SAMPLES / "loop.lips").read_text().splitlines()
    assert "l(0.3) u~(0.2) u p.start p.end" in lines
    timeline = plan(load_script(SAMPLES / "loop.lips"))
    assert [k.span for k in timeline.keyframes] == [3, 2, 1, 1, None]
    assert timeline.duration == F(7, 10)


def test_every_sample_plans_and_the_sentence_is_a_few_seconds():
    samples = sorted(SAMPLES.glob("*.lips"))
    assert len(samples) >= 4
    for sample in samples:
        timeline = plan(load_script(sample))
        # Every frame lies in one keyframe's stage, plus the final pose's frame without a hold.
        assert timeline.frame_count == (sum(k.span or 0 for k in timeline.keyframes)
                                        + (0 if timeline.hold else 1))
    sentence = plan(load_script(SAMPLES / "hello.lips"))
    assert 3 <= sentence.duration <= 10
    assert max(k.word_index for k in sentence.keyframes) == 8


def test_defaults_come_from_the_table_on_a_10ms_grid():
    timeline = planned("l u p")
    # l 80 ms, u (= UW) 210 ms, p: closure 50 ms then release (last: no hold).
    assert [k.duration for k in timeline.keyframes] == [F(8, 100), F(21, 100), F(5, 100), None]
    assert timeline.frame_period == F(1, 100)
    assert timeline.frame_count == 8 + 21 + 5 + 1


def test_bare_plosive_expands_into_closure_and_release():
    timeline = planned("a p a")
    assert [(k.token, k.state, k.duration) for k in timeline.keyframes] == [
        ("a", None, F(24, 100)), ("p", "start", F(5, 100)), ("p", "end", F(4, 100)),
        ("a", None, None),
    ]


def test_written_plosive_states_default_to_the_stage_durations():
    timeline = planned("a p.start p.end a")
    assert [k.duration for k in timeline.keyframes[1:3]] == [F(5, 100), F(4, 100)]


def test_written_duration_on_a_bare_plosive_is_closure_plus_release():
    timeline = planned("a p(0.2) a")
    assert [k.duration for k in timeline.keyframes[1:3]] == [F(16, 100), F(4, 100)]
    assert timeline.keyframes[2].time - timeline.keyframes[1].time == F(16, 100)


def test_default_directive_replaces_every_unwritten_duration():
    timeline = planned("@default 100ms\na p e(0.3) m.start m.end")
    assert [k.duration for k in timeline.keyframes] == [
        F(1, 10), F(1, 10), F(1, 10), F(3, 10), F(1, 10), None,
    ]


def test_duration_on_the_last_token_is_a_hold():
    timeline = planned("a(0.2) e(0.3)")
    assert timeline.hold == F(3, 10)
    assert timeline.duration == F(5, 10)
    assert timeline.frame_period == F(1, 10)
    assert [k.span for k in timeline.keyframes] == [2, 3]
    # Frames at 0, 0.1, ..., 0.4 s: the instant 0.5 s, the end of the hold, is not one, so
    # five frames of 0.1 s play exactly the 0.5 s.
    assert timeline.frame_count == 5
    assert timeline.video_duration == timeline.duration


def test_a_single_held_pose():
    timeline = planned("_(0.5)")
    assert (timeline.keyframes[0].phoneme, timeline.keyframes[0].viseme) == ("_", "sil")
    assert timeline.frame_count == 1 and timeline.frame_period == F(1, 2)
    assert timeline.video_duration == F(1, 2)


def test_word_boundaries_number_the_words_without_timing_effect():
    with_words = planned("| h e | l o | | w |")
    without = planned("h e l o w")
    assert [k.word_index for k in with_words.keyframes] == [0, 0, 1, 1, 2]
    assert [k.time for k in with_words.keyframes] == [k.time for k in without.keyframes]


def test_symbols_ignore_case_and_stress():
    timeline = planned("AA1 aa Aa AA0 UW2")
    assert {k.phoneme for k in timeline.keyframes[:4]} == {"AA"}
    assert timeline.keyframes[4].viseme == "ou"


def test_fixed_rate_samples_the_same_timeline():
    exact = planned("l(1.0) i(0.3) p.start(0.5) p.end")
    fixed = planned("l(1.0) i(0.3) p.start(0.5) p.end", fps=24)
    assert fixed.frame_period is None and fixed.fps == 24.0
    assert [k.time for k in fixed.keyframes] == [k.time for k in exact.keyframes]
    # frames at k/24 for k/24 <= 1.8 s: k = 0 .. 43
    assert fixed.frame_count == 44
    assert fixed.frame_times()[-1] == F(43, 24)
    # stage [0, 1): k = 0..23; [1, 1.3): 24..31; [1.3, 1.8): 32..43
    assert [k.span for k in fixed.keyframes] == [24, 8, 12, None]
    assert [k.inserted for k in fixed.keyframes] == [23, 7, 12, None]


def test_fps_directive_and_argument():
    by_directive = planned("@fps 30\nl(0.3) u~(0.2) u p.start p.end")
    assert by_directive.frame_period is None and by_directive.fps == 30.0
    # 0.3 + 0.2 + 0.21 (u) + 0.05 (p closure) = 0.76 s: k/30 <= 0.76 for k = 0 .. 22
    assert by_directive.duration == F(76, 100) and by_directive.frame_count == 23
    short = planned("@fps 30\nl(0.3) u")
    assert short.frame_count == 10  # 0.3 s at 30 fps: k = 0 .. 9
    overridden = plan(parse("@fps 30\nl(0.3) u"), fps=12.5)
    assert overridden.frame_rate == F(25, 2) and overridden.frame_count == 4
    with pytest.raises(LipscriptError, match="invalid frame rate -1"):
        planned("a e", fps=-1)


def test_fixed_rate_allows_durations_finer_than_120_fps():
    timeline = planned("@fps 30\nl a(0.013) l")
    assert timeline.frame_count == int((F(8, 100) + F(13, 1000)) * 30) + 1


def test_period_faster_than_120_fps_is_an_error_naming_the_durations():
    with pytest.raises(ScriptError) as caught:
        planned("l(0.3) a(0.2)\n  e(0.0075) o")
    assert str(caught.value) == (
        "t.lips:2:3: error: the frame period would be 0.0025 s (400 fps), faster than "
        "120 fps\n"
        "  e(0.0075) o\n"
        "  ^~~~~~~~~\n"
        "  hint: 'l(0.3)' (line 1, column 1) lasts 0.3 s and 'e(0.0075)' (line 2, column 3) "
        "lasts 0.0075 s: their common step is 0.0075 s\n"
        "  hint: round the durations to a common step (e.g. 10 ms), or sample at a fixed "
        "rate with '@fps 30' at the top of the script (or lipc --fps 30)"
    )


def test_the_120_fps_limit():
    # A period of 0.0084 s (119.05 fps) is allowed, 0.008 s (125 fps) is not.
    assert planned("a(0.01) e").frame_period == F(1, 100)
    assert planned("a(0.0084) e").frame_period == F(21, 2500)  # 119.05 fps
    with pytest.raises(ScriptError, match=r"0\.008 s \(125 fps\), faster than 120 fps"):
        planned("a(0.008) e")


def test_fraction_gcd():
    assert fraction_gcd(F(1), F(3, 10)) == F(1, 10)
    assert fraction_gcd(F(3, 10), F(1, 2)) == F(1, 10)
    assert fraction_gcd(F(1, 3), F(1, 4)) == F(1, 12)


def test_planning_is_deterministic():
    text = (SAMPLES / "hello.lips").read_text()
    assert planned(text).to_json() == planned(text).to_json()
