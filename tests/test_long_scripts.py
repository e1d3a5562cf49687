"""Hours-long scripts: every stage linear in the duration, memory bounded (issue 22, part 6).

Nothing here is timed: the blink schedule and the speech model's windows give the same
values as the full frames × blinks / frames × phones formulas, a 10-hour motion's weights
at a handful of frames cost the same memory as a 10-minute one's, and a script too long for
the limits is one positioned error.
"""

from __future__ import annotations

import io
import json
import tracemalloc
from fractions import Fraction

import numpy as np
import pytest

import lipscript
from lipscript.commands import write_measure_json
from lipscript.compiler import _runs
from lipscript.errors import ScriptError
from lipscript.motion import blink, speech
from lipscript.motion.model import FrameTimes, pose
from lipscript.timeline import MAX_FRAMES, plan

SENTENCE = "HH AH0 L OW1 | W ER1 L D | _(0.3) M AA1 M AH0 | F AY1 V | P AA1 P AH0"


def long_script(blocks: int, fps: int = 30) -> str:
    """``blocks`` times: a sentence, then a rest holding for about 10 minutes."""
    return f"@fps {fps}\n" + "\n".join(f"{SENTENCE}\n_(597)" for _ in range(blocks)) + "\n"


def full_closure(times, starts):
    """The closure as first written: a frames × blinks table, its maximum per frame."""
    t = np.asarray(times, dtype=float)[:, None] - np.asarray(starts, dtype=float)[None, :]
    closing = blink._smoothstep(t / blink.CLOSE_S)
    opening = blink._smoothstep((t - blink.CLOSE_S - blink.SHUT_S) / blink.OPEN_S)
    value = np.where(t < blink.CLOSE_S + blink.SHUT_S, closing, 1.0 - opening)
    value = np.where((t < 0) | (t > blink.CLOSE_S + blink.SHUT_S + blink.OPEN_S), 0.0, value)
    return value.max(axis=1, initial=0.0)


def looped_starts(duration):
    starts, time, k = [], blink.FIRST_S, 0
    while time < duration:
        starts.append(time)
        time += blink.GAPS_S[k % len(blink.GAPS_S)]
        k += 1
    return np.array(starts)


def test_the_blink_schedule_and_closure_equal_the_full_formulas_exactly():
    for duration in (0.0, 1.9, 1.95, 5.0, 20.0, 123.4):
        assert np.array_equal(blink.blink_starts(duration), looped_starts(duration))
    starts = blink.blink_starts(60.0)
    t = np.concatenate([np.arange(-0.5, 61.0, 0.001), starts, starts + blink.BLINK_S,
                        starts + blink.CLOSE_S + blink.SHUT_S])
    assert np.array_equal(blink.closure(t, starts), full_closure(t, starts))
    assert np.array_equal(blink.closure(t, []), np.zeros(len(t)))


def test_a_ten_hour_blink_schedule_is_looked_up_not_tabled():
    starts = blink.blink_starts(10 * 3600.0)
    assert 15 * 600 <= len(starts) <= 17 * 600
    t = np.array([5 * 3600 + 0.5, starts[-1] + 0.1, starts[4000] + 0.08])
    tracemalloc.start()
    c = blink.closure(t, starts)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert peak < 20_000  # a few arrays of 3 values; the table would be 3 × 9,474 floats
    np.testing.assert_array_equal(c, full_closure(t, starts))


def test_nearest_sorted_is_argmin():
    rng = np.random.default_rng(7)
    centres = np.sort(np.round(rng.uniform(0, 10, 40), 1))  # ties among equal centres
    times = np.round(rng.uniform(-1, 11, 500), 2)
    expected = np.abs(times[:, None] - centres[None, :]).argmin(axis=1)
    assert np.array_equal(speech.nearest_sorted(centres, times), expected)


def test_windowed_activation_is_the_full_activation():
    start = np.array([0.1, 0.5, 0.52, 2.0])
    end = np.array([0.3, 0.6, 0.7, 2.05])
    times = np.linspace(-0.5, 3.0, 3501)
    np.testing.assert_allclose(speech.windowed_activation(times, start, end, (0.1, 0.05)),
                               speech.activation(times, start, end, (0.1, 0.05)),
                               rtol=0, atol=1e-15)


def test_frame_times_are_the_plans():
    timeline = plan(lipscript.parse("@fps 24\nl(1.0) i(0.3) p.start(0.5) p.end\n"))
    times = FrameTimes(timeline.frame_count, timeline.frame_rate)
    assert list(times) == timeline.frame_times() and times == tuple(timeline.frame_times())
    assert times[-1] == timeline.frame_times()[-1] and times[3:5] == timeline.frame_times()[3:5]
    with pytest.raises(IndexError):
        times[len(times)]


def test_render_runs_are_the_held_frames():
    class Chunked:
        def __init__(self, rows, chunk):
            self.rows, self.chunk = rows, chunk

        def weight_chunks(self):
            for start in range(0, len(self.rows), self.chunk):
                yield start, self.rows[start:start + self.chunk]

    rows = np.array([[0, 1], [0, 1], [1, 0], [1, 0], [1, 0], [0.5, 0.5], [0, 1], [0, 1]], float)
    for chunk in (1, 2, 3, 8):
        runs = [(row.tolist(), n) for row, rigid, n in _runs(Chunked(rows, chunk))]
        assert runs == [([0, 1], 2), ([1, 0], 3), ([0.5, 0.5], 1), ([0, 1], 2)]


