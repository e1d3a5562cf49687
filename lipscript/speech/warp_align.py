"""Alignment without a language model: espeak-ng's synthesis of the transcript, warped onto
the recording (the method of aeneas).

For a language PocketSphinx has no acoustic model for (it ships US English only), the
transcript is spoken by espeak-ng in the language's voice (:mod:`.synth`: its audio, and a
WORD and a PHONEME event where each word and phone starts), both signals (at 16 kHz, with
:data:`LEAD` s of the recording's room noise before and after) are described by the same
spectral features every :data:`HOP` s (13 MFCCs and the level, librosa; each row normalised
to zero mean and unit variance over its signal, so that a voice's timbre and a channel's
colour weigh less than which sound is made), and dynamic time warping (librosa's, on cosine
distances) finds the cheapest monotone match of the synthesis's frames to the
recording's. Every word and phone event of the
synthesis is then carried through the path to the recording: a word where its first phone
lands (a stop-initial word where its closure's silence starts, found in the synthesis's
sound: :mod:`.closures`), each phone inside it likewise, so that word by word and phone by
phone the recording's times follow the warp.

Long recordings are warped twice (:func:`warp_path`): a coarse pass over frames of
:data:`COARSE_FACTOR` fine frames or more (as many as keep its matrix to
:data:`WHOLE_CELLS`) finds the path's course, then a fine pass at :data:`HOP` s runs
in stretches of about :data:`CHUNK_SECONDS` s of recording, each from where the last one
ended and with an open end over a margin past it, so memory stays bounded (a frame pair
costs 8 bytes, and one stretch's matrix at most a few million of them) and the time grows
with the recording, not its square.

The result (:class:`WarpAlignment`) keeps espeak-ng's IPA phone names beside the script's
phones the synthesiser gave them (the IPA inventory, :func:`lipscript.speech.ipa.
phones_from_espeak`, as for ``lipc say``). :mod:`lipscript.talk` makes the script.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import LipscriptError
from .lts import INSTALL_HINT

#: The rate both signals are analysed at, Hz (the aligner's and the recording's reader's).
SAMPLE_RATE = 16000
#: The fine pass's frame step and analysis window, s.
HOP, WINDOW = 0.005, 0.025
#: MFCCs per frame (the first, the level, left out: loudness differs between voices).
COEFFICIENTS = 13
#: A recording whose fine cost matrix would exceed this many cells is warped in two passes.
WHOLE_CELLS = 4_000_000
#: The coarse pass's frame step: the fine step times this, or longer for a recording so
#: long that the coarse matrix would exceed :data:`WHOLE_CELLS`.
COARSE_FACTOR = 8
#: The fine pass's stretches of recording, s, and how far past the coarse path's course
#: each one's synthesis reaches on both sides, s.
CHUNK_SECONDS, CHUNK_MARGIN = 12.0, 1.0
#: The frames of mel spectrum taken at a time (a minute of fine frames).
BLOCK_FRAMES = 12000
#: The range of the level feature below the loudest frame, dB.
LEVEL_RANGE = 60.0
#: Silence put before and after both the synthesis and the recording, s, so that either's
#: own silence at its ends has something to match (espeak-ng starts speaking at its first
#: sample, a recording may too, or after a second).
LEAD = 0.4
#: The recording's noise floor is the level its quietest windows reach (this percentile of
#: 25 ms windows, dB, kept within the range): the leads, and the whole synthesis, get seeded
#: noise at that level, so that the synthesis's silences (digital zeros) look like the
#: recording's room, not like its quietest sounds. Measured: with the synthesis left clean
#: (the leads only), 70 s of French after 20 s of -40 dB noise put 2 % of words more than
#: 50 ms off, none with it; at the 5th percentile the English recordings' median was 20 ms,
#: at the 1st 17.5 ms.
FLOOR_PERCENTILE, FLOOR_RANGE = 1.0, (-90.0, -35.0)
#: The recording is silent when its loudest 25 ms window is below this, dBFS.
SILENT_DB = -60.0
#: espeak-ng's names of events that are not sounds: a switch of language, '(en)'.
_SWITCH = "("


class WarpError(LipscriptError):
    """The recording cannot be warped onto the synthesis (silent, too short, no voice)."""


@dataclass(frozen=True)
class WarpedPhone:
    """A phone of the transcript where the recording has it: ``ipa`` espeak-ng's name of
    it, ``start``/``end`` s from the start of the recording, and ``phone`` the script's
    phone for it (:func:`lipscript.speech.ipa.phones_from_espeak`, as ``lipc say`` names
    it; one of several when espeak-ng's phoneme is several of the script's)."""

    ipa: str
    start: float
    end: float
    phone: object = None


@dataclass(frozen=True)
class WarpedWord:
    """A word of the transcript as espeak-ng read it (``text`` as written), ``index`` in
    order, ``start``/``end`` s in the recording, and its ``phones``."""

    index: int
    text: str
    start: float
    end: float
    phones: tuple[WarpedPhone, ...]


@dataclass(frozen=True)
class WarpAlignment:
    """The warped words in order, the pauses between them ((start, end) s), the recording's
    ``duration`` s, the ``voice`` the transcript was spoken with, and the ``cost``: the
    path's mean cosine distance per frame (measured: 0.06 to 0.4 for the same words in two
    espeak-ng voices, 0.40 to 0.49 for the English recordings against en-us's reading of
    their transcripts, 0.61 to 0.67 against a French sentence's; another sentence in the
    same espeak-ng voice family, 0.50): not yet a check of the transcript."""

    words: tuple[WarpedWord, ...]
    pauses: tuple[tuple[float, float], ...]
    duration: float
    voice: str
    cost: float


def _librosa():
    try:
        import librosa
    except ImportError:
        raise WarpError("error: alignment without a language model needs librosa, which is "
                        f"not installed\n  hint: {INSTALL_HINT}") from None
    return librosa


def resample(samples: np.ndarray, rate: int) -> np.ndarray:
    """(n,) int16 or float samples at ``rate`` Hz -> (m,) float32 in [-1, 1] at
    :data:`SAMPLE_RATE`."""
    from math import gcd

    from scipy.signal import resample_poly

    x = np.asarray(samples)
    x = x.astype(np.float32) / (32768.0 if x.dtype.kind in "iu" else 1.0)
    if rate != SAMPLE_RATE:
        g = gcd(int(rate), SAMPLE_RATE)
        x = resample_poly(x, SAMPLE_RATE // g, int(rate) // g).astype(np.float32)
    return x


def features(samples: np.ndarray, hop: float = HOP) -> np.ndarray:
    """(F, n) MFCCs 1..:data:`COEFFICIENTS` and the level (dB) of ``samples`` ((N,) float at
    :data:`SAMPLE_RATE`), one frame every ``hop`` s (frame k centred at k·hop), each row
    normalised to zero mean and unit variance over the signal. The mel spectrum is taken
    :data:`BLOCK_FRAMES` frames at a time (an hour's short-time spectrum whole would be
    1.5 GB), then the decibels, the cepstrum and the normalisation over all of it. (Deltas
    were tried: on the English recordings they moved word onsets by more, 85 ms median on
    one, than without.)"""
    librosa = _librosa()
    step = max(int(round(hop * SAMPLE_RATE)), 1)
    window = int(round(max(WINDOW, hop) * SAMPLE_RATE))
    n_fft = max(512, 1 << (window - 1).bit_length())
    padded = np.pad(np.asarray(samples, dtype=np.float32), n_fft // 2)  # frames centred
    count = 1 + len(samples) // step
    blocks = []
    for first in range(0, count, BLOCK_FRAMES):
        last = min(count, first + BLOCK_FRAMES)
        piece = padded[first * step:(last - 1) * step + n_fft]
        blocks.append(librosa.feature.melspectrogram(
            y=piece, sr=SAMPLE_RATE, n_fft=n_fft, hop_length=step, win_length=window,
            center=False, n_mels=40, fmin=60.0, fmax=7600.0))
    mel = np.concatenate(blocks, axis=1)
    mfcc = librosa.feature.mfcc(S=librosa.power_to_db(mel), n_mfcc=COEFFICIENTS + 1)[1:]
    # The level in dB (LEVEL_RANGE below the loudest frame at least): silence matches
    # silence, which the spectral shape alone does not tell from a quiet fricative.
    level = librosa.power_to_db(mel.sum(axis=0, keepdims=True), top_db=LEVEL_RANGE)
    stacked = np.vstack([mfcc, level])
    mean = stacked.mean(axis=1, keepdims=True)
    spread = stacked.std(axis=1, keepdims=True) + 1e-6
    return ((stacked - mean) / spread).astype(np.float64)


def _dtw(reference: np.ndarray, recording: np.ndarray, open_end: bool = False
         ) -> tuple[np.ndarray, float]:
    """(P, 2) the warping path, (reference frame, recording frame) pairs in increasing
    order, between (F, n) and (F, m) features, and its mean cost per step: librosa's DTW on
    cosine distances (which weigh a frame's spectral shape, not its loudness: on the English
    recordings 16 ms median word-onset error against 20 ms for Euclidean distances), steps
    (1, 1), (0, 1), (1, 0) of equal weight (a frame of either may repeat). From the first
    frames of both to the last of both, or with ``open_end`` to the recording's last frame
    and whichever reference frame ends the cheapest path there."""
    from scipy.spatial.distance import cdist

    librosa = _librosa()
    cost = cdist(reference.T, recording.T, "cosine")
    if not open_end:
        _, path = librosa.sequence.dtw(C=cost, backtrack=True)
        path = path[::-1].astype(np.int64)
    else:
        total, steps = librosa.sequence.dtw(C=cost, backtrack=False, return_steps=True)
        path = _backtrack(steps, int(np.argmin(total[:, -1])), cost.shape[1] - 1)
    return path, float(cost[path[:, 0], path[:, 1]].mean())


#: librosa's default steps, in the order its step matrix names them.
_STEPS = ((1, 1), (0, 1), (1, 0))


def _backtrack(steps: np.ndarray, i: int, j: int) -> np.ndarray:
    """(P, 2) the path from (0, 0) to (``i``, ``j``) that librosa's step matrix records."""
    path = [(i, j)]
    while i > 0 or j > 0:
        di, dj = _STEPS[steps[i, j]] if i > 0 and j > 0 else ((1, 0) if i > 0 else (0, 1))
        i, j = i - di, j - dj
        path.append((i, j))
    return np.array(path[::-1], dtype=np.int64)


