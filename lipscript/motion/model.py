"""The poses stage: a planned timeline and a solved library -> :class:`Motion`.

A :class:`Motion` is what passes from posing to rendering and export: the frame times, a
weight vector per frame over a fixed :class:`~.basis.PoseBasis`, and the curves that
produced them (to sample other instants: a still, dense measurement). Node positions are
``basis.rest + Σ_j w_j D_j``; nothing downstream needs the script or its file.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from .basis import PoseBasis, library_basis
from .curves import KeyframeCurves
from .keyframes import keyframe_weights

from ..options import DEFAULT_BLINK, DEFAULT_INTERPOLATION, INTERPOLATIONS


@dataclass(frozen=True, eq=False)
class Motion:
    """Weight curves sampled at the output frames.

    times : (F,) exact frame times, s (Fractions).
    weights : (F, J) float, one weight vector per frame.
    basis : the J columns (and the rest pose) the weights blend.
    frame_rate : frames per second, exact.
    interpolation : the model's name.
    curves : the model; ``curves.at(times)`` gives (len(times), J) weights at any times.
    keyframe_weights : (K, J) the timeline's keyframe poses as weights.
    """

    times: tuple
    weights: np.ndarray
    basis: PoseBasis
    frame_rate: Fraction
    interpolation: str
    curves: object
    keyframe_weights: np.ndarray

    @property
    def frame_count(self) -> int:
        return len(self.times)

    @property
    def names(self) -> tuple:
        """The J column names."""
        return self.basis.names

    def positions(self, start: int = 0, stop: int | None = None) -> np.ndarray:
        """(F', N, 3) node positions, cm, of frames ``start:stop``."""
        return self.basis.positions(self.weights[start:stop])

    def weights_at(self, times) -> np.ndarray:
        """(len(times), J) weights at any times, s (Fractions for exactness)."""
        return self.curves.at(list(times))

    def positions_at(self, times) -> np.ndarray:
        """(len(times), N, 3) node positions, cm, at any times."""
        return self.basis.positions(self.weights_at(times))

    def keyframe_positions(self) -> np.ndarray:
        """(K, N, 3) node positions of the keyframes' own poses."""
        return self.basis.positions(self.keyframe_weights)


def pose(timeline, solved, interpolation: str = DEFAULT_INTERPOLATION,
         parameters=None) -> Motion:
    """The motion of ``timeline`` on ``solved`` (a :class:`~lipscript.viseme.SolvedLibrary`)
    under ``interpolation`` (one of :data:`INTERPOLATIONS`). ``parameters``: the speech
    model's (:func:`~.speech.load_parameters`; default: the built-in file). The eyes blink
    (:mod:`.blink`) unless the timeline's ``@blink`` is ``off``."""
    if interpolation not in INTERPOLATIONS:
        raise ValueError(f"unknown interpolation {interpolation!r}; "
                         f"expected one of {', '.join(INTERPOLATIONS)}")
    basis = library_basis(solved)
    keys = keyframe_weights(timeline, basis, solved.library)
    if interpolation == "speech":
        from .speech import SpeechCurves, load_parameters

        curves = SpeechCurves(timeline, keys, basis, solved.face,
                              parameters if parameters is not None else load_parameters())
        basis = curves.basis
        # The keyframes' own poses, over the extended basis (no closure correction).
        keys = np.hstack([keys, np.zeros((len(keys), basis.column_count - keys.shape[1]))])
    else:
        times = [k.time for k in timeline.keyframes]
        curves = KeyframeCurves(times, keys, interpolation)
    if (getattr(timeline, "blink", None) or DEFAULT_BLINK) == "on":
        # Blinks: two more columns and their weights on a fixed schedule (.blink).
        from .blink import NAMES, BlinkingCurves, blink_basis

        basis = basis.extended(NAMES, blink_basis(solved.face))
        curves = BlinkingCurves(curves, float(timeline.duration))
        keys = np.hstack([keys, np.zeros((len(keys), len(NAMES)))])
    frame_times = tuple(timeline.frame_times())
    return Motion(frame_times, curves.at(frame_times), basis, timeline.frame_rate,
                  interpolation, curves, keys)
