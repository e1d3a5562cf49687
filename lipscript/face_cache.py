"""The built default face kept on disk, so that a warm start reads it instead of building it.

Building the default face (:func:`lipscript.face.default_face`) costs about a fifth of a
second of CPU and the imports of its construction (SciPy's interpolation and spatial
modules), every time a process starts. :func:`default_face` returns the same face from one
file in the cache folder (:func:`lipscript.viseme.cache.cache_dir`, beside the solved
visemes), ``face-<key>.npz``, where the key is a SHA-256 of everything the face is made
from: the bytes of every source and data file of the modules a face may import (its layer
and the ones below, :data:`FACE_DEPENDENCIES`), the arguments, and the Python, NumPy and
SciPy versions. Any change to any of them gives another key, so a stale face is never
read.

The file is data, never code: a cache entry (:func:`lipscript.viseme.cache.write_entry`)
of the face's arrays (a sparse matrix as its CSR/CSC/COO arrays) and a JSON header giving
the structure (which of lipscript's face dataclasses holds which field, the dicts of
landmarks, chains and regions, the scalars), with a keyed checksum (HMAC-SHA256, its key
outside the cache folder) over all of it. Reading it rebuilds the face explicitly from
those fields, through a fixed table of classes (:data:`_CLASSES`); nothing in the file can
name anything else. A missing file means the face is built and written (atomically); an
unreadable, damaged, truncated, foreign or planted one is refused with one note
(:func:`lipscript.viseme.cache.take_notes`), and the face is built and the file replaced. Arrays the built face holds read-only come back
read-only.
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
import platform
import sys
from functools import lru_cache
from pathlib import Path

import numpy as np

#: Bump when the file layout changes (2: arrays and JSON in place of a pickle; 3: the
#: cache entry's checksum is keyed, an HMAC).
FACE_CACHE_FORMAT = 3

_PACKAGE = Path(__file__).resolve().parent


#: The modules and packages a face may import: lipscript.face's layer and the ones below it
#: (tests/test_seams.py enforces the layers and checks this list against them).
FACE_DEPENDENCIES = ("errors", "resources", "options", "settings", "diagnostics", "atomic",
                     "images", "reading", "progress", "audio", "speech", "language", "timeline",
                     "fe", "face", "interchange")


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

    return cache_dir() / f"face-{key}.npz"


def _classes() -> dict:
    """The only classes a cached face is rebuilt from, by the name the header gives."""
    import scipy.sparse as sp

    from .face.jaw import Jaw
    from .face.model import Body, Face, RenderPart

    return {"Face": Face, "Body": Body, "RenderPart": RenderPart, "Jaw": Jaw,
            "csr_matrix": sp.csr_matrix, "csc_matrix": sp.csc_matrix,
            "coo_matrix": sp.coo_matrix, "csr_array": sp.csr_array,
            "csc_array": sp.csc_array, "coo_array": sp.coo_array}


class _Unsupported(Exception):
    """A value of the face the layout cannot hold, or a header node it does not know."""


class _Encoder:
    """Turns a face into JSON data naming arrays (``{"array": 12}``), and the arrays.

    JSON nodes: ``None``, booleans, ints, floats and strings as themselves; every other
    value is an object with one tag: ``array`` (an index into the array table), ``scalar``
    (a NumPy scalar, as a 0-d array), ``tuple`` / ``list`` (items), ``dict`` (``[key,
    value]`` pairs, keeping the keys' types and order), ``sparse`` (class, shape and its
    arrays), ``object`` (one of :func:`_classes`' dataclasses and its fields).

    The arrays are packed: one flat member per dtype, all arrays of that dtype one after
    the other, and a table of ``[member, offset, shape, read-only]`` (a hundred small
    ``.npy`` members cost ten times more to read than the few bytes they hold).
    """

    def __init__(self, classes: dict):
        self.names = {cls: name for name, cls in classes.items()}
        self.arrays: list = []

    def _member(self, array: np.ndarray) -> int:
        self.arrays.append(array)
        return len(self.arrays) - 1

    def packed(self) -> tuple:
        """``(members, table)``: name → flat array per dtype, and the array table."""
        groups: dict = {}  # dtype → (member name, flat arrays, their total size)
        table = []
        for array in self.arrays:
            flat = np.ascontiguousarray(array).reshape(-1)
            name, parts, size = groups.get(flat.dtype.str, (f"p{len(groups)}", [], 0))
            table.append([name, size, list(array.shape), not array.flags.writeable])
            groups[flat.dtype.str] = name, parts + [flat], size + flat.size
        members = {name: np.concatenate(parts) for name, parts, _ in groups.values()}
        return members, table

    def encode(self, value):
        kind = type(value)
        if value is None or kind in (bool, int, float, str):
            return value
        if kind is np.ndarray:
            return {"array": self._member(value)}
        if isinstance(value, np.generic) and value.dtype.kind in "biuf":
            return {"scalar": self._member(np.asarray(value))}
        if kind in (tuple, list):
            return {kind.__name__: [self.encode(item) for item in value]}
        if kind is dict:
            return {"dict": [[self.encode(k), self.encode(v)] for k, v in value.items()]}
        name = self.names.get(kind)
        if name is not None and hasattr(value, "format") and hasattr(value, "nnz"):
            parts = ((value.data, (value.row, value.col)) if value.format == "coo"
                     else (value.data, value.indices, value.indptr))
            return {"sparse": name, "shape": list(value.shape),
                    "parts": self.encode(parts)}
        if name is not None and dataclasses.is_dataclass(value):
            return {"object": name, "fields": {
                field.name: self.encode(getattr(value, field.name))
                for field in dataclasses.fields(value)}}
        raise _Unsupported(f"a face value of type {kind.__name__}")


class _Decoder:
    """Rebuilds the value :class:`_Encoder` described, strictly: a node or a field that
    is not exactly what an encoder writes raises :class:`_Unsupported`."""

    def __init__(self, classes: dict, members: dict, table):
        self.classes = classes
        if type(table) is not list:
            raise _Unsupported("no array table")
        self.arrays = [self._unpack(members, row) for row in table]

    @staticmethod
    def _unpack(members: dict, row) -> np.ndarray:
        """One array of the table: a view of its member (read-only where it was)."""
        if (type(row) is not list or len(row) != 4 or row[0] not in members
                or type(row[1]) is not int or type(row[2]) is not list
                or any(type(n) is not int or n < 0 for n in row[2]) or type(row[3]) is not bool):
            raise _Unsupported(f"an array table row {row!r}")
        flat, offset = members[row[0]], row[1]
        size = math.prod(row[2])  # exact: a planted shape cannot overflow it
        if flat.ndim != 1 or not 0 <= offset <= offset + size <= flat.size:
            raise _Unsupported(f"an array table row {row!r} outside its member")
        array = flat[offset:offset + size].reshape(row[2])
        if row[3]:
            array.flags.writeable = False
        return array

    def _array(self, index) -> np.ndarray:
        if type(index) is not int or not 0 <= index < len(self.arrays):
            raise _Unsupported(f"no array {index!r}")
        return self.arrays[index]

    def decode(self, node):
        if node is None or type(node) in (bool, int, float, str):
            return node
        if type(node) is not dict or len(node) not in (1, 2, 3):
            raise _Unsupported("a node that is neither a value nor a tagged object")
        if node.keys() == {"array"}:
            return self._array(node["array"])
        if node.keys() == {"scalar"}:
            scalar = self._array(node["scalar"])
            if scalar.shape != () or scalar.dtype.kind not in "biuf":
                raise _Unsupported("a scalar that is not one number")
            return scalar[()]
        if node.keys() == {"tuple"} or node.keys() == {"list"}:
            (tag, items), = node.items()
            if type(items) is not list:
                raise _Unsupported(f"a {tag} without items")
            decoded = [self.decode(item) for item in items]
            return tuple(decoded) if tag == "tuple" else decoded
        if node.keys() == {"dict"}:
            pairs = node["dict"]
            if type(pairs) is not list or any(type(p) is not list or len(p) != 2 for p in pairs):
                raise _Unsupported("a dict that is not a list of pairs")
            return {self._key(k): self.decode(v) for k, v in pairs}
        if node.keys() == {"sparse", "shape", "parts"}:
            return self._sparse(node)
        if node.keys() == {"object", "fields"}:
            return self._object(node)
        raise _Unsupported(f"a node tagged {sorted(node)}")

    def _key(self, node):
        key = self.decode(node)
        if isinstance(key, (list, dict, np.ndarray)):
            raise _Unsupported("a dict key that cannot be one")
        return key

    def _class(self, name, kind):
        cls = self.classes.get(name) if isinstance(name, str) else None
        if cls is None or dataclasses.is_dataclass(cls) != (kind == "object"):
            raise _Unsupported(f"a {kind} of class {name!r}")
        return cls

    def _sparse(self, node):
        cls = self._class(node["sparse"], "sparse")
        shape, parts = node["shape"], self.decode(node["parts"])
        if type(shape) is not list or len(shape) != 2 or any(type(n) is not int for n in shape):
            raise _Unsupported("a sparse matrix without a shape")
        try:
            matrix = cls(parts, shape=tuple(shape))
            if matrix.format in ("csr", "csc"):  # indices in range, indptr sorted: SciPy's
                matrix.check_format(full_check=True)  # compiled code trusts them
            return matrix
        except (TypeError, ValueError, IndexError) as error:
            raise _Unsupported(f"a sparse matrix of inconsistent arrays: {error}") from None

    def _object(self, node):
        cls = self._class(node["object"], "object")
        fields = node["fields"]
        names = {field.name for field in dataclasses.fields(cls) if field.init}
        if type(fields) is not dict or fields.keys() != names:
            raise _Unsupported(f"a {cls.__name__} with other fields than its own")
        return cls(**{name: self.decode(item) for name, item in fields.items()})


def _header(key: str) -> dict:
    return {"entry": "face", "format": FACE_CACHE_FORMAT, "key": key}


def _load(path: Path, key: str):
    """The face of the entry at ``path``, or ``None`` (missing, or refused with a note)."""
    from .face.model import Face
    from .viseme.cache import read_entry, refused

    found = read_entry(path, _header(key))
    if found is None:
        return None
    arrays, header = found
    try:
        face = _Decoder(_classes(), arrays, header.get("arrays")).decode(header.get("face"))
    except (_Unsupported, TypeError, ValueError, RecursionError) as error:
        return refused(path, f"its structure is not a face ({error})")
    if not isinstance(face, Face):
        return refused(path, "its structure is not a face")
    return face


def _store(path: Path, key: str, face) -> None:
    from .viseme.cache import write_entry

    encoder = _Encoder(_classes())
    try:
        structure = encoder.encode(face)
    except _Unsupported:
        return  # a face this layout cannot hold is used, just not kept (tests keep it whole)
    members, table = encoder.packed()
    write_entry(path, members, {**_header(key), "face": structure, "arrays": table})


@lru_cache(maxsize=16)
def _cached(resolution: str, tongue_support: str, conformation: tuple):
    arguments = dict(conformation)
    key = face_key(resolution, tongue_support, arguments)
    path = face_path(key)
    face = _load(path, key)
    if face is not None:
        return face
    from .face import default_face as build

    face = build(resolution, tongue_support, **arguments)
    _store(path, key, face)
    return face


def default_face(resolution: str = "default", tongue_support: str = "root", **conformation):
    """:func:`lipscript.face.default_face` with these arguments, read from the cache folder
    when a file of this key is there (else built and written there). One face per arguments
    and process, like the builder's own cache."""
    return _cached(resolution, tongue_support, tuple(sorted(conformation.items())))