def warp_path(reference: np.ndarray, recording: np.ndarray) -> tuple[np.ndarray, float]:
    """(P, 2) path between the reference's and the recording's samples (both at
    :data:`SAMPLE_RATE`) in fine frames (:data:`HOP`), and its mean cost per step. One
    pass where the cost matrix is small (:data:`WHOLE_CELLS`), else coarse then fine in
    stretches (the module's docstring): each stretch of recording, and :data:`CHUNK_MARGIN`
    s after it, is warped onto the reference from where the last one ended to the coarse
    path's course plus the margin, with an open end (the margin's own end is not known);
    the path is kept up to the stretch's end, and the next starts there."""
    fine_ref, fine_rec = features(reference), features(recording)
    n, m = fine_ref.shape[1], fine_rec.shape[1]
    if n * m <= WHOLE_CELLS:
        return _dtw(fine_ref, fine_rec)
    factor = max(COARSE_FACTOR, int(np.ceil(np.sqrt(n * m / WHOLE_CELLS))))
    coarse, _ = _dtw(features(reference, HOP * factor), features(recording, HOP * factor))
    coarse = coarse * factor
    # The margin reaches past the coarse path's own uncertainty: three of its frames.
    chunk, margin = int(CHUNK_SECONDS / HOP), max(int(CHUNK_MARGIN / HOP), 3 * factor)
    pieces, costs, ref_at, rec_at = [], [], 0, 0
    while rec_at < m:
        last = m - rec_at < 1.5 * chunk
        rec_end = m if last else rec_at + chunk
        reach = min(m, rec_end + margin)
        on_path = coarse[min(np.searchsorted(coarse[:, 1], reach - 1), len(coarse) - 1), 0]
        ref_end = n if last else int(min(n, max(on_path + margin, ref_at + 1)))
        piece, cost = _dtw(fine_ref[:, ref_at:ref_end], fine_rec[:, rec_at:reach],
                           open_end=not last)
        piece = piece + [ref_at, rec_at]
        if not last:
            piece = piece[piece[:, 1] < rec_end]
        pieces.append(piece)
        costs.append(cost)
        ref_at, rec_at = int(piece[-1, 0]) + 1, int(piece[-1, 1]) + 1
        if ref_at >= n:
            if rec_at < m:
                pieces.append(np.stack([np.full(m - rec_at, n - 1),
                                        np.arange(rec_at, m)], axis=1))
            break
    return np.concatenate(pieces), float(np.mean(costs))


