"""The previewed script's files watched by polling: each file's modification time (ns) and
size, read every :data:`POLL_SECONDS` on a daemon thread. Polling needs no library and
sees every editor's way of saving (in place, or a new file renamed over the old one)."""

from __future__ import annotations

import os
import threading
from pathlib import Path

#: Seconds between two looks at the files: a change is seen within this, well inside the
#: page's 1 s goal (the rebuild and the page's drawing take the rest).
POLL_SECONDS = 0.1

#: Seconds a changed file's stamp must hold still before it is read: a save in place is a
#: truncation and then writes, and a rebuild begun between them would read a part of the
#: file (an empty script) and show its diagnostics.
SETTLE_SECONDS = 0.05


def stamp(paths) -> tuple:
    """Per path, (mtime_ns, size), or None for a file that is missing (being replaced)."""
    out = []
    for path in paths:
        try:
            status = os.stat(path)
        except OSError:
            out.append(None)
        else:
            out.append((status.st_mtime_ns, status.st_size))
    return tuple(out)


class Watcher:
    """Calls ``on_change()`` on its own thread whenever the stamp of ``paths()`` (a callable:
    the script and the inputs its last version read, which an edit may change) differs from
    the last one seen. :meth:`stop` ends the thread."""

    def __init__(self, paths, on_change, poll: float = POLL_SECONDS):
        self._paths = paths
        self._on_change = on_change
        self._poll = poll
        self._stop = threading.Event()
        self._seen = stamp(self._paths())
        self._thread = threading.Thread(target=self._run, name="lipc-preview-watch", daemon=True)

    def start(self) -> "Watcher":
        self._thread.start()
        return self

    def mark(self) -> None:
        """Take the files as they are now as seen (after the server wrote the script)."""
        self._seen = stamp(self._paths())

    def _run(self) -> None:
        while not self._stop.wait(self._poll):
            now = stamp(self._paths())
            if now == self._seen:
                continue
            while not self._stop.wait(SETTLE_SECONDS):  # until the save is over
                later = stamp(self._paths())
                if later == now:
                    break
                now = later
            if now != self._seen and None not in now[:1]:
                self._seen = now
                self._on_change()

    def stop(self) -> None:
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(timeout=5)


def script_inputs(script_path: Path, script=None) -> list:
    """The files a version of the script depends on: the script, and the ``@audio``,
    ``@lexicon`` and ``@face`` files its last good parse named."""
    paths = [Path(script_path)]
    if script is not None:
        from ..language import script_inputs as named

        paths += [Path(p) for p in named(script)]
    return paths


__all__ = ["POLL_SECONDS", "SETTLE_SECONDS", "Watcher", "script_inputs", "stamp"]
