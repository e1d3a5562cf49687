"""Recognition: the words a recording says, when no transcript is given.

PocketSphinx 5 (the ``pocketsphinx`` wheel, the speech extra) ships a US English acoustic
model, a trigram language model (``en-us.lm.bin``) and the CMU dictionary; decoding with
them gives the words of read English at about 28 % word error (the LibriVox test clips,
"mister" against "mr" counted). Its mistakes are mostly near-homophones ("until this" for
"an ill dis-"), which move the lips alike, so the video of the recognised words is close to
the video of the true ones: that share of video frames is what ``benchmarks/recognize.py``
measures, not the word error alone.

What is tuned, measured there:

- the HMMs searched each frame capped (:data:`BEAMS`) and no second (flat-lexicon) pass:
  about 1.5 times as fast for the same frames' agreement; the lattice pass stays on, since
  the N-best list it gives is the confidence; a noisy recording (one the enhancer below
  cleans) capped lower (:data:`NOISY_BEAMS`), since noise keeps more HMMs alive;
- the recording's stationary noise is suppressed first (:mod:`~lipscript.speech.denoise`,
  a log-MMSE estimator): at 10 dB SNR of white noise the model otherwise hears the noise as
  words; only the recogniser hears the enhanced samples, the aligner the recording;
- the recording is padded with :data:`~lipscript.speech.align.PADDING` s of silence at both
  ends, as for the aligner (a word starting with the audio is otherwise lost), and a
  faint seeded noise is added (:data:`DITHER`; the same result every time);
- recordings longer than :data:`CHUNK_SECONDS` s are decoded in chunks ending at their
  quietest 10 ms near there (:func:`chunk_bounds`), so the search and its lattice stay the
  size of a short recording's.

Each recognised word keeps the dictionary pronunciation the decoder chose (``to(3)`` is
``T AH``: the weak form it heard) and a ``confidence``: the share of the
:data:`NBEST` best hypotheses of its chunk that keep the word where the best one has it.
:mod:`lipscript.talk` then force-aligns the words as it aligns a transcript.
"""

from __future__ import annotations

import difflib
import itertools
import threading
from dataclasses import dataclass

import numpy as np

from .align import (CHUNK_SECONDS, CHUNK_SLACK, INSTALL_HINT, PADDING, SAMPLE_RATE,
                    SILENCE_PEAK, AlignmentError, _quiet_point, arpabet_for_sphinx)

#: PocketSphinx's frames per second.
FRAME_RATE = 100
#: The search's beams (probability ratios) and most HMMs a frame: PocketSphinx's default
#: beams, the HMMs searched a frame capped at 3000 rather than 30000. On the benchmark's
#: quick set (its five real recordings, three of espeak-ng's) the video agreed on 86 % of
#: frames at 2.7x real time (recognised and aligned), against 85 % at 1.9x uncapped;
#: narrower beams (1e-45, 1e-28, 1e-45 with 15000) were 3.0x but 80 % (benchmarks/
#: recognize.py).
BEAMS = {"beam": 1e-48, "wbeam": 7e-29, "pbeam": 1e-48, "maxhmmpf": 3000}
#: The beams for a noisy recording (one the enhancer cleans first): at most 2000 HMMs a
#: frame. Noise fits many phones a little, so the beams keep more HMMs alive and the cap
#: binds: on the benchmark's quick set at 10 dB SNR recognition was 2.1x real time and 58.9 %
#: of frames agreed at 3000, 2.6x and 58.6 % at 2000 (clean, 2000 cost 4 points: 86 % ->
#: 82 %, so clean recordings keep 3000).
NOISY_BEAMS = {**BEAMS, "maxhmmpf": 2000}
#: Seeded white noise added before decoding (its standard deviation, 16-bit units): a
#: recording's digital silence (synthesised speech, the padding) otherwise gives frames of
#: no energy at all, which the model fits as no silence it knows: on espeak-ng's Harvard
#: list 2, 51 % of video frames agreed with the true transcript's without it, 64 % with it
#: (3 units; 10 the same, 30 worse), on LibriVox the same.
DITHER = 3.0
#: Hypotheses of the N-best list a word's confidence is counted over.
NBEST = 40



