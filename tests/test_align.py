"""lipc align and lipc sync: forced alignment of recordings with their transcripts.

Accuracy on real read speech (two LibriVox utterances, public domain, from the test data of
the pocketsphinx source distribution, against the alignment shipped with them) and on
espeak-ng speech (against the synthesiser's own phoneme times); every kind of transcript
that does not match is an error that says where; the scripts and videos made of it."""

from __future__ import annotations

import difflib
import json
import re
import statistics
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from lipscript.audio import Audio, audio_duration, ffmpeg, read_audio, write_wav
from lipscript.cli import main
from lipscript.language import load_script
from lipscript.speech.align import (SAMPLE_RATE, SHORT_WORDS, AlignmentError, aligner,
                                    arpabet_for_sphinx, mismatches)
from lipscript.speech.closures import word_onsets
from lipscript.speech.synth import synthesize
from lipscript.talk import (LEAD_OUT, TranscriptText, _weak_message, align_script, aligned,
                            transcript_variants, transcript_words)
from lipscript.timeline import plan
from lipscript.video import probe_video

ROOT = Path(__file__).resolve().parent.parent
SPEECH = ROOT / "tests" / "data" / "speech"
REFERENCE = ROOT / "benchmarks" / "data" / "librivox-alignments.json"


def librivox(key: str):
    """(samples at 16 kHz, transcript, reference [(phone, onset s), ...], word onsets)."""
    utterance = next(u for u in json.loads(REFERENCE.read_text())["utterances"]
                     if u["id"] == key)
    phones, words = [], []
    for word in utterance["words"]:
        if word["word"].startswith("<"):
            continue
        words.append(word["start"])
        clock = word["start"]
        for symbol, length in word["phones"]:
            phones.append((symbol, clock))
            clock += length
    samples = read_audio(SPEECH / f"librivox-{key}.flac", SAMPLE_RATE).samples
    return samples, utterance["text"], phones, words


def word_onset_errors(alignment, reference_words) -> list[float]:
    assert len(alignment.words) == len(reference_words)
    return [abs(w.start - r) * 1000 for w, r in zip(alignment.words, reference_words)]


def with_noise(samples, snr_db: float, seed: int = 0):
    power = float(np.mean(samples.astype(np.float64) ** 2))
    noise = np.random.default_rng(seed).normal(0, np.sqrt(power / 10 ** (snr_db / 10)),
                                               len(samples))
    return np.clip(samples + noise, -1, 1).astype(np.float32)


def refusal(samples, transcript: str, name: str = "speech.flac") -> str:
    """The error of aligning ``transcript`` with ``samples`` (as the recording ``name``),
    which must be refused."""
    with pytest.raises(AlignmentError) as caught:
        aligned(samples, transcript_words(transcript), name)
    return str(caught.value)


def refused_between(message: str, rest: str) -> tuple:
    """(start, end) s of a mismatch ``message`` of speech.flac that must be, in full, "the
    transcript does not match the recording: " and then ``rest`` (a regular expression whose
    ``\\1`` is the start and whose group 2 is the end)."""
    match = re.fullmatch(r"speech\.flac:(\d\.\d\d)s: error: the transcript does not match "
                         r"the recording: " + rest, message)
    assert match, message
    return float(match.group(1)), float(match.group(2))


@pytest.fixture(scope="module")
def utterances():
    return {key: librivox(key) for key in ("0880", "0930")}


# -- accuracy ----------------------------------------------------------------------------


def test_real_read_speech_word_onsets_meet_the_goals(utterances):
    errors = []
    for samples, text, _, reference in utterances.values():
        errors += word_onset_errors(aligned(samples, transcript_words(text), "librivox"),
                                    reference)
    assert len(errors) == 16
    assert statistics.median(errors) <= 20
    assert np.mean(np.array(errors) <= 50) >= 0.9


def test_real_read_speech_in_noise_stays_close(utterances):
    """At 10 dB SNR (white noise) the words still land near their clean places (the goal
    is reported by benchmarks/align.py; this bounds regressions). The transcript check is
    left out: in this much noise it can doubt a true word (benchmarks/align.py counts how
    often)."""
    errors = []
    for seed, (samples, text, _, reference) in enumerate(utterances.values()):
        noisy = with_noise(samples, 10, seed)
        errors += word_onset_errors(aligned(noisy, transcript_words(text), "noisy",
                                            check_words=False), reference)
    assert statistics.median(errors) <= 30
    assert np.mean(np.array(errors) <= 50) >= 0.8


SENTENCES = ("Glue the sheet to the dark blue background.",
             "Rice is often served in round bowls.",
             "Four hours of steady work faced us.")


@pytest.mark.parametrize("sentence", SENTENCES)
def test_synthesised_speech_onsets_meet_the_goals(sentence, tmp_path):
    """Against espeak-ng's own phoneme times: the truth of what it said."""
    speech = synthesize(sentence)
    path = write_wav(tmp_path / "s.wav",
                     Audio(speech.samples.astype(np.float32) / 32768, speech.sample_rate))
    samples = read_audio(path, SAMPLE_RATE).samples
    words = transcript_words(sentence)
    alignment = aligned(samples, words, str(path))
    truth = [p for p in speech.phones if p.phone is not None]
    found = [(p, k == 0) for w in alignment.words for k, p in enumerate(w.phones)]
    # espeak-ng may say a word otherwise than the dictionary ("to" as T AH, a final L
    # clipped): phones are paired where their symbols agree.
    matcher = difflib.SequenceMatcher(a=[p.symbol for p, _ in found],
                                      b=[arpabet_for_sphinx(p.phone.symbol) for p in truth],
                                      autojunk=False)
    errors, word_errors = [], []
    for block in matcher.get_matching_blocks():
        for k in range(block.size):
            phone, first = found[block.a + k]
            error = abs(phone.start - truth[block.b + k].start) * 1000
            errors.append(error)
            if first:
                word_errors.append(error)
    assert len(errors) >= 0.85 * len(truth)
    assert statistics.median(word_errors) <= 20
    assert np.mean(np.array(word_errors) <= 50) >= 0.85
    assert statistics.median(errors) <= 25


