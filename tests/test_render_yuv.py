"""Frames for an encoder converted to YUV 4:2:0 on the GPU (Renderer.use_pixel_format): the
BT.601 limited-range values of the RGB frame, rounded; a yuv420p sink encodes them as an
RGB sink encodes the RGB frames."""

import imageio_ffmpeg
import numpy as np
import pytest

from lipscript.errors import RenderError
from lipscript.render import Renderer
from lipscript.video import open_sink

SIZE = (160, 120)


def _i420(rgb: np.ndarray) -> np.ndarray:
    """The I420 planes of an (H, W, 3) uint8 frame, as floats (BT.601 limited range, each
    chroma value from the mean of its 2 x 2 pixels)."""
    height, width = rgb.shape[:2]
    f = rgb.astype(float) / 255
    luma = 16 + f @ np.array([65.481, 128.553, 24.966])
    mean = f.reshape(height // 2, 2, width // 2, 2, 3).mean(axis=(1, 3))
    u = 128 + mean @ np.array([-37.797, -74.203, 112.0])
    v = 128 + mean @ np.array([112.0, -93.786, -18.214])
    return np.concatenate([luma.ravel(), u.ravel(), v.ravel()]).reshape(-1, width)


@pytest.mark.parametrize("quality", [pytest.param("normal", marks=pytest.mark.slow), "draft"])
def test_the_gpu_planes_are_the_rgb_frame_converted_and_rounded(face, quality):
    with Renderer(face, size=SIZE, view="three-quarter", quality=quality) as renderer:
        rgb = renderer.render(face.rest_positions())
        renderer.use_pixel_format("yuv420p")
        assert renderer.frame_shape == (180, 160)
        planes = renderer.render(face.rest_positions())
        renderer.use_pixel_format("rgb24")
        again = renderer.render(face.rest_positions())
    assert planes.shape == (180, 160) and planes.dtype == np.uint8
    assert np.abs(planes - _i420(rgb)).max() <= 0.5 + 1e-6  # round to nearest
    assert np.array_equal(again, rgb)
    assert len(np.unique(planes[:120])) > 20  # a face, not a flat plane


def test_odd_sizes_and_unknown_formats_are_refused(face):
    with Renderer(face, size=(161, 120), quality="draft") as renderer:
        with pytest.raises(RenderError, match="yuv420p frames need an even width and height, "
                                              "got 161x120"):
            renderer.use_pixel_format("yuv420p")
        with pytest.raises(RenderError, match="pixel format 'nv12' is not one of rgb24, yuv420p"):
            renderer.use_pixel_format("nv12")


@pytest.mark.slow
def test_a_yuv420p_sink_encodes_what_an_rgb_sink_does(face, tmp_path):
    with Renderer(face, size=SIZE, quality="draft") as renderer:
        rgb = renderer.render(face.rest_positions())
        renderer.use_pixel_format("yuv420p")
        planes = renderer.render(face.rest_positions())
    decoded = {}
    for name, frame, pixel_format in (("rgb", rgb, None), ("yuv", planes, "yuv420p")):
        path = tmp_path / f"{name}.mp4"
        with open_sink(path, 30, SIZE, pixel_format=pixel_format) as sink:
            assert sink.frame_shape == frame.shape
            for _ in range(3):
                sink.write(frame)
        reader = imageio_ffmpeg.read_frames(str(path))
        next(reader)
        decoded[name] = [np.frombuffer(f, np.uint8).reshape(120, 160, 3) for f in reader]
    assert len(decoded["rgb"]) == len(decoded["yuv"]) == 3
    def psnr(image):
        return 10 * np.log10(255 ** 2 / np.mean((image.astype(float) - rgb) ** 2))

    for ours, theirs in zip(decoded["yuv"], decoded["rgb"]):
        assert psnr(ours) > psnr(theirs) - 0.3  # as close to the frame as ffmpeg's own
        assert np.abs(ours.astype(int) - theirs).mean() < 2.0  # chroma filtered alike


def test_a_yuv420p_sink_names_the_shape_it_takes(tmp_path):
    sink = open_sink(tmp_path / "a.mp4", 30, SIZE, pixel_format="yuv420p")
    with pytest.raises(RenderError, match=r"a frame must be a \(180, 160\) uint8 array "
                                          r"\(yuv420p\), got \(120, 160, 3\) uint8"):
        sink.write(np.zeros((120, 160, 3), np.uint8))
    sink.abort()
    assert list(tmp_path.iterdir()) == []
    gif = open_sink(tmp_path / "a.gif", 30, SIZE, pixel_format="yuv420p")
    assert gif.pixel_format == "rgb24" and gif.frame_shape == (120, 160, 3)
    gif.abort()
