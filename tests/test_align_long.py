"""lipc align on long recordings: aligned in chunks (bounded memory, linear time), as
accurately as a short one, against espeak-ng's own phone times over 80 s of its reading."""

from __future__ import annotations

import difflib
import json
import re
import statistics
import tempfile
from pathlib import Path

import numpy as np
import pytest

from lipscript.audio import Audio, read_audio, read_pcm16, write_wav
from lipscript.speech import align as align_module
from lipscript.speech.align import (CHUNK_LONGEST, SAMPLE_RATE, Aligner, AlignmentError,
                                    aligner, arpabet_for_sphinx)
from lipscript.speech.synth import synthesize

ROOT = Path(__file__).resolve().parent.parent
SPEECH = ROOT / "tests" / "data" / "speech"
from lipscript.talk import TranscriptText, aligned, transcript_words

#: Harvard sentences (IEEE 1969), lists 1 and 2 (``tests/data/speech/harvard.txt``, one a
#: line): about 80 s when read twice over.
SENTENCES = "".join(f"{line} " for line in (SPEECH / "harvard.txt").read_text().splitlines())
TEXT = SENTENCES * 2


@pytest.fixture(scope="module")
def reading():
    """(samples at 16 kHz, the text, espeak-ng's [(phone, onset s), ...])."""
    speech = synthesize(TEXT)
    with tempfile.TemporaryDirectory() as folder:
        path = write_wav(Path(folder) / "reading.wav",
                         Audio(speech.samples.astype(np.float32) / 32768, speech.sample_rate))
        samples = read_audio(path, SAMPLE_RATE).samples
    truth = [(arpabet_for_sphinx(p.phone.symbol), p.start) for p in speech.phones
             if p.phone is not None]
    return samples, TEXT, truth


@pytest.fixture(scope="module")
def chunked(reading):
    """The reading's alignment, and the chunks' first frames as the aligner took them."""
    samples, text, _ = reading
    seen = []
    original = Aligner._prefix_pass

    def spy(self, decoder, samples, names, first_frame, aligned_before):
        seen.append(first_frame)
        return original(self, decoder, samples, names, first_frame, aligned_before)

    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(Aligner, "_prefix_pass", spy)
        alignment = aligner().align(samples, transcript_words(text))
    return alignment, seen


@pytest.mark.slow
def test_a_long_reading_is_aligned_in_chunks_as_accurately_as_a_short_one(reading, chunked):
    samples, text, truth = reading
    duration = len(samples) / SAMPLE_RATE
    assert duration > CHUNK_LONGEST + 30  # at least two chunks before the last
    words = transcript_words(text)
    alignment, windows = chunked
    assert len(windows) >= 2
    assert windows == sorted(windows) and windows[0] == 0
    # Every word, in order, none overlapping the next, within the recording.
    assert [w.index for w in alignment.words] == list(range(len(words)))
    starts = np.array([w.start for w in alignment.words])
    ends = np.array([w.end for w in alignment.words])
    assert np.all(ends > starts) and np.all(starts[1:] >= ends[:-1] - 1e-9)
    assert ends[-1] <= duration
    for word, (_, phones) in zip(alignment.words, words):
        assert len(word.phones) == len(phones)
    # Against espeak-ng's own phone times (paired where the symbols agree: it says some
    # words otherwise than the dictionary), words near the chunks' ends included.
    found = [(p.symbol, p.start, k == 0) for w in alignment.words
             for k, p in enumerate(w.phones)]
    matcher = difflib.SequenceMatcher(a=[f[0] for f in found], b=[t[0] for t in truth],
                                      autojunk=False)
    errors = [abs(found[b.a + k][1] - truth[b.b + k][1]) * 1000
              for b in matcher.get_matching_blocks() for k in range(b.size)
              if found[b.a + k][2]]
    assert len(errors) >= 0.85 * len(words)
    assert statistics.median(errors) <= 20
    assert np.mean(np.array(errors) <= 50) >= 0.9


@pytest.mark.slow
def test_the_pauses_of_chunks_do_not_overlap_their_words(chunked):
    alignment, _ = chunked
    spans = sorted([(w.start, w.end) for w in alignment.words]
                   + [(p.start, p.end) for p in alignment.pauses])
    assert all(b[0] >= a[1] - 1e-9 for a, b in zip(spans, spans[1:]))


@pytest.mark.slow
def test_a_transcript_that_stops_early_in_a_long_reading_is_an_error(reading):
    samples, text, _ = reading
    words = text.split()
    with pytest.raises(AlignmentError) as caught:
        aligned(samples, transcript_words(" ".join(words[:40])), "reading.wav")
    assert re.match(r"reading\.wav:\d+\.\d\ds: error: the transcript does not match the "
                    r"recording: ", str(caught.value)), str(caught.value)


def test_a_chunk_ends_at_the_quietest_point_near_its_length():
    rate = SAMPLE_RATE
    samples = np.full(60 * rate, 0.1, np.float32)
    samples[int(31.2 * rate):int(31.25 * rate)] = 0.0
    point = align_module._quiet_point(samples, 30 * rate)
    assert int(31.2 * rate) <= point < int(31.25 * rate)