def test_any_file_at_any_rate_and_channel_count_aligns_the_same(utterances, tmp_path):
    """A 44.1 kHz stereo MP3 of the recording, resampled by ffmpeg, aligns as the FLAC."""
    mp3 = tmp_path / "speech.mp3"
    subprocess.run([ffmpeg(), "-v", "error", "-i", str(SPEECH / "librivox-0930.flac"),
                    "-ac", "2", "-ar", "44100", "-b:a", "128k", str(mp3)], check=True,
                   timeout=60)
    samples, text, _, reference = utterances["0930"]
    words = transcript_words(text)
    flac = aligned(samples, words, "flac")
    again = aligned(read_audio(mp3, SAMPLE_RATE).samples, words, str(mp3))
    assert [w.start for w in again.words] == pytest.approx([w.start for w in flac.words],
                                                           abs=0.03)


def test_words_outside_the_dictionary_are_aligned_with_a_guess(tmp_path):
    speech = synthesize("We tested lipscript today.")
    path = write_wav(tmp_path / "s.wav",
                     Audio(speech.samples.astype(np.float32) / 32768, speech.sample_rate))
    words = transcript_words("We tested lipscript today.")
    assert words[2][0] == "lipscript" and len(words[2][1]) >= 7  # guessed: not in the CMU
    alignment = aligned(read_audio(path, SAMPLE_RATE).samples, words, str(path))
    # A stop-initial word ("tested", "today") may start at its closure's silence (the
    # sound's word onset) or at espeak-ng's event (its burst): near one of them.
    for found, onset, spoken in zip(alignment.words, word_onsets(speech), speech.words):
        assert min(abs(found.start - onset), abs(found.start - spoken.start)) <= 0.05


def test_one_phone_words_are_aligned_with_their_own_phone(tmp_path):
    """'a' (AH) and 'I' (AY) are aligned as the transcript says them, not as the stock
    dictionary's words of the same name ('ah' is AA there, 'ay' EY)."""
    text = "I saw a cat."
    speech = synthesize(text)
    path = write_wav(tmp_path / "s.wav",
                     Audio(speech.samples.astype(np.float32) / 32768, speech.sample_rate))
    alignment = aligned(read_audio(path, SAMPLE_RATE).samples, transcript_words(text),
                        str(path))
    assert [[p.symbol for p in w.phones] for w in alignment.words] == [
        ["AY"], ["S", "AO"], ["AH"], ["K", "AE", "T"]]


@pytest.mark.parametrize("sentence, voice, rate", [
    # espeak-ng clips the final consonants: "planks" as "pla-" (its N K S squeezed).
    ("The birch canoe slid on the smooth planks.", "en-us", 175),
    # Fast speech the acoustic model fits poorly (refused by the phone-loop grammar this
    # check replaced: its search dropped the transcript's path, "catch" the worst word).
    ("A rod is used to catch pink salmon.", "en-us+m3", 210),
    # Four words of a voice the model fits poorly: their median fit is -46.
    ("I saw a cat.", "en-us", 175),
])
def test_true_transcripts_of_synthesised_speech_pass_the_check(sentence, voice, rate,
                                                                tmp_path):
    speech = synthesize(sentence, voice, rate)
    path = write_wav(tmp_path / "s.wav",
                     Audio(speech.samples.astype(np.float32) / 32768, speech.sample_rate))
    words = transcript_words(sentence)
    samples = read_audio(path, SAMPLE_RATE).samples
    aligned(samples, words, str(path))  # raises if refused
    # The check weighs the aligner's own segments (what aligned() returns is as the
    # script shows them: its words moved onto their sound).
    alignment = aligner().align(samples, words, variants=transcript_variants(words))
    assert aligner().unmatched(samples, alignment) == []


# -- transcripts that do not match -------------------------------------------------------


def test_a_replaced_word_is_found_and_named(utterances):
    samples, text, _, _ = utterances["0930"]
    wrong = text.replace("even", "elephant")
    spans: list = []
    words = transcript_words(wrong, "words.txt", spans=spans)
    with pytest.raises(AlignmentError) as caught:
        aligned(samples, words, "speech.flac", transcript=TranscriptText(wrong, "words.txt",
                                                                         tuple(spans)))
    match = re.fullmatch(
        r"speech\.flac:(\d\.\d\d)s: error: the transcript does not match the recording: "
        r"from (\d\.\d\d) s to (\d\.\d\d) s it does not seem to say 'elephant' \(word 3 of "
        r"the transcript\)\n"
        r"words\.txt:1:10: note: 'elephant' in the transcript\n"
        r"he might elephant have been made amiable himself\n"
        r"         \^~~~~~~~\n"
        r"  hint: correct the transcript there; if it is right \(a clipped or unusual "
        r"pronunciation\), align anyway with --no-word-check", str(caught.value))
    assert match, str(caught.value)
    # Where "even" is in the recording (the reference: 0.89-1.17 s; the forced path
    # stretches "might" and "have" around the wrong word).
    assert match.group(1) == match.group(2)
    start, end = float(match.group(2)), float(match.group(3))
    assert start < 1.17 and end > 0.89 and end - start <= 0.6


