"""The poses stage: a planned timeline and a solved library -> :class:`Motion`.

A :class:`Motion` is what passes from posing to rendering and export: the frame times, a
weight vector per frame over a fixed :class:`~.basis.PoseBasis`, and the curves that
produce them (to sample other instants: a still, dense measurement). Node positions are
``basis.rest + Σ_j w_j D_j``; nothing downstream needs the script or its file.

The frames are evaluated when asked for, a chunk at a time (:meth:`Motion.weight_chunks`,
:meth:`Motion.frame_weights`): posing an hours-long script holds its curves (a few numbers
per keyframe), never a table of every frame, and a still evaluates only its instant.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction
from functools import cached_property

import numpy as np

from .basis import PoseBasis, library_basis
from .curves import KeyframeCurves
from .keyframes import keyframe_weights

from ..options import (DEFAULT_BLINK, DEFAULT_BROWS, DEFAULT_GAZE, DEFAULT_HEAD,
                       DEFAULT_INTERPOLATION, INTERPOLATIONS)
from .rigid import CHANNELS, still


#: Frames evaluated at once by :meth:`Motion.weight_chunks`: bounds memory to
#: chunk × J floats (plus the model's own per-chunk work) whatever the duration.
WEIGHT_CHUNK = 2048


class FrameTimes(Sequence):
    """The exact times k / ``rate`` (s, Fractions) of frames k = 0 … ``count`` − 1, made
    when read: a sequence of any length in constant memory."""

    def __init__(self, count: int, rate: Fraction):
        self.count, self.rate = int(count), Fraction(rate)

    def __len__(self) -> int:
        return self.count

    def __getitem__(self, index):
        if isinstance(index, slice):  # k / (n / d) = k d / n, made in one step
            n, d = self.rate.numerator, self.rate.denominator
            return [Fraction(k * d, n) for k in range(*index.indices(self.count))]
        k = range(self.count)[index]  # negative indices and IndexError as a tuple's
        return Fraction(k) / self.rate

    def __iter__(self):
        return (Fraction(k) / self.rate for k in range(self.count))

    def __eq__(self, other):
        if isinstance(other, FrameTimes):
            return (self.count, self.rate) == (other.count, other.rate)
        if isinstance(other, (tuple, list)):
            return len(other) == self.count and all(a == b for a, b in zip(self, other))
        return NotImplemented

    def __repr__(self) -> str:
        return f"FrameTimes({self.count}, {self.rate})"


@dataclass(frozen=True, eq=False)
class Motion:
    """Weight curves and the output frames they are sampled at.

    times : (F,) exact frame times, s (Fractions; a :class:`FrameTimes`, made when read).
    basis : the J columns (and the rest pose) the weights blend.
    frame_rate : frames per second, exact.
    interpolation : the model's name.
    curves : the model; ``curves.at(times)`` gives (len(times), J) weights at any times.
    keyframe_weights : (K, J) the timeline's keyframe poses as weights.
    rigid_curves : the head and gaze model (:class:`~.head.HeadMotion`):
        ``rigid_curves.at(times)`` gives (len(times), 5) degrees, a row of
        :data:`~.rigid.CHANNELS` per instant; None: a still head looking ahead.

    The frames' weights are evaluated when asked for: :meth:`weight_chunks` (in chunks:
    what rendering, measuring and export use), :meth:`frame_weights` (a range), and
    :attr:`weights` (all F at once, kept: for short motions and tests); the rigid rows
    likewise (:meth:`frame_rigid`, :meth:`frame_chunks` with the weights, :attr:`rigid`).
    """

    times: Sequence
    basis: PoseBasis
    frame_rate: Fraction
    interpolation: str
    curves: object
    keyframe_weights: np.ndarray
    rigid_curves: object = None

    @property
    def frame_count(self) -> int:
        return len(self.times)

    @cached_property
    def weights(self) -> np.ndarray:
        """(F, J) float, one weight vector per frame (all of them, evaluated once and kept:
        F × J floats; long motions use :meth:`weight_chunks`)."""
        return self.frame_weights(0, self.frame_count)

    def frame_weights(self, start: int = 0, stop: int | None = None) -> np.ndarray:
        """(stop − start, J) the weights of frames ``start:stop``."""
        stop = self.frame_count if stop is None else min(stop, self.frame_count)
        if "weights" in self.__dict__:
            return self.__dict__["weights"][start:stop]
        times = self.times[start:stop]
        if not times:
            return np.zeros((0, self.basis.column_count))
        return np.asarray(self.curves.at(times), dtype=float)

    def weight_chunks(self, chunk: int = WEIGHT_CHUNK):
        """Yield (first frame index, (n, J) weights) over every frame in order, ``chunk``
        frames at a time (memory bounded by the chunk, not the duration)."""
        for start in range(0, self.frame_count, chunk):
            yield start, self.frame_weights(start, start + chunk)

    @cached_property
    def rigid(self) -> np.ndarray:
        """(F, 5) degrees, the rigid row of every frame (evaluated once and kept)."""
        return self.frame_rigid(0, self.frame_count)

    def frame_rigid(self, start: int = 0, stop: int | None = None) -> np.ndarray:
        """(stop − start, 5) the rigid rows (:data:`~.rigid.CHANNELS`, deg) of frames
        ``start:stop``."""
        stop = self.frame_count if stop is None else min(stop, self.frame_count)
        if "rigid" in self.__dict__:
            return self.__dict__["rigid"][start:stop]
        return self.rigid_at(self.times[start:stop])

    def rigid_at(self, times) -> np.ndarray:
        """(len(times), 5) the rigid rows, deg, at any times, s."""
        times = list(times)
        if self.rigid_curves is None or not times:
            return still(len(times))
        return np.asarray(self.rigid_curves.at(times), dtype=float).reshape(len(times), len(CHANNELS))

    def frame_chunks(self, chunk: int = WEIGHT_CHUNK):
        """Yield (first frame index, (n, J) weights, (n, 5) rigid rows) over every frame in
        order, ``chunk`` frames at a time."""
        for start in range(0, self.frame_count, chunk):
            yield start, self.frame_weights(start, start + chunk), self.frame_rigid(start, start + chunk)

    @property
    def names(self) -> tuple:
        """The J column names."""
        return self.basis.names

    def positions(self, start: int = 0, stop: int | None = None) -> np.ndarray:
        """(F', N, 3) node positions, cm, of frames ``start:stop``."""
        return self.basis.positions(self.frame_weights(start, stop))

    def weights_at(self, times) -> np.ndarray:
        """(len(times), J) weights at any times, s (Fractions for exactness)."""
        return self.curves.at(list(times))

    def positions_at(self, times) -> np.ndarray:
        """(len(times), N, 3) node positions, cm, at any times."""
        return self.basis.positions(self.weights_at(times))

    def keyframe_positions(self) -> np.ndarray:
        """(K, N, 3) node positions of the keyframes' own poses."""
        return self.basis.positions(self.keyframe_weights)


def _voice_contour(timeline):
    """The pitch and level of the timeline's recording (:mod:`lipscript.speech.pitch`), or
    None without one or when the head does not move. A file that cannot be read is left
    out here: the compile's own check of the sound reports it."""
    sound = getattr(timeline, "sound", None)
    still = (getattr(timeline, "head", None) or DEFAULT_HEAD) == "still"
    browless = (getattr(timeline, "brows", None) or DEFAULT_BROWS) == "off"
    if sound is None or (still and browless):
        return None
    from ..audio import AudioError
    from ..speech.pitch import read_voice_contour

    try:
        return read_voice_contour(sound)
    except AudioError:
        return None


def pose(timeline, solved, interpolation: str = DEFAULT_INTERPOLATION,
         parameters=None) -> Motion:
    """The motion of ``timeline`` on ``solved`` (a :class:`~lipscript.viseme.SolvedLibrary`)
    under ``interpolation`` (one of :data:`INTERPOLATIONS`). ``parameters``: the speech
    model's (:func:`~.speech.load_parameters`; default: the built-in file). The eyes blink
    (:mod:`.blink`) unless the timeline's ``@blink`` is ``off``, the upper lids following
    the eyes down under ``@gaze camera``; the brows rise on accents
    (:mod:`.brows`, a ``brows.raise`` column) unless its ``@brows`` is ``off``; the head
    and eyes move as its ``@head`` and ``@gaze`` say (:mod:`.head`: the rigid rows)."""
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
        keys = curves.keyframe_weights(keys)
    else:
        times = [k.time for k in timeline.keyframes]
        curves = KeyframeCurves(times, keys, interpolation)
    from .head import HeadMotion
    from .rigid import head_pivot

    contour = _voice_contour(timeline)
    rigid = HeadMotion(timeline, getattr(timeline, "head", None) or DEFAULT_HEAD,
                       getattr(timeline, "gaze", None) or DEFAULT_GAZE, head_pivot(solved.face),
                       contour)
    if (getattr(timeline, "blink", None) or DEFAULT_BLINK) == "on":
        # Blinks: two more columns and their weights on a fixed schedule (.blink); under
        # @gaze camera the upper lids also follow the eyes' downward pitch in the head.
        from .blink import NAMES, BlinkingCurves, LidFollow, blink_basis

        columns = blink_basis(solved.face)
        basis = basis.extended(NAMES, columns)
        following = rigid.gaze == "camera"
        curves = BlinkingCurves(curves, float(timeline.duration),
                                gaze=rigid.eye_angles if following else None,
                                lids=LidFollow(solved.face, columns) if following else None)
        keys = np.hstack([keys, np.zeros((len(keys), len(NAMES)))])
    if (getattr(timeline, "brows", None) or DEFAULT_BROWS) == "on":
        # The brows: one more column and its weight from the prosody (.head, .brows).
        from .brows import NAME, brow_basis
        from .head import BrowingCurves

        basis = basis.extended((NAME,), brow_basis(solved.face))
        curves = BrowingCurves(curves, timeline, contour)
        keys = np.hstack([keys, np.zeros((len(keys), 1))])
    frame_times = FrameTimes(timeline.frame_count, timeline.frame_rate)
    return Motion(frame_times, basis, timeline.frame_rate, interpolation, curves, keys, rigid)
