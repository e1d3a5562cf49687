"""Frame sinks: formats, exact frame rates, atomic outputs, protected inputs."""

from __future__ import annotations

from fractions import Fraction

import imageio_ffmpeg
import numpy as np
import pytest

from lipscript.errors import LipscriptError, RenderError
from lipscript.images import read_png
from lipscript.video import (MemorySink, exact_fps, open_sink, probe_video, GifSink,
                             PngFolderSink)

WIDTH, HEIGHT = 64, 48


def _frames(count):
    """Smooth moving gradients (lossy codecs keep them close), (count, H, W, 3) uint8."""
    y, x = np.mgrid[0:HEIGHT, 0:WIDTH]
    frames = []
    for k in range(count):
        r = 128 + 100 * np.sin((x + 3 * k) / 9.0)
        g = 128 + 100 * np.cos((y - 2 * k) / 7.0)
        b = np.full_like(r, 40 + 8 * k)
        frames.append(np.stack([r, g, b], axis=2).astype(np.uint8))
    return np.stack(frames)


def _write(path, frames, fps, **options):
    with open_sink(path, fps, (WIDTH, HEIGHT), **options) as sink:
        for frame in frames:
            sink.write(frame)
    return sink


def _only(directory):
    return sorted(p.name for p in directory.iterdir())


@pytest.mark.parametrize("suffix", [".mp4", ".webm"])
def test_ffmpeg_video_keeps_count_rate_size_and_pixels(tmp_path, suffix):
    frames = _frames(19)
    path = tmp_path / f"out{suffix}"
    _write(path, frames, Fraction(100, 3))
    info = probe_video(path)
    assert info.frame_count == 19
    assert info.size == (WIDTH, HEIGHT)
    assert info.fps == pytest.approx(100 / 3, abs=0.005)
    assert info.duration == pytest.approx(19 * 3 / 100, abs=0.011)
    reader = imageio_ffmpeg.read_frames(str(path))
    next(reader)
    decoded = np.stack([np.frombuffer(b, np.uint8).reshape(HEIGHT, WIDTH, 3) for b in reader])
    assert decoded.shape == frames.shape
    assert np.abs(decoded.astype(int) - frames).mean() < 6
    assert _only(tmp_path) == [path.name]


def test_mp4_is_h264_yuv420p(tmp_path):
    path = tmp_path / "out.mp4"
    _write(path, _frames(3), 10)
    reader = imageio_ffmpeg.read_frames(str(path))
    meta = next(reader)
    reader.close()
    assert meta["codec"] == "h264"
    assert meta["pix_fmt"].startswith("yuv420p")


def test_quality_changes_the_mp4(tmp_path):
    frames = _frames(6)
    _write(tmp_path / "best.mp4", frames, 10, quality=0)
    _write(tmp_path / "poor.mp4", frames, 10, quality=45)
    assert (tmp_path / "best.mp4").stat().st_size > 2 * (tmp_path / "poor.mp4").stat().st_size


def test_odd_size_mp4_is_refused_with_a_fix(tmp_path):
    with pytest.raises(RenderError) as error:
        open_sink(tmp_path / "odd.mp4", 10, (65, 48))
    assert str(error.value) == (
        f"{tmp_path / 'odd.mp4'}: .mp4 video (yuv420p) needs an even width and height, got "
        "65x48; use e.g. --size 66x48"
    )
    assert _only(tmp_path) == []


def test_bad_quality_names_the_range(tmp_path):
    with pytest.raises(RenderError, match=r"quality 80 must be a whole CRF value from 0 \(best\) "
                                          r"to 51 for \.mp4$"):
        open_sink(tmp_path / "q.mp4", 10, (WIDTH, HEIGHT), quality=80)
    with pytest.raises(RenderError, match="quality and codec apply only to .mp4 and .webm"):
        open_sink(tmp_path / "q.gif", 10, (WIDTH, HEIGHT), quality=5)


