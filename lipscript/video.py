"""Frame sinks: where rendered frames go (video files, GIFs, PNG folders, memory).

:func:`open_sink` picks a sink by the output path:

=================  ===========================================================================
``*.mp4``          H.264 (libx264), yuv420p, through imageio-ffmpeg. Width and height must be
                   even (yuv420p halves the colour resolution): odd sizes are an error rather
                   than a silent resize. ``quality`` is the x264 CRF, 0–51 (default 17;
                   lower is better), preset ``veryfast``.
``*.webm``         VP9 (libvpx-vp9), yuv420p, constant-quality mode; ``quality`` is the CRF,
                   0–63 (default 32). Even sizes required as for mp4.
``*.gif``          Pillow, one adaptive 256-colour palette per frame, looping. GIF delays are
                   whole centiseconds: each frame's delay is rounded so that the running
                   total stays exact (no drift). Identical consecutive frames are stored once
                   with their delays added (the animation's timing is unchanged).
folder             ``frame_000000.png``, ``frame_000001.png``, ... for a path without a
                   suffix or ending in ``/``. An existing folder is replaced only when it
                   holds nothing but such frames.
=================  ===========================================================================

Sound (``open_sink(..., audio=FILE, audio_duration=SECONDS)``): an ``.mp4`` gets it as AAC,
a ``.webm`` as Opus, muxed once the video stream is finished (:func:`lipscript.audio.mux`),
starting with the first frame and lasting as long as the video (padded with silence). When
the sound lasts longer than the frames, the last frame is held until the sound ends
(:attr:`Sink.hold_until`). A GIF or a PNG folder cannot hold sound: asking for it is an
error that says to write the sound beside them (``lipc compile --wav``).

The frame rate is kept exact: it is a :class:`fractions.Fraction` and reaches ffmpeg as
a ratio (``-r 100/3``). Every sink writes to a temporary name in the output's folder and
renames it on :meth:`Sink.close`; an exception or Ctrl-C inside ``with open_sink(...)``
removes the temporary output, so no partial file is ever left, and a path listed in
``protect`` (the inputs) is never overwritten.

ffmpeg runs in its own process; frames are handed to it from a writer thread so that the
renderer can draw the next frame while ffmpeg encodes.
"""

from __future__ import annotations

import math
import os
import queue
import re
import subprocess
import threading
import weakref
from dataclasses import dataclass
from fractions import Fraction
from functools import cache
from pathlib import Path

import numpy as np

from .errors import RenderError
from .atomic import atomic_folder, atomic_path, reap, uninterrupted
from .options import PIXEL_FORMATS, QUALITY_RANGES, check_fps, check_size

FRAME_PATTERN = "frame_{:06d}.png"
_FRAME_NAME = re.compile(r"frame_\d{6}\.png")

#: suffix -> (default encoder, CRF range, default CRF); the ranges are options.QUALITY_RANGES.
_FFMPEG_FORMATS = {
    suffix: (encoder, QUALITY_RANGES[suffix][:2], QUALITY_RANGES[suffix][2])
    for suffix, encoder in ((".mp4", "libx264"), (".webm", "libvpx-vp9"))
}

#: What to do when imageio-ffmpeg's ffmpeg is missing (the error and ``lipc doctor``).
from .audio import FFMPEG_INSTALL_HINT  # noqa: E402,F401 (doctor and the sinks name it here)

#: Frames waiting for ffmpeg (bounded so a slow encoder applies back-pressure).
_QUEUE_FRAMES = 4

#: Sinks opened and not yet closed or aborted (see :func:`abort_open_sinks`).
_OPEN_SINKS: "weakref.WeakSet[Sink]" = weakref.WeakSet()


#: A sink's frame rate is read as every other one is (:func:`lipscript.options.check_fps`).
exact_fps = check_fps


def abort_open_sinks() -> None:
    """Abort every sink not yet closed or aborted: the command line's last clean-up on
    Ctrl-C, SIGTERM or SIGHUP, for a sink that was opened but not yet inside its ``with``
    block when the signal came."""
    for sink in list(_OPEN_SINKS):
        try:
            sink.abort()
        except Exception:  # half-built: remove its temporary output at least
            atomic = getattr(sink, "_atomic", None)
            if atomic is not None:
                try:
                    atomic.__exit__(RenderError, RenderError("aborted"), None)
                except Exception:
                    pass


