"""lipc align --lang: alignment without a language model, espeak-ng's reading of the
transcript warped onto the recording (lipscript.speech.warp_align).

Accuracy against the goals of issue 25 (tests/tools/warp_cases.py: the cases and the truth,
shared with benchmarks/align_warp.py): espeak-ng speech of one voice aligned with another
voice's reading in five languages, and the English recordings; the script lipc align writes;
its errors, word for word."""

from __future__ import annotations

import sys
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest

from lipscript.audio import Audio, write_wav
from lipscript.cli import main
from lipscript.language import load_script
from lipscript.speech import warp_align
from lipscript.speech.synth import synthesize
from lipscript.talk import _tiled
from lipscript.timeline import plan
from lipscript.video import probe_video

sys.path.insert(0, str(Path(__file__).resolve().parent / "tools"))
import warp_cases  # noqa: E402

pytest.importorskip("librosa")

FRENCH = warp_cases.TEXTS["fr"][0]


@pytest.fixture(scope="module")
def french_wav(tmp_path_factory):
    """The first French sentence spoken by fr+m3 at 150 words a minute, as a WAV, and its
    speech."""
    speech = synthesize(FRENCH, "fr+m3", 150)
    path = tmp_path_factory.mktemp("warp") / "fr.wav"
    write_wav(path, Audio(speech.samples.astype(np.float32) / 32768, speech.sample_rate))
    return path, speech


@pytest.mark.slow
@pytest.mark.parametrize("lang", sorted(warp_cases.TEXTS))
def test_another_voices_speech_meets_the_goals_in_five_languages(lang):
    speaking, reading = warp_cases.PAIRS[1]  # +f2 at 200 wpm against the plain voice at 175
    errors = np.concatenate([warp_cases.synthetic_case(lang, text, speaking, reading).errors
                             for text in warp_cases.TEXTS[lang]])
    median, within = warp_cases.figures(errors)
    assert median <= warp_cases.MEDIAN_MS
    assert within >= warp_cases.WITHIN_SHARE
    assert len(errors) >= 20


@pytest.mark.slow
def test_the_english_recordings_meet_the_goal():
    errors = np.concatenate([warp_cases.english_case(*case).errors
                             for case in warp_cases.english_references()])
    median, within = warp_cases.figures(errors)
    assert len(errors) == 8 + 14 + 8 + 4 + 4
    assert median <= warp_cases.ENGLISH_MEDIAN_MS
    assert within >= 0.8


@pytest.mark.slow
def test_speech_after_a_long_noisy_silence_is_found_by_the_two_pass_warp():
    # 20 s of white noise at -40 dBFS, then the speech in the same noise: the fine cost
    # matrix would be far past WHOLE_CELLS, so the coarse pass and the stretches run.
    spoken = synthesize(FRENCH, "fr+m3", 150)
    read = synthesize(FRENCH, "fr", 175)
    speech = warp_align.resample(spoken.samples, spoken.sample_rate)
    lead = 20.0
    noise = np.random.default_rng(1).normal(0, 0.01, int(lead * 16000) + len(speech))
    recording = (noise + np.concatenate([np.zeros(int(lead * 16000)), speech])).astype(
        np.float32)
    assert (len(read.samples) / read.sample_rate / warp_align.HOP
            * len(recording) / 16000 / warp_align.HOP) > warp_align.WHOLE_CELLS
    truth = np.array([onset for _, onset, _ in warp_align.word_onsets(spoken)]) + lead
    alignment = warp_align.warp(recording, 16000, read)
    median, within = warp_cases.figures(
        (np.array([w.start for w in alignment.words]) - truth) * 1000)
    assert median <= warp_cases.MEDIAN_MS and within >= warp_cases.WITHIN_SHARE


@pytest.mark.slow
def test_words_espeak_ng_reads_as_one_are_each_a_word():
    # "to be" has one WORD event; "Über" a pause before its first sound.
    speech = synthesize("unless to be rather cold", "en-us", 175)
    assert [w for w, _ in warp_align.written_words(speech)] == [
        "unless", "to", "be", "rather", "cold"]
    german = synthesize("Über grüne Brücken.", "de", 175)
    words = warp_align.word_onsets(german)
    assert [w for w, _, _ in words] == ["Über", "grüne", "Brücken"]
    assert [german.phones[k].ipa for k in words[0][2]][0].lstrip("ˈˌ") == "yː"


@pytest.mark.slow
def test_lipc_align_lang_writes_an_ordinary_script(french_wav, tmp_path, capsys):
    path, speech = french_wav
    out = tmp_path / "fr.lips"
    assert main(["align", str(path), "--text", FRENCH, "--lang", "fr", "-o", str(out)]) == 0
    assert capsys.readouterr().err.startswith(f"{out}: 22 words, ")
    text = out.read_text()
    assert "espeak-ng (fr) synthesis warped onto the recording" in text
    assert '"garçon": G' in text
    script = load_script(out)
    assert (out.parent / script.directives.audio).resolve() == path.resolve()
    timeline = plan(script)
    assert timeline.frame_rate == 30
    starts = {}
    for keyframe in timeline.keyframes:
        if keyframe.word and keyframe.word_index not in starts:
            starts[keyframe.word_index] = float(keyframe.time)
    # Each word starts where the warp put it: within a frame of the truth.
    truth = [onset for _, onset, _ in warp_align.word_onsets(speech)]
    assert len(starts) == len(truth) == 22
    assert np.median(np.abs(np.array(sorted(starts.values())) - truth)) < 1 / 30


