"""lipc align and lipc sync without a transcript (the words recognised), and with the
transcript as a hint (``--hint``): what the scripts say, how close their video comes to the
true transcript's, and the warnings naming where a hint is wrong."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from lipscript.audio import read_audio
from lipscript.cli import main
from lipscript.language import load_script
from lipscript.language.phonemes import load_table
from lipscript.speech.align import SAMPLE_RATE, aligner, shown
from lipscript.speech.denoise import NOISY_BELOW, estimated_snr, log_mmse
from lipscript.speech.recognize import (BEAMS, NOISY_BEAMS, Recognizer, chunk_bounds,
                                        recognizer)
from lipscript.talk import align_script, heard_words, transcript_words

ROOT = Path(__file__).resolve().parent.parent
SPEECH = ROOT / "tests" / "data" / "speech"
FPS = 30


def viseme_track(alignment) -> list:
    """The viseme class of each 30 fps frame of ``alignment`` ('sil' in pauses)."""
    table = load_table()
    track = ["sil"] * int(alignment.duration * FPS)
    for word in alignment.words:
        for phone in word.phones:
            for k in range(int(np.ceil(phone.start * FPS)),
                           min(int(np.ceil(phone.end * FPS)), len(track))):
                track[k] = table.lookup(phone.symbol).viseme
    return track


def agreement(samples, transcript: str, words) -> float:
    """The share of frames whose class the true ``transcript``'s alignment shows too."""
    truth = viseme_track(aligner().align(samples, transcript_words(transcript)))
    other = viseme_track(aligner().align(samples, words))
    return float(np.mean([a == b for a, b in zip(truth, other)]))


def flac(name: str):
    return read_audio(SPEECH / name, SAMPLE_RATE).samples


def test_the_recognised_script_says_so_and_keeps_each_words_confidence(tmp_path, capsys):
    out = tmp_path / "bobby.lips"
    assert main(["align", str(SPEECH / "praatio-bobby.flac"), "-o", str(out)]) == 0
    assert capsys.readouterr().err == (f"{out}: 4 words, 15 poses, 1.19 s of "
                                       f"{SPEECH / 'praatio-bobby.flac'}\n")
    text = out.read_text()
    lines = text.splitlines()
    assert lines[0] == ("# bobby.lips: PocketSphinx 5 recognition and forced alignment, by "
                        "lipc align.")
    assert lines[1] == ("# Recording: praatio-bobby.flac, 1.19 s; no transcript: the words "
                        "were recognised: bobby ripped the letter")
    words = [line for line in lines if line.startswith('"')]
    assert [w.split('"')[1] for w in words] == ["bobby", "ripped", "the", "letter"]
    for line in words:
        assert re.search(r" \|  # heard, confidence (0\.\d\d|1\.00)$", line), line
    assert load_script(out).directives.audio


def test_corrected_words_of_a_recognised_script_align_again(tmp_path, capsys):
    heard = tmp_path / "heard.lips"
    assert main(["align", str(SPEECH / "praatio-bobby.flac"), "-o", str(heard)]) == 0
    heard.write_text(heard.read_text().replace('"letter":', '"ledger":'))
    fixed = tmp_path / "fixed.lips"
    assert main(["align", str(SPEECH / "praatio-bobby.flac"), "--text-file", str(heard),
                 "-o", str(fixed)]) == 0
    capsys.readouterr()
    text = fixed.read_text()
    assert "transcript: bobby ripped the ledger" in text
    assert '"ledger": L(' in text and "JH(" in text and "heard" not in text


def test_hint_needs_a_transcript(tmp_path, capsys):
    assert main(["align", str(SPEECH / "praatio-bobby.flac"), "--hint", "-o",
                 str(tmp_path / "x.lips")]) == 1
    assert capsys.readouterr().err == (
        "error: --hint needs the transcript to take as a hint\n"
        '  hint: give --text "..." or --text-file FILE, or leave --hint out to recognise '
        "the words\n")
    assert list(tmp_path.iterdir()) == []


def test_a_silent_recording_has_nothing_to_recognise(tmp_path, capsys):
    from lipscript.audio import Audio, write_wav

    silent = write_wav(tmp_path / "silent.wav", Audio(np.zeros(SAMPLE_RATE, np.float32),
                                                      SAMPLE_RATE))
    assert main(["align", str(silent), "-o", str(tmp_path / "x.lips")]) == 1
    assert capsys.readouterr().err == (f"{silent}: error: the recording is silent: there is "
                                       "no speech to recognise\n")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["silent.wav"]


