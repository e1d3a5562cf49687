"""A deterministic fuzz corpus of the user's sound files (issue 28): small valid WAVs made
with the stdlib ``wave`` module and mutated by ``random.Random(seed)`` — wrong RIFF, format
and data chunk sizes, huge declared sizes, zero or huge rates and channel counts, bit depths
of 0, 7 or 64, unknown format tags, truncated data, byte flips, text in a WAV's name, MP3,
Ogg and FLAC headers glued to noise, NUL bytes, an empty file.

Every reader of user sound (``lipscript.audio.read_audio`` and ``audio_duration``, and
``lipc plan``'s ``audio_duration`` of a script's ``@audio``, ``lipc check``'s look at its
header, and alignment's public entry ``lipscript.talk.align_script``) gives a valid decode or a
:class:`LipscriptError` whose message starts with the file's name and ``error:`` — never
another exception, never a hang (each case has a bound), and its memory stays small (a
header declaring 4 GB of samples allocates nothing of the kind).

The pure-Python header check (:func:`lipscript.audio.wav_header_problem`) is run on all
cases in-process; ffmpeg's decodes on 40 of them (each run costs about 50 ms) and on the
rest in the slow set; alignment on 32 (slow: PocketSphinx's model loads in about 2 s). The
aligner is given the samples ``read_audio`` decoded, so it sees only valid decodes.
"""

from __future__ import annotations

import concurrent.futures
import io
import json
import math
import random
import struct
import tracemalloc
import wave

import numpy as np
import pytest

from lipscript import audio
from lipscript.commands import plan_command
from lipscript.errors import LipscriptError

CASES = 300
FAST = 40
#: How long one reader may take on one tiny file before the case counts as hung (s).
BOUND = 60


def _valid_wav(rnd: random.Random) -> bytes:
    """A small valid PCM WAV: 8-32 bits, 1-2 channels, a common rate, 0.05-0.2 s of noise."""
    rate = rnd.choice([8000, 11025, 16000, 22050, 44100, 48000])
    channels, width = rnd.choice([1, 2]), rnd.choice([1, 2, 3, 4])
    frames = int(rate * rnd.uniform(0.05, 0.2))
    buffer = io.BytesIO()
    with wave.open(buffer, "wb") as out:
        out.setnchannels(channels)
        out.setsampwidth(width)
        out.setframerate(rate)
        out.writeframes(rnd.randbytes(frames * channels * width))
    return buffer.getvalue()


def _put(data: bytes, offset: int, fmt: str, value: int) -> bytes:
    data = bytearray(data)
    data[offset:offset + struct.calcsize(fmt)] = struct.pack(fmt, value)
    return bytes(data)


#: Offsets in the 44-byte header ``wave`` writes.
_RIFF_SIZE, _FMT_SIZE, _TAG, _CHANNELS, _RATE, _BYTE_RATE, _ALIGN, _BITS, _DATA_SIZE = (
    4, 16, 20, 22, 24, 28, 32, 34, 40)
_HUGE32 = [0, 1, 2, 3, 0x7FFFFFFF, 0x80000000, 0xFFFFFFFE, 0xFFFFFFFF, 4_000_000_000]
_GLUED = {".mp3": [b"ID3\x04\x00\x00\x00\x00\x00\x0f", b"\xff\xfb\x90\x64", b"\xff\xf3"],
          ".ogg": [b"OggS\x00\x02" + bytes(20) + b"\x01\x1e\x01vorbis", b"OggS\x00\x02"],
          ".flac": [b"fLaC\x00\x00\x00\x22" + bytes(34), b"fLaC\x80\x00\x00\x22"]}


