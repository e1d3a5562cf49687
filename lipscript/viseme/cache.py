"""On-disk cache of solved viseme fields, and the one reader and writer of every cache entry.

Entries live under ``platformdirs.user_cache_dir("lipscript")`` (the environment variable
``LIPSCRIPT_CACHE_DIR`` overrides it), one ``.npz`` file per key, where the key is a SHA-256
of everything that affects the solve (the face's arrays, the viseme files' bytes, the phoneme
table, the engine version). Entries are written to a temporary name and renamed, so a reader
never sees half a file.

An entry is data only, never code: plain arrays (``np.savez``, read with
``allow_pickle=False``), a JSON header (what the entry is, its key, and whatever structure
its writer needs), and a keyed checksum, an HMAC-SHA256 over the header and every array's
name, dtype, shape and bytes. :func:`read_entry` verifies all three, so a corrupted,
truncated, foreign or planted file is refused; its caller recomputes the entry and
:func:`write_entry` replaces it. Each refusal, and a cache folder that cannot be written,
leaves one note for the command line (:func:`take_notes`), once per file or folder and
process.

The HMAC's key is not in the cache folder (:mod:`lipscript.viseme.secret`:
``LIPSCRIPT_CACHE_SECRET``, else a random key in the user's config folder), so whoever may
write the folder but does not hold the key cannot plant an entry that is read: a forged
one, or one written under another key, is refused as a damaged one is. Machines sharing a
folder share the secret too (docs/batch.md). When the key file can be neither read nor
created, the process signs with a random key of its own, and one note says the cache cannot
be reused across runs.
"""

from __future__ import annotations

import hashlib
import hmac
import json
import os
import zipfile
from pathlib import Path

import numpy as np

from ..atomic import atomic_path
from ..errors import LipscriptError
from .secret import SECRET_ENV, cache_secret

#: Bump when the layout of a cache entry or the meaning of its arrays changes.
#: 2: every entry carries a JSON header and a SHA-256 of its content.
#: 3: the checksum is an HMAC-SHA256 keyed by the cache secret (``__hmac__``).
CACHE_FORMAT = 3
CACHE_ENV = "LIPSCRIPT_CACHE_DIR"

#: The members of an entry that are not its writer's arrays (a writer's names never start
#: with "__").
_HEADER = "__header__"
_CHECKSUM = "__hmac__"

#: The most bytes an entry's members may declare uncompressed, by the entry's kind (the
#: header's ``entry``; :data:`MAX_ENTRY_BYTES` for any other): the default face's entries
#: hold about 6 MB, its viseme fields about 8 MB. A zip bomb (a few KB of compressed zeros
#: declaring gigabytes) is refused from its declared sizes, before a byte is decompressed.
MAX_ENTRY_BYTES = 1 << 30
ENTRY_LIMITS = {"arrays": MAX_ENTRY_BYTES, "face": MAX_ENTRY_BYTES}
#: ... and at most this many times the file's own size: entries are written uncompressed
#: (``np.savez``), so a real one declares about its file's size.
MAX_EXPANSION = 64
#: The most members an entry may have (each costs memory to list before it is read).
MAX_MEMBERS = 4096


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


# -- notes for the command line -----------------------------------------------------------

_notes: list = []
_noted: set = set()


def _note(topic, message: str) -> None:
    if topic not in _noted:
        _noted.add(topic)
        _notes.append(message)


def take_notes() -> list:
    """The cache's warnings since the last call (each a sentence without a prefix; the
    command line prints them as ``lipc: warning: ...``), at most one per file or folder
    and process."""
    taken = list(_notes)
    _notes.clear()
    return taken


# -- entries ------------------------------------------------------------------------------


def secret_key() -> bytes:
    """The key of every entry's HMAC (:func:`lipscript.viseme.secret.cache_secret`); when
    it is a key of this process only, one note says why."""
    key, problem = cache_secret()
    if problem is not None:
        _note(("secret",), f"{problem}: cache entries are signed with a key of this run "
                           f"only and cannot be reused across runs; set {SECRET_ENV} to "
                           "keep them")
    return key


