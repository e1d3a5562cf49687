"""Sound files: decode, resample, measure, write, and mux beside a video stream.

Everything goes through the ffmpeg inside the ``imageio-ffmpeg`` wheel, so any file it
reads works (WAV, FLAC, MP3, Ogg, M4A, the sound track of a video), at any rate and channel
count. Decoded audio is mono: the channels are averaged.

- :func:`read_audio` decodes a file to (n,) float32 samples in [-1, 1] at its own rate, or
  resampled (``rate=16000`` for the aligner);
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

from .atomic import atomic_path, refuse_input
from .errors import LipscriptError

#: The sound codec and bit rate of each video container that holds sound.
CONTAINER_CODECS = {".mp4": ("aac", "160k"), ".webm": ("libopus", "96k")}

#: How long decoding or muxing one file may take (s) before it counts as hung.
FFMPEG_TIMEOUT = 600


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


def ffmpeg() -> str:
    """The bundled ffmpeg's path (``IMAGEIO_FFMPEG_EXE`` overrides it)."""
    try:
        import imageio_ffmpeg

        return imageio_ffmpeg.get_ffmpeg_exe()
    except (ImportError, RuntimeError) as error:
        raise AudioError(f"ffmpeg not found ({error}); reinstall imageio-ffmpeg "
                         "('pip install --force-reinstall imageio-ffmpeg')") from None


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
    return path


def read_audio(path, rate: int | None = None) -> Audio:
    """Decode the sound of the file at ``path``: mono, at its own rate or resampled to
    ``rate`` Hz (ffmpeg's resampler). An unreadable file, one without sound or without a
    single sample is an :class:`AudioError`."""
    path = check_audio_file(path)
    command = [ffmpeg(), "-nostdin", "-v", "error", "-i", str(path), "-vn", "-map", "0:a:0"]
    if rate is not None:
        command += ["-ar", str(int(rate))]
    command += ["-c:a", "pcm_f32le", "-f", "wav", "-"]
    try:
        result = subprocess.run(command, capture_output=True, timeout=FFMPEG_TIMEOUT)
    except subprocess.TimeoutExpired:
        raise AudioError(f"{path}: error: decoding took longer than {FFMPEG_TIMEOUT} s") from None
    if result.returncode != 0:
        raise AudioError(f"{path}: error: {_ffmpeg_reason(result.stderr)}")
    try:
        samples, found_rate = _parse_wav(result.stdout)
    except ValueError as error:
        raise AudioError(f"{path}: error: ffmpeg's decoded output is unreadable ({error})"
                         ) from None
    if len(samples) == 0:
        raise AudioError(f"{path}: error: the sound track has no samples")
    return Audio(samples, found_rate, path)


def audio_duration(path) -> float:
    """The exact length in seconds of the sound of the file at ``path``: its samples
    counted as ffmpeg decodes them (streamed, so an hour of sound needs no memory)."""
    path = check_audio_file(path)
    command = [ffmpeg(), "-nostdin", "-v", "error", "-i", str(path), "-vn", "-map", "0:a:0",
               "-ac", "1", "-c:a", "pcm_s16le", "-f", "wav", "-"]
    with subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE) as process:
        try:
            head = process.stdout.read(_HEADER_BYTES)
            total = len(head)
            while chunk := process.stdout.read(1 << 20):
                total += len(chunk)
            stderr = process.stderr.read()
            process.wait(timeout=FFMPEG_TIMEOUT)
        except BaseException:
            process.kill()
            raise
    if process.returncode != 0:
        raise AudioError(f"{path}: error: {_ffmpeg_reason(stderr)}")
    try:
        rate, data_start = _wav_layout(head)
    except ValueError as error:
        raise AudioError(f"{path}: error: ffmpeg's decoded output is unreadable ({error})"
                         ) from None
    samples = (total - data_start) // 2
    if samples <= 0:
        raise AudioError(f"{path}: error: the sound track has no samples")
    return samples / rate


#: Enough of a WAV stream to hold ffmpeg's header chunks.
_HEADER_BYTES = 4096


def _wav_layout(head: bytes) -> tuple[int, int]:
    """(rate, offset of the samples) of the WAV header at the start of ``head``."""
    if head[:4] != b"RIFF" or head[8:12] != b"WAVE":
        raise ValueError("no RIFF/WAVE header")
    position, rate = 12, None
    while position + 8 <= len(head):
        chunk = head[position:position + 4]
        size = struct.unpack("<I", head[position + 4:position + 8])[0]
        if chunk == b"fmt ":
            rate = struct.unpack("<I", head[position + 12:position + 16])[0]
        elif chunk == b"data":
            if rate is None:
                raise ValueError("data before format")
            return rate, position + 8
        position += 8 + size + (size & 1)
    raise ValueError("no data chunk")


def _ffmpeg_reason(stderr: bytes) -> str:
    """ffmpeg's complaint about an input, in words a user can act on."""
    text = stderr.decode("utf-8", errors="replace").strip()
    if "matches no streams" in text:
        return "the file has no sound track"
    if "Invalid data found" in text or "could not find codec parameters" in text.lower():
        return ("not a sound file ffmpeg can read (invalid data)\n"
                "  hint: give a WAV, FLAC, MP3, Ogg or M4A file, or a video with sound")
    last = text.splitlines()[-1] if text else "ffmpeg failed"
    return f"cannot read the sound: {last}"


def _parse_wav(data: bytes) -> tuple[np.ndarray, int]:
    """(mono samples float32, rate) of the 32-bit float WAV ffmpeg wrote to a pipe (its
    data size may be unknown: the rest of the stream); channels are averaged (ffmpeg's own
    downmix, ``-ac 1``, adds correlated channels at +3 dB)."""
    if data[:4] != b"RIFF" or data[8:12] != b"WAVE":
        raise ValueError("no RIFF/WAVE header")
    position, rate, channels = 12, None, 1
    while position + 8 <= len(data):
        chunk, size = data[position:position + 4], struct.unpack("<I", data[position + 4:position + 8])[0]
        body = position + 8
        if chunk == b"fmt ":
            channels = max(struct.unpack("<H", data[body + 2:body + 4])[0], 1)
            rate = struct.unpack("<I", data[body + 4:body + 8])[0]
        elif chunk == b"data":
            if rate is None:
                raise ValueError("data before format")
            end = len(data) if size in (0, 0xFFFFFFFF) or body + size > len(data) else body + size
            usable = (end - body) // (4 * channels) * 4 * channels
            samples = np.frombuffer(data[body:body + usable], "<f4").reshape(-1, channels)
            return samples.mean(axis=1, dtype=np.float32), rate
        position = body + size + (size & 1)
    raise ValueError("no data chunk")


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
        result = subprocess.run(command, capture_output=True, timeout=FFMPEG_TIMEOUT)
    except subprocess.TimeoutExpired:
        raise AudioError(f"{output}: error: adding the sound took longer than "
                         f"{FFMPEG_TIMEOUT} s") from None
    if result.returncode != 0:
        raise AudioError(f"{output}: error: cannot add the sound of {sound}: "
                         f"{_ffmpeg_reason(result.stderr)}")
