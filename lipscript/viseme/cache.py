"""On-disk cache of solved viseme fields.

Entries live under ``platformdirs.user_cache_dir("lipscript")`` (the environment variable
``LIPSCRIPT_CACHE_DIR`` overrides it), one ``.npz`` file per key, where the key is a SHA-256
of everything that affects the solve (the face's arrays, the viseme files' bytes, the phoneme
table, the engine version). Entries are written to a temporary name and renamed, so a reader
never sees half a file; an entry that cannot be read is recomputed and rewritten.
"""

from __future__ import annotations

import hashlib
import os
import zipfile
from pathlib import Path

import numpy as np

from ..atomic import atomic_path
from ..errors import LipscriptError

#: Bump when the layout of a cache entry or the meaning of its arrays changes.
CACHE_FORMAT = 1
CACHE_ENV = "LIPSCRIPT_CACHE_DIR"


def cache_dir() -> Path:
    """The cache folder (not created here)."""
    override = os.environ.get(CACHE_ENV)
    if override:
        return Path(override)
    import platformdirs

    return Path(platformdirs.user_cache_dir("lipscript"))


class KeyHasher:
    """Accumulates a cache key from arrays, bytes and text, each framed by its kind and
    length so that different inputs can never produce the same byte stream."""

    def __init__(self):
        self._hash = hashlib.sha256(f"lipscript-visemes-{CACHE_FORMAT}".encode())

    def _frame(self, kind: str, payload: bytes):
        self._hash.update(f"\0{kind}:{len(payload)}:".encode())
        self._hash.update(payload)

    def text(self, value: str):
        self._frame("text", value.encode("utf-8"))

    def bytes(self, value: bytes):
        self._frame("bytes", value)

    def array(self, value):
        value = np.ascontiguousarray(value)
        self._frame("array", f"{value.dtype.str}{value.shape}".encode())
        self._frame("data", value.tobytes())

    def hexdigest(self) -> str:
        return self._hash.hexdigest()


def entry_path(key: str) -> Path:
    return cache_dir() / f"visemes-{key}.npz"


def load(key: str):
    """The cached arrays for ``key`` as a dict, or ``None`` when missing or unreadable."""
    path = entry_path(key)
    try:
        with np.load(path, allow_pickle=False) as data:
            return {name: data[name] for name in data.files}
    except (OSError, ValueError, EOFError, KeyError, zipfile.BadZipFile):
        return None


def store(key: str, arrays: dict) -> Path | None:
    """Write ``arrays`` for ``key`` atomically; returns the path, or ``None`` when the cache
    folder is not writable (the solve result is still used, just not kept)."""
    path = entry_path(key)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        with atomic_path(path) as temporary:
            with open(temporary, "wb") as stream:
                np.savez(stream, **arrays)
    except (OSError, LipscriptError):
        return None
    return path