def content_digest(arrays: dict, header_text: str, key: bytes | None = None) -> str:
    """HMAC-SHA256 (hex) of an entry's content (:func:`feed_content`). ``key`` is the cache
    secret (:func:`secret_key`) unless given."""
    return feed_content(hmac.new(secret_key() if key is None else key,
                                 b"lipscript-cache-entry", hashlib.sha256),
                        arrays, header_text).hexdigest()


def feed_content(digest, arrays: dict, header_text: str):
    """``digest`` (a :mod:`hashlib` or :mod:`hmac` object, fed ``b"lipscript-cache-entry"``
    first) updated with an entry's content: the header text and every array's name, dtype,
    shape and bytes, each framed by its length, in name order; returns ``digest``. (With
    plain SHA-256 it is the checksum of cache format 2, which anyone could forge.)"""
    for name, payload in [(_HEADER, header_text.encode("utf-8"))] + [
            (name, np.ascontiguousarray(arrays[name])) for name in sorted(arrays)]:
        if isinstance(payload, np.ndarray):
            digest.update(f"\0{name}:{payload.dtype.str}{payload.shape}:".encode())
            payload = payload.reshape(-1).view(np.uint8)  # the bytes, without a copy
        else:
            digest.update(f"\0{name}:text:{len(payload)}:".encode())
        digest.update(payload)
    return digest


def write_entry(path: Path, arrays: dict, header: dict) -> Path | None:
    """Write ``arrays`` (name → array of a plain dtype: numbers, booleans, text) and
    ``header`` (JSON data; give at least ``entry`` and ``key``, which :func:`read_entry`
    checks) to ``path`` atomically, with their checksum. Returns the path, or ``None`` when
    the cache folder is not writable (the result is still used, just not kept; one note
    says so)."""
    if any(name.startswith("__") for name in arrays):
        raise ValueError("cache entry array names may not start with '__'")
    arrays = {name: np.asarray(value) for name, value in arrays.items()}
    if any(array.dtype.hasobject for array in arrays.values()):
        raise ValueError("cache entries hold plain arrays, never Python objects")
    header_text = json.dumps(header, sort_keys=True)
    members = {**arrays, _HEADER: np.array(header_text),
               _CHECKSUM: np.array(content_digest(arrays, header_text))}
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        with atomic_path(path) as temporary:
            with open(temporary, "wb") as stream:
                np.savez(stream, **members)
    except (OSError, LipscriptError) as error:
        reason = getattr(error, "strerror", None) or str(error)
        if isinstance(error, LipscriptError):  # "<temporary>: cannot write: <reason>"
            reason = str(error).rpartition(": ")[2] or reason
        _note(("unwritable", str(path.parent)),
              f"cannot write the cache folder {path.parent}: solves will be repeated on "
              f"every run; set {CACHE_ENV} to a writable folder ({reason})")
        return None
    _noted.discard(("refused", str(path)))  # replaced: a new damage is worth a new note
    return path


def read_entry(path: Path, expect: dict):
    """``(arrays, header)`` of the entry at ``path``, or ``None`` when there is none or it is
    refused: unreadable (not an ``.npz`` of plain arrays: truncated, a pickle, ...), its
    checksum does not match its content, or its header differs from ``expect`` in any key
    ``expect`` gives (an entry of another kind, key or format). A refused file leaves one
    note naming it; the caller recomputes and rewrites it.

    Nothing larger than the entry's kind allows is read (:data:`ENTRY_LIMITS`,
    :data:`MAX_EXPANSION`): the members' declared sizes and each array's declared shape are
    checked first, so a planted zip bomb is refused like a damaged entry."""
    try:
        too_large = _too_large(path, ENTRY_LIMITS.get(expect.get("entry"), MAX_ENTRY_BYTES))
        if too_large:
            return refused(path, too_large)
        with np.load(path, allow_pickle=False) as data:
            members = {name: data[name] for name in data.files}
    except (FileNotFoundError, NotADirectoryError):  # none there (a file for the folder)
        return None
    except Exception as error:  # noqa: BLE001  anything unreadable is recomputed, never run
        return refused(path, _unreadable(error))
    try:
        header_text = str(members.pop(_HEADER)[()])
        checksum = str(members.pop(_CHECKSUM)[()])
    except (KeyError, IndexError, ValueError):
        return refused(path, "not a lipscript cache entry (no header or checksum)")
    if not hmac.compare_digest(content_digest(members, header_text).encode(),
                               checksum.encode("utf-8", "replace")):
        return refused(path, "its checksum does not match its content (damaged, forged, "
                             "or signed with another cache secret)")
    try:
        header = json.loads(header_text)
    except (ValueError, RecursionError):  # not JSON, or nested deeper than Python goes
        return refused(path, "its header is not JSON")
    if not isinstance(header, dict):
        return refused(path, "its header is not a JSON object")
    for name, value in expect.items():
        if header.get(name) != value:
            what = "kind" if name == "entry" else name
            return refused(path, f"it is an entry of another {what} ({header.get(name)!r})")
    return members, header