@pytest.fixture(scope="module")
def long_real_speech():
    """(samples, transcript, [(word index, start s of its utterance)]): the three LibriVox
    utterances read five times over, 58 s of real speech."""
    reference = json.loads((ROOT / "benchmarks" / "data" /
                            "librivox-alignments.json").read_text())["utterances"]
    texts = {u["id"]: u["text"] for u in reference}
    parts, words, starts, clock = [], [], [], 0.0
    for _ in range(5):
        for key in ("0880", "0890", "0930"):
            samples = read_audio(SPEECH / f"librivox-{key}.flac", SAMPLE_RATE).samples
            starts.append((len(words), clock))
            words += texts[key].split()
            parts.append(samples)
            clock += len(samples) / SAMPLE_RATE
    return np.concatenate(parts), words, starts


def in_fourth_0890(long_real_speech, word: str, written: str):
    """(words, the word's index, the utterance's start s): the long reading's transcript
    with ``word`` written ``written`` in the fourth reading of 0890 ("unless to be rather
    cold ...", in the recording's second chunk)."""
    _, words, starts = long_real_speech
    first, clock = starts[10]
    position = first + words[first:].index(word)
    return words[:position] + [written] + words[position + 1:], position, clock


def not_said(caught, rest: str):
    """The match of the refusal ``caught`` (a pytest.raises record), which must begin
    "reading.flac:<s>s: error: ... it does not seem to say " and then ``rest`` (a regular
    expression); group 1 is the error's time (s)."""
    match = re.match(r"reading\.flac:(\d+\.\d\d)s: error: the transcript does not match "
                     r"the recording: from [\d.]+ s to [\d.]+ s it does not seem to say " + rest,
                     str(caught.value))
    assert match, str(caught.value)
    return match


@pytest.mark.slow
def test_a_wrong_word_far_into_a_long_recording_is_found_where_it_is(long_real_speech):
    samples = long_real_speech[0]
    assert len(samples) / SAMPLE_RATE > CHUNK_LONGEST + 10  # aligned in chunks
    wrong, position, clock = in_fourth_0890(long_real_speech, "cold", "window")
    spans: list = []
    text = " ".join(wrong)
    with pytest.raises(AlignmentError) as caught:
        aligned(samples, transcript_words(text, spans=spans), "reading.flac",
                transcript=TranscriptText(text, "<text>", tuple(spans)))
    match = not_said(caught, rf"'window' \(word {position + 1} of the transcript\)\n"
                              r"<text>:1:(\d+): note: 'window' in the transcript\n")
    # "cold" is 0.95-1.47 s into the utterance (its reference alignment).
    assert clock + 0.5 <= float(match.group(1)) <= clock + 1.6
    assert int(match.group(2)) == len(" ".join(wrong[:position])) + 2


@pytest.mark.slow
def test_a_short_word_said_otherwise_far_into_a_long_recording_is_found(long_real_speech):
    """The short-word search runs over each chunk's stretch with the chunk's words: "is"
    written "was" in the fourth reading of 0890 ('is' at 3.63-3.88 s into it), a
    warning."""
    samples = long_real_speech[0]
    wrong, position, clock = in_fourth_0890(long_real_speech, "is", "was")
    warned: list = []
    aligned(samples, transcript_words(" ".join(wrong)), "reading.flac", warnings=warned)
    # A warning: 'was' fits 44 below the words around it, true short words down to 52.
    assert [(w.words, w.heard) for w in warned] == [((position,), "is")]
    assert clock + 3.5 <= warned[0].start <= clock + 3.7


@pytest.mark.slow
def test_the_true_transcript_of_a_long_recording_passes_the_check(long_real_speech):
    samples, words, _ = long_real_speech
    alignment = aligned(samples, transcript_words(" ".join(words)), "reading.flac")
    assert len(alignment.words) == len(words)


@pytest.mark.slow
def test_the_int16_samples_lipc_align_streams_align_as_the_float_ones(reading, chunked,
                                                                       tmp_path):
    # lipc align reads 16-bit samples (read_pcm16): PocketSphinx reads the same PCM, and
    # the chunks' quiet points are looked for in the float samples' energies read with
    # them (rounding makes the faint ripple of a digital silence exact zeros, all equal).
    import struct

    samples, text, _ = reading
    # A 32-bit float WAV at 16 kHz: decoded, the very samples the float alignment had.
    data = samples.astype("<f4").tobytes()
    path = tmp_path / "reading.wav"
    path.write_bytes(b"RIFF" + struct.pack("<I", 36 + len(data)) + b"WAVEfmt "
                     + struct.pack("<IHHIIHH", 16, 3, 1, SAMPLE_RATE, 4 * SAMPLE_RATE, 4, 32)
                     + b"data" + struct.pack("<I", len(data)) + data)
    assert np.array_equal(read_audio(path, SAMPLE_RATE).samples, samples)
    pcm, energies = read_pcm16(path, SAMPLE_RATE, energy_frame=SAMPLE_RATE // 100)
    assert aligner().align(pcm, transcript_words(text), energies) == chunked[0]
