"""Forced alignment: where each word and phone of a known transcript lies in a recording.

PocketSphinx 5 (the ``pocketsphinx`` wheel, which ships the US English acoustic model; the
optional extra ``lipscript[speech]``) aligns in two passes, as its documentation lays out:
a word-level pass through a grammar of the transcript (``set_align_text``), then a
phone-level pass over the words it found (``set_alignment``). What it needs, measured:

- a decoder with ``bestpath=False``: the lattice rescoring of the default drops words at
  the end of the utterance;
- silence at both ends: :data:`PADDING` s of it is added, else a word that starts with the
  audio fails to align ("Final result does not match the grammar");
- every word in its dictionary: each transcript word is added under a name of its own
  (``w0``, ``w1``, ...) with the pronunciation the caller gives (lipscript's lexicon and
  letter to sound), so the alignment uses exactly the phones the script will show;
- beams wider than the defaults (:data:`BEAMS`): synthetic and noisy speech otherwise
  falls off the beam part-way and the whole alignment fails.

A transcript that does not match the audio is found in two ways. If no path through all
the words exists, the alignment fails; the longest prefix of the transcript that still
aligns (the rest of the recording taken as a pause) says where it broke down
(:class:`Mismatch`, bisected: a handful of passes). If a path exists, a forced path can
still run through words the recording does not say, or over speech the transcript lacks:
:meth:`Aligner.unmatched` decodes the same audio once more as any phones in any order and
weighs each word, and each pause, against it (a likelihood ratio per frame: the decoder
scores every senone each frame, so the two passes' scores compare), and reports
:class:`Unmatched` places (:func:`mismatches`): the transcript fitting poorly throughout,
a word or two neighbours fitting far worse than the words around them, a pause whose
silence fits far worse than speech; where it finds none, a search through the transcript
with short words offered in, out and in place of its own (:meth:`Aligner.short_word_edits`)
reports the edits its best path takes where the words there also fit worse than the rest.

What the check finds is an error only where the evidence is strong (:data:`REFUSAL`: past
the worst true transcripts measured, so that a true transcript is not refused) and a
warning where it is weak (:meth:`Aligner.check`). Each word may be any of its dictionary
pronunciations (``variants``: the weak forms, "to" as T AH), the search choosing; a
pause under :data:`SHORTEST_REST` s is no rest in the script (:func:`shown`), and a word
after a pause starts where its sound does (:func:`on_the_sound`: the model takes slow
speech's stretches for silence); a pause between words that holds sound is a warning
(:func:`sounded_pauses`: a word left out).

Recordings longer than :data:`CHUNK_LONGEST` s are aligned in chunks of about
:data:`CHUNK_SECONDS` s (:meth:`Aligner._align_chunked`), so memory stays bounded.

Like the synthesiser, the aligner is one object with a ``name`` and an ``align(audio,
words)`` method; :mod:`lipscript.talk` builds the script.
"""

from __future__ import annotations

import threading
from contextlib import contextmanager
from dataclasses import dataclass, replace

import numpy as np

from ..errors import LipscriptError
from .arpabet import VOWELS

#: The aligner's sample rate (Hz): the acoustic model's.
SAMPLE_RATE = 16000
#: PocketSphinx's frames per second.
FRAME_RATE = 100
#: Where in its frame a boundary is placed, s. PocketSphinx names the frame a segment
#: starts in, and a true boundary falls anywhere in it: half a frame is the unbiased guess
#: (measured on espeak-ng's own phone times, 90 word onsets: median -4.5 ms when the
#: frame's start is taken, +0.5 ms with half a frame added).
BOUNDARY_IN_FRAME = 0.5 / FRAME_RATE
#: Silence added at each end (s): at least 0.1 s is needed.
PADDING = 0.25
#: Beams (probability ratios) of the alignment search, wider than the defaults.
BEAMS = {"beam": 1e-200, "pbeam": 1e-200, "wbeam": 1e-150}
#: The transcript check (:meth:`Aligner.unmatched`) weighs the forced alignment against a
#: free decoding of the same audio as any phones in any order (PocketSphinx's phone loop
#: with the model's phone bigram, :data:`FREE_PHONE_WEIGHT` its language weight, searched
#: with :data:`FREE_PHONE_BEAMS`). Every score comes from a decoder that computes all
#: senones each frame, so a frame's scores in both passes are log-likelihoods against the
#: same best senone and subtract: a word's fit is its forced score per frame less the free
#: phones' over the same frames (0: the transcript's phones explain them as well as any;
#: PocketSphinx's scaled log-likelihood units). Measured in benchmarks/align.py
#: (``--calibrate``): true words fit at -5 to +10 on clean read speech and at -10 to -45
#: on espeak-ng's voices, which the model fits worse.
FREE_PHONE_WEIGHT = 2.0
FREE_PHONE_BEAMS = {"beam": 1e-60, "pbeam": 1e-60, "wbeam": 1e-50}
#: The transcript fits the recording poorly throughout — another recording's, or shifted —
#: where the median fit of the words around one (:data:`FIT_WINDOW` either side) is below
#: this: true transcripts' medians measured -46 to +11, other sentences' -39 to -102.
POOR_FIT = -50
#: A word does not match where its shortfall (its fit below the median of the words around
#: it), or that of two neighbouring words together (frame-weighted; a word replaced,
#: inserted or left out between them), is large per frame or in weight of evidence (the
#: shortfall times the square root of the frames: their noise averages out). Per frame:
#: two words :data:`PAIR_SHORTFALL`, one word of at least :data:`FEWEST_FRAMES` frames
#: :data:`WORD_SHORTFALL` (a word squeezed to fewer is too noisy alone: "a" of 3 frames
#: at -98 in true speech); in evidence: one word :data:`WORD_EVIDENCE`, two
#: :data:`PAIR_EVIDENCE`. Measured over 58 true transcripts (benchmarks/align.py), the
#: worst true words: two -43 per frame, one -78, in evidence -291 and -226; "window" in
#: place of "cold" in read speech is -70 per frame over 37 frames (-426), "today" past
#: the recording's end -83 over 14 (-310). The thresholds keep a margin from the true
#: words (least for one word's evidence, 9) at the cost of the wrong transcripts whose
#: shortfall lies among true words' — mostly short words changed (see docs/audio.md).
PAIR_SHORTFALL = -50
WORD_SHORTFALL = -90
FEWEST_FRAMES = 5
WORD_EVIDENCE = -300
PAIR_EVIDENCE = -300
#: A pause of at least :data:`PAUSE_CHECKED` s holds speech where its silence scores this
#: far below the free phones there: a word left out of the transcript and taken as a
#: pause measured -27 to -120; true pauses -14 to +3 between espeak-ng's sentences, but
#: down to -24 in read speech, where a stop's release runs into the pause ("not | an" in
#: LibriVox 0880: 0.21 s at -24; shorter pauses are left alone, that one aligned alone is
#: 0.13 s at -31).
PAUSE_FIT = -30
PAUSE_CHECKED = 0.2
#: The thresholds above find where the evidence that the recording says otherwise than the
#: transcript is weak: a warning (:meth:`Aligner.check`). It is an error, a refusal, only
#: beyond these (:func:`mismatches`' keywords; the short-word search's
#: :data:`SHORT_WORD_REFUSAL` besides). Measured over 166 true transcripts
#: (benchmarks/align.py: LibriVox and praatio clean and at 10 dB, 24 Harvard sentences by
#: espeak-ng at 120, 175 and 220 words a minute and at 10 dB, 12 more at 120 in three
#: voices and at 170 and 220), the worst true words: one -91 per frame below the median
#: around it and -408 in evidence ("maple" at 120 wpm), two together -51 and -280, a
#: pause's silence -41 below free phones, the median fit around a word -62 ("Peter picked
#: a peck of pickled peppers" at 120 wpm); the old thresholds (the warnings') refused 13 of
#: them (9 with the weak forms). "window" in place of "cold" in read speech is -70 per frame over 37 frames
#: (-426): still an error. The median fit cannot tell the slowest espeak-ng speech's true
#: transcripts from other sentences' transcripts of read speech (-53, -66, -70 measured):
#: at -64 the margin is 2 either side, and one of those is only a warning.
REFUSAL = {"poor": -64, "word": -115, "pair": -60, "evidence": (-420, -330), "pause": -50}
#: Short-word edits whose words fall this far below the median are an error (true
#: transcripts' worst: -52); any other edit the short-word search takes is a warning.
SHORT_WORD_REFUSAL = -60
#: A warning, where the evidence is weak, beyond these (:func:`mismatches`' keywords):
#: more sensitive than the thresholds above, which were the errors' before; and a pause
#: holding :data:`SOUNDED_PAUSE` s of sound or more (:func:`sounded_pauses`). Measured
#: (benchmarks/align.py) over the 166 true transcripts above and 332 with one content word
#: left out or replaced, back to back on the same alignments: word -70, pair -40, evidence
#: -250 for both, pause -25, sounded pauses of 150 ms: 84.6 % of the wrong ones an error or
#: a warning within a word of the change (83.3 % on the calibration set, 85.3 % held out),
#: 30 true ones warned. Chosen on the calibration set alone (LibriVox and Harvard list 1:
#: the fewest true ones warned there with >= 92.5 % of its wrong ones found, a margin for
#: the rest): two words' evidence -150, pause -20, sounded pauses of 120 ms: 91.0 % (92.6 %
#: on the calibration set, 90.2 % held out), 46 true ones warned (16 of its 54, 30 of the
#: other 112). The least warned at >= 90 % there, evidence -200 for both: 90.1 %, 41.
WARNING = {"word": -70, "pair": -40, "evidence": (-250, -150), "pause": -20}
SOUNDED_PAUSE = 0.12
#: Words either side of a word whose median fit it is measured against.
FIT_WINDOW = 12
#: The short words a transcript most often has wrong, as the lexicon says them (its first
#: pronunciation, tested against it): a word's fit barely tells one from another, or one
#: left out from its neighbours' stretched sounds. The check decodes the recording once more
#: through the transcript where any of these may be inserted between two words, and a
#: transcript word that is one of them left out or said as another, each at
#: :data:`SHORT_WORD_EDIT`; where the best path takes such an edit, and the transcript's
#: words there also fall :data:`SHORT_WORD_SHORTFALL` below the median fit around them,
#: the place is reported. Measured (benchmarks/align.py, 58 true transcripts): 1e-20
#: refused 2 true ones where the words' shortfall was -22 and -28; content words left
#: out as an edit refused "ledger" (-31) and "came" (-78) of true transcripts: not offered.
SHORT_WORDS = {
    "the": "DH AH", "a": "AH", "an": "AE N", "of": "AH V", "to": "T UW", "in": "IH N",
    "and": "AH N D", "is": "IH Z", "it": "IH T", "that": "DH AE T", "for": "F AO R",
    "on": "AA N", "was": "W AA Z", "with": "W IH DH", "he": "HH IY", "she": "SH IY",
    "as": "AE Z", "at": "AE T", "by": "B AY", "be": "B IY", "or": "AO R", "are": "AA R",
    "I": "AY", "you": "Y UW", "we": "W IY", "his": "HH IH Z", "her": "HH ER",
    "they": "DH EY"}