class Sink:
    """A destination for (H, W, 3) uint8 frames of one size at one frame rate.

    Use as a context manager: leaving the block normally finishes the output (renamed
    into place); leaving it by an exception discards it.
    """

    def __init__(self, path, fps, size):
        self.path = None if path is None else Path(path)
        self.fps = exact_fps(fps)
        self.size = check_size(size)
        self.frame_count = 0
        width, height = self.size
        #: What :meth:`write` takes: ``rgb24`` frames, (H, W, 3) uint8 (an ffmpeg sink may
        #: take ``yuv420p`` instead, :class:`FfmpegSink`).
        self.pixel_format = "rgb24"
        self.frame_shape = (height, width, 3)
        #: Seconds the output must last at least: on close, the last frame is repeated
        #: until ``frame_count / fps`` reaches it (a sound longer than the script). None:
        #: the frames written.
        self.hold_until = None
        self._last_frame = None
        self._closed = False
        _OPEN_SINKS.add(self)

    def write(self, frame) -> None:
        """Append one frame: (H, W, 3) uint8 (:attr:`frame_shape` for a ``yuv420p`` sink)."""
        if self._closed:
            raise RenderError(f"{self.path}: the output is already closed")
        frame = np.asarray(frame)
        if frame.shape != self.frame_shape or frame.dtype != np.uint8:
            shape = ", ".join(str(n) for n in self.frame_shape)
            raise RenderError(
                f"{self.path or 'sink'}: a frame must be a ({shape}) uint8 array"
                f"{' (' + self.pixel_format + ')' if self.pixel_format != 'rgb24' else ''}, "
                f"got {frame.shape} {frame.dtype}"
            )
        frame = np.ascontiguousarray(frame)
        self._write(frame)
        self._last_frame = frame
        self.frame_count += 1

    def held_frames(self) -> int:
        """How many copies of the last frame :meth:`close` adds to reach
        :attr:`hold_until`."""
        if self.hold_until is None or self.frame_count == 0:
            return 0
        needed = math.ceil(Fraction(self.hold_until) * self.fps - Fraction(1, 10**9))
        return max(needed - self.frame_count, 0)

    def close(self) -> None:
        """Finish the output and move it into place (idempotent)."""
        _OPEN_SINKS.discard(self)
        if not self._closed:
            self._closed = True
            if self.frame_count == 0:
                self._abort()
                raise RenderError(f"{self.path or 'sink'}: no frames were written")
            try:
                for _ in range(self.held_frames()):
                    self._write(self._last_frame)
                    self.frame_count += 1
            except BaseException:
                self._abort()
                raise
            self._finish()

    def abort(self) -> None:
        """Discard everything written so far; the target is left untouched (idempotent)."""
        _OPEN_SINKS.discard(self)
        if not self._closed:
            self._closed = True
            self._abort()

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, traceback) -> None:
        if exc_type is None:
            self.close()
        else:
            self.abort()

    # -- for subclasses ---------------------------------------------------------------
    def _write(self, frame: np.ndarray) -> None:
        raise NotImplementedError

    def _finish(self) -> None:
        raise NotImplementedError

    def _abort(self) -> None:
        raise NotImplementedError


class MemorySink(Sink):
    """Keeps the frames in ``.frames`` (a list of (H, W, 3) uint8 arrays); for tests."""

    def __init__(self, fps, size):
        super().__init__(None, fps, size)
        self.frames = []

    def _write(self, frame):
        self.frames.append(frame.copy())

    def _finish(self):
        pass

    def _abort(self):
        self.frames.clear()


class _TemporaryFileSink(Sink):
    """A sink writing one file under a temporary name beside the target."""

    def __init__(self, path, fps, size):
        super().__init__(path, fps, size)
        self._atomic = atomic_path(self.path, suffix=self.path.suffix, error=RenderError)
        self.temporary = self._atomic.__enter__()

    def _finish(self):
        try:
            self._finalise_temporary()
        except BaseException as error:
            self._atomic.__exit__(type(error), error, error.__traceback__)
            raise
        self._atomic.__exit__(None, None, None)

    def _abort(self):
        try:
            self._discard_temporary()
        finally:
            error = RenderError("aborted")
            self._atomic.__exit__(RenderError, error, None)

    def _finalise_temporary(self):
        raise NotImplementedError

    def _discard_temporary(self):
        pass