def map_times(path: np.ndarray, times: np.ndarray) -> np.ndarray:
    """(k,) reference times (s) -> recording times (s) through ``path`` (fine frames): the
    first recording frame the path matches with the reference frame a time falls in, plus
    the time's offset inside it scaled by the path's local slope."""
    times = np.asarray(times, dtype=np.float64)
    frames = times / HOP
    ref_frames = path[:, 0]
    first = np.searchsorted(ref_frames, np.floor(frames), side="left").clip(0, len(path) - 1)
    after = np.searchsorted(ref_frames, np.floor(frames) + 1, side="left").clip(0, len(path) - 1)
    start = path[first, 1].astype(np.float64)
    span = np.maximum(path[after, 1] - path[first, 1], 0).astype(np.float64)
    return np.maximum((start + (frames - np.floor(frames)) * span) * HOP, 0.0)


def silent(samples: np.ndarray) -> bool:
    """Whether ``samples`` ((n,) float at :data:`SAMPLE_RATE`) hold no sound: no 25 ms window
    reaches :data:`SILENT_DB`."""
    size = int(0.025 * SAMPLE_RATE)
    if len(samples) < size:
        return True
    power = np.convolve(samples.astype(np.float64) ** 2, np.ones(size) / size, "valid")
    return 10 * np.log10(power.max() + 1e-20) < SILENT_DB


