"""Head motion, gaze and brows from the speech (issue 24): the measured goals.

Speech at 150-180 wpm with ``@head natural``: head rotation RMS 0.5-3° per axis, peak ≤ 8°,
no energy above 4 Hz; a nod or brow raise within 250 ms of at least half the phrase-final
stressed words; silence sways slowly only (≤ 1° RMS); brow raises of 1-3 mm on at least 30 %
of the accented words; the same script gives the same rows; ``@head still`` gives zeros; a
turned head is drawn as a rigid rotation.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

import lipscript
from lipscript.motion.gaze import gaze_angles
from lipscript.motion.head import BrowCurve, HeadMotion, gaze_direction, prosody
from lipscript.motion.rigid import CHANNELS, head_pivot, head_rotation, head_transform
from lipscript.timeline import plan

#: A paragraph read at 165 words a minute: three sentences, six phrases.
PARAGRAPH = """@rate 165wpm
@fps 30
_(0.3)
"The old lighthouse stood alone on the rocky point, and every night its keeper climbed the narrow stairs."
"He trimmed the wick, polished the great lens, and watched the ships pass safely by."
"Nobody in the village remembered a winter without that steady light."
_(0.5)
"""
#: Seconds between the dense samples the curves are measured at (100 per second).
STEP = 0.01


def _spectrum(curves):
    """(frequencies Hz, (K, C) power) of (F, C) curves sampled every STEP s, their means
    taken out and a Hann window over them (a finite stretch of a slow sine leaks less)."""
    curves = (curves - curves.mean(axis=0)) * np.hanning(len(curves))[:, None]
    return np.fft.rfftfreq(len(curves), STEP), np.abs(np.fft.rfft(curves, axis=0)) ** 2


def _timeline(text=PARAGRAPH):
    return plan(lipscript.parse(text, filename="<paragraph>"))


def _dense(timeline, head="natural", gaze="camera"):
    times = np.arange(0.0, float(timeline.duration), STEP)
    return times, HeadMotion(timeline, head, gaze).at(times)


def test_the_paragraph_is_read_at_150_to_180_words_a_minute():
    timeline = _timeline()
    words = len({k.word_index for k in timeline.keyframes if k.word})
    speaking = float(timeline.duration) - 0.8  # less the written rests
    assert 150 <= words / speaking * 60 <= 180


def test_speech_moves_the_head_0_5_to_3_degrees_rms_per_axis_and_at_most_8():
    _, rows = _dense(_timeline())
    head = rows[:, :3]
    rms = np.sqrt((head ** 2).mean(axis=0))
    assert ((0.5 <= rms) & (rms <= 3.0)).all(), rms
    assert np.abs(head).max() <= 8.0
    # Not a constant offset either: every axis varies by at least half a degree RMS.
    assert (head.std(axis=0) >= 0.5).all(), head.std(axis=0)


def test_the_angle_curves_have_no_energy_above_4_hz():
    # The head's: the gaze's saccades are quick by nature (tests/test_gaze_wired.py).
    _, rows = _dense(_timeline())
    frequency, power = _spectrum(rows[:, :3])
    share = power[frequency > 4.0].sum(axis=0) / power.sum(axis=0)
    assert (share < 1e-3).all(), share


def _nodded(times, pitch, at: float) -> bool:
    """Whether the head pitch peaks (a nod down of at least 0.8° over the 0.3 s either
    side) within 250 ms after ``at``."""
    window = (times >= at) & (times <= at + 0.25)
    peak = np.flatnonzero(window)[np.argmax(pitch[window])]
    before = np.interp(times[peak] - 0.3, times, pitch)
    after = np.interp(times[peak] + 0.3, times, pitch)
    return pitch[peak] - max(before, after) >= 0.8


def test_a_nod_or_brow_raise_marks_most_phrase_final_stressed_words():
    timeline = _timeline()
    times, rows = _dense(timeline)
    accents = prosody(timeline).accents
    finals = [a for a in accents if a.last]
    assert len(finals) == 6  # one per phrase
    brows = BrowCurve(prosody(timeline)).at(times)
    marked = [_nodded(times, rows[:, 0], a.time)
              or brows[(times >= a.time - 0.25) & (times <= a.time + 0.25)].max() >= 1 / 3
              for a in finals]
    assert np.mean(marked) >= 0.5, marked


def test_silence_only_sways_slowly():
    timeline = _timeline("_(12)\n")
    times, rows = _dense(timeline)
    head = rows[:, :3]
    assert (np.sqrt((head ** 2).mean(axis=0)) <= 1.0).all()
    frequency, power = _spectrum(head)
    assert (power[frequency >= 0.5].sum(axis=0) / power.sum(axis=0) < 1e-3).all()
    assert not BrowCurve(prosody(timeline)).raises


def test_still_is_all_zeros_and_camera_gaze_counters_the_head():
    timeline = _timeline()
    _, still = _dense(timeline, head="still", gaze="still")
    assert still.shape[1] == len(CHANNELS) and not still.any()
    times, natural = _dense(timeline)
    # The eyes take the head's turn back: the head's rotation of the eyes' direction is the
    # gaze model's (in the world, relative to the lens).
    world = np.einsum("fij,fj->fi", head_rotation(natural), gaze_direction(natural[:, 3:]))
    np.testing.assert_allclose(world, gaze_direction(gaze_angles(times, timeline.duration)), atol=1e-12)
    _, ahead = _dense(timeline, gaze="still")
    assert not ahead[:, 3:].any() and ahead[:, :3].any()


def test_the_same_script_gives_the_same_rows():
    first = _dense(_timeline())[1]
    second = _dense(_timeline())[1]
    np.testing.assert_array_equal(first, second)
    # Evaluated in pieces (a long script's chunks), the rows are the same numbers.
    timeline = _timeline()
    motion = HeadMotion(timeline)
    times = np.arange(0.0, float(timeline.duration), STEP)
    pieces = np.vstack([motion.at(times[k:k + 97]) for k in range(0, len(times), 97)])
    np.testing.assert_allclose(pieces, first, rtol=0, atol=1e-12)


def test_brows_rise_on_at_least_30_percent_of_the_accents_by_1_to_3_mm():
    from lipscript.motion.brows import RAISE_CM

    timeline = _timeline()
    accents = prosody(timeline).accents
    curve = BrowCurve(prosody(timeline))
    times = np.arange(0.0, float(timeline.duration), STEP)
    height = curve.at(times) * RAISE_CM * 10  # mm: the column lifts the band RAISE_CM at 1
    raised = []
    for accent in accents:
        near = (times >= accent.time - 0.25) & (times <= accent.time + 0.25)
        raised.append(height[near].max())
    raised = np.array(raised)
    assert np.mean(raised >= 1.0) >= 0.3, raised
    assert raised.max() <= 3.0


def test_the_rotation_follows_the_conventions():
    # Positive pitch turns the face (+z) down, positive yaw toward +x; roll about +z.
    face_ahead = np.array([0.0, 0.0, 1.0])
    assert (head_rotation([10, 0, 0, 0, 0]) @ face_ahead)[1] < 0
    assert (head_rotation([0, 10, 0, 0, 0]) @ face_ahead)[0] > 0
    assert (head_rotation([0, 0, 10, 0, 0]) @ [1.0, 0, 0])[1] > 0
    rows = np.array([[3.0, -2.0, 1.5, 0, 0], [0, 0, 0, 0, 0]])
    rotations = head_rotation(rows)
    np.testing.assert_allclose(rotations[0] @ rotations[0].T, np.eye(3), atol=1e-12)
    np.testing.assert_array_equal(rotations[1], np.eye(3))
    pivot = np.array([0.0, 1.0, -7.0])
    transform = head_transform(rows[0], pivot)
    np.testing.assert_allclose(transform[:3, :3] @ pivot + transform[:3, 3], pivot, atol=1e-12)


def test_the_glb_quaternions_are_the_renderers_rotations():
    from lipscript.interchange.gltf import head_quaternions

    rows = np.array([[3.0, -2.0, 1.5, 0, 0], [-7.0, 5.0, -2.0, 0, 0]])
    for (x, y, z, w), rotation in zip(head_quaternions(rows), head_rotation(rows)):
        matrix = [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                  [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                  [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]
        np.testing.assert_allclose(matrix, rotation, atol=1e-12)


def test_bad_directive_values_are_diagnostics_with_a_caret():
    from lipscript.errors import ScriptError

    for name, value, choices in (("head", "wobbly", "'natural' or 'still'"),
                                 ("gaze", "up", "'camera' or 'still'"),
                                 ("brows", "yes", "'on' or 'off'")):
        text = f"@{name} {value}\nm a\n"
        with pytest.raises(ScriptError) as error:
            lipscript.parse(text, filename="s.lips")
        column = len(name) + 3
        assert str(error.value).startswith(
            f"s.lips:1:{column}: error: unknown {name} setting '{value}': it is {choices}\n"
            f"@{name} {value}\n{' ' * (column - 1)}^{'~' * (len(value) - 1)}"), str(error.value)


@pytest.mark.slow
def test_a_turned_head_is_drawn_as_a_rigid_rotation_of_the_mesh():
    # The same face without its parts: the skin drawn turned by the head channel is the skin
    # drawn at the rotated positions (a still head), pixel for pixel up to round-off.
    from lipscript.compiler import resolve_face
    from lipscript.render import Renderer

    face = resolve_face()
    bare = replace(face, parts=())
    row = np.array([6.0, -7.0, 4.0, 0.0, 0.0])
    rest = bare.rest_positions()
    turned = (rest - head_pivot(bare)) @ head_rotation(row).T + head_pivot(bare)
    with Renderer(bare, size=(320, 240), view="three-quarter", quality="draft",
                  background="#000000") as renderer:
        by_channel = renderer.render(rest, rigid=row).astype(int)
        by_positions = renderer.render(turned).astype(int)
        still = renderer.render(rest).astype(int)
        (camera,) = renderer._cameras
    differ = np.abs(by_channel - by_positions).max(axis=2) > 8
    assert differ.mean() < 0.002, differ.mean()
    # ... and it did turn: the still head differs over much of the face.
    assert (np.abs(still - by_channel).max(axis=2) > 8).mean() > 0.05
    # The fixed camera projects the turned skin's nodes onto the drawn face: the drawn
    # pixels' box is the projected nodes' box, to a pixel or two.
    clip = np.c_[turned[: bare.skin.node_count], np.ones(bare.skin.node_count)] @ (
        camera.projection_matrix @ camera.view_matrix).T
    pixels = (clip[:, :2] / clip[:, 3:] + 1) / 2 * [320, 240]
    rows, columns = np.nonzero(by_channel.max(axis=2) > 0)
    drawn = np.array([[columns.min(), 240 - 1 - rows.max()], [columns.max() + 1, 240 - rows.min()]])
    np.testing.assert_allclose(drawn, [pixels.min(axis=0), pixels.max(axis=0)], atol=2.0)


@pytest.mark.slow
def test_measured_brows_rise_1_to_3_mm_and_frames_are_deterministic(tmp_path):
    from lipscript.compiler import prepare
    from lipscript.motion.measures import MeasuredFrames

    path = tmp_path / "paragraph.lips"
    path.write_text(PARAGRAPH)
    prepared = prepare(path)
    frames = MeasuredFrames(prepared.face, prepared.motion)
    chunks = list(frames.chunks())
    times = np.concatenate([t for _, t, _, _ in chunks])
    brow = np.concatenate([shapes["brow"] for _, _, shapes, _ in chunks])  # cm
    assert 0.1 <= brow.max() <= 0.3  # 1-3 mm
    # Measured on the FE skin: the brows 1-3 mm up within 250 ms of 30 % of the accents.
    accents = prosody(prepared.timeline).accents
    peaks = np.array([brow[np.abs(times - a.time) <= 0.25].max() for a in accents])
    assert np.mean((peaks >= 0.1) & (peaks <= 0.3)) >= 0.3, peaks
    again = prepare(path).motion
    np.testing.assert_array_equal(again.rigid, prepared.motion.rigid)
    np.testing.assert_array_equal(again.weights, prepared.motion.weights)


@pytest.mark.slow
def test_the_edge_filter_never_cuts_a_head_turned_to_the_range_limit():
    # The edge filter covers only the face's rectangle; turned 8° (the head model's range),
    # the face must still be inside it: every pixel the unfiltered frame draws, the filtered
    # one draws too (no hard cut to the background).
    from lipscript.compiler import resolve_face
    from lipscript.motion.rigid import HEAD_RANGE_DEG
    from lipscript.render import Renderer

    face = resolve_face()
    row = np.array([-HEAD_RANGE_DEG, HEAD_RANGE_DEG, HEAD_RANGE_DEG, 0.0, 0.0])
    drawn = {}
    for quality in ("draft", "normal"):
        with Renderer(face, size=(320, 240), view="side", quality=quality,
                      background="#000000") as renderer:
            drawn[quality] = renderer.render(face.rest_positions(), rigid=row).max(axis=2) > 0
    cut = drawn["draft"] & ~drawn["normal"]
    assert cut.sum() <= 3, cut.sum()