@pytest.mark.parametrize("transcript, named", [
    ("the birch canoe slid on the smooth planks", ""),
    ("even have been made amiable himself and he was", ""),
])
def test_wrong_transcripts_of_real_speech_are_errors(utterances, transcript, named):
    """Another sentence, the sentence shifted by two words: each an error, never an
    alignment (a word left out: test_words_missing_from_the_transcript_are_found; a short
    word inserted, one too many at the end: warnings,
    test_weak_evidence_is_a_warning_that_names_the_word_and_its_time)."""
    samples, _, _, _ = utterances["0930"]
    message = refusal(samples, transcript)
    assert re.match(r"speech\.flac:\d+\.\d\ds: error: the transcript does not match the "
                    r"recording", message), message
    assert re.search(named, message), message


@pytest.mark.parametrize("transcript, expected", [
    # A short word inserted: the short-word search leaves it out; aligned as its weak
    # form (DH IY) it fits too well to be refused.
    ("he might even have the been made amiable himself",
     r"x\.flac:1\.\d\ds: warning: the recording may not say 'the' \(word 5 of the "
     r"transcript\) from 1\.\d\d s to 1\.\d\d s: it fits poorly there"),
    # One word too many at the end, squeezed into the last 0.11 s.
    ("he might even have been made amiable himself today",
     r"x\.flac:2\.9\ds: warning: the recording may not say 'today' \(word 9 of the "
     r"transcript\) from 2\.9\d s to 3\.0\d s: it fits poorly there"),
])
def test_weak_evidence_is_a_warning_that_names_the_word_and_its_time(utterances, transcript,
                                                                      expected, tmp_path):
    """Where the evidence against the transcript is too weak to refuse it (true
    transcripts fit as badly somewhere), lipc align warns with the word and its time, and
    the script has a comment before the word."""
    samples, _, _, _ = utterances["0930"]
    warned: list = []
    alignment = aligned(samples, transcript_words(transcript), "x.flac", warnings=warned)
    assert len(alignment.words) == len(transcript.split())
    messages = [_weak_message("x.flac", transcript_words(transcript), w, None)
                for w in warned]
    assert len(messages) == 1 and re.fullmatch(
        expected + r"\n  hint: if the transcript is wrong there, correct it; if it is right, "
        r"the mouth may still be off the voice there: look at the video", messages[0]), \
        messages
    talk = align_script(SPEECH / "librivox-0930.flac", transcript,
                        script_path=tmp_path / "x.lips")
    # The same warning, with the transcript's line and a caret under the word.
    assert [w.splitlines()[0].split(": warning: ")[1] for w in talk.warnings] == \
        [m.splitlines()[0].split(": warning: ")[1] for m in messages]
    assert talk.warnings[0].splitlines()[1].startswith("<text>:1:")
    word = re.search(r"may not say '(\w+)'", messages[0]).group(1)
    lines = talk.text.splitlines()
    at = next(k for k, line in enumerate(lines) if line.startswith(f'"{word}": '))
    assert re.fullmatch(rf"# weak evidence: the recording may not say '{word}' here "
                        r"\(\d\.\d\d-\d\.\d\d s\)", lines[at - 1]), lines[at - 1]


def test_the_error_points_at_the_word_in_a_transcript_file(utterances, tmp_path, capsys):
    """lipc align with --text-file: the recording's time, then the transcript's line and
    column of the word, under its line."""
    transcript = tmp_path / "words.txt"
    transcript.write_text("he might even\nhave been made elephant himself\n")
    assert main(["align", str(SPEECH / "librivox-0930.flac"), "--text-file",
                 str(transcript), "-o", str(tmp_path / "x.lips")]) == 1
    err = capsys.readouterr().err
    assert re.fullmatch(
        re.escape(str(SPEECH / "librivox-0930.flac")) + r":(\d\.\d\d)s: error: the "
        r"transcript does not match the recording: from \1 s to \d\.\d\d s it does not seem "
        r"to say 'elephant' \(word 7 of the transcript\)\n"
        + re.escape(f"{transcript}:2:16: note: 'elephant' in the transcript\n"
                    "have been made elephant himself\n"
                    "               ^~~~~~~~\n") +
        r"  hint: correct the transcript there; if it is right \(a clipped or unusual "
        r"pronunciation\), align anyway with --no-word-check\n", err), err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["words.txt"]


def test_a_transcript_running_past_the_recording_says_where_it_broke_down(utterances):
    samples, text, _, _ = utterances["0880"]
    longer = text + " and he was very rich indeed"
    message = refusal(samples, longer)
    match = re.match(r"speech\.flac:([\d.]+)s: error: the transcript does not match the "
                     r"recording: it says the "
                     r"first (\d+) words \(up to '(\w+)'\), then something else from word "
                     r"(\d+), '(\w+)', at ([\d.]+) s, on\n"
                     r"  hint: the transcript must be the words spoken in the recording "
                     r"\(2\.99 s\), in order; check for missing, extra or misspelt words there",
                     message)
    assert match, message
    aligned_count = int(match.group(2))
    # The recording has the first 8 (ending at 2.61 s): the words a forced path placed
    # after them fit it poorly, so the first extra word is named (+-1 word), and its time.
    assert 7 <= aligned_count <= 9
    assert int(match.group(4)) == aligned_count + 1
    assert match.group(1) == match.group(6) and abs(float(match.group(6)) - 2.61) <= 0.3


