"""Weight curves between keyframes: eq. 24 (linear) and the monotone cubic (smooth), and the
pose basis that turns weights into node positions."""

from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lipscript.motion import KeyframeCurves, PoseBasis

TIMES = [Fraction(0), Fraction(1), Fraction(13, 10), Fraction(18, 10)]


def _weights(rng, count=4, columns=5):
    return rng.normal(size=(count, columns))


def test_linear_is_thesis_eq24():
    rng = np.random.default_rng(1)
    keys = _weights(rng)
    # 0.65 s lies in the first stage (0 -> 1 s) at τ = 0.65; 1.6 s in the third at τ = 0.6.
    got = KeyframeCurves(TIMES, keys).at([Fraction(65, 100), Fraction(16, 10)])
    np.testing.assert_allclose(got[0], 0.35 * keys[0] + 0.65 * keys[1], rtol=0, atol=1e-15)
    np.testing.assert_allclose(got[1], 0.4 * keys[2] + 0.6 * keys[3], rtol=0, atol=1e-15)


@pytest.mark.parametrize("interpolation", ["linear", "smooth"])
def test_keyframes_are_reproduced_exactly(interpolation):
    keys = _weights(np.random.default_rng(2))
    assert np.array_equal(KeyframeCurves(TIMES, keys, interpolation).at(TIMES), keys)


@pytest.mark.parametrize("interpolation", ["linear", "smooth"])
def test_times_outside_are_clamped(interpolation):
    keys = _weights(np.random.default_rng(3))
    got = KeyframeCurves(TIMES, keys, interpolation).at([Fraction(-1), Fraction(5)])
    assert np.array_equal(got[0], keys[0]) and np.array_equal(got[1], keys[-1])


def test_single_keyframe_holds():
    keys = np.arange(3.0).reshape(1, 3)
    got = KeyframeCurves([0], keys).at([0, 0.5, 2])
    assert got.shape == (3, 3) and (got == keys[0]).all()


def test_smooth_is_c1_at_interior_keyframes():
    curves = KeyframeCurves(TIMES, _weights(np.random.default_rng(4)), "smooth")
    h = 1e-6
    for knot in (1.0, 1.3):
        left = (curves.at([knot])[0] - curves.at([knot - h])[0]) / h
        right = (curves.at([knot + h])[0] - curves.at([knot])[0]) / h
        np.testing.assert_allclose(left, right, atol=1e-4)


def test_smooth_holds_still_at_a_weight_extremum():
    """A column weighted 1 on two keyframes in a row (a plosive closure held) stays at 1
    between them and never overshoots it."""
    keys = np.array([[1.0, 0.0], [0.0, 1.0], [0.0, 1.0], [0.6, 0.4]])
    curves = KeyframeCurves(TIMES, keys, "smooth")
    samples = curves.at(np.linspace(0, 1.8, 721))
    assert samples.min() >= 0.0 and samples.max() <= 1.0
    assert np.array_equal(curves.at([Fraction(1), Fraction(115, 100), Fraction(13, 10)])[:, 1],
                          [1.0, 1.0, 1.0])


@settings(max_examples=60, deadline=None)
@given(
    values=st.lists(st.floats(-5, 5), min_size=2, max_size=6),
    durations=st.lists(st.integers(1, 20), min_size=5, max_size=5),
)
def test_smooth_never_leaves_the_range_of_its_two_keyframes(values, durations):
    times = [Fraction(0)]
    for duration in durations[: len(values) - 1]:
        times.append(times[-1] + Fraction(duration, 10))
    curves = KeyframeCurves(times, np.array(values).reshape(-1, 1), "smooth")
    fractions = np.linspace(0, 1, 41)
    for stage in range(len(values) - 1):
        start, end = float(times[stage]), float(times[stage + 1])
        samples = curves.at(start + fractions * (end - start))[:, 0]
        low, high = sorted((values[stage], values[stage + 1]))
        assert (samples >= low - 1e-12).all() and (samples <= high + 1e-12).all()


def test_bad_arguments_are_rejected():
    with pytest.raises(ValueError, match="unknown interpolation 'cubic'"):
        KeyframeCurves([0, 1], np.zeros((2, 3)), "cubic")
    with pytest.raises(ValueError, match="increase strictly"):
        KeyframeCurves([0, 0], np.zeros((2, 3)))
    with pytest.raises(ValueError, match=r"\(K, J\)"):
        KeyframeCurves([0, 1], np.zeros((3, 3)))


def test_a_one_hot_weight_is_its_column_bit_for_bit_and_a_blend_is_eq_24():
    rng = np.random.default_rng(5)
    rest = rng.normal(size=(4, 3))
    columns = rng.normal(size=(3, 4, 3))
    basis = PoseBasis(rest, columns, ("a", "b", "c"))
    assert np.array_equal(basis.positions(basis.one_hot("b"))[0], rest + columns[1])
    tau = 0.3
    blend = basis.positions([[0.0, 1 - tau, tau]])[0]
    assert np.array_equal(blend, rest + ((1 - tau) * columns[1] + tau * columns[2]))
    with pytest.raises(KeyError):
        basis.index("d")
    extended = basis.extended(["d"], columns[:1])
    assert extended.names == ("a", "b", "c", "d")
    assert np.array_equal(extended.positions(extended.one_hot("d")), basis.positions([[1, 0, 0]]))