def _case(seed: int) -> tuple[str, bytes]:
    """(file suffix, content) of case ``seed``."""
    rnd = random.Random(seed)
    data = _valid_wav(rnd)
    kind = seed % 16
    if kind == 0:
        return ".wav", data
    if kind == 1:
        return ".wav", _put(data, _RIFF_SIZE, "<I", rnd.choice(_HUGE32 + [len(data) * 3]))
    if kind == 2:
        return ".wav", _put(data, _DATA_SIZE, "<I", rnd.choice(_HUGE32))
    if kind == 3:
        return ".wav", _put(data, _FMT_SIZE, "<I", rnd.choice(_HUGE32 + [14, 18, 40, 17]))
    if kind == 4:
        return ".wav", _put(data, _RATE, "<I", rnd.choice(_HUGE32 + [8, 10_000_000]))
    if kind == 5:
        return ".wav", _put(data, _CHANNELS, "<H", rnd.choice([0, 3, 9, 64, 255, 256, 4096,
                                                                 65535]))
    if kind == 6:
        bits = rnd.choice([0, 1, 7, 9, 12, 20, 64, 128, 255, 65535])
        data = _put(data, _BITS, "<H", bits)
        if rnd.random() < 0.5:  # the block alignment made to agree, or not
            data = _put(data, _ALIGN, "<H", max(bits // 8, 0) * data[_CHANNELS])
        return ".wav", data
    if kind == 7:
        return ".wav", _put(data, _TAG, "<H", rnd.choice([0, 2, 3, 6, 7, 0x11, 0x55, 0xFFFE,
                                                          0xFFFF]))
    if kind == 8:
        return ".wav", data[:rnd.randrange(len(data))]
    if kind == 9:
        return ".wav", _put(data, _BYTE_RATE, "<I", rnd.choice(_HUGE32))
    if kind == 10:  # a text file named .wav, or one that starts like a WAV
        text = rnd.choice([b"hello, this is not sound\n" * 20, b"RIFF\x00\x00\x00\x00WAVE",
                           b"RIFF" + b"x" * 200, "d\u00e9j\u00e0 vu\n".encode() * 30])
        return ".wav", text
    if kind == 11:
        suffix = rnd.choice(sorted(_GLUED))
        return suffix, rnd.choice(_GLUED[suffix]) + rnd.randbytes(rnd.randrange(0, 4000))
    if kind == 12:
        return ".wav", rnd.choice([b"", b"\x00", bytes(rnd.randrange(1, 5000)),
                                   data[:44] + bytes(len(data) - 44)])
    if kind == 13:  # flips in the header
        data = bytearray(data)
        for _ in range(rnd.randint(1, 6)):
            data[rnd.randrange(44)] ^= 1 << rnd.randrange(8)
        return ".wav", bytes(data)
    if kind == 14:  # several fields at once
        for offset, fmt in rnd.sample([(_RIFF_SIZE, "<I"), (_DATA_SIZE, "<I"), (_RATE, "<I"),
                                       (_CHANNELS, "<H"), (_BITS, "<H"), (_ALIGN, "<H")], 3):
            data = _put(data, offset, fmt, rnd.randrange(1 << (8 * struct.calcsize(fmt))))
        return ".wav", data
    # an extra chunk before the data, of a declared size that may lie
    chunk = b"LIST" + struct.pack("<I", rnd.choice(_HUGE32 + [10])) + rnd.randbytes(10)
    return ".wav", data[:36] + chunk + data[36:]


def _write(tmp_path, seed: int):
    suffix, content = _case(seed)
    path = tmp_path / f"case{seed}{suffix}"
    path.write_bytes(content)
    return path


def _bounded(function, *args):
    """``function(*args)``, or the case fails as hung after :data:`BOUND` s."""
    pool = concurrent.futures.ThreadPoolExecutor(1)
    try:
        return pool.submit(function, *args).result(timeout=BOUND)
    finally:
        pool.shutdown(wait=False)  # a hung reader fails the case instead of the whole run


def _outcome(function, path):
    """("ok", value) or ("error", message); any other exception fails the case."""
    try:
        return "ok", _bounded(function, path)
    except LipscriptError as error:
        message = str(error)
        assert message.startswith(f"{path}: error: "), message
        assert "Traceback" not in message
        return "error", message


def _check_decodes(tmp_path, seeds):
    found = {"ok": 0, "error": 0}
    tracemalloc.start()
    try:
        for seed in seeds:
            path = _write(tmp_path, seed)
            kind, decoded = _outcome(audio.read_audio, path)
            found[kind] += 1
            if kind == "ok":
                assert decoded.samples.dtype == np.float32 and decoded.samples.ndim == 1
                assert len(decoded.samples) > 0 and 0 < decoded.rate <= audio.MAX_RATE
                assert np.isfinite(decoded.samples).all()
            kind, duration = _outcome(audio.audio_duration, path)
            if kind == "ok":
                assert math.isfinite(duration) and duration > 0
                if decoded is not None and not isinstance(decoded, str):
                    # the same samples counted as decoded (streamed, at the file's rate)
                    assert duration == pytest.approx(decoded.duration, abs=2 / decoded.rate)
            path.unlink()
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 64 << 20  # the largest decode is 0.2 s of stereo
    return found


def test_the_header_check_names_the_problem_of_every_case(tmp_path):
    """In-process, all cases: a problem named (or none), never an exception; the valid WAVs
    pass, and what each field of a broken header says is named."""
    named = 0
    for seed in range(CASES):
        path = _write(tmp_path, seed)
        problem = audio.wav_header_problem(path)
        if seed % 16 == 0:
            assert problem is None
        if problem is not None:
            assert isinstance(problem, str) and problem
            named += 1
        path.unlink()
    assert named >= CASES // 4
    assert audio.wav_header_problem(_write_bytes(tmp_path, b"hello\n")) == (
        "not a WAV file (it does not start with 'RIFF' ... 'WAVE')")


def _write_bytes(tmp_path, content: bytes, name="x.wav"):
    path = tmp_path / name
    path.write_bytes(content)
    return path


@pytest.mark.parametrize("field, value, problem", [
    (_CHANNELS, 0, "the header declares 0 channels"),
    (_CHANNELS, 9, "the header declares 9 channels (at most 8 are read)"),
    (_CHANNELS, 65535, "the header declares 65535 channels (at most 8 are read)"),
    (_RATE, 0, "the header declares a sample rate of 0 Hz (a sound file's is 1000 to 768000)"),
    (_RATE, 8, "the header declares a sample rate of 8 Hz (a sound file's is 1000 to 768000)"),
    (_RATE, 0xFFFFFFFF,
     "the header declares a sample rate of 4294967295 Hz (a sound file's is 1000 to 768000)"),
    (_BITS, 0, "the header declares 0 bits per sample (its format has 8, 16, 24, 32 or 64)"),
    (_BITS, 1, "the header declares 1 bit per sample (its format has 8, 16, 24, 32 or 64)"),
    (_BITS, 7, "the header declares 7 bits per sample (its format has 8, 16, 24, 32 or 64)"),
])
def test_a_wav_header_field_out_of_range_is_named(tmp_path, field, value, problem):
    data = _valid_wav(random.Random(1))
    fmt = "<I" if field == _RATE else "<H"
    path = _write_bytes(tmp_path, _put(data, field, fmt, value))
    assert audio.wav_header_problem(path) == problem
    for reader in (audio.read_audio, audio.audio_duration):  # refused before ffmpeg runs
        with pytest.raises(audio.AudioError) as caught:
            reader(path)
        assert str(caught.value) == f"{path}: error: {problem}"


def test_a_wav_that_is_text_is_said_to_be_no_wav_file(tmp_path):
    """Said only once ffmpeg cannot read it either: a renamed MP3 still plays."""
    path = _write_bytes(tmp_path, b"hello, this is not sound\n" * 20)
    with pytest.raises(audio.AudioError) as caught:
        audio.read_audio(path)
    assert str(caught.value) == (
        f"{path}: error: not a WAV file (it does not start with 'RIFF' ... 'WAVE')\n"
        "  hint: give a WAV, FLAC, MP3, Ogg or M4A file, or a video with sound")
    import subprocess

    source = _write_bytes(tmp_path, _valid_wav(random.Random(2)), "source.wav")
    renamed = tmp_path / "flac.wav"
    subprocess.run([audio.ffmpeg(), "-nostdin", "-v", "error", "-i", str(source), "-f", "flac",
                    str(renamed)], check=True, timeout=BOUND)
    assert audio.wav_header_problem(renamed).startswith("not a WAV file")
    assert len(audio.read_audio(renamed).samples) == len(audio.read_audio(source).samples)


def test_ffmpeg_decodes_or_names_the_file_fast_cases(tmp_path):
    found = _check_decodes(tmp_path, range(FAST))
    assert found["ok"] >= FAST // 16 and found["error"] > 0


@pytest.mark.slow
def test_ffmpeg_decodes_or_names_the_file_slow_cases(tmp_path):
    _check_decodes(tmp_path, range(FAST, CASES))


def test_lipc_plan_gives_the_sound_length_or_names_the_file(tmp_path):
    """``lipc plan --json`` of a script whose @audio is a case: its ``audio_duration``, or
    the error naming the sound file (a broken WAV header: at the script's @audio)."""
    outcomes = set()
    for seed in range(0, 48, 3):
        sound = _write(tmp_path, seed)
        script = tmp_path / "talk.lips"
        script.write_text(f"@audio {sound.name}\nAA(0.5)\n")
        out = io.StringIO()
        try:
            assert _bounded(plan_command, str(script), True, None, out, io.StringIO()) == 0
        except LipscriptError as error:  # the header's problem at the directive, or ffmpeg's
            assert str(error).startswith((f"{sound}: error: ", f"{script}:1:8: error: audio "
                                          f"file '{sound.name}': the header")), str(error)
            outcomes.add("error")
        else:
            duration = json.loads(out.getvalue())["audio_duration"]
            assert math.isfinite(duration) and duration > 0
            outcomes.add("ok")
    assert outcomes == {"ok", "error"}


def _rf64(data: bytes, declared: int) -> bytes:
    """``data`` (a 44-byte-header WAV) as RF64 whose ds64 chunk declares ``declared`` bytes
    of samples and as many bytes of file."""
    ds64 = b"ds64" + struct.pack("<IQQQI", 28, declared + 72, declared, declared // 2, 0)
    return (b"RF64" + struct.pack("<I", 0xFFFFFFFF) + b"WAVE" + ds64 + data[12:36]
            + b"data" + struct.pack("<I", 0xFFFFFFFF) + data[44:])


_MEASURE = """
import json, resource, sys, tracemalloc
from lipscript import audio
tracemalloc.start()
found = []
for path in sys.argv[1:]:
    for reader in (audio.read_audio, audio.audio_duration):
        try:
            value = reader(path)
            found.append(round(getattr(value, "duration", value), 6))
        except audio.AudioError as error:
            found.append(str(error))
# VmHWM, not RUSAGE_SELF: Linux carries the forking process's peak (a test worker's, a
# gigabyte after its solves) across the exec into ru_maxrss; VmHWM is this image's own.
hwm = next(int(line.split()[1]) for line in open("/proc/self/status")
           if line.startswith("VmHWM:"))
print(json.dumps({"found": found, "peak": tracemalloc.get_traced_memory()[1],
                  "rss": hwm,
                  "children": resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss}))
"""


def test_headers_declaring_gigabytes_allocate_nothing_of_the_kind(tmp_path):
    """A WAV whose RIFF and data sizes say 4 GB, and an RF64 whose ds64 says 1 TB, each with
    0.1 s of samples: decoded as the 0.1 s that are there, the reader's and ffmpeg's peak
    memory far below the declared sizes (measured in a fresh process: its own and its
    children's peak resident memory)."""
    import subprocess
    import sys

    data = _valid_wav(random.Random(5))
    rate, frames = struct.unpack("<I", data[_RATE:_RATE + 4])[0], (len(data) - 44)
    huge = _put(_put(data, _RIFF_SIZE, "<I", 0xFFFFFFFF), _DATA_SIZE, "<I", 0xFFFFFFF0)
    paths = [_write_bytes(tmp_path, huge, "huge.wav"),
             _write_bytes(tmp_path, _rf64(data, 1 << 40), "huge-rf64.wav")]
    result = subprocess.run([sys.executable, "-c", _MEASURE, *map(str, paths)],
                            capture_output=True, text=True, timeout=BOUND, check=True)
    measured = json.loads(result.stdout)
    block = data[_ALIGN] | data[_ALIGN + 1] << 8
    seconds = frames // block / rate
    assert measured["found"] == [pytest.approx(seconds, abs=2 / rate)] * 4
    assert measured["peak"] < 16 << 20
    assert measured["rss"] < 1 << 20 and measured["children"] < 1 << 20  # KiB: below 1 GiB


def test_lipc_check_names_a_broken_wav_header_at_the_audio_directive(tmp_path, check_error):
    """``lipc check`` decodes nothing, but reads a WAV's header: a positioned error."""
    from lipscript.cli import main

    _write_bytes(tmp_path, _put(_valid_wav(random.Random(1)), _CHANNELS, "<H", 0), "speech.wav")
    script = tmp_path / "talk.lips"
    script.write_text("@fps 25\n@audio speech.wav\nl a\n")
    check_error(script, "2:8: error: audio file 'speech.wav': the header declares 0 channels",
                "@audio speech.wav", "       ^~~~~~~~~~",
                "@audio names a sound file: WAV, FLAC, MP3, Ogg, M4A or a video with sound")
    _write_bytes(tmp_path, b"text, which ffmpeg judges later", "speech.wav")
    assert main(["check", str(script)]) == 0


@pytest.mark.slow
def test_alignment_aligns_or_names_the_file(tmp_path):
    """``align_script`` on 32 cases with a transcript of one word: the noise does not fit it
    ("does not match the recording", at a time in the file) or the file is refused, each
    a LipscriptError naming the file."""
    pytest.importorskip("pocketsphinx")
    from lipscript.talk import align_script

    for seed in range(0, 96, 3):
        path = _write(tmp_path, seed)
        try:
            _bounded(align_script, path, "hello")
        except LipscriptError as error:
            first = str(error).splitlines()[0]  # FILE: error: ... or FILE:0.00s: error: ...
            assert first.startswith(f"{path}:") and ": error: " in first, str(error)


def test_a_sound_that_decodes_to_more_than_the_limit_is_refused(tmp_path, monkeypatch):
    """A few KB of FLAC silence may decode to days: ffmpeg stops at the limit (here 64 KiB,
    a second of 16 kHz samples; 256 MiB in use) and the file is named."""
    import subprocess

    buffer = io.BytesIO()
    with wave.open(buffer, "wb") as out:
        out.setnchannels(1)
        out.setsampwidth(2)
        out.setframerate(16000)
        out.writeframes(bytes(2 * 16000 * 10))
    source = _write_bytes(tmp_path, buffer.getvalue(), "silence.wav")
    path = tmp_path / "silence.flac"
    subprocess.run([audio.ffmpeg(), "-nostdin", "-v", "error", "-i", str(source), str(path)],
                   check=True, timeout=BOUND)
    assert path.stat().st_size < 16384  # 10 s: 320 KB decoded
    assert audio.read_audio(path).duration == 10.0
    monkeypatch.setattr(audio, "MAX_DECODED_BYTES", 1 << 16)
    with pytest.raises(audio.AudioError) as caught:
        audio.read_audio(path)
    assert str(caught.value) == (f"{path}: error: the sound is too long to decode at once "
                                 "(more than 0.0625 MiB of 32-bit samples)\n"
                                 "  hint: cut it into shorter parts")
    assert audio.audio_duration(path) == 10.0  # streamed: no limit needed