def test_words_missing_from_the_transcript_are_found(utterances):
    samples, text, _, _ = utterances["0930"]
    for transcript, where in (("he might even have been made himself",
                               r"from 1\.9\d s to 2\.[23]\d s, after 'made' and before "
                               "'himself', "),
                              ("he might even have been", r"from 1\.[89]\d s to 3\.0\d s, "
                                                          "after 'been', ")):
        message = refusal(samples, transcript, "x")
        assert re.fullmatch(r"x:\d\.\d\ds: error: the transcript does not match the "
                            r"recording: there is speech " + where + r"that the transcript lacks\n"
                            r"  hint: add the words spoken there to the transcript; if it is "
                            r"right \(a cough, a noise\), align anyway with --no-word-check",
                            message), message


def test_another_recordings_transcript_fits_poorly_throughout(utterances):
    """A transcript of other words that still has a path through the recording (LibriVox
    0880's first sentence on 0930): every word fits far worse than free phones, so the
    error is about the whole transcript, at the word that fits worst."""
    samples, _, _, _ = utterances["0930"]
    message = refusal(samples, "he was not an ill disposed young man")
    assert re.fullmatch(
        r"speech\.flac:(\d\.\d\d)s: error: the transcript does not match the recording"
        r"( \(and \d+ more places?\))?: it fits the recording poorly throughout \(is it "
        r"this recording's\?\); worst from \1 s to \d\.\d\d s, at '\w+' \(word \d of the "
        r"transcript\)\n"
        r"  hint: check that the transcript is this recording's; if it is \(a voice or a "
        r"recording the speech model fits poorly\), align anyway with --no-word-check",
        message), message


