"""The voice's pitch and level over time: what marks a pitch accent in a recording.

:func:`voice_contour` tracks the fundamental frequency with YIN (de Cheveigné & Kawahara
2002, "YIN, a fundamental frequency estimator for speech and music": the cumulative mean
normalised difference function, its first dip under a threshold, refined by a parabola)
and the level as RMS dB, every :data:`HOP_S` over windows of :data:`WINDOW_S`. The
difference function of every frame comes from FFT correlations of a block of frames at
once (numpy), so an hour of speech is a few seconds of work, in bounded memory.

Written here rather than taken from a library: librosa's ``yin`` compiles with numba on
its first call in a process (about a minute on two cores, measured), longer than the
compile it would serve; pyworld ships no wheel.

Used by the head's motion (:mod:`lipscript.motion.head`): a word whose stressed vowel
carries a pitch peak above its phrase nods and raises the brows (Graf et al. 2002,
"Visual prosody": the head and brows move with the pitch accents).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: The rate the sound is analysed at, Hz (a voice's F0 and first harmonics are far below).
RATE = 16000
#: Frame step and window, s: 40 ms holds two periods of the lowest F0 tracked.
HOP_S = 0.01
WINDOW_S = 0.04
#: The range of F0 tracked, Hz: low male to high female and child speech.
F0_MIN = 60.0
F0_MAX = 500.0
#: YIN's absolute threshold on the normalised difference (the paper's 0.1–0.15); a frame
#: whose deepest dip stays above :data:`UNVOICED_DIP` is unvoiced.
THRESHOLD = 0.15
UNVOICED_DIP = 0.35
#: Frames more than this far below the recording's loud level (its 95th percentile) are
#: silence, dB: no pitch is read there.
SILENCE_DB = 35.0
#: Frames per FFT block (bounds the memory: a block is BLOCK x 2048 complex values).
BLOCK = 1024


@dataclass(frozen=True)
class VoiceContour:
    """The voice over time: ``times`` (F,) s, the frames' centres; ``f0`` (F,) Hz, NaN
    where the frame is unvoiced or silent; ``level`` (F,) dB RMS (re full scale)."""

    times: np.ndarray
    f0: np.ndarray
    level: np.ndarray

    def window(self, start: float, end: float) -> slice:
        """The frames whose centres lie in [start, end] s."""
        low, high = np.searchsorted(self.times, [start, end], side="left")
        return slice(int(low), int(max(high, low)))


def voice_contour(samples: np.ndarray, rate: int = RATE) -> VoiceContour:
    """The pitch and level of ``samples`` (n,) (int16 or float in [-1, 1]) at ``rate`` Hz."""
    x = np.asarray(samples)
    x = x.astype(np.float64) / 32768.0 if x.dtype == np.int16 else x.astype(np.float64)
    hop, window = int(round(HOP_S * rate)), int(round(WINDOW_S * rate))
    lag_min, lag_max = int(rate / F0_MAX), int(np.ceil(rate / F0_MIN))
    count = max(0, (len(x) - window - lag_max) // hop + 1)
    times = (np.arange(count) * hop + window / 2) / rate
    if count == 0:
        empty = np.zeros(0)
        return VoiceContour(empty, empty, empty)
    f0 = np.full(count, np.nan)
    level = np.empty(count)
    span = window + lag_max
    size = 1 << int(np.ceil(np.log2(span + window)))
    squares = np.concatenate([[0.0], np.cumsum(x * x)])
    for first in range(0, count, BLOCK):
        starts = np.arange(first, min(first + BLOCK, count)) * hop
        frames = x[starts[:, None] + np.arange(span)]  # (B, W + lag_max)
        level[first:first + len(starts)] = 10 * np.log10(
            np.mean(frames[:, :window] ** 2, axis=1) + 1e-12)
        f0[first:first + len(starts)] = _yin(frames, starts, squares, window, lag_min,
                                             lag_max, size, rate)
    loud = np.percentile(level, 95)
    f0[level < loud - SILENCE_DB] = np.nan
    return VoiceContour(times, f0, level)


def _yin(frames, starts, squares, window, lag_min, lag_max, size, rate) -> np.ndarray:
    """(B,) F0 Hz (NaN: unvoiced) of ``frames`` (B, W + lag_max) starting at sample
    ``starts`` (B,), from ``squares`` (n + 1,) the signal's cumulative sum of squares."""
    head = np.fft.rfft(frames[:, :window], size)
    whole = np.fft.rfft(frames, size)
    # r(τ) = Σ_{j<W} x_j x_{j+τ}, for τ = 0 .. lag_max.
    cross = np.fft.irfft(np.conj(head) * whole, size)[:, :lag_max + 1]
    lags = np.arange(lag_max + 1)
    energy_head = squares[starts + window] - squares[starts]  # Σ_{j<W} x_j²
    shifted = squares[starts[:, None] + lags + window] - squares[starts[:, None] + lags]
    difference = np.maximum(energy_head[:, None] + shifted - 2.0 * cross, 0.0)  # d(τ)
    running = np.cumsum(difference[:, 1:], axis=1)
    normalised = np.ones_like(difference)
    with np.errstate(divide="ignore", invalid="ignore"):
        normalised[:, 1:] = np.where(running > 0, difference[:, 1:] * lags[1:] / running, 1.0)
    band = normalised[:, lag_min:lag_max]  # lags lag_min .. lag_max - 1
    # The first lag under the threshold, then down to the bottom of its dip.
    below = band < THRESHOLD
    has = below.any(axis=1)
    lag = np.where(has, below.argmax(axis=1), band.argmin(axis=1))
    rows = np.arange(len(band))
    for _ in range(band.shape[1]):
        step = (lag + 1 < band.shape[1]) & (band[rows, np.minimum(lag + 1, band.shape[1] - 1)]
                                            < band[rows, lag])
        if not step.any():
            break
        lag = lag + step
    dip = band[rows, lag]
    voiced = dip < UNVOICED_DIP
    # A parabola through the dip and its neighbours places it between samples.
    left = band[rows, np.maximum(lag - 1, 0)]
    right = band[rows, np.minimum(lag + 1, band.shape[1] - 1)]
    curvature = left - 2.0 * dip + right
    with np.errstate(divide="ignore", invalid="ignore"):
        offset = np.where(curvature > 0, 0.5 * (left - right) / curvature, 0.0)
    period = lag_min + lag + np.clip(offset, -0.5, 0.5)
    return np.where(voiced, rate / period, np.nan)


#: The contours of the last few files read, by (path, modification time, size): a
#: long-lived process (``lipc preview`` poses a script again on every edit) decodes and
#: tracks a recording once, not once per pose.
_READ: dict = {}
_KEEP = 4


def read_voice_contour(path) -> VoiceContour:
    """The pitch and level of the sound file at ``path`` (any format ffmpeg reads; errors
    as :func:`lipscript.audio.read_pcm16`'s); a file unchanged since it was last read here
    is not read again."""
    import os

    from ..audio import read_pcm16

    try:
        status = os.stat(path)
        key = (os.path.realpath(path), status.st_mtime_ns, status.st_size)
    except OSError:
        key = None
    if key is not None and key in _READ:
        return _READ[key]
    contour = voice_contour(read_pcm16(path, RATE), RATE)
    if key is not None:
        for array in (contour.times, contour.f0, contour.level):
            array.flags.writeable = False  # shared by every caller
        while len(_READ) >= _KEEP:
            _READ.pop(next(iter(_READ)))
        _READ[key] = contour
    return contour
