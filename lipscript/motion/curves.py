"""Weight curves between keyframes: w(t) for the keyframe-interpolating models.

- ``linear`` is the thesis's eq. 24 (Liu 2005, §5.1) on the weights: between keyframes with
  weight vectors a and b, ``w = (1 − τ) a + τ b``, τ the fraction of the stage elapsed. As
  the FE model is linear, this is node by node ``P = (1 − τ) Pa + τ Pb``.
- ``smooth`` is a monotone piecewise-cubic Hermite interpolant (Fritsch & Carlson 1980, the
  PCHIP slopes of :class:`scipy.interpolate.PchipInterpolator`) of each weight: C¹, and
  monotone on every stage, so no weight leaves the range of its two keyframes (weights
  stay in [0, 1]) and every keyframe is met exactly.

Times are seconds. Times given as :class:`fractions.Fraction` (the planner's exact times)
are located exactly, so a frame on a keyframe reproduces that keyframe's weights bit for bit.
Times outside the keyframes take the first / last keyframe's weights.
"""

from __future__ import annotations

import bisect
from fractions import Fraction

import numpy as np


def exact_time(time) -> Fraction:
    """``time`` (s) as a Fraction: Fractions and ints exactly, floats by their value."""
    if isinstance(time, Fraction):
        return time
    if isinstance(time, (int, np.integer)):
        return Fraction(int(time))
    return Fraction(float(time))


def float_seconds(times) -> np.ndarray:
    """(F,) ``times`` (s; Fractions, ints or floats) as floats, each the float nearest its
    value (what ``float(t)`` gives). Fractions of small terms (all frame times) are divided
    as arrays: float64 division of integers below 2**53 is correctly rounded too."""
    times = list(times)
    if times and all(type(t) is Fraction for t in times):
        numerators = [t.numerator for t in times]
        denominators = [t.denominator for t in times]
        limit = 2**53
        if max(map(abs, numerators)) < limit and max(denominators) < limit:
            return np.array(numerators, dtype=float) / np.array(denominators, dtype=float)
    return np.array([float(exact_time(t)) for t in times], dtype=float)


class KeyframeCurves:
    """Weights between keyframes.

    Parameters
    ----------
    times : (K,) strictly increasing keyframe times, s (Fractions or floats); K ≥ 1.
    weights : (K, J) float, the keyframes' weight vectors.
    interpolation : "linear" (eq. 24) or "smooth" (monotone cubic Hermite).
    """

    MODELS = ("linear", "smooth")

    def __init__(self, times, weights, interpolation: str = "linear"):
        if interpolation not in self.MODELS:
            raise ValueError(f"unknown interpolation {interpolation!r}; "
                             f"expected one of {', '.join(self.MODELS)}")
        weights = np.asarray(weights, dtype=float)
        if weights.ndim != 2 or weights.shape[0] != len(times):
            raise ValueError(f"weights must be (K, J) with K = {len(times)} keyframe times, "
                             f"got {weights.shape}")
        self.times = [exact_time(t) for t in times]
        if any(b <= a for a, b in zip(self.times, self.times[1:])):
            raise ValueError("keyframe times must increase strictly")
        self.weights = weights
        self.interpolation = interpolation
        self._slopes = _pchip_slopes(self.times, weights) if interpolation == "smooth" else None

    def locate(self, at):
        """Stage index (F,) int and stage fraction τ (F,) float in [0, 1] for times ``at``."""
        count = len(self.times)
        stages = np.zeros(len(at), dtype=np.int64)
        fractions = np.zeros(len(at))
        if count == 1:
            return stages, fractions
        first, last = self.times[0], self.times[-1]
        for i, time in enumerate(at):
            time = exact_time(time)
            if time <= first:
                stage, tau = 0, 0.0
            elif time >= last:
                stage, tau = count - 2, 1.0
            else:
                stage = bisect.bisect_right(self.times, time) - 1
                start, end = self.times[stage], self.times[stage + 1]
                tau = float((time - start) / (end - start))
            stages[i], fractions[i] = stage, tau
        return stages, fractions

    def at(self, times) -> np.ndarray:
        """(F, J) weights at ``times`` (s)."""
        times = list(times)
        if len(self.times) == 1:
            return np.repeat(self.weights[:1], len(times), axis=0)
        stages, tau = self.locate(times)
        start, end = self.weights[stages], self.weights[stages + 1]
        tau = tau[:, None]
        if self.interpolation == "linear":
            return (1.0 - tau) * start + tau * end
        # Cubic Hermite basis on each stage: exactly (1, 0, 0, 0) at τ = 0 and (0, 0, 1, 0)
        # at τ = 1, so keyframes are met exactly.
        spans = np.array([float(self.times[s + 1] - self.times[s]) for s in stages])[:, None]
        t2, t3 = tau * tau, tau * tau * tau
        h00 = 2 * t3 - 3 * t2 + 1
        h10 = t3 - 2 * t2 + tau
        h01 = -2 * t3 + 3 * t2
        h11 = t3 - t2
        return (h00 * start + h01 * end
                + spans * (h10 * self._slopes[stages] + h11 * self._slopes[stages + 1]))


def _pchip_slopes(times, weights) -> np.ndarray:
    """(K, J) Fritsch–Carlson slopes, 1/s, at the keyframes (zero at local extrema)."""
    if len(times) < 2:
        return np.zeros_like(weights)
    from scipy.interpolate import PchipInterpolator

    knots = np.array([float(t) for t in times])
    with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
        derivative = PchipInterpolator(knots, weights, axis=0).derivative()
        slopes = derivative(knots)
    return np.nan_to_num(slopes)
