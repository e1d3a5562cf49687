"""The gaze model: fixations on the camera, saccades on the main sequence, micro-saccades,
the same every run; the upper lid's drop with a downward gaze."""

import numpy as np
import pytest

from lipscript.motion import gaze

FPS = 30.0


def _on_camera(angles: np.ndarray, within: float = 2.0) -> np.ndarray:
    return np.linalg.norm(angles, axis=1) <= within


def test_a_talk_looks_at_the_camera_most_of_the_time_without_jumps():
    """Over a 60 s talk at 30 fps the gaze is within 2 deg of the camera >= 70 % of the time,
    looks away a dozen or more times a minute, and never moves more than 15 deg between two
    frames (nor ever strays past the caps)."""
    times = np.arange(0.0, 60.0, 1.0 / FPS)
    angles = gaze.gaze_angles(times, 60.0)
    assert angles.shape == (len(times), 2)
    on = _on_camera(angles)
    assert 0.70 <= on.mean() <= 0.9, on.mean()
    departures = np.count_nonzero(on[:-1] & ~on[1:])
    assert 10 <= departures <= 30, departures
    assert np.linalg.norm(np.diff(angles, axis=0), axis=1).max() <= 15.0
    assert np.linalg.norm(angles, axis=1).max() <= gaze.MAX_SACCADE_DEG + 2 * gaze.MICRO_REACH_DEG
    assert np.abs(angles[:, 1]).max() <= gaze.MAX_PITCH_DEG + 2 * gaze.MICRO_REACH_DEG
    # A listener holds the speaker's eyes longer.
    assert _on_camera(gaze.gaze_angles(times, 60.0, "listening")).mean() > on.mean()


def test_saccades_follow_the_main_sequence():
    """Each saccade's duration, measured on the curve sampled at 10 kHz (from the last
    sample at its origin to the first at its target), fits 20-30 ms + 2-3 ms per degree."""
    starts, lengths, origins, targets = gaze.gaze_schedule(60.0)
    magnitude = np.linalg.norm(targets - origins, axis=1)
    assert (starts[1:] >= starts[:-1] + lengths[:-1]).all()  # one at a time
    measured = []
    for start, length, origin, target in zip(starts, lengths, origins, targets):
        t = start + np.arange(-50, int(length * 1e4) + 50) * 1e-4
        angles = gaze.gaze_angles(t, 60.0)
        moving = np.flatnonzero((np.abs(angles - origin).max(axis=1) > 1e-9)
                                & (np.abs(angles - target).max(axis=1) > 1e-9))
        measured.append((moving[-1] - moving[0] + 2) * 1e-4)
    slope, intercept = np.polyfit(magnitude, measured, 1)
    assert 0.020 <= intercept <= 0.030 and 0.002 <= slope <= 0.003, (intercept, slope)
    # Big shifts away and back, and many micro-saccades (0.1-1 deg) between them.
    micro = magnitude < 1.0
    assert micro.sum() > 40 and magnitude[micro].min() >= 0.1
    assert (magnitude > 2.0).sum() >= 20 and np.median(magnitude[magnitude > 2.0]) > 3.0


def test_the_gaze_is_the_same_every_run_and_for_a_longer_script():
    times = np.linspace(0.0, 10.0, 301)
    once = gaze.gaze_angles(times, 10.0)
    np.testing.assert_array_equal(once, gaze.gaze_angles(times, 10.0))
    np.testing.assert_array_equal(once, gaze.gaze_angles(times, 40.0))
    np.testing.assert_array_equal(gaze.gaze_angles([0.0], 10.0), [[0.0, 0.0]])
    assert gaze.gaze_angles(np.zeros(0), 5.0).shape == (0, 2)
    assert gaze.gaze_angles([0.0, 1.0], 0.0).shape == (2, 2)


def test_an_unknown_mode_is_refused():
    with pytest.raises(ValueError, match="unknown gaze mode 'dreaming'; expected one of talking, listening"):
        gaze.gaze_angles([0.0], 1.0, "dreaming")


def test_the_upper_lid_follows_a_downward_gaze():
    """About 0.18 mm per degree down (the lid turning 0.85 of the eye's pitch over a 12 mm
    eye), nothing looking up."""
    drop = gaze.upper_lid_drop(np.array([-10.0, 0.0, 1.0, 10.0]))
    assert drop[0] == 0.0 and drop[1] == 0.0
    assert 0.015 <= drop[2] <= 0.02 and 0.16 <= drop[3] <= 0.19


@pytest.mark.slow
def test_the_blink_columns_lower_the_upper_lid_with_the_gaze(face):
    """On the solved blink columns the upper lid's margin above the iris comes down as
    upper_lid_drop says (to 0.05 mm) for 0-15 deg down, so it keeps covering the iris's
    top as the iris goes down; a blink still closes the eye whatever the gaze."""
    from lipscript.motion import blink

    columns = blink.blink_basis(face)
    lids = blink.LidFollow(face, columns)
    pitch = np.array([-5.0, 0.0, 5.0, 10.0, 15.0])
    c = lids.closure(pitch)
    moved = -np.tensordot(blink.weights(c), columns[:, lids.node, 1], axes=1)
    np.testing.assert_allclose(moved, gaze.upper_lid_drop(pitch), atol=0.005)
    assert c[0] == 0.0 and c[1] == 0.0 and (np.diff(c[1:]) > 0).all()
    curves = blink.BlinkingCurves(_Still(), 10.0, gaze=lambda t: np.tile([0.0, 10.0], (len(t), 1)), lids=lids)
    w = curves.at(np.array([0.0, blink.FIRST_S + blink.CLOSE_S + 0.5 * blink.SHUT_S]))
    np.testing.assert_allclose(w[0], blink.weights(c[3:4])[0])
    np.testing.assert_allclose(w[1], [0.0, 1.0])  # shut mid-blink


class _Still:
    """Curves of no columns."""

    def at(self, times):
        return np.zeros((len(times), 0))