@pytest.mark.slow
def test_the_check_weighs_the_forced_path_against_free_phones_on_one_scale(utterances):
    """Both passes are scored by a decoder that scores every senone each frame: a frame's
    score is its log-likelihood against the best senone of all, never above 0, so the
    forced and free scores subtract. The true transcripts of clean read speech fit about
    as well as free phones do (each median within 15 of 0) and pass the check."""
    engine = aligner()
    for samples, text, _, _ in utterances.values():
        alignment = engine.align(samples, transcript_words(text))
        free = engine.free_phone_scores(samples, alignment)
        assert free.shape == (len(samples) // 160 + 1,)
        assert not np.isnan(free).any() and free.max() < 0
        assert max(p.score for w in alignment.words for p in w.phones) < 0
        fit = engine.fit(samples, alignment)
        assert -15 <= float(np.median(fit.words)) <= 15
        assert engine.unmatched(samples, alignment) == []


def test_no_word_check_aligns_a_transcript_with_speech_left_out(utterances):
    samples, _, _, _ = utterances["0930"]
    words = transcript_words("he might even have been made himself")
    with pytest.raises(AlignmentError):
        aligned(samples, words, "x")
    alignment = aligned(samples, words, "x", check_words=False)
    assert [w.index for w in alignment.words] == list(range(7))


@pytest.mark.slow
def test_a_short_word_said_otherwise_or_left_out_is_found_by_the_short_word_search():
    """Short words the words' fit barely tells apart: the recording decoded once more with
    short-word edits offered finds them, and names what it heard instead (LibriVox 0890,
    "... selfish is to be ill disposed": 'is' at 3.63-3.88 s and 'to' at 0.59-0.70 s in
    the reference alignment). Where the words there fit far worse than the rest it is an
    error, else a warning (true transcripts' words fall up to 52 below the median there)."""
    samples, text, _, _ = librivox("0890")

    def warned(transcript):
        found: list = []
        words = transcript_words(transcript)
        aligned(samples, words, "speech.flac", warnings=found)
        assert len(found) == 1, found
        return _weak_message("speech.flac", words, found[0], None)

    message = warned(text.replace(" is ", " was "))
    match = re.match(r"speech\.flac:(\d\.\d\d)s: warning: the recording may not say 'was' "
                     r"\(word 10 of the transcript; it sounds more like 'is'\) from \1 s to "
                     r"(\d\.\d\d) s: it fits poorly there\n", message)
    assert match, message
    assert 3.5 <= float(match.group(1)) <= 3.7 and 3.8 <= float(match.group(2)) <= 3.95
    message = warned(text.replace("unless to be", "unless be"))
    match = re.match(r"speech\.flac:(\d\.\d\d)s: warning: there may be speech from \1 s to "
                     r"(\d\.\d\d) s, after 'unless' and before 'be', that the transcript "
                     r"lacks \(it sounds like 'to'\)\n", message)
    assert match, message
    assert 0.55 <= float(match.group(1)) <= 0.65 and 0.65 <= float(match.group(2)) <= 0.75
    # A short word that fits far worse than the rest: an error, naming what it heard.
    message = refusal(samples, text.replace("unless to be", "unless for be"))
    assert re.match(r"speech\.flac:0\.\d\ds: error: the transcript does not match the "
                    r"recording: from 0\.\d\d s to 0\.\d\d s it does not seem to say 'for' "
                    r"\(word 2 of the transcript; it sounds more like 'to'\)\n",
                    message), message


def test_the_short_words_are_said_as_the_lexicon_says_them():
    words = transcript_words(" ".join(SHORT_WORDS))
    assert [" ".join(arpabet_for_sphinx(p) for p in phones) for _, phones in words] == \
        list(SHORT_WORDS.values())


def test_silence_and_empty_transcripts_are_clear_errors(tmp_path):
    silent = write_wav(tmp_path / "silent.wav", Audio(np.zeros(16000, np.float32), 16000))
    with pytest.raises(AlignmentError) as caught:
        align_script(silent, "hello world")
    assert str(caught.value) == (f"{silent}: error: the recording is silent: there is no "
                                 "speech to align")
    with pytest.raises(Exception) as caught:
        align_script(silent, "  \n ")
    assert str(caught.value) == ("<text>: error: the transcript has no words\n"
                                 '  hint: give the words spoken in the recording, --text "..." '
                                 "or --text-file FILE")


@pytest.mark.slow
def test_align_without_a_transcript_recognises_the_words(tmp_path, capsys):
    out = tmp_path / "x.lips"
    assert main(["align", str(SPEECH / "librivox-0880.flac"), "-o", str(out)]) == 0
    assert capsys.readouterr().err.startswith(f"{out}: ")
    assert "no transcript: the words were recognised: he was not" in out.read_text()
    out.unlink()
    bad = tmp_path / "notes.wav"
    bad.write_text("not audio")
    assert main(["align", str(bad), "--text", "hi", "-o", str(tmp_path / "x.lips")]) == 1
    assert capsys.readouterr().err.startswith(
        f"{bad}: error: not a WAV file (it does not start with 'RIFF' ... 'WAVE')")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes.wav"]


# -- scripts and videos ------------------------------------------------------------------


@pytest.mark.slow
def test_lipc_align_writes_a_script_with_the_recording_words_and_times(tmp_path, capsys):
    transcript = tmp_path / "words.txt"
    transcript.write_text("He was not an ill-disposed young man\n")
    out = tmp_path / "scripts" / "speech.lips"
    out.parent.mkdir()
    assert main(["align", str(SPEECH / "librivox-0880.flac"), "--text-file", str(transcript),
                 "-o", str(out)]) == 0
    # 27 poses: the 0.13 s pause between "not" and "an" is no rest (under 150 ms).
    assert capsys.readouterr().err == (f"{out}: 8 words, 27 poses, 2.99 s of "
                                       f"{SPEECH / 'librivox-0880.flac'}\n")
    text = out.read_text()
    assert "@audio ../../../tests/data/speech/librivox-0880.flac" not in text  # relative to out
    script = load_script(out)
    assert (out.parent / script.directives.audio).resolve() == \
        (SPEECH / "librivox-0880.flac").resolve()
    assert '"ill-disposed": ' in text or '"ill": ' in text
    timeline = plan(script)
    words = [k.word for k in timeline.keyframes if k.word]
    assert words[0] == "He" and words[-1] == "man"
    assert timeline.frame_rate == 30
    # The words start where the alignment put them (exact: 10 ms frames, on the ms grid).
    alignment = aligned(read_audio(SPEECH / "librivox-0880.flac", SAMPLE_RATE).samples,
                        transcript_words(transcript.read_text()), "x")
    starts = {}
    for keyframe in timeline.keyframes:
        if keyframe.word and keyframe.word_index not in starts:
            starts[keyframe.word_index] = float(keyframe.time)
    assert sorted(starts.values()) == pytest.approx(
        [w.start for w in alignment.words], abs=1 / 30)


@pytest.mark.slow
def test_lipc_sync_makes_a_video_of_the_recording_with_its_sound(tmp_path, lipc):
    out, lips = tmp_path / "speech.mp4", tmp_path / "speech.lips"
    flac = SPEECH / "librivox-0930.flac"
    result = lipc("sync", flac, "--text", "he might even have been made amiable himself",
                  "-o", out, "--lips", lips, "--size", "64x48", "--quality", "draft",
                  "--fps", "25")
    assert result.returncode == 0, result.stderr
    # The sound is the recording, after a lead-in of silence where it starts speaking at
    # once (the script's @audio names that copy); the video ends at rest, a lead-out past
    # the last word (the sound padded with silence to it).
    heard = lips.parent / load_script(lips).directives.audio
    sound = audio_duration(heard)
    info = probe_video(out)
    timeline = plan(load_script(lips))
    last_word = max(float(k.time + k.duration) for k in timeline.keyframes if k.word)
    assert sound - 1 / 25 <= info.duration <= max(sound, last_word + LEAD_OUT) + 1 / 25
    assert timeline.keyframes[0].phoneme == timeline.keyframes[-1].phoneme == "_"
    facts = subprocess.run([ffmpeg(), "-hide_banner", "-i", str(out)], capture_output=True,
                           text=True, timeout=60).stderr
    assert "Audio: aac" in facts and re.search(r"start: 0\.000000", facts)
    muxed = read_audio(out, 16000).samples
    original = read_audio(heard, 16000).samples
    n = min(len(muxed), len(original))
    lags = range(-160, 161)
    scores = [np.dot(original[max(0, -k):n - max(0, k)], muxed[max(0, k):n - max(0, -k)])
              for k in lags]
    assert lags[int(np.argmax(scores))] == 0
    assert abs(read_audio(out).duration - info.duration) <= 1 / 25
    if heard.name != flac.name:   # the padded copy is the recording after silence
        lead = read_audio(heard, 16000).samples
        pad = len(lead) - len(read_audio(flac, 16000).samples)
        assert pad > 0 and np.abs(lead[:pad]).max() == 0


def test_align_without_pocketsphinx_says_how_to_install_it(tmp_path):
    """The speech extra missing: one error with the fix (the package hidden in a fresh
    process)."""
    code = (
        "import sys\n"
        "sys.modules['pocketsphinx'] = None\n"
        "from lipscript.cli import main\n"
        f"sys.exit(main(['align', {str(SPEECH / 'librivox-0880.flac')!r}, '--text', 'he was',"
        " '-o', 'x.lips']))\n")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            cwd=tmp_path, timeout=120)
    assert result.returncode == 1
    assert result.stderr == ("error: alignment needs PocketSphinx, which is not installed\n"
                             "  hint: pip install 'lipscript[speech]'\n")
    assert list(tmp_path.iterdir()) == []