def _filler(name: str) -> bool:
    """Whether a decoder word is silence or noise (``<sil>``, ``[NOISE]``, ``+SPN+``)."""
    return name[:1] in "<[+"


@dataclass(frozen=True)
class HeardWord:
    """A recognised word: ``text`` (the dictionary's spelling, lower case), ``phones``
    (ARPAbet, no stress: the pronunciation the decoder chose), ``start``/``end`` (s from the
    start of the recording) and ``confidence`` in [0, 1] (the share of the N-best
    hypotheses that keep it)."""

    text: str
    phones: tuple[str, ...]
    start: float
    end: float
    confidence: float


@dataclass(frozen=True)
class Recognition:
    """The recognised words in order and the recording's length (s)."""

    words: tuple[HeardWord, ...]
    duration: float

    @property
    def text(self) -> str:
        return " ".join(w.text for w in self.words)


class Recognizer:
    """PocketSphinx's large-vocabulary decoder with its bundled US English models."""

    name = "PocketSphinx"

    def __init__(self, beams: dict | None = None, noisy_beams: dict | None = None):
        """``beams``: the search's settings (:data:`BEAMS`); ``noisy_beams``: those for a
        recording the enhancer cleans (:data:`NOISY_BEAMS`; ``beams`` when only those
        are given). Each decoder is made when a recording of its kind is first heard
        (0.4 s and 90 MB each), so a process given only a noisy recording makes one."""
        import pocketsphinx  # noqa: F401  (an ImportError here, for the install hint)

        self._lock = threading.Lock()
        if noisy_beams is None:
            noisy_beams = NOISY_BEAMS if beams is None else beams
        self._beams = [BEAMS if beams is None else beams, noisy_beams]
        self._decoders: dict = {}

    def _decoder_for(self, noisy: bool):
        """The decoder for a clean or a noisy (``noisy``) recording, made once."""
        beams = self._beams[noisy]
        if noisy and beams == self._beams[False]:
            noisy = False
        if noisy not in self._decoders:
            import pocketsphinx

            self._decoders[noisy] = pocketsphinx.Decoder(
                samprate=SAMPLE_RATE, loglevel="FATAL", fwdflat=False, bestpath=True,
                **beams)
        return self._decoders[noisy]

    def recognize(self, samples: np.ndarray) -> Recognition:
        """The words of ``samples``, (n,) mono at 16 kHz, float in [-1, 1] or int16 (as
        :func:`lipscript.audio.read_pcm16` streams a file). An :class:`AlignmentError`
        for a silent recording; a recording with no words recognised gives none."""
        peak = max(float(samples.max()), -float(samples.min())) if len(samples) else 0.0
        if samples.dtype == np.int16:
            peak /= 32767
        if peak < SILENCE_PEAK:
            raise AlignmentError("error: the recording is silent: there is no speech to "
                                 "recognise")
        words: list[HeardWord] = []
        with self._lock:
            for first, end in chunk_bounds(samples):
                words += self._decode(samples[first:end], first / SAMPLE_RATE)
        return Recognition(tuple(words), len(samples) / SAMPLE_RATE)

    def _decode(self, samples: np.ndarray, offset: float) -> list[HeardWord]:
        """The words of one chunk starting ``offset`` s into the recording."""
        enhanced, noisy = _enhanced(samples)
        decoder = self._decoder_for(noisy)
        decoder.reinit_feat()  # a fresh cepstral mean: the result is the chunk's alone
        decoder.start_utt()
        decoder.process_raw(_padded(enhanced), full_utt=True)
        decoder.end_utt()
        if decoder.hyp() is None:
            return []
        shift = offset - PADDING
        segments = [(s.word, s.start_frame, s.end_frame + 1) for s in decoder.seg()
                    if not _filler(s.word)]
        best = [_spelling(name) for name, _, _ in segments]
        confidence = _agreement(best, [h.hypstr.split() for h in
                                       itertools.islice(decoder.nbest(), NBEST)])
        duration = len(samples) / SAMPLE_RATE
        return [HeardWord(_spelling(name), _phones(decoder, name),
                          min(max(shift + first / FRAME_RATE, offset), offset + duration),
                          min(max(shift + stop / FRAME_RATE, offset), offset + duration),
                          share)
                for (name, first, stop), share in zip(segments, confidence)]


