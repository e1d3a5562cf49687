"""Sound files: decode, resample, measure, write, and mux beside a video stream.

Everything goes through the ffmpeg inside the ``imageio-ffmpeg`` wheel, so any file it
reads works (WAV, FLAC, MP3, Ogg, M4A, the sound track of a video), at any rate and channel
count. Decoded audio is mono: the channels are averaged.

- :func:`read_audio` decodes a file to (n,) float32 samples in [-1, 1] at its own rate, or
  resampled;
- :func:`read_pcm16` decodes it to (n,) int16 samples at a given rate (16 kHz for the
  aligner), streamed from ffmpeg a megabyte at a time: 2 bytes a sample (115 MB an hour at
  16 kHz) and a bounded overhead, whatever the file's rate, channels and length;
- :func:`audio_duration` is the exact length in seconds (decoded samples / rate);
- :func:`write_wav` writes samples as 16-bit PCM WAV, atomically;
- :func:`mux` puts a sound track beside a finished video stream: AAC in ``.mp4``, Opus in
  ``.webm``, padded with silence or cut to the video's length.

Every problem is a :class:`AudioError` naming the file and saying what to do. Importing
this module loads only the standard library, numpy and :mod:`lipscript.atomic`.
"""

from __future__ import annotations

import struct
import subprocess
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

import numpy as np

from .atomic import atomic_path, reap, refuse_input, uninterrupted
from .errors import LipscriptError

#: The sound codec and bit rate of each video container that holds sound.
CONTAINER_CODECS = {".mp4": ("aac", "160k"), ".webm": ("libopus", "96k")}

#: How long decoding or muxing one file may take (s) before it counts as hung.
FFMPEG_TIMEOUT = 600

#: What a WAV header may declare (:func:`wav_header_problem`): ffmpeg decodes any rate, but a
#: header of 1 Hz turns a few KB into an hour of sound (and of video frames); its downmix to
#: mono (``audio_duration``) knows no layout beyond 8 channels.
MIN_RATE, MAX_RATE = 1000, 768000
MAX_CHANNELS = 8
#: The most bytes of decoded samples :func:`read_audio` holds (32-bit, every channel): 70
#: minutes of mono sound at the aligner's 16 kHz. ffmpeg stops writing past it (``-fs``), so
#: a few KB of FLAC silence that decode to days cannot take the memory. The peak is about
#: three times it (the pipe's chunks joined, then the mono mix): under 1 GB.
MAX_DECODED_BYTES = 256 << 20
#: The sample sizes (bits) of each WAV format tag whose samples ffmpeg reads by that size:
#: integer PCM, float, and WAVE_FORMAT_EXTENSIBLE's container; other tags are codecs.
_WAV_BITS = {1: (8, 16, 24, 32, 64), 3: (32, 64), 0xFFFE: (8, 16, 24, 32, 64)}


class AudioError(LipscriptError):
    """A sound file is missing, unreadable, empty or otherwise unusable (the message names
    the file and the fix)."""


@dataclass(frozen=True)
class Audio:
    """Decoded sound: ``samples`` (n,) float32 in [-1, 1], mono, at ``rate`` Hz; ``path``
    the file it came from (None when made in memory)."""

    samples: np.ndarray
    rate: int
    path: Path | None = None

    @property
    def duration(self) -> float:
        """Seconds."""
        return len(self.samples) / self.rate

    @property
    def peak(self) -> float:
        """The largest absolute sample (0 for silence)."""
        return float(np.max(np.abs(self.samples))) if len(self.samples) else 0.0

    def pcm16(self) -> bytes:
        """The samples as little-endian 16-bit PCM."""
        return (np.clip(self.samples, -1.0, 1.0) * 32767.0).round().astype("<i2").tobytes()


#: How to get ffmpeg back, for every "ffmpeg not found".
FFMPEG_INSTALL_HINT = ("reinstall imageio-ffmpeg ('pip install --force-reinstall imageio-ffmpeg') "
                       "or set IMAGEIO_FFMPEG_EXE to an ffmpeg executable")


def ffmpeg(error=None) -> str:
    """The bundled ffmpeg's path (``IMAGEIO_FFMPEG_EXE`` overrides it): the one lookup, for
    decoding, muxing, the WAV export and the video sinks. ``error``: the LipscriptError
    class raised when it is missing (default :class:`AudioError`)."""
    try:
        import imageio_ffmpeg

        return imageio_ffmpeg.get_ffmpeg_exe()
    except (ImportError, RuntimeError) as missing:
        raise (error or AudioError)(f"ffmpeg not found ({missing}); {FFMPEG_INSTALL_HINT}") \
            from None