@pytest.mark.slow
def test_recognised_words_keep_the_pronunciation_heard():
    recognition = recognizer().recognize(flac("librivox-0890.flac"))
    words = heard_words(recognition)
    assert len(words) == len(recognition.words) >= 10
    assert all(0.0 <= w.confidence <= 1.0 for w in recognition.words)
    assert all(a.end <= b.start + 1e-9 for a, b in zip(recognition.words,
                                                        recognition.words[1:]))
    # "to" as the recogniser heard it: one of the dictionary's forms, stress added.
    to = [phones for text, phones in words if text == "to"]
    assert to and all(p in (("T", "UW1"), ("T", "AH0"), ("T", "IH0"), ("T", "UW0"))
                      for p in to), to


def test_long_recordings_are_recognised_in_chunks_at_quiet_points():
    rng = np.random.default_rng(3)
    samples = rng.normal(0, 0.1, 80 * SAMPLE_RATE).astype(np.float32)
    samples[int(31 * SAMPLE_RATE):int(31.2 * SAMPLE_RATE)] = 0.0
    bounds = chunk_bounds(samples)
    assert bounds[0][0] == 0 and bounds[-1][1] == len(samples)
    assert all(a[1] == b[0] for a, b in zip(bounds, bounds[1:]))
    assert 31 * SAMPLE_RATE <= bounds[0][1] < 31.2 * SAMPLE_RATE


REAL = [("librivox-0880.flac", "he was not an ill disposed young man"),
        ("librivox-0890.flac", "unless to be rather cold hearted and rather selfish is to "
                               "be ill disposed"),
        ("librivox-0930.flac", "he might even have been made amiable himself"),
        ("praatio-bobby.flac", "bobby ripped the ledger"),
        ("praatio-mary.flac", "mary rolled the barrel")]


@pytest.mark.slow
def test_recognised_video_agrees_with_the_true_transcripts():
    """The real recordings' video from their words recognised against their true
    transcripts' (the issue's goal is 85 % of frames over these and espeak-ng's Harvard
    list 2; measured in benchmarks/recognize.py, these five 93 % on average)."""
    shares = []
    for name, transcript in REAL:
        samples = flac(name)
        shares.append(agreement(samples, transcript,
                                heard_words(recognizer().recognize(samples))))
    assert min(shares) >= 0.72 and np.mean(shares) >= 0.80, shares


def test_the_enhancer_leaves_clean_recordings_as_they_are():
    for name in ("praatio-bobby.flac", "librivox-0930.flac"):
        samples = flac(name)
        assert estimated_snr(samples) >= NOISY_BELOW + 2
        assert np.array_equal(log_mmse(samples), samples)
    assert log_mmse(np.zeros(100, np.float32)).tolist() == [0.0] * 100


@pytest.mark.slow
def test_the_enhancer_takes_white_noise_out_of_speech(benchmark_module):
    """At 10 dB SNR of white noise, the enhanced recording is 6 dB or more closer to the
    clean one (measured 7.2 dB on praatio's bobby), the same length, and 10 dB or more
    quieter where the clean one is quiet (frames 20 dB below its mean)."""
    clean = flac("praatio-bobby.flac").astype(np.float64)
    # White noise as benchmarks/align.py adds it (seeded, over the speech's power).
    noisy = benchmark_module("align").with_noise(clean.astype(np.float32), 10, seed=1)
    assert estimated_snr(noisy) < NOISY_BELOW
    enhanced = log_mmse(noisy)
    assert enhanced.shape == noisy.shape and enhanced.dtype == np.float32

    def snr(x):
        return 10 * np.log10(np.sum(clean ** 2) / np.sum((x - clean) ** 2))

    assert snr(enhanced) >= snr(noisy) + 6, (snr(noisy), snr(enhanced))
    frames = len(clean) // 512 * 512

    def power(x):
        return (np.asarray(x[:frames], np.float64).reshape(-1, 512) ** 2).mean(axis=1)

    quiet = power(clean) < 1e-2 * power(clean).mean()
    assert quiet.sum() >= 3
    assert 10 * np.log10(power(noisy)[quiet].mean() / power(enhanced)[quiet].mean()) >= 10