@pytest.mark.slow
def test_lipc_sync_lang_makes_the_video_at_rest_first(french_wav, tmp_path, capsys):
    path, speech = french_wav
    video, lips = tmp_path / "fr.mp4", tmp_path / "fr.lips"
    assert main(["sync", str(path), "--text", FRENCH, "--lang", "fr", "-o", str(video),
                 "--lips", str(lips), "--size", "160x120", "--quiet"]) == 0
    text = lips.read_text()
    # The recording speaks at once: the script is on a copy after 0.3 s of silence.
    assert "# Sound: the recording after 0.300 s of silence" in text
    assert "@audio fr-rest.wav" in text and text.split("\n\n", 1)[1].startswith("_(0.3)")
    # The whole padded recording is in the video, and it ends at rest after the last word.
    assert probe_video(video).frame_count >= (0.3 + speech.duration) * 30
    assert text.rstrip().endswith(")") and text.rstrip().rsplit("\n", 1)[1].startswith("_(")


@pytest.mark.slow
def test_the_same_recording_and_reading_give_the_same_alignment(french_wav):
    _, speech = french_wav
    read = synthesize(FRENCH, "fr", 175)
    first, second = (warp_align.warp(speech.samples, speech.sample_rate, read)
                     for _ in range(2))
    assert [w.text for w in first.words] == [w.text for w in second.words]
    assert [p.start for w in first.words for p in w.phones] == pytest.approx(
        [p.start for w in second.words for p in w.phones], abs=1e-9)


def test_the_pieces_of_a_warped_script_tile_its_time():
    F = Fraction
    phones = [(F(0), F(1, 10), "_", "pause", None),
              (F(8, 100), F(2, 10), "P", "p", 0),      # a closure inside the pause
              (F(2, 10), F(3, 10), "AA1", "a", 0),
              (F(35, 100), F(4, 10), "M", "m", 1)]     # a gap before it
    tiled = _tiled(phones, F(1, 2))
    assert [(p[0], p[1], p[2]) for p in tiled] == [
        (F(0), F(8, 100), "_"), (F(8, 100), F(2, 10), "P"), (F(2, 10), F(3, 10), "AA1"),
        (F(3, 10), F(35, 100), "_"), (F(35, 100), F(4, 10), "M"), (F(4, 10), F(1, 2), "_")]


def test_an_unknown_language_is_a_diagnostic_with_the_closest(french_wav, tmp_path, capsys):
    path, _ = french_wav
    assert main(["align", str(path), "--text", "Une lune", "--lang", "fx", "-o",
                 str(tmp_path / "x.lips")]) == 1
    err = capsys.readouterr().err
    assert err.startswith(f"{path}: error: espeak-ng has no voice for the language 'fx'\n"
                          "  hint: did you mean 'fo' or 'fi' or 'fa'? its languages include ")
    assert "Traceback" not in err and not (tmp_path / "x.lips").exists()


def test_pocketsphinx_for_another_language_is_refused(french_wav, tmp_path, capsys):
    path, _ = french_wav
    assert main(["align", str(path), "--text", "Une lune", "--lang", "fr", "--aligner",
                 "sphinx", "-o", str(tmp_path / "x.lips")]) == 1
    assert capsys.readouterr().err == (
        "error: PocketSphinx has a model for English only, not 'fr'\n"
        "  hint: align it with --aligner warp (or leave --aligner out)\n")


@pytest.mark.slow  # ffmpeg, scipy's resampler: seconds on a busy machine
def test_a_silent_recording_is_a_diagnostic(tmp_path, capsys):
    silent = write_wav(tmp_path / "silent.wav", Audio(np.zeros(16000, np.float32), 16000))
    assert main(["align", str(silent), "--text", "Une lune", "--lang", "fr", "-o",
                 str(tmp_path / "x.lips")]) == 1
    assert capsys.readouterr().err == (
        f"{silent}: error: the recording is silent: there is no speech to align\n")


def test_without_espeak_ng_the_warp_says_how_to_install_it(tmp_path, capsys, monkeypatch):
    from lipscript.speech import synth

    def missing():
        raise synth.SynthError("error: speech synthesis needs espeak-ng")

    monkeypatch.setattr(synth, "synthesizer", missing)
    noise = np.random.default_rng(0).normal(0, 0.1, 16000).astype(np.float32)
    wav = write_wav(tmp_path / "speech.wav", Audio(noise, 16000))
    assert main(["align", str(wav), "--text", "Une lune", "--lang", "fr", "-o",
                 str(tmp_path / "x.lips")]) == 1
    assert capsys.readouterr().err == (
        f"{wav}: error: alignment without a language model (--lang fr) needs espeak-ng, "
        "which is not installed\n  hint: pip install 'lipscript[speech]'\n")


def test_the_warp_needs_a_transcript_and_takes_no_hint(french_wav, tmp_path, capsys):
    path, _ = french_wav
    out = tmp_path / "x.lips"
    assert main(["align", str(path), "--lang", "fr", "-o", str(out)]) == 1
    err = capsys.readouterr().err
    assert err == ("error: without a transcript the words are recognised with PocketSphinx's "
                   "English model, which cannot hear 'fr'\n  hint: give the words spoken, "
                   "--text \"...\" or --text-file FILE\n")
    assert main(["align", str(path), "--lang", "fr", "--text", "Une lune", "--hint",
                 "-o", str(out)]) == 1
    err = capsys.readouterr().err
    assert err == ("error: --hint needs PocketSphinx's English model to hear what the "
                   "transcript lacks; the warp aligns the transcript as it is\n"
                   "  hint: leave --hint out\n")
    assert not out.exists()
