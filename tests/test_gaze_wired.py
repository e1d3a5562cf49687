"""The gaze reaches the video (issue 24): ``@gaze camera`` rows are the gaze model's saccades
in the world, counter-rotated against the head; the upper lids follow the eyes down; a
turned head's eyes are drawn where the turned eye looks; a compiled sentence's irises move
where the rows say.

Goals: over a 60 s talk (``@head natural @gaze camera``) the eyes look within 2° of the
camera's axis at least 70 % of the time, with no frame-to-frame jump over 15°; ``@gaze
still`` is zero gaze; the same script gives the same rows and the same frames.
"""

from __future__ import annotations

import numpy as np
import pytest

import lipscript
from lipscript.face.parts import EYE_TURN_RADIUS
from lipscript.motion.blink import NAMES, closure
from lipscript.motion.gaze import gaze_angles, gaze_schedule, upper_lid_drop
from lipscript.motion.head import HeadMotion, counter_rotated, gaze_direction
from lipscript.motion.rigid import head_pivot, head_rotation, head_transform
from lipscript.render import Renderer
from lipscript.timeline import plan

from test_face_eyes import SIZE, _luminance, _pole, _projector

SENTENCES = ('"The old lighthouse stood alone on the rocky point, and every night its keeper '
             'climbed the narrow stairs."',
             '"He trimmed the wick, polished the great lens, and watched the ships pass safely by."')


def _talk(count: int, gaze: str = "camera", fps: int = 30) -> str:
    """A script of ``count`` sentences (the two above in turn) read at 165 wpm."""
    lines = ["@rate 165wpm", f"@fps {fps}", "@head natural", f"@gaze {gaze}", "_(0.3)"]
    return "\n".join(lines + [SENTENCES[k % 2] for k in range(count)]) + "\n"


def _rows(text: str) -> tuple:
    """(timeline, (F, 5) deg rigid rows at its frames) of a script's text."""
    timeline = plan(lipscript.parse(text, filename="<talk>"))
    times = np.arange(timeline.frame_count) / float(timeline.frame_rate)
    gaze = "camera" if "@gaze camera" in text else "still"
    return timeline, HeadMotion(timeline, "natural", gaze).at(times)


def _world(rows: np.ndarray) -> np.ndarray:
    """(F, 3) unit directions the eyes look along in the world: the head's turn of the
    eyes' direction in the head."""
    return np.einsum("fij,fj->fi", head_rotation(rows), gaze_direction(rows[:, 3:]))


def _degrees_between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.degrees(np.arccos(np.clip((a * b).sum(axis=1), -1.0, 1.0)))


def test_a_minute_of_talk_looks_into_the_camera_70_percent_and_never_jumps_15_degrees():
    timeline, rows = _rows(_talk(10))
    assert 60.0 <= float(timeline.duration) <= 75.0
    world = _world(rows)
    off = _degrees_between(world, np.array([[0.0, 0.0, 1.0]]))  # the camera's axis: +z
    assert (off <= 2.0).mean() >= 0.70, (off <= 2.0).mean()
    # ... and it does look away: saccades of several degrees, not a stare.
    assert (off > 4.0).mean() >= 0.05 and off.max() >= 6.0, off.max()
    for directions in (world, gaze_direction(rows[:, 3:])):  # in the world and in the head
        assert _degrees_between(directions[1:], directions[:-1]).max() <= 15.0
    # The world's gaze is the model's exactly: the head's turn is taken back.
    np.testing.assert_allclose(world, gaze_direction(gaze_angles(np.arange(len(rows)) / 30.0,
                                                                 float(timeline.duration))), atol=1e-12)


def test_gaze_still_is_zero_gaze_and_the_same_script_gives_the_same_rows():
    _, still = _rows(_talk(2, gaze="still"))
    assert not still[:, 3:].any() and np.abs(still[:, :3]).max() > 0.5
    first, second = _rows(_talk(2))[1], _rows(_talk(2))[1]
    np.testing.assert_array_equal(first, second)
    # The counter-rotation of a still head is no rotation: the model's angles themselves.
    head = np.zeros((4, 3))
    angles = np.array([[0.0, 0.0], [7.0, -1.0], [-3.0, 8.0], [12.0, 0.0]])
    np.testing.assert_allclose(counter_rotated(head, angles), angles, atol=1e-12)


def _pupil(image: np.ndarray, near: np.ndarray, reach: int) -> np.ndarray:
    """(2,) px (column, row): the centre of the pupil's dark pixels (linear luminance under
    0.004) within ``reach`` px of ``near``."""
    x0, y0 = int(near[0]) - reach, int(near[1]) - reach
    rows, cols = np.nonzero(_luminance(image[y0:y0 + 2 * reach, x0:x0 + 2 * reach]) < 0.004)
    assert len(rows) > 20
    return np.array([cols.mean() + x0, rows.mean() + y0])


def _expected_pupil(face, row) -> np.ndarray:
    """(3,) cm, world: the entrance pupil (2.5 mm behind the cornea's apex, as
    tests/test_face_eyes.py says) of the right eye turned by the gaze in the head and
    then with the head, about the ball's centre EYE_TURN_RADIUS behind the apex."""
    centre = _pole(face) - np.array([0.0, 0.0, EYE_TURN_RADIUS])
    point = centre + (EYE_TURN_RADIUS - 0.25) * gaze_direction(np.asarray(row[3:]))[0]
    transform = head_transform(row, head_pivot(face))
    return transform[:3, :3] @ point + transform[:3, 3]


