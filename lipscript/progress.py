"""A one-line progress bar for long renders, shown only to a person at a terminal.

Hand-written rather than a dependency: the need is one self-overwriting stderr line, and
the rule (draw only when stderr is a TTY and not ``--quiet``) is ours to keep.
"""

from __future__ import annotations

import sys
import time
from typing import Iterable, Iterator

_BAR_WIDTH = 30
_MIN_INTERVAL_S = 0.1


def progress(items: Iterable, total: int, label: str = "rendering", quiet: bool = False,
             stream=None) -> Iterator:
    """Yield ``items`` unchanged, drawing ``label [####....] k/total`` on ``stream``.

    Silent when ``quiet``, when ``stream`` (default stderr) is not a terminal, or for a
    single item. The line is erased when the iteration ends.
    """
    stream = sys.stderr if stream is None else stream
    isatty = getattr(stream, "isatty", None)
    if quiet or total <= 1 or not (isatty and isatty()):
        yield from items
        return
    last = 0.0
    done = 0
    try:
        for item in items:
            yield item
            done += 1
            now = time.monotonic()
            if now - last >= _MIN_INTERVAL_S or done == total:
                last = now
                filled = _BAR_WIDTH * min(done, total) // total
                stream.write(f"\r{label} [{'#' * filled}{'.' * (_BAR_WIDTH - filled)}] "
                             f"{done}/{total}")
                stream.flush()
    finally:
        stream.write("\r\033[K")
        stream.flush()
