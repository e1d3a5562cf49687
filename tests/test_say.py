"""lipc say: espeak-ng's speech and its phoneme events, the script made of them, and the
video with the voice in it (read back: frames, sound stream, duration, start)."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest

from lipscript.audio import audio_duration, ffmpeg, read_audio
from lipscript.cli import main
from lipscript.language import load_script
from lipscript.speech.arpabet import Phone
from lipscript.speech.closures import STOPS, closures
from lipscript.speech.synth import (SynthError, _RawEvent, speech_timing, synthesize,
                                    synthesizer)
from lipscript.talk import LEAD_IN, LEAD_OUT, say_script
from lipscript.timeline import plan
from lipscript.video import probe_video

HELLO = "Hello world. The quick brown fox."


@pytest.fixture(scope="module")
def speech():
    return synthesizer().synthesize(HELLO)


def test_synthesis_returns_22050_hz_audio_and_timed_words_and_phones(speech):
    assert speech.sample_rate == 22050
    assert speech.samples.dtype == np.int16
    assert 1.5 < speech.duration < 4.0
    assert [w.text for w in speech.words] == ["Hello", "world", "The", "quick", "brown", "fox"]
    spoken = [p.phone.text for p in speech.phones if p.phone is not None]
    assert spoken == ["HH", "AH0", "L", "OW1", "W", "ER1", "L", "D", "DH", "AH0", "K", "W",
                      "IH1", "K", "B", "R", "AW1", "N", "F", "AA1", "K", "S"]
    # Phones tile the speech in time order; each word spans its own phones.
    for before, after in zip(speech.phones, speech.phones[1:]):
        assert before.end == pytest.approx(after.start) and before.start < before.end
    assert speech.phones[-1].end == pytest.approx(speech.duration, abs=0.001)
    for index, word in enumerate(speech.words):
        own = [p for p in speech.phones if p.word == index]
        assert (word.start, word.end) == (own[0].start, own[-1].end)
    # The full stop is a pause of its own, in no word.
    pauses = [p for p in speech.phones if p.phone is None and p.end - p.start > 0.1]
    assert pauses and pauses[0].word is None
    assert speech.words[1].end <= pauses[0].start < speech.words[2].start


def test_the_sound_is_the_phones_the_events_name(speech):
    """Where espeak-ng says a phone starts, the audio has it: the pause after "world." is
    quiet, the vowels are loud."""
    samples = speech.samples.astype(np.float64) / 32768
    rate = speech.sample_rate

    def loudness(phone):
        part = samples[int(phone.start * rate):int(phone.end * rate)]
        return float(np.sqrt(np.mean(part ** 2)))

    pause = next(p for p in speech.phones if p.phone is None and p.end - p.start > 0.1)
    vowels = [p for p in speech.phones if p.phone is not None and p.phone.is_vowel]
    assert loudness(pause) < 0.01
    assert min(loudness(v) for v in vowels) > 10 * loudness(pause)


def test_synthesis_is_deterministic_and_rate_and_voice_change_it():
    engine = synthesizer()
    first, again = synthesize("Good morning"), synthesize("Good morning")
    assert np.array_equal(first.samples, again.samples) and first.phones == again.phones
    slow = engine.synthesize("Good morning", rate=100)
    assert slow.duration > 1.4 * first.duration
    other = engine.synthesize("Good morning", voice="en-us+f3")
    assert other.voice == "en-us+f3" and not np.array_equal(other.samples[:len(first.samples)],
                                                            first.samples[:len(other.samples)])


def test_letter_to_sound_still_guesses_in_american_english_after_another_voice():
    from lipscript.speech.lts import letter_to_sound

    guess = letter_to_sound().guess("tomato")
    synthesizer().synthesize("tomato", voice="en-gb")
    assert letter_to_sound().guess("tomato") == guess


def test_bad_synthesis_requests_are_clear_errors():
    engine = synthesizer()
    with pytest.raises(SynthError) as caught:
        engine.synthesize("hi", voice="en-ux")
    message = str(caught.value)
    assert message.startswith("error: espeak-ng has no voice 'en-ux'\n  hint: did you mean "
                              "'en-us'")
    with pytest.raises(SynthError, match="there is no text to speak"):
        engine.synthesize("   ")
    with pytest.raises(SynthError, match="outside espeak-ng's 80 to 450"):
        engine.synthesize("hi", rate=20)


def test_events_map_to_arpabet_with_doubles_merged_and_numbers_kept_as_written():
    events = [_RawEvent(1, 0, 1, 2, ""), _RawEvent(7, 10, 1, 0, "f"),
              _RawEvent(7, 60, 1, 0, "ˈɔː"), _RawEvent(7, 150, 1, 0, "ɹ"),
              _RawEvent(7, 200, 1, 0, "ɹ"), _RawEvent(1, 240, 1, 2, ""),
              _RawEvent(7, 240, 1, 0, "t"), _RawEvent(7, 280, 1, 0, "ˈuː"),
              _RawEvent(7, 400, 4, 0, "")]
    words, phones = speech_timing(events, "42 ", 0.5)
    assert [w.text for w in words] == ["42", "42"]
    assert [(p.phone, p.start, p.end, p.word) for p in phones] == [
        (Phone("F"), 0.01, 0.06, 0), (Phone("AO", 1), 0.06, 0.15, 0),
        (Phone("R"), 0.15, 0.24, 0), (Phone("T"), 0.24, 0.28, 1),
        (Phone("UW", 1), 0.28, 0.4, 1), (None, 0.4, 0.5, None)]
    # A sound the IPA inventory lacks (a click) is an error naming it; /ʁ/ is in it.
    with pytest.raises(SynthError, match=r"spoke sounds the IPA inventory lacks: /ʘ/"):
        speech_timing([_RawEvent(1, 0, 1, 1, ""), _RawEvent(7, 0, 1, 0, "ʘ")], "r", 0.1)
    _, phones = speech_timing([_RawEvent(1, 0, 1, 1, ""), _RawEvent(7, 0, 1, 0, "ʁ")], "r", 0.1)
    assert phones[0].phone.text == "/ʁ/"


def test_the_script_of_speech_has_its_times_words_and_audio(speech, tmp_path):
    wav = tmp_path / "hello.wav"
    script_path = tmp_path / "hello.lips"
    talk = say_script(speech, wav, fps=25, script_path=script_path)
    assert '@audio hello.wav' in talk.text and "@fps 25" in talk.text
    assert '"Hello": HH(' in talk.text
    timeline = plan(talk.script)
    spoken = [k for k in timeline.keyframes if k.word is not None]
    assert [k.word for k in spoken][:4] == ["Hello"] * 4
    # Each phone's keyframe is at the synthesiser's time (ms grid), except a phone after a
    # pause shorter than a frame, which starts earlier with the pause merged into it, a
    # stop (at its closure's silence) and the phone after an m (at the murmur's end).
    times = {round(float(k.time), 3) for k in timeline.keyframes}
    moved = {k for k, p in enumerate(speech.phones) if p.phone is not None and (
        p.phone.symbol in STOPS or k and speech.phones[k - 1].phone is not None
        and speech.phones[k - 1].phone.symbol == "M")}
    kept = {round(p.start, 3) for k, p in enumerate(speech.phones)
            if p.phone is not None and k not in moved}
    assert len(kept - times) <= 2
    # "quick brown": K's closure starts on its silence, B's closure and release are
    # split at its burst.
    found = {c.phone: c for c in closures(speech)}
    stops = [k for k in timeline.keyframes if k.phoneme in ("k", "b") and k.word in
             ("quick", "brown")]
    b_index = next(k for k, p in enumerate(speech.phones) if p.phone and p.phone.symbol == "B")
    b_start, b_end = [k for k in stops if k.phoneme == "b"]
    assert (b_start.state, b_end.state) == ("start", "end")
    assert float(b_end.time) == pytest.approx(found[b_index].burst, abs=0.0011)
    assert float(b_start.time) <= found[b_index].onset + 0.0085
    assert timeline.duration == Fraction(round(speech.duration * 1000), 1000)


@pytest.mark.slow
def test_lipc_say_makes_a_video_with_the_voice_in_it(tmp_path, lipc):
    out, lips = tmp_path / "hello.mp4", tmp_path / "hello.lips"
    result = lipc("say", "Hello world.", "-o", out, "--lips", lips, "--size", "64x48",
                  "--quality", "draft", "--fps", "25")
    assert result.returncode == 0, result.stderr
    wav = tmp_path / "hello.wav"
    assert wav.is_file() and lips.is_file()
    sound = audio_duration(wav)
    info = probe_video(out)
    assert info.fps == 25
    assert abs(info.duration - sound) <= 1 / 25
    assert info.frame_count == int(np.ceil(sound * 25 - 1e-9))
    facts = subprocess.run([ffmpeg(), "-hide_banner", "-i", str(out)], capture_output=True,
                           text=True, timeout=60).stderr
    assert "Audio: aac" in facts and re.search(r"start: 0\.000000", facts)
    assert abs(read_audio(out).duration - info.duration) <= 1 / 25
    # The video's sound is the voice: it correlates with the WAV at lag 0.
    voice, muxed = read_audio(wav, 22050).samples, read_audio(out, 22050).samples
    n = min(len(voice), len(muxed))
    lags = range(-200, 201)
    scores = [np.dot(voice[max(0, -k):n - max(0, k)], muxed[max(0, k):n - max(0, -k)])
              for k in lags]
    assert lags[int(np.argmax(scores))] == 0
    planned = json.loads(lipc("plan", lips, "--json", timeout=60).stdout)
    assert planned["audio"] == "hello.wav"
    assert planned["audio_duration"] == pytest.approx(sound, abs=1e-5)
    # From rest to rest: the lead-in and lead-out are pauses of their own, in the sound too.
    assert [k["word"] for k in planned["keyframes"]] == [None] + ["Hello"] * 4 + ["world"] * 4 \
        + [None]
    assert planned["keyframes"][0]["phoneme"] == planned["keyframes"][-1]["phoneme"] == "_"
    assert planned["keyframes"][1]["time"] >= LEAD_IN
    assert planned["duration"] - planned["keyframes"][-1]["time"] >= LEAD_OUT - 0.001
    silent = read_audio(wav, 22050).samples
    assert np.abs(silent[:int(0.29 * 22050)]).max() == 0
    assert np.abs(silent[-int(0.29 * 22050):]).max() == 0
    assert load_script(lips).directives.audio == "hello.wav"


def test_lipc_say_to_a_gif_needs_wav_and_leaves_nothing(tmp_path, capsys):
    out = tmp_path / "hello.gif"
    assert main(["say", "Hello", "-o", str(out), "--lips", str(tmp_path / "h.lips")]) == 1
    assert capsys.readouterr().err == (
        f"{out}: error: a GIF cannot hold sound\n"
        "  hint: write an .mp4 or .webm, or give --wav hello.wav to write the sound beside it\n")
    assert list(tmp_path.iterdir()) == []


def test_lipc_say_rate_and_voice_are_checked(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as caught:
        main(["say", "hi", "-o", "x.mp4", "--rate", "fast"])
    assert caught.value.code == 2
    assert "invalid rate 'fast': whole words per minute" in capsys.readouterr().err
    assert main(["say", "hi", "-o", "x.mp4", "--voice", "nosuchvoice"]) == 1
    assert "espeak-ng has no voice 'nosuchvoice'" in capsys.readouterr().err
    assert not Path("x.mp4").exists()


def test_lipc_say_without_espeak_says_how_to_install_it(tmp_path):
    """The speech extra missing: one error with the fix (the library hidden in a fresh
    process)."""
    code = (
        "import sys, lipscript.speech.lts as lts\n"
        "lts._locations = lambda: iter(())\n"
        "from lipscript.cli import main\n"
        "sys.exit(main(['say', 'hi', '-o', 'x.mp4']))\n")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            cwd=tmp_path, timeout=120)
    assert result.returncode == 1
    assert result.stderr == (
        "error: speech synthesis needs espeak-ng, which is not installed\n"
        "  hint: pip install 'lipscript[speech]' (or the system's libespeak-ng1)\n")
    assert list(tmp_path.iterdir()) == []


def test_a_final_l_espeak_reports_no_event_for_is_put_back():
    from lipscript.speech.synth import CLIPPED_SHARE, SpokenPhone, SpokenWord, \
        restore_clipped_endings

    words = (SpokenWord("to", 0.0, 0.1), SpokenWord("sell", 0.1, 0.6))
    phones = (SpokenPhone(Phone("T"), "t", 0.0, 0.04, 0),
              SpokenPhone(Phone("AH", 0), "ə", 0.04, 0.1, 0),
              SpokenPhone(Phone("S"), "s", 0.1, 0.2, 1),
              SpokenPhone(Phone("EH", 1), "ˈɛ", 0.2, 0.6, 1),
              SpokenPhone(None, "", 0.6, 0.7, None))
    rules = {"to": (Phone("T"), Phone("UW", 1)), "sell": (Phone("S"), Phone("EH", 1), Phone("L"))}
    restored = restore_clipped_endings(words, phones, rules.get)
    cut = 0.2 + (1 - CLIPPED_SHARE) * 0.4
    assert [(p.phone, p.start, p.end, p.word) for p in restored[2:]] == [
        (Phone("S"), 0.1, 0.2, 1), (Phone("EH", 1), 0.2, pytest.approx(cut), 1),
        (Phone("L"), pytest.approx(cut), 0.6, 1), (None, 0.6, 0.7, None)]
    assert restored[:2] == phones[:2]  # "to" said otherwise than its rules: left alone
    assert "L" in [p.phone.symbol for p in synthesize("to sell").phones if p.phone]