class FfmpegSink(_TemporaryFileSink):
    """``.mp4`` (H.264) and ``.webm`` (VP9) through imageio-ffmpeg's ffmpeg."""

    def __init__(self, path, fps, size, quality=None, codec=None, audio=None,
                 pixel_format="rgb24"):
        path = Path(path)
        #: The sound file muxed beside the frames (None: silent).
        self.audio = None if audio is None else Path(audio)
        default_codec, (low, high), default_crf = _FFMPEG_FORMATS[path.suffix.lower()]
        codec = codec or default_codec
        width, height = check_size(size)
        if width % 2 or height % 2:
            raise RenderError(
                f"{path}: {path.suffix} video (yuv420p) needs an even width and height, got "
                f"{width}x{height}; use e.g. --size {width + width % 2}x{height + height % 2}"
            )
        crf = default_crf if quality is None else quality
        if not isinstance(crf, (int, np.integer)) or not low <= crf <= high:
            raise RenderError(
                f"{path}: quality {quality!r} must be a whole CRF value from {low} (best) to "
                f"{high} for {path.suffix}"
            )
        if pixel_format not in PIXEL_FORMATS:
            raise RenderError(f"{path}: pixel format {pixel_format!r} is not rgb24 or yuv420p")
        require_encoder(codec, path)
        import imageio_ffmpeg

        output_params = ["-crf", str(int(crf))]
        if codec == "libvpx-vp9":
            output_params += ["-b:v", "0", "-row-mt", "1", "-deadline", "good", "-cpu-used", "4"]
        else:
            # veryfast at CRF 17 against medium at 18 (the earlier default): the same file
            # size, 45 dB from medium's frames, 45 % less x264 CPU (docs/render.md
            # "Encoding"); the compile's two cores are shared by renderer and encoder.
            output_params += ["-preset", "veryfast"]
        output_params += ["-f", path.suffix.lower().lstrip(".")]
        self._queue = queue.Queue(maxsize=_QUEUE_FRAMES)
        self._error = None
        self._thread = None
        self._generator = None
        self._process = None  # ffmpeg, read from the generator's frame (see _stop_ffmpeg)
        self._atomic = None
        try:
            # A signal waits until ffmpeg is running (or has failed): a child interrupted
            # while being spawned would outlive the clean-up and write the file after it.
            with uninterrupted():
                super().__init__(path, fps, size)
                # yuv420p frames (the renderer converts them on the GPU) reach x264 as
                # they are: half the bytes, and no conversion in ffmpeg (about 3 ms of a
                # 640x480 frame's 8).
                self.pixel_format = pixel_format
                if pixel_format == "yuv420p":
                    self.frame_shape = (height + height // 2, width)
                self._generator = imageio_ffmpeg.write_frames(
                    str(self.temporary), self.size, fps=self.fps, codec=codec, quality=None,
                    pix_fmt_in=pixel_format, pix_fmt_out="yuv420p", macro_block_size=1,
                    ffmpeg_log_level="error", output_params=output_params,
                )
                try:
                    self._generator.send(None)  # starts ffmpeg
                except OSError as error:
                    raise RenderError(f"{path}: cannot start ffmpeg: {error}") from error
                self._process = self._generator.gi_frame.f_locals.get("p")
                self._thread = threading.Thread(target=self._feed, name="lipscript-ffmpeg",
                                                daemon=True)
                self._thread.start()
        except BaseException as error:
            self._closed = True
            _OPEN_SINKS.discard(self)
            self._stop_ffmpeg()
            if self._atomic is not None:
                self._atomic.__exit__(type(error), error, error.__traceback__)
            raise

    def _feed(self):
        while True:
            frame = self._queue.get()
            if frame is None:
                return
            if self._error is None:
                try:
                    self._generator.send(frame)
                except BaseException as error:  # reported on the caller's thread
                    self._error = error

    def _raise_feed_error(self):
        if self._error is not None:
            raise RenderError(f"{self.path}: ffmpeg failed while encoding: "
                              f"{str(self._error).strip().splitlines()[0]}") from self._error

    def _write(self, frame):
        self._raise_feed_error()
        self._queue.put(frame)

    def _stop_thread(self):
        if self._thread is not None:
            self._queue.put(None)
            self._thread.join()

    def _finalise_temporary(self):
        self._stop_thread()
        self._raise_feed_error()
        self._generator.close()  # closes ffmpeg's input and waits for it to finish
        if self.temporary.stat().st_size == 0:
            raise RenderError(f"{self.path}: ffmpeg produced an empty file")
        if self.audio is not None:
            self._add_sound()

    def _add_sound(self):
        """Mux :attr:`audio` beside the finished video stream, lasting as long as it."""
        from .audio import AudioError, mux

        silent = self.temporary.with_name(self.temporary.name + ".video" + self.path.suffix)
        os.replace(self.temporary, silent)
        try:
            mux(silent, self.audio, self.temporary, Fraction(self.frame_count) / self.fps)
        except AudioError as error:
            raise RenderError(str(error)) from None
        finally:
            silent.unlink(missing_ok=True)

    def _discard_temporary(self):
        # Drop queued frames so the writer thread stops promptly.
        try:
            while True:
                self._queue.get_nowait()
        except queue.Empty:
            pass
        self._stop_thread()
        self._stop_ffmpeg()

    def _stop_ffmpeg(self):
        if self._generator is None:
            return
        try:
            # imageio-ffmpeg kills ffmpeg (rather than waiting for it to finish encoding)
            # when anything but GeneratorExit is thrown in.
            self._generator.throw(_Discard())
        except (_Discard, StopIteration):
            pass
        # ... but it never waits for the killed process (on an interruption inside its
        # close() either), which would stay a zombie while this process lives (a batch
        # worker's whole life); its Popen is a local of the generator, read once started.
        reap(self._process)


class _Discard(BaseException):
    """Thrown into the ffmpeg writer to stop it at once."""


class GifSink(_TemporaryFileSink):
    """``.gif`` through Pillow (see the module docstring for timing)."""

    def __init__(self, path, fps, size):
        if Fraction(100) / exact_fps(fps) > GIF_MAX_DELAY_CS:
            raise RenderError(_gif_too_long(path, 1 / exact_fps(fps), faster=True))
        super().__init__(path, fps, size)
        self._frames = []

    def _write(self, frame):
        from PIL import Image

        self._frames.append(Image.fromarray(frame, mode="RGB").quantize(
            colors=256, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE))

    def _check_runs(self, delays):
        """Identical consecutive frames become one GIF frame (Pillow adds their delays): a
        run may not outlast the format's largest delay."""
        run, previous = 0, None
        for image, delay in zip(self._frames, delays):
            key = (image.tobytes(), bytes(image.getpalette() or ()))
            run = run + delay if key == previous else delay
            previous = key
            if run > 10 * GIF_MAX_DELAY_CS:
                raise RenderError(_gif_too_long(self.path, Fraction(run, 1000)))

    def frame_delays_ms(self) -> list:
        """Per-frame delays, ms, whole centiseconds whose running sum tracks i / fps."""
        ends = [round(Fraction(100 * (i + 1)) / self.fps) for i in range(self.frame_count)]
        starts = [0] + ends[:-1]
        return [10 * max(end - start, 1) for start, end in zip(starts, ends)]

    def _finalise_temporary(self):
        delays = self.frame_delays_ms()
        self._check_runs(delays)
        first, *rest = self._frames
        first.save(self.temporary, format="GIF", save_all=True, append_images=rest,
                   duration=delays, loop=0, optimize=False)
        self._frames.clear()

    def _discard_temporary(self):
        self._frames.clear()


#: The longest a GIF shows one picture: its delay field holds 65535 centiseconds.
GIF_MAX_DELAY_CS = 65535


def _gif_too_long(path, seconds, faster: bool = False) -> str:
    return (f"{path}: a GIF shows one picture for at most {GIF_MAX_DELAY_CS / 100:g} s, and "
            f"this one would show a picture for {float(seconds):g} s; use an .mp4 or .webm "
            f"output{', or a faster --fps' if faster else ''}")


class PngFolderSink(Sink):
    """A folder of numbered PNGs (``frame_000000.png`` ...), built beside the target."""

    def __init__(self, path, fps, size):
        super().__init__(path, fps, size)
        _check_replaceable_folder(self.path)
        self._atomic = atomic_folder(self.path, error=RenderError)
        self.temporary = self._atomic.__enter__()

    def _write(self, frame):
        from .images import encode_png  # Pillow, imported only for PNG frames

        (self.temporary / FRAME_PATTERN.format(self.frame_count)).write_bytes(encode_png(frame))

    def _finish(self):
        try:
            _check_replaceable_folder(self.path)
        except BaseException as error:
            self._atomic.__exit__(type(error), error, error.__traceback__)
            raise
        self._atomic.__exit__(None, None, None)

    def _abort(self):
        error = RenderError("aborted")
        self._atomic.__exit__(RenderError, error, None)


def open_sink(path, fps, size, quality=None, codec=None, protect=(), audio=None,
              audio_duration=None, pixel_format=None) -> Sink:
    """The sink for ``path``, chosen by its suffix (see the module docstring).

    Parameters
    ----------
    path : str or Path
        ``.mp4``, ``.webm``, ``.gif``, or a folder (no suffix, or ending in ``/``).
    fps : int, float, Fraction or ``"num/den"``
        Frames per second, kept exact.
    size : (width, height)
        Pixels of every frame.
    quality : int, optional
        CRF for ``.mp4`` / ``.webm``.
    codec : str, optional
        An ffmpeg encoder replacing the default for ``.mp4`` / ``.webm``.
    protect : iterable of paths
        Files that must not be overwritten (the inputs).
    audio : path, optional
        A sound file to mux into an ``.mp4`` or ``.webm`` (an error for other outputs).
    audio_duration : float, optional
        The sound's length (s): the last frame is held until it ends (:attr:`Sink.hold_until`).
    pixel_format : ``"yuv420p"``, optional
        Frames given as I420 planes (:attr:`Sink.frame_shape`) where the sink is an
        ffmpeg one (``.mp4``, ``.webm``); the other sinks take RGB whatever this says
        (read :attr:`Sink.pixel_format` for what was opened).
    """
    text = os.fspath(path)
    as_folder = text.endswith(("/", os.sep))
    path = Path(text)
    _check_not_input(path, protect)
    suffix = "" if as_folder else path.suffix.lower()
    check_sound_container(text, audio)
    sink = _open_sink(path, suffix, fps, size, quality, codec, audio, pixel_format)
    sink.hold_until = audio_duration
    return sink


def check_sound_container(path, audio) -> None:
    """A RenderError when the output ``path`` (a GIF, a PNG folder) cannot hold the sound
    file ``audio`` that would be muxed into it (None: no sound, nothing to check)."""
    text = os.fspath(path)
    suffix = "" if text.endswith(("/", os.sep)) else Path(text).suffix.lower()
    if audio is not None and suffix in (".gif", ""):
        path = Path(text)
        kind = "a GIF" if suffix == ".gif" else "a folder of PNGs"
        raise RenderError(
            f"{path}: {kind} cannot hold sound, and the script has {audio}\n"
            f"  hint: write an .mp4 or .webm to hear it, or keep this output and write the "
            f"sound beside it with --wav {path.with_suffix('.wav').name if suffix else 'sound.wav'} "
            "(or leave it out with --no-audio)")


def _open_sink(path, suffix, fps, size, quality, codec, audio, pixel_format=None) -> Sink:
    if suffix in _FFMPEG_FORMATS:
        return FfmpegSink(path, fps, size, quality=quality, codec=codec, audio=audio,
                          pixel_format=pixel_format or "rgb24")
    if quality is not None or codec is not None:
        raise RenderError(f"{path}: quality and codec apply only to .mp4 and .webm outputs")
    if suffix == ".gif":
        return GifSink(path, fps, size)
    if suffix == "":
        return PngFolderSink(path, fps, size)
    raise RenderError(
        f"{path}: unknown output type {path.suffix!r}: use .mp4, .webm, .gif, or a folder "
        "for numbered PNGs"
    )


# -- ffmpeg ------------------------------------------------------------------------------


def ffmpeg_executable() -> str:
    """Path of imageio-ffmpeg's ffmpeg (:func:`lipscript.audio.ffmpeg`, the one lookup), a
    missing one a :class:`RenderError`."""
    from .audio import ffmpeg

    return ffmpeg(RenderError)


@cache
def ffmpeg_encoders(executable: str) -> frozenset:
    """Names of the video encoders ``executable`` offers."""
    try:
        listing = subprocess.run([executable, "-hide_banner", "-encoders"], capture_output=True,
                                 text=True, check=True, timeout=60).stdout
    except (OSError, subprocess.SubprocessError) as error:
        raise RenderError(f"cannot run ffmpeg at {executable}: {error}") from error
    names = set()
    for line in listing.splitlines():
        fields = line.split()
        if len(fields) >= 2 and len(fields[0]) == 6 and fields[0].startswith("V"):
            names.add(fields[1])
    return frozenset(names)


def ffmpeg_version(executable: str) -> str:
    """The version ``ffmpeg -version`` reports (e.g. ``n7.1``)."""
    try:
        out = subprocess.run([executable, "-version"], capture_output=True, text=True,
                             check=True, timeout=60).stdout
    except (OSError, subprocess.SubprocessError) as error:
        raise RenderError(f"cannot run ffmpeg at {executable}: {error}") from error
    first = out.splitlines()[0].split() if out else []
    return first[2] if first[:2] == ["ffmpeg", "version"] and len(first) > 2 else "unknown"


def require_encoder(codec: str, path) -> None:
    executable = ffmpeg_executable()
    if codec not in ffmpeg_encoders(executable):
        raise RenderError(
            f"{path}: the ffmpeg at {executable} has no {codec} encoder; install an ffmpeg "
            f"built with it and point IMAGEIO_FFMPEG_EXE at it, or choose another output type"
        )


# -- reading outputs back (tests, tools) -------------------------------------------------


@dataclass(frozen=True)
class VideoInfo:
    """What a written output holds.

    ``fps`` is exact for PNG folders (None: a folder has no rate) and GIFs (frames over
    total delay); for ffmpeg files it is ffmpeg's reported rate (two decimals).
    ``duration`` is in seconds.
    """

    frame_count: int
    fps: float | None
    size: tuple
    duration: float | None


def probe_video(path) -> VideoInfo:
    """Frame count, frame rate, (width, height) and duration of a sink's output."""
    path = Path(path)
    if path.is_dir():
        frames = sorted(p for p in path.iterdir() if _FRAME_NAME.fullmatch(p.name))
        if not frames:
            raise RenderError(f"{path}: no numbered PNG frames")
        from PIL import Image

        with Image.open(frames[0]) as image:
            return VideoInfo(len(frames), None, image.size, None)
    if not path.is_file():
        raise RenderError(f"{path}: no such file")
    if path.suffix.lower() == ".gif":
        from PIL import Image

        with Image.open(path) as image:
            delays = []
            for index in range(image.n_frames):
                image.seek(index)
                delays.append(image.info.get("duration", 0))
            total = sum(delays) / 1000
            return VideoInfo(image.n_frames, image.n_frames / total if total else None,
                             image.size, total)
    import imageio_ffmpeg

    reader = imageio_ffmpeg.read_frames(str(path))
    try:
        meta = reader.__next__()
    except (RuntimeError, OSError, StopIteration) as error:
        raise RenderError(f"{path}: not a readable video ({error})") from error
    finally:
        reader.close()
    count, seconds = imageio_ffmpeg.count_frames_and_secs(str(path))
    return VideoInfo(int(count), float(meta["fps"]), tuple(meta["size"]), float(seconds))


# -- checks ------------------------------------------------------------------------------


def _check_not_input(path: Path, protect) -> None:
    target = path.resolve()
    for item in protect:
        item = Path(item).resolve()
        if item == target or target in item.parents:
            raise RenderError(f"{path}: error: refusing to overwrite the input {item}")


def _check_replaceable_folder(path: Path) -> None:
    if path.exists() and not path.is_dir():
        raise RenderError(f"{path}: exists and is not a folder; a PNG sequence needs a folder")
    if path.is_dir():
        strangers = [p.name for p in path.iterdir() if not _FRAME_NAME.fullmatch(p.name)]
        if strangers:
            raise RenderError(
                f"{path}: folder holds files that are not lipscript frames "
                f"({', '.join(sorted(strangers)[:3])}); choose a new or empty folder"
            )