def noise_floor(samples: np.ndarray) -> float:
    """The level of the quiet between sounds in ``samples`` ((n,) float at
    :data:`SAMPLE_RATE`), dBFS (:data:`FLOOR_PERCENTILE`)."""
    size = int(0.025 * SAMPLE_RATE)
    count = len(samples) // size
    if count == 0:
        return FLOOR_RANGE[0]
    power = np.mean(samples[:count * size].astype(np.float64).reshape(count, size) ** 2, 1)
    level = 10 * np.log10(np.percentile(power, FLOOR_PERCENTILE) + 1e-20)
    return float(np.clip(level, *FLOOR_RANGE))


def _with_lead(samples: np.ndarray, floor_db: float, everywhere: bool) -> np.ndarray:
    """``samples`` with :data:`LEAD` s of noise at ``floor_db`` dBFS before and after, and
    with ``everywhere`` the same noise added throughout (seeded: the same input always
    gives the same warp)."""
    lead = int(LEAD * SAMPLE_RATE)
    padded = np.concatenate([np.zeros(lead), samples, np.zeros(lead)])
    noise = np.random.default_rng(0).normal(0.0, 10 ** (floor_db / 20), len(padded))
    if not everywhere:
        noise[lead:lead + len(samples)] = 0.0
    return (padded + noise).astype(np.float32)


def _without_lead(path: np.ndarray, length: int) -> np.ndarray:
    """``path`` between the padded signals -> between the synthesis itself (``length``
    samples padded) and the recording itself: the steps inside the synthesis's leads are
    left out, so a time at its start maps to where the recording's speech starts, not to
    the recording's first frame; the recording's frames are shifted back by the lead (a
    frame of its lead is its frame 0 or its last)."""
    shift = int(round(LEAD / HOP))
    last = int(np.ceil((length / SAMPLE_RATE - 2 * LEAD) / HOP))
    inside = (path[:, 0] >= shift) & (path[:, 0] - shift <= last)
    kept = path[inside] if inside.any() else path[-1:]
    return np.stack([kept[:, 0] - shift, np.maximum(kept[:, 1] - shift, 0)], axis=1)


