"""Sound files and sound in the video: decoding, resampling, the errors a bad file gives,
and muxing (AAC in mp4, Opus in webm) read back: the sound starts with the first frame,
lasts as long as the video, a longer sound holds the final pose, a shorter one is padded."""

from __future__ import annotations

import json
import re
import subprocess
import wave
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest

import lipscript
from lipscript.audio import (Audio, AudioError, audio_duration, ffmpeg, read_audio, read_pcm16,
                             write_wav)
from lipscript.cli import main
from lipscript.compiler import compile_script
from lipscript.errors import RenderError
from lipscript.video import MemorySink, open_sink, probe_video

DATA = Path(__file__).resolve().parent / "data" / "speech"
RATE = 22050


def clicks(path, seconds: float, at=(0.5, 1.7), rate: int = RATE) -> Path:
    """A silent WAV of ``seconds`` with one-sample clicks at the times ``at``."""
    samples = np.zeros(int(round(seconds * rate)), np.float32)
    for k, t in enumerate(t for t in at if t < seconds):
        samples[int(round(t * rate))] = 0.9 if k % 2 == 0 else -0.9
    return write_wav(path, Audio(samples, rate))


def click_times(path, near=(0.5, 1.7), rate: int = RATE) -> list[float]:
    """Where the file's decoded sound peaks, within 0.1 s of each time in ``near``."""
    audio = read_audio(path, rate)
    found = []
    for t in near:
        start = int((t - 0.1) * rate)
        window = np.abs(audio.samples[start:int((t + 0.1) * rate)])
        found.append((start + int(np.argmax(window))) / rate)
    return found


def stream_facts(path) -> str:
    """ffmpeg's description of a file's streams (its Duration/start line and streams)."""
    result = subprocess.run([ffmpeg(), "-hide_banner", "-i", str(path)], capture_output=True,
                            text=True, timeout=60)
    return result.stderr


def write_frames(path, count: int, fps=25, size=(32, 24), **sound) -> Path:
    """``count`` frames of a brightening grey into a sink for ``path``."""
    with open_sink(path, fps, size, **sound) as sink:
        for index in range(count):
            sink.write(np.full((size[1], size[0], 3), 10 + index, np.uint8))
    return Path(path)


# -- decoding ----------------------------------------------------------------------------


def test_a_stereo_wav_decodes_to_mono_at_its_rate_and_resamples(tmp_path):
    path = tmp_path / "stereo.wav"
    left = (0.5 * np.sin(2 * np.pi * 440 * np.arange(44100) / 44100)).astype(np.float32)
    with wave.open(str(path), "wb") as out:
        out.setnchannels(2)
        out.setsampwidth(2)
        out.setframerate(44100)
        frames = np.stack([left, left], axis=1)
        out.writeframes((frames * 32767).round().astype("<i2").tobytes())
    audio = read_audio(path)
    assert audio.rate == 44100 and len(audio.samples) == 44100
    assert audio.duration == 1.0
    np.testing.assert_allclose(audio.samples, left, atol=2 / 32767)
    resampled = read_audio(path, rate=16000)
    assert resampled.rate == 16000 and abs(len(resampled.samples) - 16000) <= 1
    assert audio_duration(path) == 1.0


def test_read_pcm16_streams_the_samples_read_audio_rounds_to_16_bits(tmp_path):
    stereo = tmp_path / "stereo.wav"
    noise = np.random.default_rng(7).standard_normal((44100 * 3 + 17, 2)) * 6000
    with wave.open(str(stereo), "wb") as stream:
        stream.setnchannels(2)
        stream.setsampwidth(2)
        stream.setframerate(44100)
        stream.writeframes(noise.clip(-32768, 32767).astype("<i2").tobytes())
    flac = Path(__file__).parent / "data" / "speech" / "librivox-0880.flac"
    for path in (stereo, flac):
        streamed = read_pcm16(path, 16000)
        assert streamed.dtype == np.int16
        assert np.array_equal(streamed, np.frombuffer(read_audio(path, 16000).pcm16(), "<i2"))
    for bad in (tmp_path / "none.wav", tmp_path):
        with pytest.raises(AudioError) as streamed:
            read_pcm16(bad, 16000)
        with pytest.raises(AudioError) as whole:
            read_audio(bad, 16000)
        assert str(streamed.value) == str(whole.value)