def test_a_guessed_transcript_word_is_a_warning_with_its_position(tmp_path, capsys):
    out = tmp_path / "x.lips"
    assert main(["align", str(SPEECH / "librivox-0880.flac"), "--text",
                 "He was not an ill dispozed young man", "-o", str(out)]) == 0
    err = capsys.readouterr().err
    assert err.startswith("<text>:1:20: warning: 'dispozed' is not in the pronouncing "
                          "dictionary; guessed D IH0 S P OW1 Z D (espeak-ng)\n"
                          '"He was not an ill dispozed young man"\n'
                          "                   ^~~~~~~~\n"
                          "  hint: did you mean 'disposed'?\n")
    assert '"dispozed": D(' in out.read_text()


def test_word_onsets_against_a_hand_made_annotation():
    """praatio's two recordings (MIT) with word tiers placed in Praat, independent of
    PocketSphinx: 8 words. Measured 16 ms median, 7 of 8 within 50 ms (the aligner starts
    the first 'B' of "Bobby" from its closure, 60 ms before the annotation's burst): the
    median meets the goal (<= 20 ms); the figures are in docs/audio.md."""
    from lipscript.interchange.located import Problems, read_text
    from lipscript.interchange.textgrid import WORD_TIER_NAMES, read_tiers

    errors = []
    for key in ("bobby", "mary"):
        problems = Problems(read_text(SPEECH / f"praatio-{key}.TextGrid"))
        tiers = read_tiers(problems)
        problems.raise_if_any()
        tier = next(t for t in tiers if t.name.lower() in WORD_TIER_NAMES)
        reference = [(i.label.strip(), float(i.start)) for i in tier.intervals
                     if i.label.strip()]
        samples = read_audio(SPEECH / f"praatio-{key}.flac", SAMPLE_RATE).samples
        alignment = aligned(samples, transcript_words(" ".join(w for w, _ in reference)),
                            key)  # the true transcripts pass the check
        errors += [abs(w.start - t) * 1000 for w, (_, t) in zip(alignment.words, reference)]
    assert len(errors) == 8
    assert statistics.median(errors) <= 20
    assert sum(e <= 50 for e in errors) >= 7 and max(errors) <= 65



@pytest.mark.slow
def test_an_alignment_does_not_depend_on_what_the_aligner_decoded_before(utterances):
    # One aligner serves a test session or a batch worker: PocketSphinx's decoder keeps
    # state from one utterance to the next (aligned after noisy LibriVox speech with a
    # used decoder, "Bobby"'s first onset moved by 15 ms).
    engine = aligner()
    samples = read_audio(SPEECH / "praatio-bobby.flac", SAMPLE_RATE).samples
    words = transcript_words("Bobby ripped the ledger")
    first = engine.align(samples, words)
    for snr in (20, 10, 5):  # noisy speech, aligned and checked
        for other, other_text, _, _ in utterances.values():
            noisy, other_words = with_noise(other, snr, seed=snr), transcript_words(other_text)
            try:
                engine.unmatched(noisy, engine.align(noisy, other_words))
            except AlignmentError:
                pass
    again = engine.align(samples, words)
    assert [(w.start, w.end) for w in again.words] == [(w.start, w.end) for w in first.words]
    assert [p.start for w in again.words for p in w.phones] == \
        [p.start for w in first.words for p in w.phones]


# -- an aligner that never refuses the truth (issue 26) ----------------------------------


def test_the_weak_form_the_recording_has_is_the_one_written():
    """LibriVox 0890 says "to" as T AH both times (the dictionary's third pronunciation of
    it): the search takes it, and the script writes it."""
    talk = align_script(SPEECH / "librivox-0890.flac", librivox("0890")[1])
    lines = [line for line in talk.text.splitlines() if line.startswith('"to": ')]
    assert len(lines) == 2
    assert all(re.fullmatch(r'"to": T\(0\.\d+\) AH0\(0\.\d+\) \|', line) for line in lines), \
        lines
    assert [w.variant for w in talk.source.words if w.index in (1, 10)] == [2, 2]


