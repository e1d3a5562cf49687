"""Keyframe interpolation: eq. 24 (linear) and the monotone cubic (smooth)."""

from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lipscript.animate import Animation, interpolate

TIMES = [Fraction(0), Fraction(1), Fraction(13, 10), Fraction(18, 10)]


def _poses(rng, count=4, nodes=5):
    return rng.normal(size=(count, nodes, 3))


def test_linear_is_thesis_eq24_node_by_node():
    rng = np.random.default_rng(1)
    poses = _poses(rng)
    # 0.65 s lies in the first stage (0 -> 1 s) at t = 0.65; 1.6 s in the third at t = 0.6.
    got = interpolate(TIMES, poses, [Fraction(65, 100), Fraction(16, 10)])
    np.testing.assert_allclose(got[0], 0.35 * poses[0] + 0.65 * poses[1], rtol=0, atol=1e-15)
    np.testing.assert_allclose(got[1], 0.4 * poses[2] + 0.6 * poses[3], rtol=0, atol=1e-15)


@pytest.mark.parametrize("interpolation", ["linear", "smooth"])
def test_keyframes_are_reproduced_exactly(interpolation):
    rng = np.random.default_rng(2)
    poses = _poses(rng)
    got = interpolate(TIMES, poses, TIMES, interpolation)
    assert np.array_equal(got, poses)


@pytest.mark.parametrize("interpolation", ["linear", "smooth"])
def test_times_outside_are_clamped(interpolation):
    rng = np.random.default_rng(3)
    poses = _poses(rng)
    got = interpolate(TIMES, poses, [Fraction(-1), Fraction(5)], interpolation)
    assert np.array_equal(got[0], poses[0]) and np.array_equal(got[1], poses[-1])


def test_single_keyframe_holds():
    pose = np.arange(6.0).reshape(1, 2, 3)
    got = interpolate([0], pose, [0, 0.5, 2])
    assert got.shape == (3, 2, 3) and (got == pose[0]).all()


def test_smooth_is_c1_at_interior_keyframes():
    rng = np.random.default_rng(4)
    poses = _poses(rng)
    animation = Animation(TIMES, poses, "smooth")
    h = 1e-6
    for knot in (1.0, 1.3):
        left = (animation.at([knot])[0] - animation.at([knot - h])[0]) / h
        right = (animation.at([knot + h])[0] - animation.at([knot])[0]) / h
        np.testing.assert_allclose(left, right, atol=1e-4)


def test_smooth_holds_still_at_a_closure_extremum():
    """A plosive closure is a local extremum of the lip gap: the smooth curve arrives there
    with zero velocity and never passes beyond it."""
    gap = np.array([0.6, 0.0, 0.0, 0.4]).reshape(4, 1, 1) * np.ones((1, 1, 3))
    animation = Animation(TIMES, gap, "smooth")
    samples = animation.at(np.linspace(0, 1.8, 721))
    assert samples.min() >= 0.0
    assert np.allclose(animation.at([Fraction(1), Fraction(115, 100), Fraction(13, 10)]), 0.0)


@settings(max_examples=60, deadline=None)
@given(
    values=st.lists(st.floats(-5, 5), min_size=2, max_size=6),
    durations=st.lists(st.integers(1, 20), min_size=5, max_size=5),
)
def test_smooth_never_leaves_the_range_of_its_two_keyframes(values, durations):
    times = [Fraction(0)]
    for duration in durations[: len(values) - 1]:
        times.append(times[-1] + Fraction(duration, 10))
    poses = np.array(values).reshape(-1, 1, 1).repeat(3, axis=2)
    animation = Animation(times, poses, "smooth")
    fractions = np.linspace(0, 1, 41)
    for stage in range(len(values) - 1):
        start, end = float(times[stage]), float(times[stage + 1])
        samples = animation.at(start + fractions * (end - start))[:, 0, 0]
        low, high = sorted((values[stage], values[stage + 1]))
        assert (samples >= low - 1e-12).all() and (samples <= high + 1e-12).all()


def test_bad_arguments_are_rejected():
    with pytest.raises(ValueError, match="unknown interpolation 'cubic'"):
        Animation([0, 1], np.zeros((2, 1, 3)), "cubic")
    with pytest.raises(ValueError, match="increase strictly"):
        Animation([0, 0], np.zeros((2, 1, 3)))
    with pytest.raises(ValueError, match=r"\(K, N, 3\)"):
        Animation([0, 1], np.zeros((3, 1, 3)))
