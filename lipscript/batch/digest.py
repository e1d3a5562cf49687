"""Content hashes: what decides whether a batch job's output is up to date.

A job's hash covers everything its frames depend on that the client can see: the script's
bytes (its ``@`` directives included), the job's options, and the engine (every file of the
installed lipscript package, its viseme library and grammar), so a new lipscript renders
everything again. The face's mesh files, which only a worker opens, are hashed there and
recorded beside the job (:func:`file_digest`). Modification times play no part: a script
that is touched but not changed is not rendered again.
"""

from __future__ import annotations

import hashlib
import json
from functools import cache
from pathlib import Path

from .. import __version__
from ..resources import grammar_dir, visemes_dir

_CHUNK = 1 << 20


def file_digest(path) -> str:
    """SHA-256 of the file at ``path`` (hex)."""
    digest = hashlib.sha256()
    with open(path, "rb") as stream:
        for block in iter(lambda: stream.read(_CHUNK), b""):
            digest.update(block)
    return digest.hexdigest()


def _package_files():
    package = Path(__file__).resolve().parent.parent
    roots = {package: "lipscript", visemes_dir().resolve(): "visemes",
             grammar_dir().resolve(): "grammar"}
    seen = set()
    for root, label in roots.items():
        for path in sorted(root.rglob("*")):
            if "__pycache__" in path.parts or not path.is_file() or path.suffix == ".pyc":
                continue
            resolved = path.resolve()
            if resolved in seen:  # an installed wheel keeps visemes/ inside the package
                continue
            seen.add(resolved)
            yield f"{label}/{path.relative_to(root).as_posix()}", resolved


@cache
def engine_digest() -> str:
    """SHA-256 over lipscript's version and every file of the installed package, its
    viseme library and grammar (names and bytes)."""
    digest = hashlib.sha256(f"lipscript {__version__}".encode())
    for name, path in _package_files():
        digest.update(f"\0{name}\0".encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()


def job_hash(job, source: bytes, engine: str | None = None) -> str:
    """The content hash of ``job`` (a :class:`~lipscript.batch.manifest.Job`) whose script
    holds ``source``: SHA-256 of the engine digest, the options and the script's bytes."""
    digest = hashlib.sha256((engine or engine_digest()).encode())
    digest.update(json.dumps(job.options.to_json(), sort_keys=True).encode())
    digest.update(b"\0script\0")
    digest.update(source)
    return digest.hexdigest()