def test_render_runs_end_where_the_head_turns():
    # Equal weights are one run only while the rigid rows are equal too.
    class Chunked:
        def __init__(self, rows, rigid, chunk):
            self.rows, self.rigid, self.chunk = rows, rigid, chunk

        def frame_chunks(self):
            for start in range(0, len(self.rows), self.chunk):
                stop = start + self.chunk
                yield start, self.rows[start:stop], self.rigid[start:stop]

    rows = np.zeros((5, 2))
    rigid = np.zeros((5, 5))
    rigid[2:4, 0] = 1.5
    for chunk in (1, 2, 5):
        runs = [(turn.tolist(), n) for _, turn, n in _runs(Chunked(rows, rigid, chunk))]
        assert runs == [([0] * 5, 2), ([1.5, 0, 0, 0, 0], 2), ([0] * 5, 1)]


def test_the_measure_json_is_streamed_as_json_writes_it():
    frames = [{"index": i, "time": i / 30, "opening": 0.1 * i, "width": -0.0, "protrusion": 1e-17,
               "weights": {"sil": 1.0 - i, 'a"b': 2.5}} for i in range(3)]
    for given in ([], frames):
        report = {"fps": 30.0, "interpolation": "speech", "frames": given}
        out = io.StringIO()
        write_measure_json({**report, "frames": iter(given)}, out)
        assert out.getvalue() == json.dumps(report, indent=2) + "\n"


def test_a_script_over_the_limits_is_one_positioned_error():
    script = lipscript.parse("@fps 30\nm a(50000) a(49999) m\n", filename="big.lips")
    with pytest.raises(ScriptError) as caught:
        plan(script)
    assert str(caught.value) == (
        "big.lips:2:12: error: the script lasts 27.8 h (2,999,975 frames at 30 fps); the limit "
        "is 24 h and 2,592,000 frames\n"
        "m a(50000) a(49999) m\n"
        "           ^~~~~~~~\n"
        "  hint: 'a(49999)' ends at 27.8 h: shorten it, or split the script into parts of "
        "under 24 h")
    # One pose over a day is an error where the script is read (lipc check says it).
    with pytest.raises(ScriptError, match=r"big.lips:1:4: error: the duration '99999' is over "
                                          r"the limit of 86400 s \(24 h\)"):
        lipscript.parse("m a(99999) m\n", filename="big.lips")
    # Under a day, but too many frames at the rate asked: the rate is the fix.
    with pytest.raises(ScriptError) as caught:
        plan(lipscript.parse("m a(30000) m\n", filename="fast.lips"), fps=100)
    assert str(caught.value).splitlines()[0] == (
        "fast.lips:1:3: error: the script lasts 8.3 h (3,000,015 frames at 100 fps); the "
        "limit is 24 h and 2,592,000 frames")
    assert "at most 86.4 fps keeps it under 2,592,000 frames" in str(caught.value)
    assert plan(lipscript.parse("@fps 30\nm a(86399) m\n")).frame_count <= MAX_FRAMES


@pytest.fixture(scope="module")
def motions(solved, monkeypatch_module):
    # The blink columns' values do not matter here (their solve is slow): zeros.
    monkeypatch_module.setattr(blink, "blink_basis",
                               lambda face: np.zeros((2, face.node_count, 3)))
    out = {}
    for blocks in (1, 60):  # 10 minutes and 10 hours
        timeline = plan(lipscript.parse(long_script(blocks)))
        out[blocks] = (timeline, pose(timeline, solved, "speech"))
    return out


@pytest.fixture(scope="module")
def monkeypatch_module():
    with pytest.MonkeyPatch.context() as patch:
        yield patch


def _peak_bytes(function):
    tracemalloc.start()
    try:
        function()
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


@pytest.mark.slow
def test_a_ten_hour_motion_evaluates_a_few_frames_in_the_memory_of_ten_minutes(motions):
    timeline, motion = motions[60]
    assert timeline.frame_count > 1_070_000  # 10 h at 30 fps
    assert motion.frame_count == timeline.frame_count and "weights" not in motion.__dict__
    peaks = {}
    for blocks, (_, m) in motions.items():
        middle = m.frame_count // 2
        frames = [0, 1, middle, middle + 1, m.frame_count - 1]
        peaks[blocks] = _peak_bytes(lambda: [m.frame_weights(f, f + 1) for f in frames])
    # Independent of the duration (the windows reach a few phones, the blinks one).
    assert peaks[60] < 1.5 * peaks[1] + 200_000, peaks
    # A frame's weights do not depend on the chunk that evaluates it (up to rounding in the
    # matrix products), and the 20th sentence moves as the first one does.
    k = frames[2]
    one = motion.frame_weights(k, k + 1)[0]
    np.testing.assert_allclose(one, motion.frame_weights(k - 7, k + 9)[7], rtol=0, atol=1e-12)
    block, short = motions[1][0].duration, motions[1][1]
    inside = Fraction(3, 2)  # into the 20th sentence, out of reach of the holds around it
    speech_only = [j for j, n in enumerate(motion.names) if not n.startswith("blink.")]
    np.testing.assert_allclose(motion.weights_at([19 * block + inside])[0][speech_only],
                               short.weights_at([inside])[0][speech_only], rtol=0, atol=1e-9)


@pytest.mark.slow
def test_the_windowed_speech_blend_is_the_full_one(motions):
    """The windowed blend equals the frames × phones formula (:func:`speech.dominances`)."""
    timeline, motion = motions[1]
    curves = motion.curves.curves  # under the blinks
    seconds = np.array([float(t) for t in motion.times[:400]])
    full = speech.dominances(seconds, curves.phones, curves.parameters.hold)
    blend = (full @ curves.phones.weights) / full.sum(axis=1)[:, None]
    windowed = curves.at(motion.times[:400])[:, : blend.shape[1]]
    np.testing.assert_allclose(windowed, blend, rtol=0, atol=1e-12)
