"""The built default face kept on disk, so that a warm start reads it instead of building it.

Building the default face (:func:`lipscript.face.default_face`) costs about a fifth of a
second of CPU and the imports of its construction (SciPy's interpolation and spatial
modules), every time a process starts. :func:`default_face` returns the same face from one
file in the cache folder (:func:`lipscript.viseme.cache.cache_dir`, beside the solved
visemes), ``face-<key>.pickle``, where the key is a SHA-256 of everything the face is made
from: the bytes of every source and data file of the modules a face may import (its layer
and the ones below, :data:`FACE_DEPENDENCIES`), the arguments, and the Python, NumPy and
SciPy versions. Any change to any of them gives another key, so a stale face is never
read; a missing, unreadable or foreign file means the face is built (and the file
rewritten, atomically).

The file is a pickle read by an unpickler that only resolves lipscript's own face classes,
NumPy arrays and SciPy sparse matrices: a file planted in a shared cache folder cannot name
any other callable. Arrays the built face holds read-only come back read-only.
"""

from __future__ import annotations

import hashlib
import io
import pickle
import platform
import sys
from functools import lru_cache
from pathlib import Path

import numpy as np

#: Bump when the file layout changes.
FACE_CACHE_FORMAT = 1

_PACKAGE = Path(__file__).resolve().parent


def _readonly_array(array: np.ndarray) -> np.ndarray:
    array.flags.writeable = False
    return array


class _FacePickler(pickle.Pickler):
    """Records read-only arrays as such (NumPy's own pickling drops the flag)."""

    def reducer_override(self, obj):
        if type(obj) is np.ndarray and not obj.flags.writeable:
            return _readonly_array, (np.array(obj),)
        return NotImplemented


#: (module, name) pairs that NumPy's array and dtype pickles name.
_NUMPY_GLOBALS = {
    ("numpy", "dtype"), ("numpy", "ndarray"),
    ("numpy._core.multiarray", "_reconstruct"), ("numpy._core.multiarray", "scalar"),
    ("numpy._core.numeric", "_frombuffer"),
    ("numpy.core.multiarray", "_reconstruct"), ("numpy.core.multiarray", "scalar"),
    ("numpy.core.numeric", "_frombuffer"),
}


class _FaceUnpickler(pickle.Unpickler):
    """Resolves only lipscript's face classes, NumPy arrays and SciPy sparse matrices."""

    def find_class(self, module, name):
        if (module, name) == (__name__, "_readonly_array"):
            return _readonly_array
        if (module, name) in _NUMPY_GLOBALS:
            return super().find_class(module, name)
        if module.startswith(("lipscript.face.", "scipy.sparse.")):
            found = super().find_class(module, name)
            if isinstance(found, type):
                return found
        raise pickle.UnpicklingError(f"a cached face may not name {module}.{name}")


#: The modules and packages a face may import: lipscript.face's layer and the ones below it
#: (tests/test_seams.py enforces the layers and checks this list against them).
FACE_DEPENDENCIES = ("errors", "resources", "options", "diagnostics", "atomic", "images", "reading",
                     "progress", "audio", "speech", "language", "timeline", "fe", "face",
                     "interchange")


def _dependency_files() -> list:
    files = []
    for name in FACE_DEPENDENCIES:
        module = _PACKAGE / f"{name}.py"
        if module.is_file():
            files.append(module)
        folder = _PACKAGE / name
        if folder.is_dir():
            files.extend(p for p in folder.rglob("*")
                         if p.is_file() and "__pycache__" not in p.parts)
    return sorted(files)


@lru_cache(maxsize=1)
def _source_digest() -> str:
    """SHA-256 of the files a face is built from (names and bytes): the source and data
    files of :data:`FACE_DEPENDENCIES`."""
    digest = hashlib.sha256()
    files = _dependency_files()
    for path in files:
        payload = path.read_bytes()
        digest.update(f"\0{path.relative_to(_PACKAGE).as_posix()}:{len(payload)}:".encode())
        digest.update(payload)
    return digest.hexdigest()


def face_key(resolution: str, tongue_support: str, conformation: dict) -> str:
    """The cache key of the default face built with these arguments."""
    import scipy

    digest = hashlib.sha256(f"lipscript-face-{FACE_CACHE_FORMAT}".encode())
    for part in (_source_digest(), resolution, tongue_support,
                 repr(sorted(conformation.items())), sys.version, platform.machine(),
                 np.__version__, scipy.__version__):
        digest.update(f"\0{len(part)}:{part}".encode())
    return digest.hexdigest()


def face_path(key: str) -> Path:
    from .viseme.cache import cache_dir

    return cache_dir() / f"face-{key}.pickle"


def _load(path: Path):
    try:
        data = path.read_bytes()
    except OSError:
        return None
    try:
        return _FaceUnpickler(io.BytesIO(data)).load()
    except Exception:  # anything unreadable (truncated, foreign, another layout) is rebuilt
        return None


def _store(path: Path, face) -> None:
    from .atomic import atomic_path
    from .errors import LipscriptError

    buffer = io.BytesIO()
    _FacePickler(buffer, protocol=pickle.HIGHEST_PROTOCOL).dump(face)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        with atomic_path(path) as temporary:
            Path(temporary).write_bytes(buffer.getvalue())
    except (OSError, LipscriptError):
        pass  # a read-only cache folder: the face is still used, just not kept


@lru_cache(maxsize=16)
def _cached(resolution: str, tongue_support: str, conformation: tuple):
    from .face.model import Face

    arguments = dict(conformation)
    path = face_path(face_key(resolution, tongue_support, arguments))
    face = _load(path)
    if isinstance(face, Face):
        return face
    from .face import default_face as build

    face = build(resolution, tongue_support, **arguments)
    _store(path, face)
    return face


def default_face(resolution: str = "default", tongue_support: str = "root", **conformation):
    """:func:`lipscript.face.default_face` with these arguments, read from the cache folder
    when a file of this key is there (else built and written there). One face per arguments
    and process, like the builder's own cache."""
    return _cached(resolution, tongue_support, tuple(sorted(conformation.items())))