@pytest.mark.slow
def test_a_turned_heads_iris_is_where_the_turned_eye_looks(face):
    """Front view, 1280 x 720 (about 40 px a cm at the eye): the head turned 8° with the gaze
    fixed in it draws the pupil where the turned eye's axis meets the cornea; the eyes
    counter-rotated (looking along the camera's axis) draw it where that line does; within a
    pixel (the same 1 px the head at rest shows: the lid's shadow on the pupil's top)."""
    project = _projector(face, "front")
    turned = (0.0, 8.0, 0.0, 0.0, 0.0)
    tilted = np.r_[5.0, -6.0, 3.0, 0.0, 0.0]
    looking = np.r_[tilted[:3], counter_rotated(tilted[None, :3], np.zeros((1, 2)))[0]]
    rows = [np.zeros(5), turned, (0.0, 8.0, 0.0, -8.0, 0.0), tilted, looking]
    with Renderer(face, size=SIZE, view="front") as renderer:
        images = [renderer.render(face.rest_positions(), rigid=row) for row in rows]
    (cx, _), (ex, _) = project(np.array([_pole(face), _pole(face) + (1.0, 0.0, 0.0)]))
    reach = int(0.45 * (ex - cx))
    errors = []
    for row, image in zip(rows, images):
        expected = project(_expected_pupil(face, np.asarray(row, float))[None])[0]
        errors.append(_pupil(image, expected, reach) - expected)
    errors = np.array(errors)
    assert (np.abs(errors - errors[0]) <= 1.0).all(), errors
    assert (np.abs(errors) <= 1.5).all(), errors


@pytest.mark.slow
def test_a_compiled_sentences_irises_move_with_its_saccade_and_its_lids_follow_down():
    """The first saccade of the gaze model (7.3° toward +x at 3.69 s): the pupil drawn in the
    frames before and after it moves as far as the rows' gaze says (to 0.5 px); the frames
    are the same bytes drawn again; the lids come down with a downward gaze."""
    from lipscript.compiler import prepare

    starts, _, origins, targets = gaze_schedule(12.0)
    first = np.flatnonzero(np.linalg.norm(targets - origins, axis=1) > 5.0)[0]
    assert 3.0 < starts[first] < 4.5
    script = lipscript.parse(_talk(2), filename="<talk>")
    prepared = prepare(script)
    motion, face = prepared.motion, prepared.face
    frames = [int(starts[first] * 30) - 1, int(starts[first] * 30) + 2]
    project = _projector(face, "front")
    with Renderer(face, size=SIZE, view="front") as renderer:
        renderer.use_basis(motion.basis)
        drawn = [list(renderer.render_weights_sequence(motion.weights[frames], rigid=motion.rigid[frames]))
                 for _ in range(2)]
    for a, b in zip(*drawn):
        np.testing.assert_array_equal(a, b)
    (cx, _), (ex, _) = project(np.array([_pole(face), _pole(face) + (1.0, 0.0, 0.0)]))
    reach = int(0.45 * (ex - cx))
    expected = [project(_expected_pupil(face, motion.rigid[k])[None])[0] for k in frames]
    measured = [_pupil(image, where, reach) for image, where in zip(drawn[0], expected)]
    assert expected[1][0] - expected[0][0] > 3.0  # a shift of several pixels is expected
    np.testing.assert_allclose(measured[1] - measured[0], expected[1] - expected[0], atol=0.5)
    # The lids: where the eyes look down in the head and no blink closes them, the upper
    # margin above the iris comes down as far as the gaze's lid drop says; a blink only
    # closes them more.
    lids, starts = motion.curves.lids, motion.curves.starts
    columns = [motion.names.index(name) for name in NAMES]
    pitch = motion.rigid[:, 4]
    down = np.flatnonzero(pitch > 4.0)
    travel = -np.asarray(motion.basis.columns)[columns][:, lids.node, 1]  # (2,) cm down
    drop = motion.weights[down][:, columns] @ travel
    wanted = upper_lid_drop(pitch[down])
    quiet = closure(np.asarray([float(t) for t in motion.times])[down], starts) == 0.0
    assert quiet.sum() >= 3 and wanted.max() > 0.1, (quiet.sum(), wanted.max())
    np.testing.assert_allclose(drop[quiet], wanted[quiet], atol=2e-3)
    assert (drop >= wanted - 2e-3).all()


def test_the_gaze_is_drawn_in_blocks_that_join_without_a_jump():
    """Ten minutes at 30 fps: each saccade starts where the last one ended (across the 30 s
    blocks too), no frame-to-frame turn over 15°, on the camera (within 2°) ≥ 70 %; a
    frame's gaze is the same evaluated alone, in any chunk, or in a longer script."""
    starts, lengths, origins, targets = gaze_schedule(600.0)
    assert (starts[:-1] + lengths[:-1] <= starts[1:]).all()
    np.testing.assert_array_equal(origins[1:], targets[:-1])
    times = np.arange(0.0, 600.0, 1 / 30)
    whole = gaze_angles(times, 600.0)
    directions = gaze_direction(whole)
    assert _degrees_between(directions[1:], directions[:-1]).max() <= 15.0
    assert (_degrees_between(directions, np.array([[0.0, 0.0, 1.0]])) <= 2.0).mean() >= 0.70
    picked = [0, 899, 900, 901, 9000, len(times) - 1]  # 900: the first block's end
    for k in picked:
        np.testing.assert_array_equal(gaze_angles(times[k:k + 1], 600.0), whole[k:k + 1])
        np.testing.assert_array_equal(gaze_angles(times[k:k + 1], 36000.0), whole[k:k + 1])