def test_missing_encoder_is_a_clear_error(tmp_path):
    with pytest.raises(RenderError, match=r"has no libnothing encoder; install an ffmpeg built "
                                          r"with it"):
        open_sink(tmp_path / "x.mp4", 10, (WIDTH, HEIGHT), codec="libnothing")


def test_png_folder_is_lossless_and_numbered(tmp_path):
    frames = _frames(5)
    target = tmp_path / "frames"
    _write(str(target) + "/", frames, 12)
    assert _only(target) == [f"frame_{k:06d}.png" for k in range(5)]
    for k, frame in enumerate(frames):
        np.testing.assert_array_equal(read_png(target / f"frame_{k:06d}.png"), frame)
    assert probe_video(target).frame_count == 5
    # Re-rendering into the same folder replaces the old frames entirely.
    _write(target, frames[:2], 12)
    assert _only(target) == ["frame_000000.png", "frame_000001.png"]
    assert _only(tmp_path) == ["frames"]


def test_png_folder_with_other_files_is_not_replaced(tmp_path):
    target = tmp_path / "mine"
    target.mkdir()
    (target / "notes.txt").write_text("keep me")
    with pytest.raises(RenderError) as error:
        open_sink(target, 10, (WIDTH, HEIGHT))
    assert str(error.value) == (f"{target}: folder holds files that are not lipscript frames "
                                "(notes.txt); choose a new or empty folder")
    assert (target / "notes.txt").read_text() == "keep me"


def test_gif_delays_are_centiseconds_without_drift(tmp_path):
    path = tmp_path / "out.gif"
    sink = _write(path, _frames(10), 30)
    delays = sink.frame_delays_ms()
    assert all(d % 10 == 0 for d in delays)
    # Running total after frame i is within 5 ms (half a centisecond) of i / fps.
    totals = np.cumsum(delays)
    assert np.abs(totals - 1000 * np.arange(1, 11) / 30).max() <= 5
    info = probe_video(path)
    assert info.frame_count == 10
    assert info.duration == pytest.approx(0.33)
    assert info.size == (WIDTH, HEIGHT)


def test_gif_merges_identical_frames_but_keeps_timing(tmp_path):
    frame = _frames(1)[0]
    path = tmp_path / "hold.gif"
    _write(path, [frame] * 4 + [255 - frame], 10)
    info = probe_video(path)
    assert info.frame_count == 2
    assert info.duration == pytest.approx(0.5)


@pytest.mark.parametrize("name", ["out.mp4", "out.webm", "out.gif", "out"])
@pytest.mark.parametrize("interruption", [RuntimeError, KeyboardInterrupt])
def test_failure_leaves_no_partial_output_and_keeps_the_old_one(tmp_path, name, interruption):
    target = tmp_path / name
    if target.suffix:
        target.write_bytes(b"previous output")
    with pytest.raises(interruption):
        with open_sink(target, 10, (WIDTH, HEIGHT)) as sink:
            for frame in _frames(3):
                sink.write(frame)
            raise interruption()
    if target.suffix:
        assert target.read_bytes() == b"previous output"
        assert _only(tmp_path) == [name]
    else:
        assert _only(tmp_path) == []


def test_input_file_is_never_overwritten(tmp_path):
    script = tmp_path / "word.lips"
    script.write_text("l a")
    with pytest.raises(RenderError) as error:
        open_sink(script, 10, (WIDTH, HEIGHT), protect=[script])
    assert str(error.value) == f"{script}: error: refusing to overwrite the input {script.resolve()}"
    with pytest.raises(RenderError, match="refusing to overwrite the input"):
        open_sink(tmp_path, 10, (WIDTH, HEIGHT), protect=[script])
    assert script.read_text() == "l a"