def test_a_short_pause_is_no_rest_and_a_stops_silence_is_its_closure():
    """Under 150 ms between two words: before a stop the stop's (it starts where the pause
    does), else the sound before it held over it; longer ones and the ends stay pauses."""
    from lipscript.speech.align import AlignedPhone, AlignedWord, Alignment, Pause, shown

    def word(index, start, end, symbols):
        step = (end - start) / len(symbols)
        return AlignedWord(index, start, end, tuple(
            AlignedPhone(s, start + k * step, start + (k + 1) * step)
            for k, s in enumerate(symbols)), -10.0)

    words = (word(0, 0.1, 0.4, ["N", "AA", "T"]), word(1, 0.46, 0.7, ["P", "IH", "K"]),
             word(2, 0.8, 1.0, ["AH", "N"]), word(3, 1.2, 1.5, ["IH", "L"]))
    pauses = (Pause(0.0, 0.1, -5.0), Pause(0.4, 0.46, -30.0), Pause(0.7, 0.8, -20.0),
              Pause(1.0, 1.2, -10.0))
    result = shown(Alignment(words, pauses, 1.5))
    assert result.pauses == (pauses[0], pauses[3])
    pick, an = result.words[1], result.words[2]
    assert pick.start == pick.phones[0].start == 0.4 and pick.phones[0].symbol == "P"
    assert result.words[1].phones[-1].end == pytest.approx(0.8) \
        and result.words[1].end == pytest.approx(0.8)
    assert an.start == 0.8 and result.words[3] == words[3]


def test_a_squeezed_word_after_a_pause_spreads_into_the_squeezed_word_after_it():
    """A pause's silence, then sound the path gave to the pause: the word after it (a stop,
    T UW, squeezed to three frames a phone) starts where the silence ends, and as all its
    phones were squeezed, the next word's squeezed phones (HH ER) share the stretch gained,
    by their inherent durations (T 75, UW 210, HH 80, ER 180 ms)."""
    from lipscript.speech.align import AlignedPhone, AlignedWord, Alignment, Pause, \
        on_the_sound

    def word(index, start, symbols, step=0.03):
        return AlignedWord(index, start, start + step * len(symbols), tuple(
            AlignedPhone(s, start + k * step, start + (k + 1) * step)
            for k, s in enumerate(symbols)), -10.0)

    rng = np.random.default_rng(0)
    samples = np.zeros(int(1.3 * SAMPLE_RATE), np.float32)
    for a, b in ((0.0, 0.4), (0.6, 1.3)):
        samples[int(a * SAMPLE_RATE):int(b * SAMPLE_RATE)] = rng.normal(
            0, 0.2, int(b * SAMPLE_RATE) - int(a * SAMPLE_RATE))
    words = (word(0, 0.0, ["S", "IY"], 0.2), word(1, 0.9, ["T", "UW"]),
             word(2, 0.96, ["HH", "ER"]), word(3, 1.02, ["F", "IY"], 0.1))
    result = on_the_sound(Alignment(words, (Pause(0.4, 0.9, -5.0),), 1.3), samples)
    to, her = result.words[1], result.words[2]
    assert to.start == pytest.approx(0.6, abs=0.01)
    assert her.start == pytest.approx(to.start + (1.02 - to.start) * 285 / 545, abs=1e-6)
    assert to.end == her.start and her.end == pytest.approx(1.02)
    assert [p.start for p in to.phones + her.phones] == sorted(
        p.start for p in to.phones + her.phones)
    assert result.pauses == (Pause(0.4, to.start, -5.0),)