def audio_encoders() -> frozenset:
    """Names of the sound encoders the bundled ffmpeg offers (``lipc doctor``)."""
    try:
        listing = subprocess.run([ffmpeg(), "-hide_banner", "-encoders"], capture_output=True,
                                 text=True, check=True, timeout=60).stdout
    except (OSError, subprocess.SubprocessError) as error:
        raise AudioError(f"cannot run ffmpeg: {error}") from None
    return frozenset(fields[1] for fields in (line.split() for line in listing.splitlines())
                     if len(fields) >= 2 and len(fields[0]) == 6 and fields[0].startswith("A"))


def check_audio_file(path) -> Path:
    """``path`` as a Path if it is a non-empty file; else an :class:`AudioError` saying
    what it is instead."""
    path = Path(path)
    if path.is_dir():
        raise AudioError(f"{path}: error: this is a folder, not a sound file")
    if not path.is_file():
        raise AudioError(f"{path}: error: the sound file does not exist\n"
                         "  hint: check the path; an @audio path is relative to the script's folder")
    if path.stat().st_size == 0:
        raise AudioError(f"{path}: error: the sound file is empty (0 bytes)")
    problem = wav_header_problem(path)
    if problem and not problem.startswith("not a WAV file"):  # else ffmpeg may still read it
        raise AudioError(f"{path}: error: {problem}")
    return path


def wav_header_problem(path) -> str | None:
    """What is wrong with the header of the WAV file at ``path``, in words, or None when it
    is a sound header or the file is no WAV (an MP3, FLAC...: ffmpeg judges those).

    Reads at most the first 64 KiB, in-process: a RIFF/WAVE whose ``fmt `` chunk declares
    0 or more than :data:`MAX_CHANNELS` channels, a rate outside :data:`MIN_RATE`..
    :data:`MAX_RATE`, or a sample size its format tag does not have; a file named ``.wav``
    that does not start like one is "not a WAV file" (said only if ffmpeg cannot read it
    either: a renamed MP3 still plays). Declared chunk sizes are never trusted to read or
    allocate anything: ffmpeg reads the data that is there."""
    with open(path, "rb") as stream:
        head = stream.read(1 << 16)
    if head[:4] not in (b"RIFF", b"RF64", b"BW64") or head[8:12] != b"WAVE":
        if Path(path).suffix.lower() in (".wav", ".wave"):
            return "not a WAV file (it does not start with 'RIFF' ... 'WAVE')"
        return None
    position = 12
    while position + 8 <= len(head):
        chunk = head[position:position + 4]
        size = struct.unpack("<I", head[position + 4:position + 8])[0]
        body = head[position + 8:position + 8 + min(size, 40)]
        if chunk == b"fmt ":
            if len(body) < 16:
                return (f"the header's format chunk holds {len(body)} bytes (a WAV's has at "
                        "least 16)")
            tag, channels, rate = struct.unpack("<HHI", body[:8])
            bits = struct.unpack("<H", body[14:16])[0]
            if channels == 0:
                return "the header declares 0 channels"
            if channels > MAX_CHANNELS:
                return (f"the header declares {channels} channels (at most {MAX_CHANNELS} "
                        "are read)")
            if not MIN_RATE <= rate <= MAX_RATE:
                return (f"the header declares a sample rate of {rate} Hz (a sound file's is "
                        f"{MIN_RATE} to {MAX_RATE})")
            allowed = _WAV_BITS.get(tag)
            if allowed and bits not in allowed:
                return (f"the header declares {bits} bit{'s' if bits != 1 else ''} per "
                        "sample (its format has "
                        f"{', '.join(map(str, allowed[:-1]))} or {allowed[-1]})")
            return None
        position += 8 + size + (size & 1)
    return None  # no format chunk in the first 64 KiB: ffmpeg says what it finds


