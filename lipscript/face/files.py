"""Writing face files atomically (:mod:`lipscript.atomic`; failures are FaceErrors)."""

from __future__ import annotations

from ..atomic import write_atomically as _write_atomically
from ..errors import FaceError


def write_atomically(path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file in the same folder and a rename."""
    _write_atomically(path, data, error=FaceError)