@pytest.mark.slow
def test_recognised_video_in_noise_agrees_with_the_true_transcripts(benchmark_module):
    """At 10 dB SNR of white noise the enhancer lets the recogniser hear LibriVox 0880's
    words ("he has not an illness fellas young man", 77.5 % of frames; without it "he
    helped build those young man", 64 %)."""
    samples = benchmark_module("align").with_noise(flac("librivox-0880.flac"), 10, seed=1)
    heard = heard_words(recognizer().recognize(samples))
    assert agreement(samples, REAL[0][1], heard) >= 0.75
    assert [w for w, _ in heard][-2:] == ["young", "man"]


@pytest.mark.slow
def test_noisy_recordings_are_searched_with_their_own_beams(benchmark_module):
    """A recording the enhancer cleans is decoded with :data:`NOISY_BEAMS` (at most 2000
    HMMs a frame: noise keeps more alive, and the cap saves a fifth of the time for the
    same frames' agreement); a clean one with :data:`BEAMS`, no second decoder made."""
    assert NOISY_BEAMS == {**BEAMS, "maxhmmpf": 2000}
    engine = Recognizer()
    clean = flac("praatio-bobby.flac")
    assert engine.recognize(clean).text == "bobby ripped the letter"
    assert list(engine._decoders) == [False]
    noisy = benchmark_module("align").with_noise(clean, 10, seed=1)
    engine.recognize(noisy)
    assert sorted(engine._decoders) == [False, True]
    assert engine._decoders[True].config["maxhmmpf"] == 2000
    assert engine._decoders[False].config["maxhmmpf"] == 3000


# -- the transcript as a hint ------------------------------------------------------------


@pytest.mark.slow
def test_a_hint_with_a_wrong_word_is_used_but_there_and_warned_of(tmp_path):
    """One word wrong ("window" for "cold"): a warning names it, its time and what was
    heard; the video differs from the true transcript's only within a word of it."""
    audio = SPEECH / "librivox-0890.flac"
    truth = ("unless to be rather cold hearted and rather selfish is to be ill disposed")
    talk = align_script(audio, truth.replace("cold", "window"), hint=True)
    assert len(talk.warnings) == 1, talk.warnings
    warning = talk.warnings[0]
    assert re.fullmatch(
        re.escape(str(audio)) + r":(\d\.\d\d)s: warning: from \1 s to (\d\.\d\d) s the "
        r"recording does not match the transcript: the transcript says 'window' \(word 5\), "
        r"the recording seems to say '([a-z' ]+)'; the script has what was heard", warning), \
        warning
    samples = flac("librivox-0890.flac")
    # The true transcript's alignment as its script shows it (no rest under 150 ms), as the
    # hinted one is.
    true_alignment = shown(aligner().align(samples, transcript_words(truth)))
    hinted = talk.source
    a, b = viseme_track(true_alignment), viseme_track(hinted)
    differ = [k for k, (x, y) in enumerate(zip(a, b)) if x != y]
    words = true_alignment.words
    low, high = words[3].start, words[5].end   # "rather cold hearted"
    assert all(low - 1 / FPS <= k / FPS <= high + 1 / FPS for k in differ), differ


@pytest.mark.slow
def test_a_true_hint_is_the_transcript(tmp_path):
    audio = SPEECH / "librivox-0930.flac"
    truth = "he might even have been made amiable himself"
    talk = align_script(audio, truth, hint=True)
    assert talk.warnings == ()
    assert [line.split('"')[1] for line in talk.text.splitlines()
            if line.startswith('"')] == truth.split()
    assert "heard" not in talk.text.split("\n\n", 1)[1]


@pytest.mark.slow
def test_a_wrong_word_beside_speech_the_hint_lacks_is_named():
    """"elephant" for "disposed": the forced path squeezes it and takes the rest of the
    word's time as a pause; the warning names the word, not only the pause."""
    audio = SPEECH / "librivox-0880.flac"
    talk = align_script(audio, "he was not an ill elephant young man", hint=True)
    assert len(talk.warnings) == 1, talk.warnings
    assert "the transcript says 'elephant' (word 6)" in talk.warnings[0], talk.warnings
    assert "elephant" not in [line.split('"')[1] for line in talk.text.splitlines()
                              if line.startswith('"')]