SHORT_WORD_EDIT = 1e-25
SHORT_WORD_SHORTFALL = -35
SHORT_WORD_BEAMS = {"beam": 1e-60, "pbeam": 1e-60, "wbeam": 1e-60}
#: The shortest a phone can last in the acoustic model (s): three HMM states of a frame.
SHORTEST_PHONE = 3 / FRAME_RATE
#: Recordings longer than this (s) are aligned in chunks of about :data:`CHUNK_SECONDS` s,
#: each ending at its quietest 10 ms within :data:`CHUNK_SLACK` s of that; the last
#: :data:`CHUNK_HELD_BACK` words a chunk finds go to the next (the chunk's end may cut
#: them). A chunk is offered enough words for :data:`CHUNK_WORDS_PER_SECOND` words a
#: second, or twice the rate measured so far if more (fast speech is 4 to 5).
CHUNK_LONGEST = 45.0
CHUNK_SECONDS = 30.0
CHUNK_SLACK = 3.0
CHUNK_HELD_BACK = 2
CHUNK_WORDS_PER_SECOND = 6.0
#: A pause between words shorter than this (s) is not shown as rest (:func:`shown`): the
#: stop after it takes it as its closure, or the sound before it is held.
SHORTEST_REST = 0.15
#: The stops, whose closure is silence.
STOP_PHONES = frozenset(("P", "B", "T", "D", "K", "G"))
#: Audio quieter than this peak (full scale 1) is silence: there is nothing to align.
SILENCE_PEAK = 1e-3
INSTALL_HINT = "pip install 'lipscript[speech]'"

_PAUSES = frozenset(("<sil>", "<s>", "</s>", "[NOISE]", "SIL", "sil"))
_PAD_FRAMES = int(round(PADDING * FRAME_RATE))
#: The dictionary names of transcript words start with this.
_WORD_PREFIX = "w_"
#: The names of the free phone search and of the short-word search.
_FREE_PHONES = "free_phones"
_SHORT_WORD_SEARCH = "short_words"
_WORDS_SEARCH = "transcript"
_VOWELS = frozenset(VOWELS)


class AlignmentError(LipscriptError):
    """The recording and the transcript could not be aligned (the message says where)."""


class Mismatch(AlignmentError):
    """The transcript does not match the recording: ``aligned`` is how many words of it
    the recording says from the start, ``at`` the time (s) the next would start;
    ``partial``, where known (a recording aligned whole), the :class:`Alignment` of those
    words (:func:`spread_rest` makes a whole one of it)."""

    def __init__(self, message, aligned: int = 0, at: float = 0.0, partial=None):
        super().__init__(message)
        self.aligned = aligned
        self.at = at
        self.partial = partial


@dataclass(frozen=True)
class AlignedPhone:
    """One phone of an aligned word: ``symbol`` (ARPAbet, no stress), ``start`` and
    ``end`` (s, from the start of the recording), and ``score``: its acoustic score per
    frame (as :attr:`AlignedWord.score`)."""

    symbol: str
    start: float
    end: float
    score: float = 0.0


@dataclass(frozen=True)
class AlignedWord:
    """A transcript word where the recording has it: ``index`` in the transcript,
    ``start``/``end`` (s), its ``phones``, and ``score``: its acoustic score per frame
    (PocketSphinx's scaled log-likelihood against the frame's best senone; 0 the best)."""

    index: int
    start: float
    end: float
    phones: tuple[AlignedPhone, ...]
    score: float
    #: Which of the word's pronunciations the recording has: 0 its own, k the k-th of the
    #: ``variants`` :meth:`Aligner.align` was given for it.
    variant: int = 0


@dataclass(frozen=True)
class Pause:
    """A pause the aligner put between words (s), with its score per frame."""

    start: float
    end: float
    score: float


@dataclass(frozen=True)
class Alignment:
    """The aligned words, in order, the pauses between them, and the recording's length
    (s)."""

    words: tuple[AlignedWord, ...]
    pauses: tuple[Pause, ...]
    duration: float
    #: The stretches of the recording, (first sample, end sample), each decoded as one
    #: utterance: the whole of a short recording, a long one's chunks.
    spans: tuple[tuple[int, int], ...] = ()


@dataclass(frozen=True)
class Fit:
    """How well a forced alignment fits its recording (:meth:`Aligner.fit`): ``words``
    (W,) each word's fit — its forced score per frame less the free phones' over the same
    frames (0: the transcript's phones explain them as well as any phones do; NaN for a
    word with no frames) —, ``frames`` (W,) how many frames that was over, ``local`` (W,)
    the median fit of the words around each (:data:`FIT_WINDOW` either side), and
    ``pauses``: (pause, its fit) for each pause."""

    words: np.ndarray
    frames: np.ndarray
    local: np.ndarray
    pauses: tuple