def read_audio(path, rate: int | None = None) -> Audio:
    """Decode the sound of the file at ``path``: mono, at its own rate or resampled to
    ``rate`` Hz (ffmpeg's resampler). An unreadable file, one without sound or without a
    single sample is an :class:`AudioError`."""
    path = check_audio_file(path)
    command = [ffmpeg(), "-nostdin", "-v", "error", "-i", str(path), "-vn", "-map", "0:a:0"]
    if rate is not None:
        command += ["-ar", str(int(rate))]
    command += ["-c:a", "pcm_f32le", "-fs", str(MAX_DECODED_BYTES), "-f", "wav", "-"]
    try:
        result = run_ffmpeg(command)
    except subprocess.TimeoutExpired:
        raise AudioError(f"{path}: error: decoding took longer than {FFMPEG_TIMEOUT} s") from None
    if result.returncode != 0:
        raise AudioError(f"{path}: error: {_decode_failure(path, result.stderr)}")
    if len(result.stdout) > MAX_DECODED_BYTES:  # ffmpeg stopped at the limit
        raise AudioError(f"{path}: error: the sound is too long to decode at once (more than "
                         f"{MAX_DECODED_BYTES / 2 ** 20:g} MiB of 32-bit samples)\n"
                         "  hint: cut it into shorter parts")
    try:
        samples, found_rate = _parse_wav(result.stdout)
    except ValueError as error:
        raise AudioError(f"{path}: error: ffmpeg's decoded output is unreadable ({error})"
                         ) from None
    if len(samples) == 0:
        raise AudioError(f"{path}: error: the sound track has no samples")
    return Audio(samples, found_rate, path)


#: Bytes of ffmpeg's output converted at a time by :func:`read_pcm16`.
_STREAM_BYTES = 1 << 20


def read_pcm16(path, rate: int, energy_frame: int | None = None):
    """The sound of the file at ``path`` as (n,) int16 samples, mono, resampled to ``rate``
    Hz, streamed: ffmpeg decodes and resamples to 32-bit float, and each megabyte is
    averaged over its channels and rounded to 16 bits as it arrives (``x * 32767`` clipped
    and rounded, exactly as :meth:`Audio.pcm16` of :func:`read_audio`'s samples), so the
    whole file is never held at more than 2 bytes a sample. Errors as :func:`read_audio`'s.

    With ``energy_frame`` (samples), returns ``(samples, energies)``: energies (F,) float64
    the sum of squares of the float samples (before rounding) of each whole frame of that
    many samples, F = n // energy_frame: what the aligner looks for a quiet point in
    (rounding makes a digital silence's faint resampling ripple exact zeros, all equal)."""
    import tempfile

    path = check_audio_file(path)
    command = [ffmpeg(), "-nostdin", "-v", "error", "-i", str(path), "-vn", "-map", "0:a:0",
               "-ar", str(int(rate)), "-c:a", "pcm_f32le", "-f", "wav", "-"]
    out = bytearray()  # grown in place (a large realloc remaps pages rather than copying)
    energies, carry = [], np.zeros(0, np.float32)
    with tempfile.TemporaryFile() as errors:  # a file: ffmpeg never blocks on its messages
        process = None
        try:
            with uninterrupted():
                process = subprocess.Popen(command, stdin=subprocess.DEVNULL,
                                           stdout=subprocess.PIPE, stderr=errors)
            with process:
                head = process.stdout.read(_HEADER_BYTES)
                try:
                    _, channels, start = _wav_format(head)
                    unreadable = None
                except ValueError as error:  # said below, unless ffmpeg itself failed
                    unreadable = error
                    while process.stdout.read(_STREAM_BYTES):
                        pass
                if unreadable is None:
                    step = 4 * channels
                    pending = head[start:]
                    while True:
                        usable = len(pending) // step * step
                        if usable:
                            frames = np.frombuffer(pending[:usable], "<f4").reshape(-1, channels)
                            mono = frames.mean(axis=1, dtype=np.float32)
                            if energy_frame:
                                carry = np.concatenate([carry, mono])
                                whole = len(carry) // energy_frame * energy_frame
                                energies.append(np.square(carry[:whole].astype(np.float64))
                                                .reshape(-1, energy_frame).sum(axis=1))
                                carry = carry[whole:]
                            pcm = (np.clip(mono, -1.0, 1.0) * 32767.0).round().astype("<i2")
                            out += pcm.tobytes()
                            pending = pending[usable:]
                        chunk = process.stdout.read(_STREAM_BYTES)
                        if not chunk:
                            break
                        pending += chunk
                process.wait(timeout=FFMPEG_TIMEOUT)
        except subprocess.TimeoutExpired:
            reap(process)
            raise AudioError(f"{path}: error: decoding took longer than {FFMPEG_TIMEOUT} s"
                             ) from None
        except BaseException:
            reap(process)
            raise
        if process.returncode != 0:
            errors.seek(0)
            raise AudioError(f"{path}: error: {_decode_failure(path, errors.read())}")
    if unreadable is not None:
        raise AudioError(f"{path}: error: ffmpeg's decoded output is unreadable ({unreadable})")
    if not out:
        raise AudioError(f"{path}: error: the sound track has no samples")
    samples = np.frombuffer(out, "<i2")
    if energy_frame:
        return samples, np.concatenate(energies) if energies else np.zeros(0)
    return samples