@pytest.mark.slow
@pytest.mark.parametrize("sentence, voice, rate, word", [
    ("The boat rope snapped above the bay.", "en-us+m3", 170, 6),    # 'bay' was +286 ms
    ("Peter picked a peck of pickled peppers.", "en-us+m3", 120, 5),  # 'pickled' +73
    ("The birch canoe slid on the smooth planks.", "en-us", 120, 2),  # 'canoe' +63
    ("It's easy to tell the depth of a well.", "en-us+m3", 120, 0),   # "It's" +185
    ("Help the woman get back to her feet.", "en-us+m3", 170, 4),     # 'back' -95
    ("Help the woman get back to her feet.", "en-us+m3", 170, 6),     # 'her' +68
    ("A rod is used to catch pink salmon.", "en-us+m3", 120, 4),      # 'to' -88
    ("The small pup gnawed a hole in the sock.", "en-us+m3", 120, 5),  # 'hole' +94
    ("Remember to buy some plums and bread.", "en-us+f3", 220, 5),    # 'and' -52
])
def test_a_word_after_a_pause_that_holds_its_sound_starts_with_its_sound(
        sentence, voice, rate, word, tmp_path):
    """Slow espeak-ng speech whose sound the acoustic model took as a pause, squeezing the
    word after it (or a stop's closure the pause took): the word starts within 50 ms of
    its acoustic onset (the closure's start for a stop), as lipc align aligns a file."""
    from lipscript.audio import read_pcm16

    speech = synthesize(sentence, voice, rate)
    path = write_wav(tmp_path / "s.wav",
                     Audio(speech.samples.astype(np.float32) / 32768, speech.sample_rate))
    samples, _ = read_pcm16(path, rate=SAMPLE_RATE, energy_frame=SAMPLE_RATE // 100)
    alignment = aligned(samples, transcript_words(sentence), "x", check_words=False)
    error = (alignment.words[word].start - word_onsets(speech)[word]) * 1000
    assert abs(error) <= 50, error
    starts = [w.start for w in alignment.words]
    assert starts == sorted(starts) and all(
        p.start <= q.start for w in alignment.words for p, q in zip(w.phones, w.phones[1:]))


@pytest.mark.slow
@pytest.mark.parametrize("sentence, voice", [
    ("Please put the paper bag back by the pump.", "en-us"),   # speech it lacked, 0.4 s
    ("My mother made a maple pie.", "en-us+m3"),                # 'maple' did not fit
    ("Bob bought a big blue map.", "en-us+m3"),                 # 'big'
    ("A bumblebee bumped into my lamp.", "en-us"),              # speech it lacked
    ("Pam keeps the brown lamb by the pen.", "en-us+m3"),       # speech it lacked
])
def test_true_transcripts_of_slow_speech_are_not_refused(sentence, voice, tmp_path):
    """espeak-ng at 120 words a minute, which the check refused before, aligned as lipc
    align aligns a file: no error (warnings where the fit is weak)."""
    speech = synthesize(sentence, voice, 120)
    path = write_wav(tmp_path / "s.wav",
                     Audio(speech.samples.astype(np.float32) / 32768, speech.sample_rate))
    talk = align_script(path, sentence)
    assert len(talk.source.words) == len(sentence.split())


#: True transcripts of LibriVox 0890 and 0930 with one content word left out or replaced
#: (as benchmarks/align.py makes them), and the word index the error or warning must name
#: within one word.
CONTENT_CHANGES = (
    ("0930", "he might even have been made amiable", 6),          # 'himself' left out
    ("0930", "he might even have been made elephant himself", 6),
    ("0930", "he might even window been made amiable himself", 3),
    ("0890", "unless to be rather cold and rather selfish is to be ill disposed", 4),
    ("0890", "unless to be rather cold hearted and rather garden is to be ill disposed", 8),
    ("0890", "unless to be rather thunder hearted and rather selfish is to be ill disposed", 4),
)


@pytest.mark.slow
def test_a_content_word_left_out_or_replaced_is_an_error_or_a_warning_naming_it():
    """Each of :data:`CONTENT_CHANGES` is refused or warned about at the changed word (+-1
    word): a word left out is findable, as the issue asks (91 % of 332 such transcripts of
    the benchmark's set, all six of these clean read ones)."""
    samples = {key: librivox(key)[0] for key in ("0890", "0930")}
    for key, transcript, index in CONTENT_CHANGES:
        words = transcript_words(transcript)
        near = {index - 1, index, index + 1}
        warned: list = []
        try:
            aligned(samples[key], words, "x", warnings=warned)
        except AlignmentError as error:   # it names a word beside the change
            message = str(error).splitlines()[0]
            assert any(f"'{words[k][0]}'" in message for k in near if 0 <= k < len(words)), \
                message
            continue
        assert any(set(w.words or (w.before - 1, w.before)) & near for w in warned), \
            (transcript, warned)


@pytest.mark.slow
def test_a_word_left_out_as_a_pause_over_its_sound_is_a_warning(tmp_path):
    """"makes" left out of espeak-ng's sentence: the forced path takes its sound as a
    pause, whose silence fits about as well as true pauses do (-23 against free phones);
    the pause's sound (150 ms or more once the next word has its own) is speech the
    transcript lacks: a warning between the words beside it, with its time."""
    from lipscript.audio import read_pcm16

    speech = synthesize("The juice of lemons makes fine punch.", "en-us+m3", 175)
    path = write_wav(tmp_path / "s.wav",
                     Audio(speech.samples.astype(np.float32) / 32768, speech.sample_rate))
    samples, _ = read_pcm16(path, rate=SAMPLE_RATE, energy_frame=SAMPLE_RATE // 100)
    words = transcript_words("The juice of lemons fine punch.")
    warned: list = []
    aligned(samples, words, "x", warnings=warned)
    lacking = [w for w in warned if not w.words]
    assert [w.before for w in lacking] == [4]
    onsets = word_onsets(speech)
    assert lacking[0].start <= onsets[4] + 0.05 and lacking[0].end >= onsets[5] - 0.05
    assert re.fullmatch(r"x:\d\.\d\ds: warning: there may be speech from \d\.\d\d s to "
                        r"\d\.\d\d s, after 'lemons' and before 'fine', that the transcript "
                        r"lacks", _weak_message("x", words, lacking[0], None).splitlines()[0])
    # The true transcript has no such pause.
    warned = []
    aligned(samples, transcript_words("The juice of lemons makes fine punch."), "x",
            warnings=warned)
    assert not [w for w in warned if not w.words]


def test_no_word_check_never_refuses_even_without_a_path(utterances):
    """Six words past the recording's end have no path through it: with the check left
    out the words it does say are aligned, the rest spread over what is left, and a
    warning names them and the time they would start."""
    samples, text, _, _ = utterances["0880"]
    words = transcript_words(text + " and he was very rich indeed")
    with pytest.raises(AlignmentError):
        aligned(samples, words, "x")
    warned: list = []
    alignment = aligned(samples, words, "x", check_words=False, warnings=warned)
    assert [w.index for w in alignment.words] == list(range(14))
    assert [w.words for w in warned] == [tuple(range(8, 14))]
    assert 2.3 <= warned[0].start <= 2.9 and alignment.words[8].start == \
        pytest.approx(alignment.words[7].end)
    assert alignment.words[-1].end <= len(samples) / SAMPLE_RATE + 1e-6