def written_words(speech) -> list[tuple[str, list[int]]]:
    """The transcript's words as written, each with the indices of its phones in
    ``speech.phones``. espeak-ng reads some runs of words as one ("to be" has one WORD
    event): the written words between two events share the phones of the first, split in
    order in proportion to their letters (each at least one phone); words spoken as
    several (a number) are one."""
    from .synth import _WRITTEN_WORD

    tokens = [m.group() for m in _WRITTEN_WORD.finditer(speech.text)]
    own: dict[int, list[int]] = {}
    for k, p in enumerate(speech.phones):
        if p.word is not None and not p.ipa.startswith(_SWITCH):
            own.setdefault(p.word, []).append(k)
    spoken = [(w.text, own.get(i, [])) for i, w in enumerate(speech.words)]
    result: list[tuple[str, list[int]]] = []
    at = 0  # the next written word no event has named
    for index, (text, phones) in enumerate(spoken):
        if not (at < len(tokens) and tokens[at].lower() == text.lower()):
            if result:  # a number's second spoken word ("42": forty two)
                result[-1][1].extend(phones)
            else:
                result.append((text, list(phones)))
            continue
        at += 1
        later = index + 1  # the next event that names a written word of its own
        while (later < len(spoken) and spoken[later][0].lower() == text.lower()
               and not (at < len(tokens) and tokens[at].lower() == text.lower())):
            later += 1
        following = spoken[later][0].lower() if later < len(spoken) else None
        group = [text]
        while at < len(tokens) and tokens[at].lower() != following:
            group.append(tokens[at])
            at += 1
        result.extend(_shared(group, phones))
    return [(text, phones) for text, phones in result if phones]


def _shared(group: list[str], phones: list[int]) -> list[tuple[str, list[int]]]:
    """The phones of one WORD event shared by the written words ``group`` in order, in
    proportion to their letters (each at least one, where there are enough)."""
    if len(group) == 1 or len(phones) < len(group):
        return [(" ".join(group) if len(phones) < len(group) else group[0], list(phones))]
    letters = np.cumsum([len(w) for w in group], dtype=np.float64)
    cuts = np.round(letters / letters[-1] * len(phones)).astype(int)
    cuts = np.maximum(cuts, np.arange(1, len(group) + 1))
    cuts = np.minimum(cuts, len(phones) - np.arange(len(group) - 1, -1, -1))
    bounds = np.concatenate([[0], cuts])
    return [(w, list(phones[bounds[i]:bounds[i + 1]])) for i, w in enumerate(group)]


def band_level_in_blocks(samples: np.ndarray, rate: int, block: float = 60.0,
                         overlap: float = 0.2) -> np.ndarray:
    """:func:`~lipscript.speech.closures.band_level` of ``samples`` ((N,) at ``rate`` Hz;
    element k at k ms) computed ``block`` s at a time, each with ``overlap`` s of sound on
    both sides (its filter runs forwards and backwards: the edges of a block are not its
    own), so that an hour's reading needs a minute's memory, not 5 GB."""
    from .closures import STEP, band_level

    count = int(np.ceil(len(samples) / rate / STEP - 1e-9))
    if len(samples) <= (block + 2 * overlap) * rate:
        return band_level(samples, rate)
    per_block, margin = int(round(block / STEP)), int(round(overlap / STEP))
    pieces = []
    for first in range(0, count, per_block):
        lo = max(first - margin, 0)
        start, stop = int(round(lo * STEP * rate)), int(round((first + per_block + margin)
                                                               * STEP * rate))
        level = band_level(samples[start:min(stop, len(samples))], rate)
        # The piece's element j is at its own j ms: from its start, lo ms into the whole.
        offset = int(round(start / rate / STEP)) - lo
        pieces.append(level[first - lo - offset:first - lo - offset + per_block])
    return np.concatenate(pieces)[:count]


def word_onsets(speech) -> list[tuple[str, float, list[int]]]:
    """The written words of a :class:`~lipscript.speech.synth.Speech`
    (:func:`written_words`): (text, onset s, phone indices) each. The onset is the first
    phone's start or, for a word that starts with a stop, the start of the stop's closure
    silence where the sound has one (:func:`~lipscript.speech.closures.closures`): the
    event of a voiceless stop marks its burst, which a recording's word onset is not. (The
    truth the tests and ``benchmarks/align_warp.py`` measure against, and what the warp
    carries to the recording.)"""
    from .closures import closures

    level = band_level_in_blocks(speech.samples, speech.sample_rate)
    by_phone = {c.phone: c.onset for c in closures(speech, level=level)
                if c.onset is not None}
    result = []
    for text, phones in written_words(speech):
        first = phones[0]
        onset = min(speech.phones[first].start, by_phone.get(first, np.inf))
        result.append((text, float(onset), phones))
    return result


