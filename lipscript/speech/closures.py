"""Where the lips close in synthesised speech: the acoustic closures of its stops and the
ends of its /m/ murmurs, found in the audio.

espeak-ng's PHONEME event for a voiceless stop marks its burst: the closure's silence lies
at the end of the phone before it. For a voiced stop after a vowel the event marks the
closure's start, and its voicing goes on through the closure. Both are found in the same
way: the sound's level in the 1–8 kHz band (where a closed mouth lets through almost
nothing, voiced or not) in 5 ms windows every millisecond; the closure is the run of levels
:data:`SILENCE_DB` below the speech's loud level that ends nearest the event, the burst
where the level rises out of it. An /m/'s murmur ends where the band's level rises fastest
into the phone after it.

Used by ``lipc say`` (:mod:`lipscript.talk` puts each stop's closure on its silence) and
by the tests and ``benchmarks/sync.py``, which measure the lips against it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: The band whose energy tells a closed mouth, Hz.
BAND = (1000.0, 8000.0)
#: Analysis window and step, s.
WINDOW, STEP = 0.005, 0.001
#: A closure's level lies this far below the speech's loud level (its 95th percentile), and
#: within this much of the quietest level near the stop, dB: where the voice's closure is
#: true silence the run is the silence, not the fading vowel before it; where a breathy
#: voice or voicing fills it (-50 to -70 dB), the run still holds all of it.
SILENCE_DB = 25.0
#: Where the quietest level near a stop is looked for: from this long before its event to
#: :data:`BURST_AFTER` after it, s.
QUIET_BEFORE = 0.08
#: Dips of a closure's level above the threshold this short are inside it (voicing
#: pulses), s.
BRIDGE = 0.004
#: The shortest closure, s.
SHORTEST = 0.008
#: How far from the stop's event the closure may end, s: espeak-ng's voiceless stops burst
#: at about their event, its voiced ones up to their phone's end.
BURST_BEFORE, BURST_AFTER = 0.03, 0.08
#: The least rise in level that ends a murmur, dB.
MURMUR_RISE = 6.0

STOPS = ("P", "B", "T", "D", "K", "G")
BILABIAL_STOPS = ("P", "B")


@dataclass(frozen=True)
class Closure:
    """A stop's closure in the sound: ``phone`` its index in the speech's phones,
    ``symbol`` (ARPAbet), ``onset`` where the silence starts (s; None where it runs into a
    pause: the closure's start is not heard) and ``burst`` where it ends (s)."""

    phone: int
    symbol: str
    onset: float | None
    burst: float


@dataclass(frozen=True)
class Murmur:
    """An /m/ before a sound the lips open for: ``phone`` its index, ``end`` (s) where the
    murmur ends (the band's level rises fastest)."""

    phone: int
    end: float


def band_level(samples: np.ndarray, rate: int) -> np.ndarray:
    """(n,) the 1–8 kHz band's level, dB (re full scale), of ``samples`` ((N,) int16 or
    float in [-1, 1] at ``rate`` Hz) in :data:`WINDOW` windows centred every
    :data:`STEP` (element k at k ms)."""
    samples = np.asarray(samples)
    x = samples.astype(float) / (32768.0 if samples.dtype.kind in "iu" else 1.0)
    y = _band_passed(x, rate) if len(x) > 30 else np.zeros_like(x)
    power = np.concatenate([[0.0], np.cumsum(y * y)])
    half = int(round(WINDOW * rate / 2))
    centres = np.round(np.arange(0, len(x) / rate, STEP) * rate).astype(np.int64)
    lo, hi = np.clip(centres - half, 0, len(x)), np.clip(centres + half, 0, len(x))
    mean = (power[hi] - power[lo]) / np.maximum(hi - lo, 1)
    return 10.0 * np.log10(mean + 1e-12)


#: The band filter's order: a Butterworth band-pass of :data:`BAND`, run forwards and
#: backwards (zero phase).
ORDER = 4
#: Silence added after the signal before its FFT, s: the filter's response dies out in it,
#: so the circular convolution does not wrap the end onto the start.
FILTER_PAD = 0.05


def _band_passed(x: np.ndarray, rate: int) -> np.ndarray:
    """(N,) ``x`` ((N,) float at ``rate`` Hz) through :data:`ORDER`'s digital Butterworth
    band-pass of :data:`BAND` (the bilinear transform's, as a filter design makes it)
    forwards and backwards: the gain |H|^2 applied to its spectrum (one FFT; what a
    forward-backward IIR filter does but at the ends, where it pads). NumPy's FFT, not
    scipy.signal, whose import alone cost ``lipc align`` a third of its CPU time."""
    low, high = BAND[0], min(BAND[1], 0.45 * rate)
    size = _fast_length(len(x) + 2 * int(FILTER_PAD * rate))
    frequency = np.fft.rfftfreq(size, 1.0 / rate)
    # The analog frequencies the bilinear transform maps these to (pre-warped).
    omega = 2.0 * rate * np.tan(np.pi * np.minimum(frequency, 0.4999 * rate) / rate)
    edges = 2.0 * rate * np.tan(np.pi * np.array([low, high]) / rate)
    with np.errstate(divide="ignore"):
        ratio = np.abs(omega ** 2 - edges[0] * edges[1]) / ((edges[1] - edges[0]) * omega)
    gain = 1.0 / (1.0 + ratio ** (2 * ORDER))   # |H|^2 of the band-pass, 0 at DC
    return np.fft.irfft(np.fft.rfft(x, size) * gain, size)[:len(x)]


def _fast_length(n: int) -> int:
    """The least length >= ``n`` whose only prime factors are 2, 3 and 5 (a fast FFT):
    ``scipy.fft.next_fast_len(n, real=True)``, without that import's 0.3 s."""
    best = 1 << int(np.ceil(np.log2(max(n, 1))))
    fives = 1
    while fives < best:
        threes = fives
        while threes < best:
            twos = threes * (1 << max(int(np.ceil(np.log2(n / threes))), 0))
            best = min(best, twos)
            threes *= 3
        fives *= 5
    return best


def _runs(mask: np.ndarray) -> np.ndarray:
    """(R, 2) [first, past-last) index of each run of True in ``mask``, runs apart by
    under :data:`BRIDGE` joined."""
    edges = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    if len(starts) == 0:
        return np.zeros((0, 2), dtype=np.int64)
    keep = np.concatenate([[True], starts[1:] - ends[:-1] > round(BRIDGE / STEP)])
    return np.stack([starts[keep], np.concatenate([ends[:-1][keep[1:]], ends[-1:]])], axis=1)


def _loud(level: np.ndarray, phones) -> float:
    """The speech's loud level, dB: the 95th percentile over the spoken phones."""
    spoken = np.zeros(len(level), dtype=bool)
    for p in phones:
        if p.phone is not None:
            spoken[int(round(p.start / STEP)):int(round(p.end / STEP))] = True
    return float(np.percentile(level[spoken] if spoken.any() else level, 95))


def closures(speech, symbols=STOPS, level: np.ndarray | None = None) -> list[Closure]:
    """The acoustic closure of every stop of ``speech`` (a
    :class:`~lipscript.speech.synth.Speech`) whose symbol is in ``symbols`` and whose
    closure is found: the quiet run whose end is nearest its event (:data:`SILENCE_DB`), ending from
    :data:`BURST_BEFORE` before it to :data:`BURST_AFTER` after it (not past the next
    phone's start)."""
    level = band_level(speech.samples, speech.sample_rate) if level is None else level
    phones = speech.phones
    loud = _loud(level, phones) - SILENCE_DB
    pause = np.zeros(len(level) + 1, dtype=bool)
    for p in phones:
        if p.phone is None:
            pause[int(round(p.start / STEP)):int(round(p.end / STEP)) + 1] = True
    pause[0] = True  # before the first sound
    found = []
    for index, p in enumerate(phones):
        if p.phone is None or p.phone.symbol not in symbols:
            continue
        event = round(p.start / STEP)
        latest = min(round((p.start + BURST_AFTER) / STEP), round(p.end / STEP))
        lo = max(event - round(QUIET_BEFORE / STEP), 0)
        hi = min(event + round(BURST_AFTER / STEP), len(level))
        if hi <= lo:
            continue
        quiet = min(loud, float(level[lo:hi].min()) + SILENCE_DB)
        # The runs below the threshold in reach: from the quiet window back to the phone
        # before the stop's start, so that a long closure is found whole.
        first_reach = max(round(phones[index - 1].start / STEP) if index else 0, 0)
        runs = _runs(level[first_reach:hi] < quiet) + first_reach
        near = runs[(runs[:, 1] >= event - round(BURST_BEFORE / STEP))
                    & (runs[:, 1] <= latest)
                    & (runs[:, 1] - runs[:, 0] >= round(SHORTEST / STEP))]
        if not len(near):
            continue
        first, past = near[np.argmin(np.abs(near[:, 1] - event))]
        heard = not (pause[first:past].any() or first == first_reach and index
                     and phones[index - 1].phone is None)
        # A window centred on a sample hears the sound half a window away: the quiet run
        # is that much shorter than the silence at each end.
        edge = round(WINDOW / 2 / STEP)
        onset = (first - edge) * STEP if heard else None
        found.append(Closure(index, p.phone.symbol, onset, (past + edge) * STEP))
    return found


def murmurs(speech, level: np.ndarray | None = None) -> list[Murmur]:
    """The end of every /m/ murmur of ``speech`` followed by a phone the lips open for (not
    a bilabial, nor a pause): where the band's level, over 10 ms, rises fastest from the
    murmur's second half to 40 ms into the next phone, when it rises by
    :data:`MURMUR_RISE` dB at least."""
    level = band_level(speech.samples, speech.sample_rate) if level is None else level
    phones = speech.phones
    found = []
    lag = 5
    for index, (p, after) in enumerate(zip(phones, phones[1:])):
        if p.phone is None or p.phone.symbol != "M" or after.phone is None \
                or after.phone.symbol in ("M", "P", "B"):
            continue
        first = round((p.start + 0.5 * (p.end - p.start)) / STEP)
        last = min(round(min(after.start + 0.04, after.end) / STEP), len(level) - lag - 1)
        if last <= first:
            continue
        k = np.arange(first, last + 1)
        rise = level[k + lag] - level[k - lag]
        best = int(np.argmax(rise))
        if rise[best] >= MURMUR_RISE:
            found.append(Murmur(index, k[best] * STEP))
    return found


def word_onsets(speech, level: np.ndarray | None = None) -> np.ndarray:
    """(W,) where each word of ``speech`` starts in its sound, s: its first phone's start
    (espeak-ng's event), or for a word that starts with a stop whose closure is heard, the
    closure's onset — the acoustic truth an aligner's word onsets are measured against
    (espeak-ng's event for a voiceless stop marks its burst, after the closure's
    silence). NaN for a word with no phone."""
    onsets = np.full(len(speech.words), np.nan)
    firsts: dict = {}
    for index, p in enumerate(speech.phones):
        if p.phone is not None and p.word is not None and p.word not in firsts:
            firsts[p.word] = index
            onsets[p.word] = p.start
    heard = {c.phone: c.onset for c in closures(speech, level=level) if c.onset is not None}
    phones = speech.phones
    for word, index in firsts.items():
        if index in heard:
            # After another stop ("lipscript today") the one silence is both stops'
            # closures: this word's starts no earlier than the stop before it.
            before = phones[index - 1] if index else None
            floor = before.start if before is not None and before.phone is not None \
                and before.phone.symbol in STOPS else -np.inf
            onsets[word] = max(heard[index], floor)
    return onsets


#: Where a word after a pause starts in its sound (:func:`quiet_spans`): the band's level
#: is quiet :data:`SILENCE_DB` below the loud level of the :data:`CONTEXT` s around and
#: within :data:`SILENCE_DB` of its floor (its 5th percentile), as :func:`closures` finds a
#: closure's silence (a murmur or a breathy fricative's tail is not silence), but never
#: within :data:`ABOVE_FLOOR` dB of the floor (in 10 dB noise the floor, the noise, lies
#: above the loud level less 25 dB).
CONTEXT = 0.5
ABOVE_FLOOR = 6.0
#: Quiet runs shorter than this are dips within speech, s.
SHORTEST_QUIET = 0.02


def quiet_spans(samples: np.ndarray, rate: int, start: float, end: float
                ) -> np.ndarray:
    """(R, 2) the quiet runs (s, from the recording's start) between ``start`` and ``end``
    s of ``samples`` ((N,) int16 or float in [-1, 1] at ``rate`` Hz), each at least
    :data:`SHORTEST_QUIET` s long: where the 1–8 kHz band's level (:func:`band_level`)
    lies :data:`SILENCE_DB` below the loud level of the :data:`CONTEXT` s around (its
    95th percentile) and within :data:`SILENCE_DB` of its floor (5th percentile), or at
    least within :data:`ABOVE_FLOOR` dB of the floor. Only that stretch is filtered, so a
    long recording costs no more per word than a short one."""
    first = max(int((start - CONTEXT) * rate), 0)
    last = min(int((end + CONTEXT) * rate), len(samples))
    if last - first < 2 * round(WINDOW * rate):
        return np.zeros((0, 2))
    level = band_level(samples[first:last], rate)
    offset = first / rate
    loud, floor = np.percentile(level, [95, 5])
    quiet = level < max(min(loud - SILENCE_DB, floor + SILENCE_DB), floor + ABOVE_FLOOR)
    lo = max(int(round((start - offset) / STEP)), 0)
    hi = min(int(round((end - offset) / STEP)), len(level))
    if hi <= lo:
        return np.zeros((0, 2))
    runs = _runs(quiet[lo:hi]) + lo
    runs = runs[runs[:, 1] - runs[:, 0] >= round(SHORTEST_QUIET / STEP)]
    # A window centred on a sample hears sound half a window away: the run is that much
    # shorter than the silence at each end (as :func:`closures` counts it).
    edge = round(WINDOW / 2 / STEP)
    return (runs + np.array([-edge, edge])) * STEP + offset