@dataclass(frozen=True)
class Unmatched:
    """A stretch of the recording that does not match the transcript, ``start`` to ``end``
    (s): ``words``, indices of transcript words it does not seem to say; or, when
    ``words`` is empty, speech the transcript lacks, before its word ``before`` (its
    word count: after the last). ``whole``: the transcript fits the recording poorly
    throughout, and ``words`` is the one that fits worst. ``heard``: the short word the
    recording seems to say there instead ('' for none, or not known)."""

    words: tuple[int, ...]
    start: float
    end: float
    before: int = 0
    whole: bool = False
    heard: str = ""


@dataclass(frozen=True)
class Edit:
    """Where the best path through the transcript with short-word edits
    (:meth:`Aligner.short_word_edits`) leaves it: ``words``, the transcript's words it
    leaves out or says otherwise (empty: a word inserted before word ``before``),
    ``heard``, the short word it says there instead ('' for none), ``start``/``end`` (s)."""

    words: tuple[int, ...]
    heard: str
    start: float
    end: float
    before: int = 0


def arpabet_for_sphinx(symbol: str) -> str:
    """An ARPAbet symbol as the acoustic model names it (no stress; AX is AH)."""
    base = symbol.rstrip("012").upper()
    return "AH" if base == "AX" else base


class Aligner:
    """PocketSphinx's forced aligner with its bundled US English model."""

    name = "PocketSphinx"

    def __init__(self):
        import pocketsphinx

        self._pocketsphinx = pocketsphinx
        self._lock = threading.Lock()
        self.version = getattr(pocketsphinx, "__version__", "5")
        self._decoder_made = None
        self._scoring_made = None
        self._shared_decoder()  # load the model now (about 0.15 s), not in the first align
        self._scoring_decoder()

    def _decoder(self, **options):
        return self._pocketsphinx.Decoder(**{"samprate": SAMPLE_RATE, "bestpath": False,
                                             "loglevel": "FATAL", **BEAMS, **options})

    def align(self, samples: np.ndarray, words, energies=None, variants=None) -> Alignment:
        """Align ``words`` — a sequence of (text, phones) with phones ARPAbet symbols —
        with ``samples``, (n,) mono at :data:`SAMPLE_RATE` Hz: float32 in [-1, 1], or int16
        as :func:`lipscript.audio.read_pcm16` streams a file (what PocketSphinx reads:
        the same alignment as of the float samples it was rounded from, at half the
        memory of float32 and a quarter of float64; ``energies``, the float samples'
        energy per 10 ms frame, :func:`~lipscript.audio.read_pcm16`'s, find the chunks'
        quiet points where the float samples would). Raises
        :class:`Mismatch` when they do not match (saying where), :class:`AlignmentError`
        for a silent recording or an empty transcript. A recording longer than
        :data:`CHUNK_LONGEST` s is aligned in chunks (:meth:`_align_chunked`), so memory
        stays bounded whatever its length. ``variants``: for each word, its other
        pronunciations (sequences of ARPAbet phones; the dictionary's weak forms, "to" as
        T AH): the search takes whichever the recording has, and
        :attr:`AlignedWord.variant` says which."""
        words = [(text, [arpabet_for_sphinx(p) for p in phones]) for text, phones in words]
        others = [[[arpabet_for_sphinx(p) for p in v] for v in found]
                  for found in (variants or [()] * len(words))]
        if not words:
            raise AlignmentError("error: the transcript has no words to align")
        if not len(samples) or _peak(samples) < SILENCE_PEAK:
            raise AlignmentError("error: the recording is silent: there is no speech to "
                                 "align")
        with self._lock:
            decoder = self._fresh_decoder()
            # Each word's alternatives by dictionary name, each with the index of the first
            # pronunciation of that name (two differing only in stress are one).
            choices = [{} for _ in words]
            for found, ((_, phones), more) in zip(choices, zip(words, others)):
                for k, pronunciation in enumerate([phones] + list(more)):
                    if pronunciation:
                        found.setdefault(self._word_name(pronunciation), k)
            names = [tuple(found) for found in choices]
            if len(samples) <= CHUNK_LONGEST * SAMPLE_RATE:
                entries = self._align_whole(decoder, samples, names)
                spans = ((0, len(samples)),)
            else:
                entries, spans = self._align_chunked(decoder, samples, names, energies)
        return _alignment(entries, len(samples) / SAMPLE_RATE, spans, choices)

    def _align_whole(self, decoder, samples: np.ndarray, names, first_frame: int = 0,
                     aligned_before: int = 0) -> list:
        """The entries (:func:`_entries`) of ``names`` aligned with all of ``samples``,
        whose first frame is ``first_frame`` of the recording; a :class:`Mismatch` (its
        word count from the recording's start: ``aligned_before`` more) if none exists."""
        pcm = _padded_pcm(samples)
        if not _word_pass(decoder, pcm, names):
            aligned, at = self._longest_prefix(decoder, pcm, names)
            aligned, at, partial = self._matching_prefix(decoder, samples, pcm, names,
                                                         aligned,
                                                         (at - _PAD_FRAMES) / FRAME_RATE)
            raise Mismatch("error: the transcript does not match the recording",
                           aligned_before + aligned,
                           max(at + first_frame / FRAME_RATE, 0.0),
                           partial if first_frame == 0 else None)
        return self._phone_pass(decoder, pcm, first_frame)

    def _matching_prefix(self, decoder, samples: np.ndarray, pcm: bytes, names,
                         count: int, end: float) -> tuple[int, float, Alignment | None]:
        """(k, s, alignment): how many words from the transcript's start the recording does
        say, where the first one it does not starts (s in ``samples``), and those k words'
        alignment (None where none was made), of the ``count`` that
        align with the rest of the recording taken as a pause (ending at ``end`` s). A
        forced path finds a place for any words, said or not: those words' fit against
        free phones (:func:`word_fit`) says where the transcript stops being spoken — the
        first word from which the median fit of three is below :data:`POOR_FIT`."""
        if count == 0:
            return 0, 0.0, None
        _set_words(decoder, names[:count])
        _decode(decoder, pcm)
        if decoder.hyp() is None:
            return count, end, None
        prefix = _alignment(self._phone_pass(decoder, pcm, 0), len(samples) / SAMPLE_RATE,
                            ((0, len(samples)),))
        fits = np.nan_to_num(word_fit(prefix, self._free_scores(samples, prefix)).words)
        kept = min(count, len(prefix.words))
        for k in range(kept):
            if np.median(fits[k:k + 3]) < POOR_FIT:
                kept = k
                break
        at = prefix.words[kept].start if kept < len(prefix.words) else end
        words = prefix.words[:kept]
        reached = words[-1].end if words else 0.0
        return kept, at, replace(prefix, words=words, pauses=tuple(
            p for p in prefix.pauses if p.end <= reached + 1e-9))

    def _phone_pass(self, decoder, pcm: bytes, first_frame: int) -> list:
        """The entries of the phone-level pass over the words ``decoder``'s last search
        found in ``pcm``, run by the scoring decoder (:meth:`_scoring_decoder`), so the
        phones' scores are against each frame's best senone of all; four times the cost
        of this pass on the searching decoder, which is why the word-level search stays
        there."""
        decoder.set_alignment()
        words = decoder.get_alignment()
        scoring = self._scoring_decoder()
        scoring.reinit_feat()
        scoring.set_alignment(words)
        _decode(scoring, pcm)
        return _entries(scoring, first_frame)

    def _align_chunked(self, decoder, samples: np.ndarray, names,
                       energies=None) -> tuple[list, tuple]:
        """The entries of a long recording, aligned a chunk at a time, and the (first, end)
        samples of each chunk: a window of about :data:`CHUNK_SECONDS` s (ending at its
        quietest 10 ms near there) is aligned with as many of the next words as fit in it
        (a grammar that may end after any word), the last :data:`CHUNK_HELD_BACK` of them
        (perhaps cut by the window's end) are put back, and the next window starts where
        the words kept end (in the middle of the pause after them, if there is one). The
        last :data:`CHUNK_LONGEST` s or less are aligned whole. Each window's search is the
        size of a short recording's, so memory does not grow with the length; time grows
        linearly."""
        entries: list = []
        spans: list = []
        start, first = 0, 0  # the window's first sample, the transcript's next word
        frame = SAMPLE_RATE // FRAME_RATE
        while True:
            if len(samples) - start <= CHUNK_LONGEST * SAMPLE_RATE:
                entries += self._align_whole(decoder, samples[start:], names[first:],
                                             start // frame, first)
                return entries, tuple(spans + [(start, len(samples))])
            end = _quiet_point(samples, start + int(CHUNK_SECONDS * SAMPLE_RATE), energies)
            window = samples[start:end]
            seconds = (end - start) / SAMPLE_RATE
            rate = first / (start / SAMPLE_RATE) if first >= 20 else 0.0
            count = min(len(names) - first,
                        int(seconds * max(2 * rate, CHUNK_WORDS_PER_SECOND)) + 10)
            found = self._prefix_pass(decoder, window, names[first:first + count],
                                      start // frame, first)
            spoken = [k for k, entry in enumerate(found) if entry[0] not in _PAUSES]
            keep = len(spoken) - CHUNK_HELD_BACK
            if keep <= 0:
                raise Mismatch("error: the transcript does not match the recording", first,
                               start / SAMPLE_RATE)
            last = spoken[keep - 1]
            kept = found[:last + 1]
            cut = found[last][1] + found[last][2]  # the frame after the last word kept
            after = found[last + 1]  # there is one: words were held back
            if after[0] in _PAUSES and after[2] >= 2:
                half = after[2] // 2  # the pause after them: its first half is theirs
                kept.append((after[0], after[1], half, after[3] * half / after[2], []))
                cut += half
            entries += kept
            spans.append((start, end))
            first += keep
            start = cut * frame

    def _prefix_pass(self, decoder, samples: np.ndarray, names, first_frame: int,
                     aligned_before: int) -> list:
        """Entries of the start of ``names`` that best explains ``samples`` (a grammar
        through them in order that may end after any word); a :class:`Mismatch` at
        ``first_frame`` if no start of them fits."""
        count, final = len(names), len(names) + 1
        transitions = []
        for index, alternatives in enumerate(names):
            share = 1.0 / len(alternatives)
            for name in alternatives:
                if index < count - 1:
                    transitions.append((index, index + 1, 0.5 * share, name))
                transitions.append((index, final, (0.5 if index < count - 1 else 1.0) * share,
                                    name))
        decoder.add_fsg("prefix", decoder.create_fsg("prefix", 0, final, transitions))
        decoder.activate_search("prefix")
        pcm = _padded_pcm(samples)
        _decode(decoder, pcm)
        if decoder.hyp() is None:
            raise Mismatch("error: the transcript does not match the recording",
                           aligned_before, first_frame / FRAME_RATE)
        return self._phone_pass(decoder, pcm, first_frame)

    def unmatched(self, samples: np.ndarray, alignment: Alignment) -> list[Unmatched]:
        """Where the recording clearly does not say what the transcript says ([] when it
        does): the errors of :meth:`check`."""
        return self.check(samples, alignment)[0]

    def check(self, samples: np.ndarray, alignment: Alignment,
              placed: Alignment | None = None) -> tuple[list[Unmatched], list[Unmatched]]:
        """(errors, warnings): where the recording does not say what the transcript says,
        by :func:`mismatches` of the forced ``alignment``'s :meth:`fit` to ``samples`` and
        of its :meth:`short_word_edits`. Errors: beyond :data:`REFUSAL` (and
        :data:`SHORT_WORD_REFUSAL`); warnings: beyond :data:`WARNING`, or any short-word
        edit, or a pause that holds :data:`SOUNDED_PAUSE` s of sound
        (:func:`sounded_pauses`), but not an error's place
        (the evidence is weak: a word left out or said otherwise, or a true word the model
        fits poorly). Where the short-word search heard another
        short word at a place, the place names it; a warning's place touching an edit's is
        the edit's. ``placed``: :func:`on_the_sound` of ``alignment`` and ``samples``, where
        the caller has made it already (the script shows it)."""
        if placed is None:
            placed = on_the_sound(alignment, samples)
        fit = self.fit(samples, alignment)
        edits = self.short_word_edits(samples, alignment)
        heard = {edit.words: edit.heard for edit in edits if edit.words and edit.heard}
        errors = _merged(mismatches(fit, alignment, **REFUSAL)
                         + mismatches(fit, alignment, edits, short=SHORT_WORD_REFUSAL))
        # The short-word edits first: they say what was heard. A word beside one fits
        # worse too (the path stretched it over the word inserted or left out): one place.
        weak = _merged(mismatches(fit, alignment, edits, short=np.inf)
                       + mismatches(fit, alignment, **WARNING)
                       + sounded_pauses(placed, samples, SOUNDED_PAUSE), touching=True)
        weak = [r for r in weak if not any(_overlap(r, e) for e in errors)]
        named = [[replace(r, heard=heard.get(r.words, r.heard)) if not r.whole else r
                  for r in found] for found in (errors, weak)]
        return named[0], named[1]

    def short_word_edits(self, samples: np.ndarray, alignment: Alignment) -> list[Edit]:
        """The :class:`Edit` s the best path takes through each span of the alignment
        (:attr:`Alignment.spans`; a span's words are those starting in it, up to the next
        span's start) where any of :data:`SHORT_WORDS` may come between two words and a
        transcript word that is one of them may be left out or be another, each at
        :data:`SHORT_WORD_EDIT` ([]: the transcript's own path is the best, or the search
        found none). One decoding on the searching decoder: the path's scores compare
        within the search."""
        import difflib

        spans = alignment.spans or ((0, len(samples)),)
        edits: list[Edit] = []
        with self._lock:
            decoder = self._shared_decoder()
            shorts, known = self._short_word_names()
            for k, (first, _) in enumerate(spans):
                end = spans[k + 1][0] if k + 1 < len(spans) else len(samples)
                placed = [w for w in alignment.words
                          if first <= w.start * SAMPLE_RATE < end]
                if not placed:
                    continue
                names = [self._word_name([p.symbol for p in w.phones]) for w in placed]
                decoder.reinit_feat()
                path = _short_word_path(decoder, names, shorts,
                                        _padded_pcm(samples[first:end]), known)
                if path is None:
                    continue
                offset = first / SAMPLE_RATE - PADDING
                matcher = difflib.SequenceMatcher(a=names, b=[w for w, _, _ in path],
                                                  autojunk=False)
                for tag, a1, a2, b1, b2 in matcher.get_opcodes():
                    if tag == "equal":
                        continue
                    heard = " ".join(known.get(w, "") for w, _, _ in path[b1:b2])
                    if b2 > b1:
                        start, stop = path[b1][1], path[b2 - 1][2]
                        start, stop = offset + start / FRAME_RATE, offset + stop / FRAME_RATE
                    else:
                        start, stop = placed[a1].start, placed[a2 - 1].end
                    edits.append(Edit(tuple(placed[i].index for i in range(a1, a2)), heard,
                                      max(start, 0.0), stop,
                                      placed[a1].index if a1 < len(placed)
                                      else placed[-1].index + 1))
        return edits

    def _short_word_names(self) -> tuple[dict, dict]:
        """({dictionary name: short word} of :data:`SHORT_WORDS` as the lexicon says them:
        the ones offered in, the same with their other pronunciations in the dictionary
        besides: a transcript word aligned as its weak form, "the" as DH IY, is still a
        short word that may be left out or be another)."""
        from .lexicon import cmudict

        offered = {self._word_name(SHORT_WORDS[w].split()): w for w in SHORT_WORDS}
        known = dict(offered)
        for word in SHORT_WORDS:
            for variant in cmudict().variants(word):
                known.setdefault(self._word_name([arpabet_for_sphinx(str(p))
                                                  for p in variant]), word)
        return offered, known

    def fit(self, samples: np.ndarray, alignment: Alignment) -> Fit:
        """How well the forced ``alignment`` of ``samples`` fits, word by word and pause by
        pause, against the free phones' decoding of the same audio
        (:meth:`free_phone_scores`)."""
        return word_fit(alignment, self.free_phone_scores(samples, alignment))

    def free_phone_scores(self, samples: np.ndarray, alignment: Alignment) -> np.ndarray:
        """(F,) the score of each 10 ms frame of ``samples`` (F = its frames, one more for
        a part-frame; NaN where the decoding covers none) in a free decoding as any
        phones: PocketSphinx's phone loop over each stretch the ``alignment`` decoded as
        one utterance (:attr:`Alignment.spans`), padded as it was, so the features (the
        cepstral mean is the utterance's) and the scores' scale are the alignment's."""
        with self._lock:
            return self._free_scores(samples, alignment)

    def _free_scores(self, samples: np.ndarray, alignment: Alignment) -> np.ndarray:
        """:meth:`free_phone_scores`, the lock held."""
        frame = SAMPLE_RATE // FRAME_RATE
        scores = np.full(len(samples) // frame + 1, np.nan)  # NaN: a frame no phone covers
        decoder = self._scoring_decoder()
        logmath = decoder.get_logmath()
        for first, end in alignment.spans or ((0, len(samples)),):
            decoder.reinit_feat()
            decoder.activate_search(_FREE_PHONES)
            _decode(decoder, _padded_pcm(samples[first:end]))
            shift = first // frame - _PAD_FRAMES
            for segment in decoder.seg():
                begin = segment.start_frame + shift
                stop = segment.end_frame + 1 + shift
                # The segment's acoustic score comes as a probability; its log is the
                # scaled log-likelihood the alignment's scores are in.
                score = logmath.log(segment.ascore) if segment.ascore > 0 else -1e9
                scores[max(begin, first // frame):max(min(stop, len(scores)), 0)] = \
                    score / max(stop - begin, 1)
        return scores

    def _shared_decoder(self):
        """The searching decoder, made once (loading the model takes about 0.15 s) and
        kept: the word-level passes."""
        if self._decoder_made is None:
            self._decoder_made = self._decoder(lm=None)
        return self._decoder_made

    def _scoring_decoder(self):
        """The scoring decoder, made once and kept: the phone-level pass and the free phone
        search, with every senone scored each frame (``compallsen``), so that a frame's
        scores are against the best of them all and the two passes' scores subtract (the
        searching decoder scores only the senones its search reaches, against the best of
        those: a wrong word's frames scored well against other wrong phones)."""
        if self._scoring_made is None:
            decoder = self._decoder(lm=None, compallsen=True)
            with _configured(decoder, {**FREE_PHONE_BEAMS, "lw": FREE_PHONE_WEIGHT}):
                decoder.add_allphone_file(_FREE_PHONES, self._phone_model())
            self._scoring_made = decoder
        return self._scoring_made

    def _phone_model(self) -> str:
        """The phone bigram shipped with the model (the free phone search's)."""
        import os

        return os.path.join(self._pocketsphinx.get_model_path(), "en-us",
                            "en-us-phone.lm.bin")

    def _fresh_decoder(self):
        """The decoder, its feature extraction started afresh for a new recording:
        PocketSphinx carries the live cepstral mean and the feature buffers from one
        utterance to the next (resetting the mean alone is not enough), so a used decoder's
        alignment depended on what it decoded before — a batch worker's earlier jobs, a
        test session's earlier tests. Started afresh, a recording aligns as it does in a
        fresh ``lipc align``."""
        decoder = self._shared_decoder()
        decoder.reinit_feat()
        return decoder

    def _word_name(self, phones) -> str:
        """The dictionary word for a pronunciation, added the first time it is needed: words
        are named by their phones, so a transcript's word is exactly its pronunciation. The
        name has a prefix no dictionary word has: bare, 'a' (AH) was named 'ah', which the
        stock dictionary already holds as AA (and 'I', AY, met its 'ay', EY), so those
        words were aligned with the wrong vowel."""
        name = _WORD_PREFIX + "_".join(phones).lower()
        # Both decoders get every word, in the same order: the scoring decoder runs the
        # phone pass over the searching decoder's words, by their dictionary ids.
        for decoder in (self._shared_decoder(), self._scoring_decoder()):
            if decoder.lookup_word(name) is None:
                decoder.add_word(name, " ".join(phones), True)
        return name

    def _longest_prefix(self, decoder, pcm: bytes, names) -> tuple[int, int]:
        """(k, frame): the most words of the transcript that align from its start, the rest
        of the recording taken as a pause (bisected), and the frame where the k-th ends."""
        low, high, end = 0, len(names) - 1, 0
        while low < high:
            middle = (low + high + 1) // 2
            _set_words(decoder, names[:middle])
            _decode(decoder, pcm)
            segments = [s for s in decoder.seg() or () if s.word not in _PAUSES] \
                if decoder.hyp() is not None else []
            if len(segments) == middle:
                low, end = middle, segments[-1].end_frame + 1
            else:
                high = middle - 1
        return low, end


def _set_words(decoder, names) -> None:
    """Search ``decoder`` for ``names`` (each word's alternative dictionary names, its
    own first) in order: PocketSphinx's alignment grammar where every word has one
    pronunciation, else a grammar through each word's alternatives, equally likely (the
    acoustics choose)."""
    if all(len(alternatives) == 1 for alternatives in names):
        decoder.set_align_text(" ".join(alternatives[0] for alternatives in names))
        return
    transitions = [(state, state + 1, 1.0 / len(alternatives), name)
                   for state, alternatives in enumerate(names) for name in alternatives]
    decoder.add_fsg(_WORDS_SEARCH, decoder.create_fsg(_WORDS_SEARCH, 0, len(names),
                                                      transitions))
    decoder.activate_search(_WORDS_SEARCH)


def _word_pass(decoder, pcm: bytes, names) -> bool:
    """The word-level pass over the transcript's words (:func:`_set_words`); whether a
    path was found."""
    _set_words(decoder, names)
    _decode(decoder, pcm)
    if decoder.hyp() is None:
        return False
    return len([s for s in decoder.seg() or () if s.word not in _PAUSES]) == len(names)


def _short_word_path(decoder, names, shorts: dict, pcm: bytes, known=None):
    """The (word, first frame, end frame) of the best path's words through ``names`` with
    short-word edits (:meth:`Aligner.short_word_edits`; ``shorts``: the short words'
    dictionary names, offered; ``known``, those with their other pronunciations: a
    transcript word among them may be left out or be another) in ``pcm``; None if the
    search found none."""
    count = len(names)
    known = shorts if known is None else known
    edit = SHORT_WORD_EDIT / len(shorts)
    transitions = []
    for state, name in enumerate(names):
        transitions.append((state, state + 1, 1.0, name))
        if name in known:
            transitions.append((state, state + 1, SHORT_WORD_EDIT))
            transitions += [(state, state + 1, edit, other) for other in shorts
                            if other != name]
    for state in range(count + 1):
        transitions += [(state, state, edit, other) for other in shorts]
    with _configured(decoder, SHORT_WORD_BEAMS):
        decoder.add_fsg(_SHORT_WORD_SEARCH, decoder.create_fsg(_SHORT_WORD_SEARCH, 0, count,
                                                               transitions))
    decoder.activate_search(_SHORT_WORD_SEARCH)
    _decode(decoder, pcm)
    if decoder.hyp() is None:
        return None
    return [(s.word, s.start_frame, s.end_frame + 1) for s in decoder.seg()
            if s.word.startswith(_WORD_PREFIX)]


@contextmanager
def _configured(decoder, settings: dict):
    """``decoder``'s configuration with ``settings`` for the block, as it was after: a
    search takes its beams and language weight from the configuration when it is made,
    and the other searches keep the decoder's own."""
    kept = {key: decoder.config[key] for key in settings}
    for key, value in settings.items():
        decoder.config[key] = value
    try:
        yield decoder
    finally:
        for key, value in kept.items():
            decoder.config[key] = value


def _padded_pcm(samples: np.ndarray) -> bytes:
    """16-bit PCM of ``samples`` (float in [-1, 1], or int16 already) with
    :data:`PADDING` s of silence at both ends."""
    if samples.dtype == np.int16:
        pad = np.zeros(int(PADDING * SAMPLE_RATE), "<i2")
        return np.concatenate([pad, samples.astype("<i2", copy=False), pad]).tobytes()
    pad = np.zeros(int(PADDING * SAMPLE_RATE), np.float32)
    padded = np.concatenate([pad, samples.astype(np.float32), pad])
    return (np.clip(padded, -1, 1) * 32767).round().astype("<i2").tobytes()


def _peak(samples: np.ndarray) -> float:
    """The largest absolute sample in [-1, 1] units (int16 samples over 32767), by two
    reductions rather than an array of absolute values (which would double a long
    recording's memory)."""
    peak = max(float(samples.max()), -float(samples.min()))
    return peak / 32767 if samples.dtype == np.int16 else peak


def _decode(decoder, pcm: bytes) -> None:
    decoder.start_utt()
    decoder.process_raw(pcm, full_utt=True)
    decoder.end_utt()


def _entries(decoder, first_frame: int) -> list:
    """The decoder's phone-level alignment as plain entries (copied out while it is
    alive): (name, first frame, frames, score, [(phone, first frame, frames, score), ...]),
    frames of the recording (the padding taken off, ``first_frame`` added)."""
    shift = first_frame - _PAD_FRAMES
    alignment = decoder.get_alignment()
    entries = [(w.name, w.start + shift, w.duration, w.score,
                [(p.name, p.start + shift, p.duration, p.score) for p in w])
               for w in alignment]
    del alignment
    return entries


def _alignment(entries, duration: float, spans=(), choices=None) -> Alignment:
    """The :class:`Alignment` of ``entries`` (:func:`_entries`, in time order) in a
    recording of ``duration`` s, decoded in ``spans``: times clamped to the recording, a
    pause never before the end of what precedes it (chunks' paddings overlap); ``choices``,
    for each word {dictionary name: pronunciation index}, say which variant each word is."""
    words, pauses, reached = [], [], 0.0

    def seconds(frame):
        return min(max(frame / FRAME_RATE + BOUNDARY_IN_FRAME, 0.0), duration)

    for name, first, frames, score, phones in entries:
        start, end = max(seconds(first), reached), seconds(first + frames)
        per_frame = score / max(frames, 1)
        if name in _PAUSES:
            if end > start:
                pauses.append(Pause(start, end, per_frame))
                reached = end
            continue
        chosen = choices[len(words)] if choices and len(words) < len(choices) else {}
        words.append(AlignedWord(len(words), start, end, tuple(
            AlignedPhone(symbol, seconds(begin), seconds(begin + count),
                         score / max(count, 1))
            for symbol, begin, count, score in phones), per_frame, chosen.get(name, 0)))
        reached = max(reached, end)
    return Alignment(tuple(words), tuple(pauses), duration, tuple(spans))


def shown(alignment: Alignment, shortest: float = SHORTEST_REST,
          samples: np.ndarray | None = None) -> Alignment:
    """``alignment`` as a script shows it: a pause between two words shorter than
    ``shortest`` s is no rest. Before a word that starts with a stop it is the stop's
    closure (the silence of a voiceless stop's closure is what the aligner took as a
    pause: "pickled", "cupboard", "poems" started 51-58 ms late against the closure's
    start), so the stop starts where the pause does; elsewhere the sound before it is
    held over it. Pauses at either end, and longer ones, stay. The words' scores are
    kept (the transcript check weighs the aligner's own segments, before this).

    Given ``samples`` ((n,) at :data:`SAMPLE_RATE` Hz), the pause's sound decides
    (:func:`_sounded_onset`): a stop after a stop ("get back", "used to") starts with its
    own closure, the last quiet run, and the release of the stop before, which the pause
    took too, is held by the word before (at the pause's start they were -95 and -88 ms);
    a word whose first phone the path squeezed to the shortest a phone lasts takes the
    pause's sound ("a hole": the pause was the H's breath, the hole +94 ms late)."""
    words = list(alignment.words)
    kept = []
    for pause in alignment.pauses:
        before = next((k for k in range(len(words) - 1, -1, -1)
                       if words[k].end <= pause.start + 1e-9), None)
        after = before + 1 if before is not None else None
        if (before is None or after >= len(words) or pause.end - pause.start >= shortest
                or words[after].start > pause.end + 1e-9):
            kept.append(pause)
            continue
        stop = bool(words[after].phones) and words[after].phones[0].symbol in STOP_PHONES
        onset = (_sounded_onset(samples, pause, words[after], short=True)
                 if samples is not None and words[after].phones else None)
        if onset is not None and abs(onset - words[after].start) <= 0.5 / FRAME_RATE:
            onset = words[after].start
        if onset is None and stop:
            onset = pause.start
        if onset is None:
            onset = pause.end
        elif onset < words[after].start - 1e-9 or stop:
            _start_at(words, after, onset)
        _hold_until(words, before, onset)
    return replace(alignment, words=tuple(words), pauses=tuple(kept))


def _hold_until(words: list, index: int, end: float) -> None:
    """Word ``index`` of ``words`` (in place) with its last sound held until ``end`` s."""
    if end > words[index].end + 1e-9:
        last = replace(words[index].phones[-1], end=end)
        words[index] = replace(words[index], end=end,
                               phones=words[index].phones[:-1] + (last,))


#: How far past a word's aligned start its sound's start is looked for (s, within its first
#: phone): the acoustic model may put a stop's burst or a squeezed phone's end there.
ONSET_REACH = 0.06
#: A pause's own stretch of sound before a stop's closure, at least this long (s), is the
#: word before's: the closure is heard and the stop starts with it.
SOUND_BEFORE_CLOSURE = 0.05


def on_the_sound(alignment: Alignment, samples: np.ndarray) -> Alignment:
    """``alignment`` as :func:`shown` makes it of ``samples`` with the start of each word
    after a pause put where its sound starts, within the pause: at slow speech the acoustic
    model takes stretches of a voice for silence and squeezes the word after into its
    shortest phones (measured on espeak-ng at 120 words a minute: "bay" +286 ms, "apart"
    +183, "makes" +156), and a stop after a pause begins with its closure's silence, which
    the pause took ("canoe" +63 against the closure's start). Words whose first phone is
    squeezed (:data:`SHORTEST_PHONE`), or is a stop, are moved: to the start of the last
    quiet run (:func:`~lipscript.speech.closures.quiet_spans`) before their aligned start
    for a stop with sound before it in the pause (the closure), else to where that run
    ends (the sound starts); a pause with no quiet run is speech throughout. The word's
    squeezed phones — and the next word's, if all of this word's were ("back to her":
    'her' +68 ms) — are spread over the stretch gained (by the duration model's inherent
    durations); what is left of the pause, if under :data:`SHORTEST_REST` s, is the word
    before's last sound held. A word starting with a vowel whose start the path put in
    a silence (:func:`_vowel_onset`) starts where the silence ends. ``samples``: (n,) at
    :data:`SAMPLE_RATE` Hz."""
    alignment = shown(alignment, samples=samples)
    words = list(alignment.words)
    kept = []
    starts = {round(w.start * 1000): k for k, w in enumerate(words)}
    for pause in alignment.pauses:
        after = starts.get(round(pause.end * 1000))
        if after is None or not words[after].phones:
            kept.append(pause)
            continue
        onset = _sounded_onset(samples, pause, words[after])
        if onset is None:
            kept.append(pause)
            continue
        _start_at(words, after, onset)
        before = after - 1
        if onset - pause.start >= SHORTEST_REST - 1e-9 or before < 0:
            if onset > pause.start + 1e-9:
                kept.append(replace(pause, end=onset))
            continue
        _hold_until(words, before, onset)
    for k in range(1, len(words)):
        onset = _vowel_onset(samples, words[k - 1], words[k])
        if onset is not None:
            first = replace(words[k].phones[0], start=onset)
            words[k] = replace(words[k], start=onset, phones=(first,) + words[k].phones[1:])
            _hold_until(words, k - 1, onset)
    return replace(alignment, words=tuple(words), pauses=tuple(kept))


def _vowel_onset(samples: np.ndarray, before: AlignedWord, word: AlignedWord
                 ) -> float | None:
    """Where ``word``, right after ``before``, starts in its sound when it starts with a
    vowel that the path began in a silence (a quiet run,
    :func:`~lipscript.speech.closures.quiet_spans`, over its aligned start, ending within
    :data:`ONSET_REACH` s and its first phone less :data:`SHORTEST_PHONE`): where the
    silence ends ("straight, and": 'and' -50 ms, the phrase's pause in its vowel); None
    to leave it. A vowel is never silent, so the silence is the word before's."""
    first = word.phones[0] if word.phones else None
    if first is None or first.symbol not in _VOWELS or before.end < word.start - 1e-9:
        return None
    from .closures import quiet_spans

    latest = min(first.end - SHORTEST_PHONE, word.start + ONSET_REACH)
    runs = quiet_spans(samples, SAMPLE_RATE, word.start - ONSET_REACH, latest + 0.01)
    over = runs[(runs[:, 0] <= word.start + 0.5 / FRAME_RATE)
                & (runs[:, 1] > word.start + 0.5 / FRAME_RATE)] if len(runs) else runs
    if not len(over) or over[-1, 1] > latest + 1e-9:
        return None
    return float(over[-1, 1])


def sounded_pauses(placed: Alignment, samples: np.ndarray,
                   least: float = SHORTEST_REST) -> list[Unmatched]:
    """The pauses between two words of ``placed`` (the aligner's alignment of ``samples``
    as :func:`on_the_sound` placed it: the words after the pauses given their sound) that
    hold at least ``least`` s of sound (not
    :func:`~lipscript.speech.closures.quiet_spans`): speech the transcript lacks (:class:`Unmatched`
    with no words). A word left out of a transcript is mostly aligned as a pause over its
    sound, whose silence fits the acoustic model about as well as true pauses do on
    espeak-ng's voices ("makes" left out of "The juice of lemons makes fine punch": -23
    against free phones; true pauses to -24); its sound is not silence. The pause after
    the last word is left out: there it is mostly the last word's clipped end (weighed
    too, it warned 10 more of the 166 true transcripts for 3 more of the 332 wrong ones
    found, none of them held out). Measured (benchmarks/align.py): see :data:`WARNING`."""
    from .closures import quiet_spans

    found = []
    for pause in placed.pauses:
        after = next((w.index for w in placed.words if w.start >= pause.end - 1e-9), None)
        if after is None or after == 0 or pause.end - pause.start < least:
            continue
        runs = np.clip(quiet_spans(samples, SAMPLE_RATE, pause.start, pause.end),
                       pause.start, pause.end)
        quiet = float(np.sum(runs[:, 1] - runs[:, 0])) if len(runs) else 0.0
        if pause.end - pause.start - quiet >= least - 1e-9:
            found.append(Unmatched((), pause.start, pause.end, before=after))
    return found


def _sounded_onset(samples: np.ndarray, pause: Pause, word: AlignedWord,
                   short: bool = False) -> float | None:
    """Where ``word``, after ``pause``, starts in the sound (:func:`on_the_sound`), or None
    to leave it (its first phone neither squeezed nor a stop, or no earlier start).
    ``short``: the pause is under :data:`SHORTEST_REST` s (:func:`shown`), where a stop
    with no sound before its quiet run starts with the pause (the run is its closure);
    the onset even where it is the word's aligned start."""
    from .closures import quiet_spans

    first = word.phones[0]
    squeezed = first.end - first.start <= SHORTEST_PHONE + 1e-6
    stop = first.symbol in STOP_PHONES
    if not (squeezed or stop):
        return None
    reach = min(first.end, word.start + ONSET_REACH)
    runs = quiet_spans(samples, SAMPLE_RATE, pause.start, reach)
    runs = runs[runs[:, 0] < word.start]
    # The pause's silence: a quiet run as long as a rest, or one from about its start (a
    # tail of the word before may come first).
    silent = runs[(runs[:, 1] - runs[:, 0] >= SHORTEST_REST - 1e-9)
                  | (runs[:, 0] <= pause.start + SOUND_BEFORE_CLOSURE)]
    if stop and len(runs) and runs[-1, 0] > pause.start + SOUND_BEFORE_CLOSURE \
            and (not len(silent) or silent[-1, 1] < runs[-1, 0]):
        onset = runs[-1, 0]   # sound, then the stop's closure
    elif stop and short:
        onset = pause.start   # the pause is the closure
    elif len(silent):
        onset = silent[-1, 1]   # the pause's silence, then the word's sound
    else:
        onset = pause.start   # sound throughout the pause
    onset = min(max(onset, pause.start), first.end - SHORTEST_PHONE)
    return onset if short or abs(onset - word.start) > 0.5 / FRAME_RATE else None


def _start_at(words: list, index: int, onset: float) -> None:
    """Word ``index`` of ``words`` (in place) starting at ``onset`` s: its squeezed first
    phones (each at :data:`SHORTEST_PHONE`, up to the first that is not; where all of its
    phones are, on into the words after it that follow without a pause) spread over the
    stretch from there to their end by the duration model's inherent durations; or, none
    squeezed, its first phone starting there."""
    from .durations import load_model

    def squeezed(phone):
        return phone.end - phone.start <= SHORTEST_PHONE + 1e-6

    # The run of squeezed phones from the word's start: (word, phone) indices.
    run = [(index, 0)]
    k = index
    while squeezed(words[k].phones[run[-1][1]]):
        if run[-1][1] + 1 < len(words[k].phones):
            run.append((k, run[-1][1] + 1))
        elif k + 1 < len(words) and words[k + 1].phones \
                and abs(words[k + 1].start - words[k].end) < 1e-6:
            k += 1
            run.append((k, 0))
        else:
            break
    if len(run) > 1 and not squeezed(words[run[-1][0]].phones[run[-1][1]]):
        run.pop()
    phones = [words[w].phones[p] for w, p in run]
    segments = load_model().segments
    weights = np.array([segments.get(p.symbol, (80.0, 50.0))[0] for p in phones])
    bounds = onset + (phones[-1].end - onset) * np.concatenate(
        [[0.0], np.cumsum(weights) / weights.sum()])
    for j, (w, p) in enumerate(run):
        placed = list(words[w].phones)
        placed[p] = replace(placed[p], start=float(bounds[j]), end=float(bounds[j + 1]))
        start = placed[0].start
        words[w] = replace(words[w], phones=tuple(placed), start=start,
                           end=placed[-1].end)


def spread_rest(partial: Alignment, words) -> Alignment:
    """A whole alignment of ``words`` ((text, ARPAbet phones) each, all of the transcript)
    from ``partial``, the alignment of its first words (:attr:`Mismatch.partial`): the
    words after those are spread evenly, phone by phone, over the rest of the recording —
    what ``--no-word-check`` makes of a transcript the recording has no path through, so
    that it is never refused (a warning says from which word). Their scores are 0."""
    done = len(partial.words)
    rest = [[arpabet_for_sphinx(p) for p in phones] for _, phones in words[done:]]
    start = partial.words[-1].end if partial.words else 0.0
    count = sum(len(phones) for phones in rest)
    step = (partial.duration - start) / max(count, 1)
    placed, clock = list(partial.words), start
    for k, phones in enumerate(rest):
        first = clock
        made = []
        for symbol in phones:
            made.append(AlignedPhone(symbol, clock, clock + step))
            clock += step
        placed.append(AlignedWord(done + k, first, clock, tuple(made), 0.0))
    return replace(partial, words=tuple(placed))


def _quiet_point(samples: np.ndarray, near: int, energies=None) -> int:
    """The sample starting the quietest 10 ms of ``samples`` within
    :data:`CHUNK_SLACK` s of sample ``near``: where a chunk ends (best in a pause).
    ``energies``: each 10 ms frame's, given (the float samples' that int16 ``samples``
    were rounded from), used where the search is on their grid."""
    frame = SAMPLE_RATE // FRAME_RATE
    slack = int(CHUNK_SLACK * SAMPLE_RATE)
    low, high = max(near - slack, frame), min(near + slack, len(samples) - frame)
    region = samples[low:high]
    frames = len(region) // frame
    if energies is not None and low % frame == 0:
        given = energies[low // frame:low // frame + frames]
        if len(given) == frames and frames:
            return low + int(np.argmin(given)) * frame
    energy = np.square(region[:frames * frame].astype(np.float64)).reshape(frames, frame)
    return low + int(np.argmin(energy.sum(axis=1))) * frame


def _clipped_ending(phones) -> int:
    """How many of the final word's last ``phones`` are a clipped ending: consonants after
    its last vowel that the forced path squeezed to the shortest a phone can last
    (:data:`SHORTEST_PHONE` s, one frame per HMM state), because the recording ends
    before them (measured on espeak-ng's voices: "planks" said as "pla-", its final NG K S
    at three frames each and -120 to -155 below the median). Only consonants: a vowel
    squeezed is a word not said (a transcript running past the recording, "... himself
    today": T at 50 ms, then AH D EY squeezed)."""
    count = 0
    for phone in reversed(phones):
        if phone.symbol in _VOWELS or phone.end - phone.start > SHORTEST_PHONE + 1e-6:
            break
        count += 1
    return count if count < len(phones) else 0


def word_fit(alignment: Alignment, free: np.ndarray) -> Fit:
    """The :class:`Fit` of ``alignment`` given the free phones' score of each frame of its
    recording (``free``, (F,)). The final word's clipped ending (:func:`_clipped_ending`)
    is left out of its fit: the recording ends before those sounds."""
    words, frames = [], []
    for word in alignment.words:
        phones = word.phones
        if word is alignment.words[-1]:
            phones = phones[:len(phones) - _clipped_ending(phones)]
        forced = spent = 0.0
        counted = 0
        for phone in phones:
            first, stop = _frames_of(phone.start, phone.end, len(free))
            known = free[first:stop][~np.isnan(free[first:stop])]
            forced += phone.score * len(known)
            spent += float(known.sum())
            counted += len(known)
        words.append((forced - spent) / counted if counted else np.nan)
        frames.append(counted)
    fits = np.array(words, float)
    local = np.array([_median(fits[max(k - FIT_WINDOW, 0):k + FIT_WINDOW + 1])
                      for k in range(len(fits))])
    pauses = []
    for pause in alignment.pauses:
        first, stop = _frames_of(pause.start, pause.end, len(free))
        known = free[first:stop][~np.isnan(free[first:stop])]
        if len(known):
            pauses.append((pause, pause.score - float(known.mean())))
    return Fit(fits, np.array(frames, int), local, tuple(pauses))


def _confirmed_edits(fit: Fit, edits, count: int, short: float) -> list[Unmatched]:
    """The :class:`Unmatched` places of ``edits`` whose words fit ``short`` below the
    median around them (an inserted word: either word beside it)."""
    below = np.nan_to_num(fit.words - fit.local)
    found = []
    for edit in edits:
        near = edit.words or tuple(k for k in (edit.before - 1, edit.before) if 0 <= k < count)
        if near and min(below[k] for k in near) < short:
            found.append(Unmatched(edit.words, edit.start, edit.end, before=edit.before,
                                   heard=edit.heard))
    return found


def _frames_of(start: float, end: float, count: int) -> tuple[int, int]:
    """The recording's frames [first, stop) of a stretch :func:`_alignment` timed (its times
    are a frame's start plus :data:`BOUNDARY_IN_FRAME`), within ``count`` frames."""
    first = min(int(np.floor(start * FRAME_RATE + 1e-6)), count)
    return first, max(min(int(np.floor(end * FRAME_RATE + 1e-6)), count), first)


def _median(values: np.ndarray) -> float:
    known = values[~np.isnan(values)]
    return float(np.median(known)) if len(known) else 0.0


def mismatches(fit: Fit, alignment: Alignment, edits=None, poor: float = POOR_FIT,
               pair: float = PAIR_SHORTFALL, word: float = WORD_SHORTFALL,
               evidence: tuple = (WORD_EVIDENCE, PAIR_EVIDENCE),
               pause: float = PAUSE_FIT, shortest: float = PAUSE_CHECKED,
               short: float = SHORT_WORD_SHORTFALL) -> list[Unmatched]:
    """The places where ``alignment`` (its :class:`Fit` ``fit``) does not match its
    recording: the transcript fitting poorly throughout (the words around one fit below
    ``poor`` at their median; reported first, at the worst of them, ``whole``); a word
    whose shortfall below the median around it is below ``word`` per frame (at least
    :data:`FEWEST_FRAMES` frames) or ``evidence[0]`` times the square root of its
    frames, or two neighbours' together below ``pair`` per frame or ``evidence[1]`` (the
    worse of the two reported; neighbours reported together); a pause of at least
    ``shortest`` s whose silence fits ``pause`` or more below the free phones (speech the
    transcript lacks). The rest in time order. Given ``edits`` (:class:`Edit`, from
    :meth:`Aligner.short_word_edits`), the places where those are instead: each edit
    whose transcript words (the two beside an inserted word) fall ``short`` below the
    median fit around them."""
    if edits is not None:
        return _confirmed_edits(fit, edits, len(alignment.words), short)
    placed = alignment.words
    count = len(placed)
    found: list[Unmatched] = []
    poorly = np.flatnonzero(fit.local < poor)
    if len(poorly):
        around = range(max(poorly[0] - FIT_WINDOW, 0), min(poorly[0] + FIT_WINDOW + 1, count))
        worst = min(around, key=lambda k: np.inf if np.isnan(fit.words[k]) else fit.words[k])
        found.append(Unmatched((worst,), placed[worst].start, placed[worst].end, whole=True))
    below = np.nan_to_num(fit.words - fit.local)
    frames = fit.frames.astype(float)
    flagged = set(np.flatnonzero(((below < word) & (frames >= FEWEST_FRAMES))
                                 | (below * np.sqrt(frames) < evidence[0])).tolist())
    for k in range(count - 1):
        total = frames[k] + frames[k + 1]
        shortfall = below[k] * frames[k] + below[k + 1] * frames[k + 1]
        if total and (shortfall / total < pair or shortfall / np.sqrt(total) < evidence[1]):
            flagged.add(k if below[k] <= below[k + 1] else k + 1)
    run: list = []
    for k in sorted(flagged) + [None]:
        if run and (k is None or k != run[-1] + 1):
            found.append(Unmatched(tuple(run), placed[run[0]].start, placed[run[-1]].end))
            run = []
        if k is not None:
            run.append(k)
    for gap, gap_fit in fit.pauses:
        if gap.end - gap.start >= shortest - 1e-9 and gap_fit < pause:
            after = next((w.index for w in placed if w.start >= gap.end - 1e-9), count)
            found.append(Unmatched((), gap.start, gap.end, before=after))
    # Words beside speech the transcript lacks fit badly too (the forced path stretched
    # them over part of it): the speech is the place, the words are not reported apart.
    lacking = [r for r in found if not r.words]
    found = [r for r in found if not r.words or r.whole or not any(
        abs(r.end - gap.start) < 1.5 / FRAME_RATE or abs(r.start - gap.end) < 1.5 / FRAME_RATE
        for gap in lacking)]
    return sorted(found, key=lambda r: (not r.whole, r.start))


def _overlap(a: Unmatched, b: Unmatched, touching: bool = False) -> bool:
    """Whether two places are one: a word in common, or overlapping times (``touching``:
    or one ending where the other starts)."""
    if touching:
        return bool(set(a.words) & set(b.words)) or (a.start <= b.end + 1e-9
                                                     and b.start <= a.end + 1e-9)
    return bool(set(a.words) & set(b.words)) or (a.start < b.end and b.start < a.end)


def _merged(found: list[Unmatched], touching: bool = False) -> list[Unmatched]:
    """``found`` (places from several searches) without the ones an earlier place already
    covers (:func:`_overlap`), the whole transcript's poor fit first, then in time order."""
    kept: list[Unmatched] = []
    for place in found:
        if not any(_overlap(place, other, touching) and not other.whole for other in kept):
            kept.append(place)
    return sorted(kept, key=lambda r: (not r.whole, r.start))


_ALIGNER: list = []


def aligner() -> Aligner:
    """The PocketSphinx aligner; an :class:`AlignmentError` with the install hint when
    PocketSphinx is not installed."""
    if not _ALIGNER:
        try:
            _ALIGNER.append(Aligner())
        except ImportError:
            raise AlignmentError("error: alignment needs PocketSphinx, which is not installed\n"
                                 f"  hint: {INSTALL_HINT}") from None
    return _ALIGNER[0]
