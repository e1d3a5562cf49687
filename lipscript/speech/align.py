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

A transcript that does not match the audio is found in three ways. If no path through all
the words exists, the alignment fails; the longest prefix of the transcript that still
aligns (the rest of the recording taken as a pause) says where it broke down
(:class:`Mismatch`, bisected: a handful of passes). If a path exists, a forced path can
still run through words the recording does not say, or over speech the transcript lacks:
:meth:`Aligner.unmatched` tests each word against a free loop of phones (a likelihood
ratio decided by one more decoding, in windows, through a grammar where the loop may take
any word's place or come between words) and reports :class:`Unmatched` stretches; and a
pause that scores like speech (:data:`SPEECH_IN_PAUSE`) is words the transcript lacks.

Recordings longer than :data:`CHUNK_LONGEST` s are aligned in chunks of about
:data:`CHUNK_SECONDS` s (:meth:`Aligner._align_chunked`), so memory stays bounded.

Like the synthesiser, the aligner is one object with a ``name`` and an ``align(audio,
words)`` method; :mod:`lipscript.talk` builds the script.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass

import numpy as np

from ..errors import LipscriptError
from .arpabet import CONSONANTS, VOWELS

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
#: A pause of at least :data:`PAUSE_CHECKED` s whose acoustic score per frame (PocketSphinx's
#: scaled log-likelihood relative to the best state, 0 the best) is below this holds speech:
#: measured (benchmarks/align.py), real pauses score about -5 to -20 clean and stay above
#: -35 at 5 dB SNR; a word left out of the transcript and taken as a pause scores -60.
SPEECH_IN_PAUSE = -45
PAUSE_CHECKED = 0.2
#: The check's grammar (:meth:`Aligner.unmatched`): the probability of entering the free
#: phone loop (in place of a word, or between two), of each further phone in it, and of
#: leaving a word out; its beams, narrower than the alignment's (a transcript path that
#: falls this far behind the loop's is dropped: the window does not match; searching such
#: a window again with beams of 1e-80 spared one true sentence of espeak-ng's, lost
#: wrong ones in noise and cost a third of the speed at 10 dB: not done). Measured in
#: benchmarks/align.py: the loop's entry sets the trade-off between wrong transcripts
#: caught and true ones refused.
LOOP_PROBABILITY = 1e-20
LOOP_PHONE_PROBABILITY = 0.5
SKIP_PROBABILITY = 1e-20
CHECK_BEAMS = {"beam": 1e-40, "pbeam": 1e-40, "wbeam": 1e-40}
#: A stretch the loop wins is reported only where the forced alignment's score per frame
#: there is also this far below the recording's median word score (PocketSphinx's scaled
#: log-likelihood per frame; measured in benchmarks/align.py, --calibrate).
CONFIRM_SCORE = -35
#: The shortest a phone can last in the acoustic model (s): three HMM states of a frame.
SHORTEST_PHONE = 3 / FRAME_RATE
#: Words per window of the check, and the recording added either side of a window.
CHECK_WINDOW = 12
CHECK_MARGIN = 0.3
#: The phones of the loop: the acoustic model's, less silence (the CMU dictionary's 39,
#: in alphabetical order).
LOOP_PHONES = tuple(sorted(VOWELS + CONSONANTS))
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
#: Audio quieter than this peak (full scale 1) is silence: there is nothing to align.
SILENCE_PEAK = 1e-3
INSTALL_HINT = "pip install 'lipscript[speech]'"

_PAUSES = frozenset(("<sil>", "<s>", "</s>", "[NOISE]", "SIL", "sil"))
_PAD_FRAMES = int(round(PADDING * FRAME_RATE))
#: The dictionary names of the phone loop's one-phone words, and of transcript words.
_LOOP_PREFIX = "loop_"
_WORD_PREFIX = "w_"
_VOWELS = frozenset(VOWELS)


class AlignmentError(LipscriptError):
    """The recording and the transcript could not be aligned (the message says where)."""


class Mismatch(AlignmentError):
    """The transcript does not match the recording: ``aligned`` is how many words of it
    align from the start (their times in ``words``), ``at`` the time (s) the last of them
    ends, or ``pause`` the (start, end) of a pause that holds speech."""

    def __init__(self, message, aligned: int = 0, at: float = 0.0, pause=None, words=()):
        super().__init__(message)
        self.aligned = aligned
        self.at = at
        self.pause = pause
        self.words = words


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
    (PocketSphinx's, 0 the best; see :data:`SPEECH_IN_PAUSE`)."""

    index: int
    start: float
    end: float
    phones: tuple[AlignedPhone, ...]
    score: float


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


@dataclass(frozen=True)
class Unmatched:
    """A stretch of the recording that does not match the transcript, ``start`` to ``end``
    (s): ``words``, indices of transcript words it does not seem to say; or, when
    ``words`` is empty, speech the transcript lacks, before its word ``before`` (its
    word count: after the last). ``whole``: no path fitted the stretch at all."""

    words: tuple[int, ...]
    start: float
    end: float
    before: int = 0
    whole: bool = False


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
        self._shared_decoder()  # load the model now (about 0.15 s), not in the first align

    def _decoder(self, **options):
        return self._pocketsphinx.Decoder(**{"samprate": SAMPLE_RATE, "bestpath": False,
                                             "loglevel": "FATAL", **BEAMS, **options})

    def align(self, samples: np.ndarray, words) -> Alignment:
        """Align ``words`` — a sequence of (text, phones) with phones ARPAbet symbols —
        with ``samples``, (n,) float32 mono at :data:`SAMPLE_RATE` Hz. Raises
        :class:`Mismatch` when they do not match (saying where), :class:`AlignmentError`
        for a silent recording or an empty transcript. A recording longer than
        :data:`CHUNK_LONGEST` s is aligned in chunks (:meth:`_align_chunked`), so memory
        stays bounded whatever its length."""
        words = [(text, [arpabet_for_sphinx(p) for p in phones]) for text, phones in words]
        if not words:
            raise AlignmentError("error: the transcript has no words to align")
        if not len(samples) or float(np.max(np.abs(samples))) < SILENCE_PEAK:
            raise AlignmentError("error: the recording is silent: there is no speech to "
                                 "align")
        with self._lock:
            decoder = self._fresh_decoder()
            names = [self._word_name(decoder, phones) for _, phones in words]
            if len(samples) <= CHUNK_LONGEST * SAMPLE_RATE:
                entries = self._align_whole(decoder, samples, names)
            else:
                entries = self._align_chunked(decoder, samples, names)
        return _alignment(entries, len(samples) / SAMPLE_RATE)

    def _align_whole(self, decoder, samples: np.ndarray, names, first_frame: int = 0,
                     aligned_before: int = 0) -> list:
        """The entries (:func:`_entries`) of ``names`` aligned with all of ``samples``,
        whose first frame is ``first_frame`` of the recording; a :class:`Mismatch` (its
        word count from the recording's start: ``aligned_before`` more) if none exists."""
        pcm = _padded_pcm(samples)
        if not _word_pass(decoder, pcm, names):
            aligned, at = self._longest_prefix(decoder, pcm, names)
            raise Mismatch("error: the transcript does not match the recording",
                           aligned_before + aligned,
                           max((at - _PAD_FRAMES + first_frame) / FRAME_RATE, 0.0))
        decoder.set_alignment()
        _decode(decoder, pcm)
        return _entries(decoder, first_frame)

    def _align_chunked(self, decoder, samples: np.ndarray, names) -> list:
        """The entries of a long recording, aligned a chunk at a time: a window of about
        :data:`CHUNK_SECONDS` s (ending at its quietest 10 ms near there) is aligned with
        as many of the next words as fit in it (a grammar that may end after any word),
        the last :data:`CHUNK_HELD_BACK` of them (perhaps cut by the window's end) are
        put back, and the next window starts where the words kept end (in the middle of
        the pause after them, if there is one). The last :data:`CHUNK_LONGEST` s or less
        are aligned whole. Each window's search is the size of a short recording's, so
        memory does not grow with the length; time grows linearly."""
        entries: list = []
        start, first = 0, 0  # the window's first sample, the transcript's next word
        frame = SAMPLE_RATE // FRAME_RATE
        while True:
            if len(samples) - start <= CHUNK_LONGEST * SAMPLE_RATE:
                entries += self._align_whole(decoder, samples[start:], names[first:],
                                             start // frame, first)
                return entries
            end = _quiet_point(samples, start + int(CHUNK_SECONDS * SAMPLE_RATE))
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
            first += keep
            start = cut * frame

    def _prefix_pass(self, decoder, samples: np.ndarray, names, first_frame: int,
                     aligned_before: int) -> list:
        """Entries of the start of ``names`` that best explains ``samples`` (a grammar
        through them in order that may end after any word); a :class:`Mismatch` at
        ``first_frame`` if no start of them fits."""
        count, final = len(names), len(names) + 1
        transitions = []
        for index, name in enumerate(names):
            if index < count - 1:
                transitions.append((index, index + 1, 0.5, name))
            transitions.append((index, final, 0.5 if index < count - 1 else 1.0, name))
        decoder.add_fsg("prefix", decoder.create_fsg("prefix", 0, final, transitions))
        decoder.activate_search("prefix")
        pcm = _padded_pcm(samples)
        _decode(decoder, pcm)
        if decoder.hyp() is None:
            raise Mismatch("error: the transcript does not match the recording",
                           aligned_before, first_frame / FRAME_RATE)
        decoder.set_alignment()
        _decode(decoder, pcm)
        return _entries(decoder, first_frame)

    def unmatched(self, samples: np.ndarray, words, alignment: Alignment
                  ) -> list[Unmatched]:
        """Where the recording does not say what the transcript says, in time order ([] when
        it does): the words of ``words`` (as for :meth:`align`) its forced ``alignment``
        runs through although the recording does not say them, and speech the transcript
        lacks. Two tests must agree: the phone loop's (:meth:`candidates`) and the forced
        alignment's own score there (:func:`forced_deficit` below :data:`CONFIRM_SCORE`)."""
        return [stretch for stretch in self.candidates(samples, words, alignment)
                if confirmed(forced_deficit(stretch, alignment))]

    def candidates(self, samples: np.ndarray, words, alignment: Alignment
                   ) -> list[Unmatched]:
        """The stretches where a free loop of phones explains the recording better than the
        transcript by more than the loop's cost. Each window of :data:`CHECK_WINDOW`
        words, on the stretch of the recording the alignment gives them
        (:data:`CHECK_MARGIN` s either side), is decoded once more through the
        transcript's words where the loop may replace any word, or come between two, at a
        cost (:data:`LOOP_PROBABILITY` to enter it, then :data:`LOOP_PHONE_PROBABILITY` a
        phone), and any word may be left out (:data:`SKIP_PROBABILITY`): a
        likelihood-ratio test of each word against whatever phones fit its frames best. A
        window where even that grammar finds no path (the transcript's path fell so far
        behind the loop's that the search dropped it) does not match as a whole: its worst
        word is reported."""
        words = [(text, [arpabet_for_sphinx(p) for p in phones]) for text, phones in words]
        found: list[Unmatched] = []
        for first in range(0, len(words), CHECK_WINDOW):
            stop = min(first + CHECK_WINDOW, len(words))
            if len(words) - stop < CHECK_WINDOW // 2:
                stop = len(words)  # no short window at the end
            begin = max(alignment.words[first].start - CHECK_MARGIN, 0.0)
            end = min(alignment.words[stop - 1].end + CHECK_MARGIN, alignment.duration)
            start_sample = int(round(begin * SAMPLE_RATE))
            part = samples[start_sample:int(round(end * SAMPLE_RATE))]
            found += self._unmatched_in(part, words[first:stop], first, start_sample,
                                        alignment)
            if stop == len(words):
                break
        return found

    def _unmatched_in(self, samples: np.ndarray, words, first: int, start_sample: int,
                      alignment: Alignment) -> list[Unmatched]:
        """:meth:`candidates` in one window: ``samples`` from ``start_sample`` of the
        recording, holding ``words``, the transcript's from index ``first``."""
        import difflib

        pcm = _padded_pcm(samples)
        offset = start_sample / SAMPLE_RATE - PADDING
        with self._lock:
            decoder = self._check_decoder()
            names = [self._word_name(decoder, phones) for _, phones in words]
            segments = _check_segments(decoder, names, pcm, CHECK_BEAMS)
        if segments is None:
            placed = alignment.words[first:first + len(words)]
            median = float(np.median([w.score for w in alignment.words]))
            worst = min(placed, key=lambda w: w.score - median)
            return [Unmatched((worst.index,), worst.start, worst.end, whole=True)]
        loops, heard, loop = [], [], []
        for word, begin, end in segments + [("</s>", 0, 0)]:
            if word.startswith(_LOOP_PREFIX):
                loop.append((begin, end))
                continue
            if loop:  # phones the transcript does not have here: its next word is heard
                loops.append((len(heard), loop[0][0], loop[-1][1]))
                loop = []
            if word not in _PAUSES and not word.startswith(("[", "(")):
                heard.append((word, begin, end))
        matcher = difflib.SequenceMatcher(a=names, b=[h[0] for h in heard], autojunk=False)
        said = {}  # transcript word -> index into heard
        for block in matcher.get_matching_blocks():
            said.update((block.a + k, block.b + k) for k in range(block.size))
        result = []
        for tag, a1, a2, _, _ in matcher.get_opcodes():
            if tag in ("replace", "delete"):
                placed = [alignment.words[first + k] for k in range(a1, a2)]
                result.append(Unmatched(tuple(first + k for k in range(a1, a2)),
                                        placed[0].start, placed[-1].end))
        for before_heard, begin, end in loops:
            start, stop = offset + begin / FRAME_RATE, offset + end / FRAME_RATE
            # The transcript word after the stretch: the first one heard after it.
            following = [k for k, h in said.items() if h >= before_heard]
            after = first + min(following) if following else first + len(names)
            if any(after - 1 in r.words or after in r.words for r in result):
                continue  # the loop stands for a word already reported
            result.append(Unmatched((), max(start, 0.0), stop, before=after))
        return sorted(result, key=lambda r: r.start)

    def _check_decoder(self):
        """The decoder of :meth:`unmatched`: the shared one, its phone loop's words added
        once."""
        decoder = self._shared_decoder()
        if decoder.lookup_word(_LOOP_PREFIX + "aa") is None:
            for phone in LOOP_PHONES:
                decoder.add_word(_LOOP_PREFIX + phone.lower(), phone, True)
        return decoder

    def _shared_decoder(self):
        """The decoder, made once (loading the model takes about 0.15 s) and kept; the
        check of an alignment goes on with it as the alignment left it."""
        if self._decoder_made is None:
            self._decoder_made = self._decoder(lm=None)
        return self._decoder_made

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

    @staticmethod
    def _word_name(decoder, phones) -> str:
        """The dictionary word for a pronunciation, added the first time it is needed: words
        are named by their phones, so a transcript's word is exactly its pronunciation. The
        name has a prefix no dictionary word has: bare, 'a' (AH) was named 'ah', which the
        stock dictionary already holds as AA (and 'I', AY, met its 'ay', EY), so those
        words were aligned with the wrong vowel."""
        name = _WORD_PREFIX + "_".join(phones).lower()
        if decoder.lookup_word(name) is None:
            decoder.add_word(name, " ".join(phones), True)
        return name

    def _longest_prefix(self, decoder, pcm: bytes, names) -> tuple[int, int]:
        """(k, frame): the most words of the transcript that align from its start, the rest
        of the recording taken as a pause (bisected), and the frame where the k-th ends."""
        low, high, end = 0, len(names) - 1, 0
        while low < high:
            middle = (low + high + 1) // 2
            decoder.set_align_text(" ".join(names[:middle]))
            _decode(decoder, pcm)
            segments = [s for s in decoder.seg() or () if s.word not in _PAUSES] \
                if decoder.hyp() is not None else []
            if len(segments) == middle:
                low, end = middle, segments[-1].end_frame + 1
            else:
                high = middle - 1
        return low, end


def _word_pass(decoder, pcm: bytes, names) -> bool:
    """The word-level pass over the transcript's words; whether a path was found."""
    decoder.set_align_text(" ".join(names))
    _decode(decoder, pcm)
    if decoder.hyp() is None:
        return False
    return len([s for s in decoder.seg() or () if s.word not in _PAUSES]) == len(names)


def _check_segments(decoder, names, pcm: bytes, beams: dict):
    """The (word, first frame, end frame) of the best path through :func:`_loop_grammar`
    over ``names`` in ``pcm``, searched with ``beams``; None if the search found none."""
    # The check's search takes its beams from the configuration when it is made.
    wide = {key: decoder.config[key] for key in beams}
    for key, value in beams.items():
        decoder.config[key] = value
    try:
        decoder.add_fsg("check", decoder.create_fsg("check", 0, len(names),
                                                    _loop_grammar(names)))
    finally:
        for key, value in wide.items():
            decoder.config[key] = value
    decoder.activate_search("check")
    _decode(decoder, pcm)
    if decoder.hyp() is None:
        return None
    return [(s.word, s.start_frame, s.end_frame + 1) for s in decoder.seg()]


def _loop_grammar(names) -> list:
    """The transitions of :meth:`Aligner.unmatched`'s grammar over the words ``names``:
    state k is before word k (``len(names)`` the final state); each state has a loop state
    of its own, entered by any phone, left for the same word (phones before it) or the
    next (phones in its place) by null transitions."""
    count = len(names)
    enter = LOOP_PROBABILITY / len(LOOP_PHONES)
    stay = LOOP_PHONE_PROBABILITY / len(LOOP_PHONES)
    transitions = []
    for state, name in enumerate(names):
        transitions += [(state, state + 1, 1.0, name), (state, state + 1, SKIP_PROBABILITY)]
    for state in range(count + 1):
        loop = count + 1 + state
        for phone in LOOP_PHONES:
            word = _LOOP_PREFIX + phone.lower()
            transitions += [(state, loop, enter, word), (loop, loop, stay, word)]
        transitions.append((loop, state, 1.0))
        if state < count:
            transitions.append((loop, state + 1, 1.0))
    return transitions


def _padded_pcm(samples: np.ndarray) -> bytes:
    """16-bit PCM of ``samples`` with :data:`PADDING` s of silence at both ends."""
    pad = np.zeros(int(PADDING * SAMPLE_RATE), np.float32)
    padded = np.concatenate([pad, samples.astype(np.float32), pad])
    return (np.clip(padded, -1, 1) * 32767).round().astype("<i2").tobytes()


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


def _alignment(entries, duration: float) -> Alignment:
    """The :class:`Alignment` of ``entries`` (:func:`_entries`, in time order) in a
    recording of ``duration`` s: times clamped to the recording, a pause never before the
    end of what precedes it (chunks' paddings overlap)."""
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
        words.append(AlignedWord(len(words), start, end, tuple(
            AlignedPhone(symbol, seconds(begin), seconds(begin + count),
                         score / max(count, 1))
            for symbol, begin, count, score in phones), per_frame))
        reached = max(reached, end)
    return Alignment(tuple(words), tuple(pauses), duration)


def _quiet_point(samples: np.ndarray, near: int) -> int:
    """The sample starting the quietest 10 ms of ``samples`` within
    :data:`CHUNK_SLACK` s of sample ``near``: where a chunk ends (best in a pause)."""
    frame = SAMPLE_RATE // FRAME_RATE
    slack = int(CHUNK_SLACK * SAMPLE_RATE)
    low, high = max(near - slack, frame), min(near + slack, len(samples) - frame)
    region = samples[low:high]
    frames = len(region) // frame
    energy = np.square(region[:frames * frame].astype(np.float64)).reshape(frames, frame)
    return low + int(np.argmin(energy.sum(axis=1))) * frame


def forced_deficit(stretch: Unmatched, alignment: Alignment) -> float:
    """How much worse than usual the forced ``alignment`` fits ``stretch``: its score per
    frame there (of the phones and pauses it overlaps, weighted by overlap) less the median
    of its words' scores (0 where it overlaps nothing). A voice the model fits poorly
    (synthetic speech) loses to the phone loop on true words too, but its forced scores
    there stay near its own median. The final word's clipped ending
    (:func:`_clipped_ending`) is not counted."""
    median = float(np.median([w.score for w in alignment.words]))
    parts = [(p.start, p.end, p.score) for p in alignment.pauses]
    for word in alignment.words:
        phones = word.phones
        if word is alignment.words[-1]:
            phones = phones[:len(phones) - _clipped_ending(phones)]
        parts += [(p.start, p.end, p.score) for p in phones]
    weight = total = 0.0
    for start, end, score in parts:
        overlap = min(end, stretch.end) - max(start, stretch.start)
        if overlap > 0:
            weight += overlap
            total += overlap * score
    return total / weight - median if weight else 0.0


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


def confirmed(deficit: float) -> bool:
    """Whether a stretch the phone loop found (:meth:`Aligner.candidates`), where the
    forced alignment's :func:`forced_deficit` is ``deficit``, is reported."""
    return deficit < CONFIRM_SCORE


def speech_in_pauses(alignment: Alignment, threshold: float = SPEECH_IN_PAUSE,
                     shortest: float = PAUSE_CHECKED) -> list[Pause]:
    """The pauses of at least ``shortest`` s that score like speech: words the transcript
    lacks."""
    return [p for p in alignment.pauses
            if p.end - p.start >= shortest and p.score < threshold]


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
