"""Keyframe interpolation: node positions at any time from the keyframe poses.

Two models, both passing exactly through every keyframe:

- ``linear`` (the default) is the thesis's eq. 24 (Liu 2005, §5.1): between keyframes Pa
  and Pb, node by node, ``P = (1 − t) Pa + t Pb`` with ``t`` the fraction of the stage
  elapsed.
- ``smooth`` is a monotone piecewise-cubic Hermite interpolant (Fritsch & Carlson 1980, the
  PCHIP slopes of :class:`scipy.interpolate.PchipInterpolator`), per coordinate: C¹ (no
  velocity jumps at keyframes), and monotone on every stage, so no coordinate ever leaves
  the range of its two keyframes — the lips never overshoot a plosive closure.

Times are seconds. Frame times may be given as :class:`fractions.Fraction` (the planner's
exact times); the stage and the fraction ``t`` are then located exactly, so a frame that
falls on a keyframe reproduces that keyframe's pose bit for bit.
"""

from __future__ import annotations

import bisect
from fractions import Fraction

import numpy as np

INTERPOLATIONS = ("linear", "smooth")


class Animation:
    """Node positions between keyframes.

    Parameters
    ----------
    times : (K,) increasing keyframe times, s (Fractions or floats); K ≥ 1.
    poses : (K, N, 3) float, keyframe node positions (or displacements), cm.
    interpolation : "linear" (eq. 24) or "smooth" (monotone cubic Hermite).
    """

    def __init__(self, times, poses, interpolation: str = "linear"):
        if interpolation not in INTERPOLATIONS:
            raise ValueError(f"unknown interpolation {interpolation!r}; "
                             f"expected one of {', '.join(INTERPOLATIONS)}")
        poses = np.asarray(poses, dtype=float)
        if poses.ndim != 3 or poses.shape[2] != 3 or poses.shape[0] != len(times):
            raise ValueError(f"poses must be (K, N, 3) with K = {len(times)} keyframe times, "
                             f"got {poses.shape}")
        self.times = [_exact(t) for t in times]
        if any(b <= a for a, b in zip(self.times, self.times[1:])):
            raise ValueError("keyframe times must increase strictly")
        self.poses = poses
        self.interpolation = interpolation
        self._slopes = _pchip_slopes(self.times, poses) if interpolation == "smooth" else None

    @property
    def duration(self):
        return self.times[-1] - self.times[0]

    def locate(self, at):
        """Stage index (F,) int and stage fraction t (F,) float in [0, 1] for times ``at``.

        Times outside the keyframes are clamped to the first / last pose.
        """
        count = len(self.times)
        stages = np.zeros(len(at), dtype=np.int64)
        fractions = np.zeros(len(at))
        if count == 1:
            return stages, fractions
        for i, time in enumerate(at):
            time = _exact(time)
            if time <= self.times[0]:
                stage, t = 0, 0.0
            elif time >= self.times[-1]:
                stage, t = count - 2, 1.0
            else:
                stage = bisect.bisect_right(self.times, time) - 1
                start, end = self.times[stage], self.times[stage + 1]
                t = float((time - start) / (end - start))
            stages[i], fractions[i] = stage, t
        return stages, fractions

    def at(self, times) -> np.ndarray:
        """(F, N, 3) positions at the given times (s)."""
        stages, t = self.locate(list(times))
        if len(self.times) == 1:
            return np.repeat(self.poses[:1], len(stages), axis=0)
        start, end = self.poses[stages], self.poses[stages + 1]
        t = t[:, None, None]
        if self.interpolation == "linear":
            return (1.0 - t) * start + t * end
        # Cubic Hermite basis on each stage; exactly (1, 0, 0, 0) at t = 0 and (0, 0, 1, 0)
        # at t = 1, so keyframes are reproduced exactly.
        spans = np.array([float(self.times[s + 1] - self.times[s]) for s in stages])
        spans = spans[:, None, None]
        t2, t3 = t * t, t * t * t
        h00 = 2 * t3 - 3 * t2 + 1
        h10 = t3 - 2 * t2 + t
        h01 = -2 * t3 + 3 * t2
        h11 = t3 - t2
        return (h00 * start + h01 * end
                + spans * (h10 * self._slopes[stages] + h11 * self._slopes[stages + 1]))


def _exact(time):
    if isinstance(time, Fraction):
        return time
    if isinstance(time, (int, np.integer)):
        return Fraction(int(time))
    return Fraction(float(time))


def _pchip_slopes(times, poses) -> np.ndarray:
    """(K, N, 3) Fritsch–Carlson slopes, cm/s, at the keyframes (zero at local extrema)."""
    if len(times) < 2:
        return np.zeros_like(poses)
    from scipy.interpolate import PchipInterpolator

    knots = np.array([float(t) for t in times])
    shape = poses.shape
    interpolant = PchipInterpolator(knots, poses.reshape(shape[0], -1), axis=0)
    derivative = interpolant.derivative()
    slopes = np.vstack([derivative(knots[:-1]), derivative(knots[-1:])])
    return slopes.reshape(shape)


def interpolate(times, poses, at, interpolation: str = "linear") -> np.ndarray:
    """(F, N, 3) positions at times ``at`` from keyframes (``times`` (K,), ``poses`` (K, N, 3))."""
    return Animation(times, poses, interpolation).at(at)
