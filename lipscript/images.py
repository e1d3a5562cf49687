"""PNG encoding, reading and atomic writing (Pillow: deterministic bytes, no timestamps).

Neutral: it loads numpy and Pillow, never the renderer, so sinks, golden frames and face
stills share it.
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
from PIL import Image

from .atomic import write_atomically
from .errors import RenderError


def encode_png(image: np.ndarray) -> bytes:
    """PNG bytes of an (H, W, 3) uint8 image."""
    buffer = io.BytesIO()
    Image.fromarray(_check_image(image), mode="RGB").save(buffer, format="PNG", compress_level=6)
    return buffer.getvalue()


def check_png_path(path) -> Path:
    """``path`` as a Path, if it names a PNG file; raises RenderError otherwise."""
    path = Path(path)
    if path.suffix.lower() != ".png":
        raise RenderError(f"{path}: pictures are written as PNG; give a name ending in .png")
    return path


def write_png(path, image: np.ndarray) -> Path:
    """Write an (H, W, 3) uint8 image to ``path`` atomically; returns the path."""
    path = check_png_path(path)
    data = encode_png(image)
    write_atomically(path, data, error=RenderError)
    return path


def read_png(path) -> np.ndarray:
    """(H, W, 3) uint8 RGB pixels of the image at ``path``."""
    path = Path(path)
    try:
        with Image.open(path) as image:
            return np.asarray(image.convert("RGB"), dtype=np.uint8).copy()
    except FileNotFoundError:
        raise RenderError(f"{path}: no such image") from None
    except (OSError, ValueError) as error:
        raise RenderError(f"{path}: not a readable image ({error})") from error


def _check_image(image) -> np.ndarray:
    image = np.asarray(image)
    if image.ndim != 3 or image.shape[2] != 3 or image.dtype != np.uint8:
        raise RenderError(f"an image must be an (H, W, 3) uint8 array, got {image.shape} "
                          f"{image.dtype}")
    return np.ascontiguousarray(image)