def test_a_flac_recording_decodes():
    audio = read_audio(DATA / "librivox-0880.flac", rate=16000)
    assert audio.rate == 16000
    assert audio.duration == pytest.approx(2.99, abs=0.01)
    assert 0.1 < audio.peak <= 1.0


def test_bad_sound_files_are_one_clear_error_each(tmp_path):
    empty = tmp_path / "empty.wav"
    empty.write_bytes(b"")
    text = tmp_path / "notes.wav"
    text.write_text("these are not sounds\n")
    silent_video = write_frames(tmp_path / "silent.mp4", 5)
    expected = {
        tmp_path / "missing.wav": "error: the sound file does not exist\n"
                                  "  hint: check the path; an @audio path is relative to the "
                                  "script's folder",
        tmp_path: "error: this is a folder, not a sound file",
        empty: "error: the sound file is empty (0 bytes)",
        text: "error: not a WAV file (it does not start with 'RIFF' ... 'WAVE')\n"
              "  hint: give a WAV, FLAC, MP3, Ogg or M4A file, or a video with sound",
        silent_video: "error: the file has no sound track",
    }
    for path, message in expected.items():
        with pytest.raises(AudioError) as caught:
            read_audio(path)
        assert str(caught.value) == f"{path}: {message}"


def test_write_wav_refuses_an_input_and_leaves_no_partial_file(tmp_path):
    source = clicks(tmp_path / "in.wav", 1.0)
    with pytest.raises(AudioError) as caught:
        write_wav(source, Audio(np.zeros(10, np.float32), RATE), protect=[source])
    assert str(caught.value) == (f"{source}: error: refusing to overwrite the input {source.resolve()}; "
                                 "write to another name")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["in.wav"]


# -- muxing ------------------------------------------------------------------------------


@pytest.mark.parametrize("suffix, codec", [(".mp4", "aac"), (".webm", "opus")])
def test_the_sound_starts_with_the_first_frame(tmp_path, suffix, codec):
    """The clicks come back at their own times: neither AAC's 1024 priming samples nor
    Opus's pre-skip shift the sound against the frames (both containers record them)."""
    sound = clicks(tmp_path / "clicks.wav", 2.0)
    video = write_frames(tmp_path / f"out{suffix}", 50, audio=sound, audio_duration=2.0)
    facts = stream_facts(video)
    assert f"Audio: {codec}" in facts
    assert re.search(r"Duration: 00:00:02\.0\d, start: 0\.000000", facts), facts
    for found, true in zip(click_times(video), (0.5, 1.7)):
        assert abs(found - true) <= 1 / RATE, (found, true)
    assert read_audio(video).duration == pytest.approx(2.0, abs=1 / 25)
    info = probe_video(video)
    assert info.frame_count == 50 and info.duration == pytest.approx(2.0, abs=1 / 25)


def test_a_longer_sound_holds_the_last_frame_to_its_end(tmp_path):
    sound = clicks(tmp_path / "clicks.wav", 2.3)
    video = write_frames(tmp_path / "held.mp4", 10, audio=sound, audio_duration=2.3)
    info = probe_video(video)
    assert info.frame_count == 58  # ceil(2.3 s x 25 fps)
    assert info.duration == pytest.approx(2.32, abs=0.001)
    assert read_audio(video).duration == pytest.approx(2.32, abs=1 / 25)
    assert click_times(video) == pytest.approx([0.5, 1.7], abs=1 / RATE)
    sink = MemorySink(25, (32, 24))
    sink.hold_until = 2.3
    with sink:
        for index in range(10):
            sink.write(np.full((24, 32, 3), index, np.uint8))
    assert sink.frame_count == 58
    assert all((frame == 9).all() for frame in sink.frames[9:])