def _spelling(name: str) -> str:
    """A dictionary entry's word: ``to(3)`` is ``to``."""
    return name.split("(", 1)[0]


def _phones(decoder, name: str) -> tuple[str, ...]:
    found = decoder.lookup_word(name)
    return tuple(arpabet_for_sphinx(p) for p in (found or "").split())


def _agreement(best: list[str], hypotheses: list[list[str]]) -> list[float]:
    """(W,) the share of ``hypotheses`` (word lists) that keep each of ``best``'s words:
    the word is in a block of words the two lists share (difflib's matching blocks)."""
    kept = np.zeros(len(best))
    counted = 0
    for words in hypotheses:
        words = [w for w in words if not _filler(w)]
        matcher = difflib.SequenceMatcher(a=best, b=[_spelling(w) for w in words],
                                          autojunk=False)
        for block in matcher.get_matching_blocks():
            kept[block.a:block.a + block.size] += 1
        counted += 1
    return (kept / counted).round(2).tolist() if counted else [1.0] * len(best)


def _enhanced(samples: np.ndarray) -> tuple[np.ndarray, bool]:
    """((n,) float32, noisy): ``samples`` (float in [-1, 1] or int16) with their stationary
    noise suppressed (:func:`~lipscript.speech.denoise.log_mmse`; the chunk's own noise
    estimate, so a long recording's noise may change from chunk to chunk) where their
    estimated SNR is under :data:`~lipscript.speech.denoise.NOISY_BELOW` (``noisy``), else
    as they are."""
    from . import denoise

    if samples.dtype == np.int16:
        samples = samples.astype(np.float32) / 32767
    samples = np.asarray(samples, np.float32)
    noisy = (len(samples) >= denoise.FRAME
             and denoise.estimated_snr(samples) < denoise.NOISY_BELOW)
    return (denoise.log_mmse(samples, SAMPLE_RATE) if noisy else samples), noisy


def _padded(samples: np.ndarray) -> bytes:
    """16-bit PCM of ``samples`` with :data:`PADDING` s of silence at both ends and
    :data:`DITHER` of seeded white noise added."""
    pad = np.zeros(int(PADDING * SAMPLE_RATE), np.float32)
    if samples.dtype == np.int16:
        samples = samples.astype(np.float32) / 32767
    padded = np.concatenate([pad, samples.astype(np.float32), pad]) * 32767
    padded += np.random.default_rng(0).normal(0.0, DITHER, len(padded)).astype(np.float32)
    return np.clip(padded, -32768, 32767).round().astype("<i2").tobytes()


def chunk_bounds(samples: np.ndarray, seconds: float = CHUNK_SECONDS) -> list[tuple[int, int]]:
    """[(first sample, end sample), ...] covering ``samples``: pieces of about ``seconds``
    s, each ending where the aligner ends its chunks, at the start of the quietest 10 ms
    within :data:`~lipscript.speech.align.CHUNK_SLACK` s of that (a pause, where there is
    one: :func:`~lipscript.speech.align._quiet_point`); the last piece at most ``seconds``
    + that slack."""
    bounds, start = [], 0
    reach, give = int(seconds * SAMPLE_RATE), int(CHUNK_SLACK * SAMPLE_RATE)
    while len(samples) - start > reach + give:
        end = _quiet_point(samples, start + reach)
        bounds.append((start, end))
        start = end
    bounds.append((start, len(samples)))
    return bounds


_RECOGNIZER: list = []


def recognizer() -> Recognizer:
    """The PocketSphinx recogniser, made once; an :class:`AlignmentError` with the install
    hint when PocketSphinx is not installed."""
    if not _RECOGNIZER:
        try:
            _RECOGNIZER.append(Recognizer())
        except ImportError:
            raise AlignmentError("error: recognition needs PocketSphinx, which is not "
                                 f"installed\n  hint: {INSTALL_HINT}") from None
    return _RECOGNIZER[0]
