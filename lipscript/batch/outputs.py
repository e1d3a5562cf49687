"""Writing a job's output into OUTDIR (on the client), atomically, never over an input.

A file output is written under a temporary name and renamed; a PNG folder is built beside
its target and swapped in, and it replaces an existing folder only when that folder holds
nothing but numbered frames (as ``lipc compile`` does). The batch's own files (names
starting with ``.``, ``batch.json``) are never outputs (the manifest reader refuses them).
"""

from __future__ import annotations

import re
from pathlib import Path

from ..atomic import atomic_folder, refuse_input, write_atomically, write_error

_FRAME_NAME = re.compile(r"frame_\d{6}\.png")


def write_output(outdir: Path, name: str, files, protect=()) -> int:
    """Write ``files`` ((name, bytes) pairs: one named ``""`` for a file output, else the
    frames of a PNG folder) as ``outdir / name``; returns the bytes written. ``protect``:
    paths that must not be overwritten (the job's inputs)."""
    target = outdir / name
    refuse_input(target, protect)   # the one input-protection rule (hard links too)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise write_error(target, error) from None
    if len(files) == 1 and files[0][0] == "":
        if target.is_dir():
            raise write_error(target, "a folder is in the way")
        write_atomically(target, files[0][1])
        return len(files[0][1])
    _check_replaceable(target)
    with atomic_folder(target) as folder:
        for frame, data in files:
            try:
                (folder / frame).write_bytes(data)
            except OSError as error:
                raise write_error(target, error) from None
    return sum(len(data) for _, data in files)


def _check_replaceable(target: Path) -> None:
    if target.exists() and not target.is_dir():
        raise write_error(target, "a file is in the way of the PNG folder")
    if target.is_dir():
        strangers = sorted(p.name for p in target.iterdir() if not _FRAME_NAME.fullmatch(p.name))
        if strangers:
            raise write_error(target, f"the folder holds files that are not lipscript frames "
                                      f"({', '.join(strangers[:3])}); it is not replaced")