def test_wrong_frame_is_rejected_and_nothing_is_left(tmp_path):
    path = tmp_path / "out.mp4"
    with pytest.raises(RenderError) as error:
        with open_sink(path, 10, (WIDTH, HEIGHT)) as sink:
            sink.write(np.zeros((HEIGHT, WIDTH + 2, 3), np.uint8))
    assert str(error.value) == (f"{path}: a frame must be a ({HEIGHT}, {WIDTH}, 3) uint8 array, "
                                f"got ({HEIGHT}, {WIDTH + 2}, 3) uint8")
    assert _only(tmp_path) == []


def test_empty_output_is_an_error(tmp_path):
    with pytest.raises(RenderError, match="no frames were written"):
        with open_sink(tmp_path / "empty.gif", 10, (WIDTH, HEIGHT)):
            pass
    assert _only(tmp_path) == []


def test_unknown_suffix(tmp_path):
    with pytest.raises(RenderError) as error:
        open_sink(tmp_path / "out.avi", 10, (WIDTH, HEIGHT))
    assert str(error.value).endswith("unknown output type '.avi': use .mp4, .webm, .gif, or a "
                                     "folder for numbered PNGs")


def test_sink_types_by_suffix(tmp_path):
    for name, kind in [("a.GIF", GifSink), ("seq", PngFolderSink)]:
        sink = open_sink(tmp_path / name, 10, (4, 4))
        assert isinstance(sink, kind)
        sink.abort()
    assert _only(tmp_path) == []


def test_exact_fps():
    assert exact_fps(100 / 3) == Fraction(100, 3)
    assert exact_fps(24000 / 1001) == Fraction(24000, 1001)
    assert exact_fps("25/2") == Fraction(25, 2)
    assert exact_fps(0.1) == Fraction(1, 10)
    assert exact_fps(29.97) == exact_fps("29.97") == Fraction(2997, 100)
    with pytest.raises(LipscriptError, match="invalid frame rate 0: it must be above 0"):
        exact_fps(0)
    with pytest.raises(LipscriptError, match="invalid frame rate 'fast': a number is needed"):
        exact_fps("fast")
    with pytest.raises(LipscriptError, match="at most 1000 frames per second"):
        exact_fps(2000)


@pytest.mark.parametrize("name", ["out.mp4", "out.gif", "frames"])
def test_outputs_get_the_usual_permissions(tmp_path, name):
    from lipscript.atomic import current_umask

    _write(tmp_path / name, _frames(2), 10)
    mode = (tmp_path / name).stat().st_mode & 0o777
    assert mode == (0o777 if name == "frames" else 0o666) & ~current_umask()


def test_memory_sink_keeps_frames():
    frames = _frames(3)
    with MemorySink(Fraction(25, 2), (WIDTH, HEIGHT)) as sink:
        for frame in frames:
            sink.write(frame)
    assert sink.fps == Fraction(25, 2) and sink.frame_count == 3
    np.testing.assert_array_equal(np.stack(sink.frames), frames)


def test_ffmpeg_that_cannot_start_leaves_nothing(tmp_path, monkeypatch):
    import imageio_ffmpeg

    def broken(*args, **kwargs):
        def generator():
            raise OSError("exec format error")
            yield

        return generator()

    monkeypatch.setattr(imageio_ffmpeg, "write_frames", broken)
    with pytest.raises(RenderError, match=r"out\.mp4: cannot start ffmpeg: exec format error"):
        open_sink(tmp_path / "out.mp4", 10, (WIDTH, HEIGHT))
    assert _only(tmp_path) == []


def test_a_folder_in_the_way_of_a_file_output_is_an_error(tmp_path):
    (tmp_path / "out.gif").mkdir()
    with pytest.raises(RenderError) as error:
        _write(tmp_path / "out.gif", _frames(2), 10)
    assert str(error.value) == f"{tmp_path / 'out.gif'}: error: cannot write: Is a directory"
    assert _only(tmp_path) == ["out.gif"]
