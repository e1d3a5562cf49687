"""PNG reading and atomic writing (Pillow: deterministic bytes, no timestamps)."""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path

import numpy as np
from PIL import Image

from ..errors import RenderError


@contextlib.contextmanager
def atomic_path(target, suffix: str = ""):
    """Yield a temporary path beside ``target``; rename it onto ``target`` on success.

    On any exception (KeyboardInterrupt included) the temporary file is removed and
    ``target`` is left as it was. ``suffix`` ends the temporary name (tools like ffmpeg
    choose formats by it).
    """
    target = Path(target)
    directory = target.parent if str(target.parent) else Path(".")
    if not directory.is_dir():
        raise RenderError(f"{target}: folder {directory} does not exist")
    try:
        handle, temporary = tempfile.mkstemp(prefix=f".{target.name}.",
                                             suffix=f".partial{suffix}", dir=directory)
    except OSError as error:
        raise RenderError(f"{target}: cannot write in {directory}: "
                          f"{error.strerror or error}") from error
    os.close(handle)
    temporary = Path(temporary)
    try:
        yield temporary
        # mkstemp makes the file private; the output gets the usual permissions instead.
        os.chmod(temporary, 0o666 & ~current_umask())
        try:
            os.replace(temporary, target)
        except OSError as error:
            raise RenderError(f"{target}: cannot write: {error.strerror or error}") from error
    except BaseException:
        temporary.unlink(missing_ok=True)
        raise


def current_umask() -> int:
    """The process's file-creation mask."""
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def encode_png(image: np.ndarray) -> bytes:
    """PNG bytes of an (H, W, 3) uint8 image."""
    import io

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
    try:
        with atomic_path(path) as temporary:
            temporary.write_bytes(data)
    except OSError as error:
        raise RenderError(f"{path}: cannot write PNG: {error.strerror or error}") from error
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