def _too_large(path: Path, limit: int) -> str | None:
    """Why the .npz at ``path`` would need more memory than an entry may take, or None.

    Reads only the zip's directory and each array's header: the members' declared
    uncompressed sizes (``ZipInfo.file_size``) in total must stay within ``limit`` bytes and
    :data:`MAX_EXPANSION` × the file's size, and each array's shape × itemsize within its
    member (NumPy allocates the declared shape before it reads a byte). Zip errors
    propagate (the caller's "damaged" refusal)."""
    with open(path, "rb") as stream:
        if stream.read(4) != b"PK\x03\x04":
            return None  # not a zip: np.load names what it is (a pickle, nothing, ...)
    size = path.stat().st_size
    limit = min(limit, MAX_EXPANSION * max(size, 1))
    with zipfile.ZipFile(path) as archive:
        members = archive.infolist()
        if len(members) > MAX_MEMBERS:
            return f"it has {len(members)} members, more than an entry has ({MAX_MEMBERS})"
        declared = sum(member.file_size for member in members)
        if declared > limit:
            return (f"its members declare {declared} bytes uncompressed, more than an "
                    f"entry of {size} bytes may hold ({limit}): a zip bomb, or damaged")
        for member in members:
            if not member.filename.endswith(".npy"):
                continue
            with archive.open(member) as stream:
                version = np.lib.format.read_magic(stream)
                if version == (1, 0):
                    shape, _, dtype = np.lib.format.read_array_header_1_0(stream)
                elif version == (2, 0):
                    shape, _, dtype = np.lib.format.read_array_header_2_0(stream)
                else:  # 3.0: non-Latin-1 field names, which an entry never has
                    return f"its member {member.filename} is an array format {version}"
            if dtype.hasobject:
                continue  # never loaded (allow_pickle=False): np.load refuses it by name
            count = 1
            for length in shape:  # Python ints: no overflow however large the header says
                count *= int(length)
            if count * dtype.itemsize > member.file_size:
                return (f"its member {member.filename} declares an array of "
                        f"{count * dtype.itemsize} bytes in {member.file_size}: damaged")
    return None


def _unreadable(error: Exception) -> str:
    """Why ``np.load`` refused a file, in words (NumPy's own message about pickled data
    suggests loading it unsafely)."""
    if isinstance(error, (zipfile.BadZipFile, EOFError)):
        return f"it is damaged, truncated or not an .npz file ({error})"
    if isinstance(error, ValueError) and "pickle" in str(error):
        return "it holds pickled objects, which are never loaded"
    return f"it is unreadable ({type(error).__name__}: {error})"


def refused(path: Path, reason: str) -> None:
    """Note that the cache file at ``path`` was refused for ``reason`` (once per file and
    process); returns ``None``, what a reader of a refused entry gives."""
    _note(("refused", str(path)), f"cache file {path} was refused: {reason}; it is "
                                  "recomputed and replaced")
    return None


# -- the solve caches' entries ------------------------------------------------------------


def entry_path(key: str) -> Path:
    return cache_dir() / f"visemes-{key}.npz"


def load(key: str):
    """The cached arrays for ``key`` as a dict, or ``None`` when missing or refused
    (:func:`read_entry`)."""
    found = read_entry(entry_path(key), {"entry": "arrays", "format": CACHE_FORMAT, "key": key})
    return None if found is None else found[0]


def store(key: str, arrays: dict) -> Path | None:
    """Write ``arrays`` for ``key`` atomically; returns the path, or ``None`` when the cache
    folder is not writable (the solve result is still used, just not kept)."""
    return write_entry(entry_path(key), arrays,
                       {"entry": "arrays", "format": CACHE_FORMAT, "key": key})