def test_a_shorter_sound_is_padded_with_silence(tmp_path):
    sound = clicks(tmp_path / "short.wav", 0.8, at=(0.5,))
    video = write_frames(tmp_path / "padded.webm", 50, audio=sound, audio_duration=0.8)
    assert probe_video(video).frame_count == 50
    decoded = read_audio(video, RATE)
    assert decoded.duration == pytest.approx(2.0, abs=1 / 25)
    assert np.max(np.abs(decoded.samples[int(0.9 * RATE):])) < 1e-3
    assert click_times(video, near=(0.5,)) == pytest.approx([0.5], abs=1 / RATE)


@pytest.mark.parametrize("name, kind", [("out.gif", "a GIF"), ("frames/", "a folder of PNGs")])
def test_outputs_without_sound_refuse_it(tmp_path, name, kind):
    sound = clicks(tmp_path / "clicks.wav", 1.0)
    target = tmp_path / name
    with pytest.raises(RenderError) as caught:
        open_sink(str(target) + ("/" if name.endswith("/") else ""), 25, (32, 24),
                  audio=sound, audio_duration=1.0)
    beside = "out.wav" if name.endswith(".gif") else "sound.wav"
    assert str(caught.value) == (
        f"{target}: {kind} cannot hold sound, and the script has {sound}\n"
        "  hint: write an .mp4 or .webm to hear it, or keep this output and write the sound "
        f"beside it with --wav {beside} (or leave it out with --no-audio)")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["clicks.wav"]


@pytest.mark.parametrize("wav, extra, message", [
    ("talk.lips", [], "{wav}: error: this is one of the inputs or the output; write the "
                      "sound to another name"),
    ("talk.gif", [], "{wav}: error: this is one of the inputs or the output; write the "
                     "sound to another name"),
    ("talk.wav", ["--no-audio"], "{wav}: error: there is no sound to write (--no-audio "
                                 "leaves the sound out)"),
])
def test_a_wav_that_contradicts_the_outputs_is_an_error_before_any_work(
        tmp_path, capsys, monkeypatch, wav, extra, message):
    import lipscript.compiler

    def no_work(*args, **kwargs):
        raise AssertionError("the face was prepared: the options were checked too late")

    monkeypatch.setattr(lipscript.compiler, "prepare", no_work)
    clicks(tmp_path / "speech.wav", 1.0)
    script = tmp_path / "talk.lips"
    script.write_text("@fps 25\n@audio speech.wav\nl a\n")
    wav = tmp_path / wav
    assert main(["compile", str(script), "-o", str(tmp_path / "talk.gif"), "--wav", str(wav),
                 *extra]) == 1
    assert capsys.readouterr().err == message.format(wav=wav) + "\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["speech.wav", "talk.lips"]


# -- @audio in scripts -------------------------------------------------------------------


class StampRenderer:
    """Frames that say which pose they show (no GL needed)."""

    size = (16, 12)

    def render(self, positions):
        return np.full((12, 16, 3), int(abs(positions).sum()) % 251, np.uint8)


def test_a_missing_audio_file_is_a_positioned_error(tmp_path, check_error):
    script = tmp_path / "talk.lips"
    script.write_text("@fps 25\n@audio speech.wav\nl a\n")
    check_error(script, "2:8: error: audio file 'speech.wav' not found",
                "@audio speech.wav", "       ^~~~~~~~~~",
                f"@audio is relative to the script's folder: there is no file "
                f"{tmp_path / 'speech.wav'}")