def audio_duration(path) -> float:
    """The exact length in seconds of the sound of the file at ``path``: its samples
    counted as ffmpeg decodes them (streamed, so an hour of sound needs no memory)."""
    path = check_audio_file(path)
    command = [ffmpeg(), "-nostdin", "-v", "error", "-i", str(path), "-vn", "-map", "0:a:0",
               "-ac", "1", "-c:a", "pcm_s16le", "-f", "wav", "-"]
    process = _start_ffmpeg(command)
    try:
        with process:
            head = process.stdout.read(_HEADER_BYTES)
            total = len(head)
            while chunk := process.stdout.read(1 << 20):
                total += len(chunk)
            stderr = process.stderr.read()
            process.wait(timeout=FFMPEG_TIMEOUT)
    except BaseException:
        reap(process)
        raise
    if process.returncode != 0:
        raise AudioError(f"{path}: error: {_decode_failure(path, stderr)}")
    try:
        rate, data_start = _wav_layout(head)
    except ValueError as error:
        raise AudioError(f"{path}: error: ffmpeg's decoded output is unreadable ({error})"
                         ) from None
    samples = (total - data_start) // 2
    if samples <= 0:
        raise AudioError(f"{path}: error: the sound track has no samples")
    return samples / rate


def _start_ffmpeg(command) -> subprocess.Popen:
    """ffmpeg started with ``command``, its output and errors piped; a signal waits until
    it has started (interrupted while being spawned, it would be left running)."""
    process = None
    try:
        with uninterrupted():
            process = subprocess.Popen(command, stdin=subprocess.DEVNULL,
                                       stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    except BaseException:  # the signal held back, raised now: ffmpeg must not outlive it
        reap(process)
        raise
    return process


def run_ffmpeg(command, timeout: float = FFMPEG_TIMEOUT) -> subprocess.CompletedProcess:
    """``subprocess.run(command, capture_output=True, timeout=timeout)``, but ffmpeg is
    killed and waited for on every way out (a timeout, Ctrl-C, the command line's
    termination): ``subprocess.run`` kills its child on Ctrl-C without waiting for it,
    leaving a zombie."""
    process = _start_ffmpeg(command)
    try:
        stdout, stderr = process.communicate(timeout=timeout)
    except BaseException:
        reap(process)
        raise
    return subprocess.CompletedProcess(command, process.returncode, stdout, stderr)


#: Enough of a WAV stream to hold ffmpeg's header chunks.
_HEADER_BYTES = 4096


def _wav_layout(head: bytes) -> tuple[int, int]:
    """(rate, offset of the samples) of the WAV header at the start of ``head``."""
    rate, _, start = _wav_format(head)
    return rate, start


def _wav_format(head: bytes) -> tuple[int, int, int]:
    """(rate, channels, offset of the samples) of the WAV header at the start of ``head``."""
    if head[:4] != b"RIFF" or head[8:12] != b"WAVE":
        raise ValueError("no RIFF/WAVE header")
    position, rate, channels = 12, None, 1
    while position + 8 <= len(head):
        chunk = head[position:position + 4]
        size = struct.unpack("<I", head[position + 4:position + 8])[0]
        if chunk == b"fmt ":
            channels = max(struct.unpack("<H", head[position + 10:position + 12])[0], 1)
            rate = struct.unpack("<I", head[position + 12:position + 16])[0]
        elif chunk == b"data":
            if rate is None:
                raise ValueError("data before format")
            return rate, channels, position + 8
        position += 8 + size + (size & 1)
    raise ValueError("no data chunk")


def _decode_failure(path: Path, stderr: bytes) -> str:
    """Why ffmpeg could not decode the file at ``path``: "not a WAV file" for a ``.wav``
    that is none (text, say), else ffmpeg's complaint (:func:`_ffmpeg_reason`)."""
    problem = wav_header_problem(path)
    if problem:
        return (f"{problem}\n  hint: give a WAV, FLAC, MP3, Ogg or M4A file, or a video "
                "with sound")
    return _ffmpeg_reason(stderr)


def _ffmpeg_reason(stderr: bytes) -> str:
    """ffmpeg's complaint about an input, in words a user can act on."""
    text = stderr.decode("utf-8", errors="replace").strip()
    if "matches no streams" in text:
        return "the file has no sound track"
    if "Invalid data found" in text or "could not find codec parameters" in text.lower():
        return ("not a sound file ffmpeg can read (invalid data)\n"
                "  hint: give a WAV, FLAC, MP3, Ogg or M4A file, or a video with sound")
    if "Error opening input files: End of file" in text:
        return ("the file ends before any sound in it (truncated, or not a sound file)\n"
                "  hint: give a WAV, FLAC, MP3, Ogg or M4A file, or a video with sound")
    if "Error opening output files: Invalid argument" in text:  # a header ffmpeg took, but
        # whose parameters (channels, sample size) no decoder accepts
        return "its sound cannot be decoded (the header's parameters are invalid)"
    last = text.splitlines()[-1] if text else "ffmpeg failed"
    return f"cannot read the sound: {last}"


def _parse_wav(data: bytes) -> tuple[np.ndarray, int]:
    """(mono samples float32, rate) of the 32-bit float WAV ffmpeg wrote to a pipe (its
    data size may be unknown: the rest of the stream); channels are averaged (ffmpeg's own
    downmix, ``-ac 1``, adds correlated channels at +3 dB)."""
    rate, channels, body = _wav_format(data)
    size = struct.unpack("<I", data[body - 4:body])[0]
    end = len(data) if size in (0, 0xFFFFFFFF) or body + size > len(data) else body + size
    usable = (end - body) // (4 * channels) * 4 * channels
    samples = np.frombuffer(data[body:body + usable], "<f4").reshape(-1, channels)
    return samples.mean(axis=1, dtype=np.float32), rate


def write_wav(path, audio: Audio, protect=()) -> Path:
    """Write ``audio`` as 16-bit PCM mono WAV at its rate to ``path``, atomically; a path
    in ``protect`` (an input) is refused."""
    import wave

    path = Path(path)
    refuse_input(path, protect, AudioError)
    with atomic_path(path, suffix=".wav") as temporary:
        with wave.open(str(temporary), "wb") as out:
            out.setnchannels(1)
            out.setsampwidth(2)
            out.setframerate(audio.rate)
            out.writeframes(audio.pcm16())
    return path


def container_codec(suffix: str):
    """(codec, bit rate) of the sound in a ``suffix`` video, or None for one without
    sound (GIF, PNG folders)."""
    return CONTAINER_CODECS.get(suffix.lower())


def mux(video, sound, output, duration: Fraction) -> None:
    """Write ``output``: the video stream of ``video`` (copied, not re-encoded) and the
    sound of ``sound`` encoded for ``output``'s container (:data:`CONTAINER_CODECS`),
    padded with silence or cut so that it lasts ``duration`` s, the video's length.

    Both streams start at time 0. The encoders' priming samples (AAC's 1024, Opus's
    pre-skip) are recorded in the container (an mp4 edit list, WebM's CodecDelay), so a
    player drops them and the first video frame meets the sound's time 0
    (``tests/test_audio_mux.py`` measures it by reading the file back).
    """
    output = Path(output)
    codec, bitrate = CONTAINER_CODECS[output.suffix.lower()]
    seconds = f"{float(duration):.6f}"
    command = [ffmpeg(), "-nostdin", "-v", "error", "-y", "-i", str(video), "-i", str(sound),
               "-map", "0:v:0", "-map", "1:a:0", "-c:v", "copy", "-c:a", codec,
               "-b:a", bitrate, "-af", "apad", "-t", seconds]
    if output.suffix.lower() == ".mp4":
        command += ["-movflags", "+faststart"]
    command += ["-f", output.suffix.lower().lstrip("."), str(output)]
    try:
        result = run_ffmpeg(command)
    except subprocess.TimeoutExpired:
        raise AudioError(f"{output}: error: adding the sound took longer than "
                         f"{FFMPEG_TIMEOUT} s") from None
    if result.returncode != 0:
        raise AudioError(f"{output}: error: cannot add the sound of {sound}: "
                         f"{_ffmpeg_reason(result.stderr)}")
