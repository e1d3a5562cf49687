"""Bounded reading of the files a user hands us (scripts, timings, manifests, lexicons, sidecars).

A text input is read whole, so it must be a regular file of a bounded size: ``/dev/zero``,
a FIFO or a 20 GB log named by mistake would otherwise grow the process without end or hang
it. :func:`read_bounded` checks what the path is before it reads, reads at most one byte more
than the limit (a file that grows while read is still caught), and says in words what was
wrong. Each reader turns that reason into its own positioned diagnostic naming the file.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

#: The largest text input read, bytes (64 MiB: a ten-hour script is about 5 MB).
MAX_TEXT_BYTES = 64 * 1024 * 1024


class UnreadableInput(Exception):
    """A path that is not a readable regular file within the limit; ``str()`` is the reason
    in words, without the file's name (the caller's diagnostic names it)."""


def _megabytes(size: int) -> str:
    if size < 1024 * 1024:
        return f"{size:,} bytes"
    return f"{size / (1024 * 1024):,.0f} MiB"


def read_bounded(path, limit: int = MAX_TEXT_BYTES) -> bytes:
    """The bytes of the regular file ``path``, at most ``limit`` of them.

    Raises :class:`UnreadableInput` for a missing or unreadable path, a folder, a device, a
    FIFO or socket (refused before opening, so a FIFO never blocks), or a file larger than
    ``limit`` (refused before reading when its size shows it, and after ``limit + 1`` bytes
    otherwise).
    """
    path = Path(path)
    try:
        info = os.stat(path)
    except OSError as error:
        raise UnreadableInput(f"cannot read the file: {error.strerror or error}") from None
    except ValueError:  # a NUL in the name: no file can have it
        raise UnreadableInput("cannot read the file: its name holds a NUL character") \
            from None
    if stat.S_ISDIR(info.st_mode):
        raise UnreadableInput("is a directory, not a file")
    if not stat.S_ISREG(info.st_mode):
        kind = ("a FIFO" if stat.S_ISFIFO(info.st_mode) else
                "a device" if stat.S_ISCHR(info.st_mode) or stat.S_ISBLK(info.st_mode) else
                "a socket" if stat.S_ISSOCK(info.st_mode) else "not a regular file")
        raise UnreadableInput(f"is {kind}, not a regular file (only files are read)")
    if info.st_size > limit:
        raise UnreadableInput(f"is too large ({_megabytes(info.st_size)}; the limit is "
                              f"{_megabytes(limit)})")
    try:
        # O_NONBLOCK: should the path have been swapped for a FIFO since the stat, the open
        # does not wait for a writer.
        descriptor = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except OSError as error:
        raise UnreadableInput(f"cannot read the file: {error.strerror or error}") from None
    with os.fdopen(descriptor, "rb") as stream:
        if not stat.S_ISREG(os.fstat(stream.fileno()).st_mode):
            raise UnreadableInput("is not a regular file (only files are read)")
        try:
            data = stream.read(limit + 1)
        except OSError as error:
            raise UnreadableInput(f"cannot read the file: {error.strerror or error}") from None
    if len(data) > limit:
        raise UnreadableInput(f"is too large (over {_megabytes(limit)}, the limit)")
    return data
