"""The cache's secret: the key of every cache entry's HMAC-SHA256 (issue 28).

Whoever may write the cache folder could plant an entry with a plain checksum of their own;
an entry signed with a key kept *outside* the folder cannot be forged without that key.
The key is, in order:

1. ``LIPSCRIPT_CACHE_SECRET``, when set and not empty: hex digits are read as the bytes
   they spell, any other text as its UTF-8 bytes. Set the same value on every machine that
   shares one cache folder (a cluster's workers); give the variable to no one who should
   not write entries.
2. The key file ``cache-secret`` in ``platformdirs.user_config_dir("lipscript")``: 32
   random bytes as 64 hex digits (so its text is also a value for the variable), created
   on first use with mode 0600. It is written to a private temporary name and hard-linked
   into place, which fails if the file exists: of two processes creating it at once, one
   key wins and both use it.
3. When the key file can be neither read nor created: a random key of this process's own,
   with a reason for one warning (entries written in this run are unreadable to the next).

The module itself imports nothing but the standard library (platformdirs when it looks
for the key file).
"""

from __future__ import annotations

import os
import secrets
import tempfile
from pathlib import Path

SECRET_ENV = "LIPSCRIPT_CACHE_SECRET"
KEY_FILE = "cache-secret"
KEY_BYTES = 32

#: Key files already read, by path (a process reads each once).
_loaded: dict = {}
_process_key: bytes | None = None


def key_path() -> Path:
    """The key file's path (not created here)."""
    import platformdirs

    return Path(platformdirs.user_config_dir("lipscript")) / KEY_FILE


def parse_secret(text: str) -> bytes:
    """The key a ``LIPSCRIPT_CACHE_SECRET`` value (or a key file's text) gives: the bytes
    spelled by hex digits, else the UTF-8 bytes of the text."""
    text = text.strip()
    try:
        return bytes.fromhex(text)
    except ValueError:
        return text.encode("utf-8")


def cache_secret() -> tuple:
    """``(key, problem)``: the cache's key (bytes) and ``None``, or a key of this process
    only and why the key file could not be used (a sentence for a warning)."""
    value = os.environ.get(SECRET_ENV)
    if value and value.strip():
        return parse_secret(value), None
    try:
        path = key_path()
    except Exception as error:  # noqa: BLE001  no config folder on this system
        return _this_process_key(), f"no configuration folder for the key file ({error})"
    if path not in _loaded:
        try:
            _loaded[path] = _read_or_create(path)
        except (OSError, ValueError) as error:
            reason = getattr(error, "strerror", None) or str(error)
            return _this_process_key(), f"cannot read or create the key file {path} ({reason})"
    return _loaded[path], None


def _this_process_key() -> bytes:
    global _process_key
    if _process_key is None:
        _process_key = secrets.token_bytes(KEY_BYTES)
    return _process_key


def _read_or_create(path: Path) -> bytes:
    """The key in ``path``, creating the file with a new random key if there is none."""
    try:
        return _read(path)
    except FileNotFoundError:
        pass
    path.parent.mkdir(mode=0o700, parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".partial",
                                         dir=path.parent)  # mode 0600
    try:
        with os.fdopen(handle, "w", encoding="ascii") as stream:
            stream.write(secrets.token_hex(KEY_BYTES) + "\n")
            stream.flush()
            os.fsync(stream.fileno())
        try:
            # A link, unlike a rename, never replaces: the first process's key stays.
            os.link(temporary, path)
        except FileExistsError:
            pass
    finally:
        os.unlink(temporary)
    return _read(path)


def _read(path: Path) -> bytes:
    text = path.read_text(encoding="ascii", errors="replace").strip()
    try:
        key = bytes.fromhex(text)
    except ValueError:
        key = b""
    if len(key) != KEY_BYTES:
        raise ValueError(f"it does not hold {2 * KEY_BYTES} hex digits; delete it for a "
                         "new key")
    return key