def test_plan_reports_the_audio_and_its_duration(tmp_path, capsys):
    clicks(tmp_path / "speech.wav", 2.3)
    script = tmp_path / "talk.lips"
    script.write_text("@fps 25\n@audio speech.wav\nl(0.4) a(0.4) l(0.4)\n")
    assert main(["plan", str(script), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["audio"] == "speech.wav"
    assert report["audio_duration"] == pytest.approx(2.3, abs=1e-4)
    assert main(["plan", str(script)]) == 0
    assert capsys.readouterr().out.splitlines()[-1] == (
        "audio speech.wav, 2.3 s; longer than the script's 1.2 s: the final pose is held to "
        "its end")


def test_compile_holds_the_final_pose_while_the_audio_lasts(tmp_path):
    clicks(tmp_path / "speech.wav", 2.3)
    script = tmp_path / "talk.lips"
    script.write_text("@fps 25\n@audio speech.wav\nl(0.4) a(0.4) l(0.4)\n")
    parsed = lipscript.language.load_script(script)
    assert parsed.directives.audio == "speech.wav"
    sink = MemorySink(25, StampRenderer.size)
    result = compile_script(parsed, sink=sink, renderer=StampRenderer(), quiet=True)
    assert result.timeline.frame_count == 30 and result.frame_count == 58
    assert result.audio == tmp_path / "speech.wav"
    assert result.audio_duration == pytest.approx(2.3, abs=1e-4)
    assert all((frame == sink.frames[29]).all() for frame in sink.frames[29:])
    silent = MemorySink(25, StampRenderer.size)
    assert compile_script(parsed, sink=silent, renderer=StampRenderer(), quiet=True,
                          audio=False).frame_count == 30


@pytest.mark.slow
def test_lipc_compile_muxes_the_script_audio_and_warns_when_it_is_longer(tmp_path, capsys):
    clicks(tmp_path / "speech.wav", 2.3)
    script = tmp_path / "talk.lips"
    script.write_text("@fps 25\n@audio speech.wav\nl(0.4) a(0.4) l(0.4)\n")
    out = tmp_path / "talk.mp4"
    assert main(["compile", str(script), "-o", str(out), "--size", "64x48",
                 "--quality", "draft"]) == 0
    captured = capsys.readouterr()
    assert (f"{script}: warning: the sound (speech.wav, 2.30 s) lasts longer than the script "
            "(1.20 s): the final pose is held to its end (28 more frames)") in captured.err
    assert captured.out.strip() == (f"{out}: 58 frames, 64x48, 25 fps, front view, sound "
                                    "2.30 s")
    assert click_times(out) == pytest.approx([0.5, 1.7], abs=1 / RATE)
    # A GIF takes the sound beside it, and still lasts as long as the sound.
    gif, wav = tmp_path / "talk.gif", tmp_path / "talk.wav"
    assert main(["compile", str(script), "-o", str(gif), "--size", "64x48", "--quality",
                 "draft"]) == 1
    assert "a GIF cannot hold sound" in capsys.readouterr().err
    assert not gif.exists()
    assert main(["compile", str(script), "-o", str(gif), "--size", "64x48", "--quality",
                 "draft", "--wav", str(wav), "--quiet"]) == 0
    assert probe_video(gif).duration == pytest.approx(2.32, abs=0.01)
    assert audio_duration(wav) == pytest.approx(2.3, abs=1e-4)
    assert main(["compile", str(script), "-o", str(tmp_path / "mute.mp4"), "--size",
                 "64x48", "--quality", "draft", "--no-audio", "--quiet"]) == 0
    assert "Audio" not in stream_facts(tmp_path / "mute.mp4")
    assert probe_video(tmp_path / "mute.mp4").frame_count == 30
    assert Fraction(30, 25) == Fraction(6, 5)


def test_doctor_reports_the_sound_encoders_and_the_speech_engines(capsys):
    from lipscript import doctor

    checks = {c.name: c for c in doctor.run()}
    assert checks["aac"].ok and checks["aac"].detail == "present (sound in .mp4)"
    assert checks["libopus"].ok and checks["libopus"].detail == "present (sound in .webm)"
    assert re.fullmatch(r"1\.\d+[.\w-]* \(.*espeak-ng.*; 22050 Hz speech\)",
                        checks["espeak-ng"].detail)
    assert re.fullmatch(r"5\.\d+\.\d+ \(US English model at .*en-us\)",
                        checks["PocketSphinx"].detail)
    assert main(["doctor"]) == 0
    report = capsys.readouterr().out
    assert "espeak-ng" in report and "PocketSphinx" in report