def warp(samples: np.ndarray, rate: int, speech) -> WarpAlignment:
    """The words and phones of ``speech`` (espeak-ng's :class:`~lipscript.speech.synth.
    Speech` of the transcript) where the recording ``samples`` ((n,) int16 or float at
    ``rate`` Hz) has them. A :class:`WarpError` when the recording is silent."""
    recording = resample(samples, rate)
    duration = len(recording) / SAMPLE_RATE
    if silent(recording):
        raise WarpError("error: the recording is silent: there is no speech to align")
    floor = noise_floor(recording)
    reference = _with_lead(resample(speech.samples, speech.sample_rate), floor, True)
    path, cost = warp_path(reference, _with_lead(recording, floor, False))
    path = _without_lead(path, len(reference))
    phones = speech.phones
    starts = map_times(path, np.array([p.start for p in phones]))
    ends = map_times(path, np.array([p.end for p in phones]))
    written = word_onsets(speech)
    onsets = map_times(path, np.array([onset for _, onset, _ in written]))
    end_of = np.minimum(np.maximum.accumulate(ends), duration)
    words, pauses = [], []
    for (text, _, own), onset in zip(written, onsets):
        times = [min(onset, starts[own[0]])] + [starts[k] for k in own[1:]]
        times.append(end_of[own[-1]])
        times = np.minimum(np.maximum.accumulate(times), duration)
        warped = tuple(WarpedPhone(phones[k].ipa, float(times[j]), float(times[j + 1]),
                                   phones[k].phone) for j, k in enumerate(own))
        words.append(WarpedWord(len(words), text, float(times[0]), float(times[-1]), warped))
    for k, p in enumerate(phones):
        if p.word is None and not p.ipa and ends[k] > starts[k]:
            pauses.append((float(starts[k]), float(min(end_of[k], duration))))
    return WarpAlignment(tuple(words), tuple(pauses), duration, speech.voice, cost)


def voice_for(lang: str) -> str:
    """The espeak-ng voice that reads language ``lang`` (a code espeak-ng names a voice or a
    language by: ``fr``, ``de``, ``pt-br``, ``cmn``; a variant after ``+``: ``fr+m3``). A
    :class:`WarpError` when espeak-ng is missing or has no such voice, naming the closest."""
    from ..diagnostics import closest_names
    from .synth import SynthError, synthesizer

    try:
        engine = synthesizer()
    except SynthError:
        raise WarpError(f"error: alignment without a language model (--lang {lang}) needs "
                        f"espeak-ng, which is not installed\n  hint: {INSTALL_HINT}") from None
    known = engine.voices()
    base = lang.split("+")[0].lower()
    names = {name.lower() for name in known}
    # espeak-ng names a voice by its file (fr) and lists its language's regions (fr-fr).
    if base in names or any(name.startswith(base + "-") for name in names):
        return lang
    codes = sorted({n for n in known if n.replace("-", "").isalnum() and n.islower()
                    and len(n) <= 6})
    close = closest_names(base, codes, most=3, cutoff=0.5)
    hint = f"did you mean {' or '.join(repr(c) for c in close)}? " if close else ""
    raise WarpError(f"error: espeak-ng has no voice for the language '{lang}'\n  hint: "
                    f"{hint}its languages include {', '.join(codes[:40])}")


def align(samples: np.ndarray, rate: int, transcript: str, lang: str, wpm: int | None = None
          ) -> WarpAlignment:
    """The ``transcript``'s words and phones in the recording ``samples`` ((n,) int16 or
    float at ``rate`` Hz), spoken in language ``lang`` (:func:`voice_for`): espeak-ng reads
    the transcript (``wpm`` words per minute, its default unless given) and its synthesis
    is warped onto the recording (:func:`warp`)."""
    from .synth import DEFAULT_WPM, synthesize

    voice = voice_for(lang)
    if silent(resample(samples, rate)):
        raise WarpError("error: the recording is silent: there is no speech to align")
    text = " ".join(transcript.split())
    speech = synthesize(text, voice, wpm or DEFAULT_WPM)
    return warp(samples, rate, speech)
