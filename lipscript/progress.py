"""Progress: a one-line bar for long renders, and what the slow stages say they do.

:func:`progress` draws ``label [####....] k/total`` over a render, shown only to a person
at a terminal. Hand-written rather than a dependency: the need is one self-overwriting
stderr line, and the rule (draw only when stderr is a TTY and not ``--quiet``) is ours to keep.

Stages that take seconds (building the default face, solving its visemes and blinks on a
first run) announce themselves through :func:`stage`, wherever they run, to the hook that
:func:`reporting` installs around a call (``lipc compile`` installs a
:class:`StderrReporter` unless ``--quiet``; with no hook a stage says nothing)::

    from lipscript.progress import reporting
    with reporting(events.append):   # each event a Progress(text, done, total, finished)
        lipscript.compile_file("loop.lips", "loop.mp4")

The hook is a context variable, so it follows the calls made in its block, also those run
on worker threads through :func:`in_context`.
"""

from __future__ import annotations

import contextlib
import contextvars
import shutil
import sys
import threading
import time
from dataclasses import dataclass
from typing import Callable, Iterable, Iterator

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


@dataclass(frozen=True)
class Progress:
    """One event of a stage: its ``text`` (what it does, e.g. "solving the default face's
    blinks (first run only)"), ``done`` of ``total`` steps (``total`` None: not counted),
    and whether it has ``finished``."""

    text: str
    done: int
    total: int | None
    finished: bool = False


_HOOK: contextvars.ContextVar = contextvars.ContextVar("lipscript_progress", default=None)


@contextlib.contextmanager
def reporting(hook: Callable[[Progress], None] | None):
    """Within the block, every :func:`stage` sends its :class:`Progress` events to ``hook``
    (None: to nobody)."""
    token = _HOOK.set(hook)
    try:
        yield hook
    finally:
        _HOOK.reset(token)


def in_context(function: Callable) -> Callable:
    """``function`` bound to the caller's context (its progress hook), to run on another
    thread (a thread pool's workers start in an empty context)."""
    context = contextvars.copy_context()
    return lambda *args, **kwargs: context.run(function, *args, **kwargs)


class Stage:
    """A running stage (:func:`stage`): ``advance()`` counts a step done."""

    def __init__(self, hook, text: str, total: int | None):
        self._hook, self.text, self.total, self.done = hook, text, total, 0

    def advance(self, steps: int = 1) -> None:
        self.done += steps
        if self._hook is not None:
            self._hook(Progress(self.text, self.done, self.total))

    def _finish(self) -> None:
        if self._hook is not None:
            self._hook(Progress(self.text, self.done, self.total, finished=True))


@contextlib.contextmanager
def stage(text: str, total: int | None = None) -> Iterator[Stage]:
    """Announce a stage that may take seconds, ``text`` saying what it does, ``total`` its
    steps if counted: the hook (:func:`reporting`) hears it start (0 done), each
    :meth:`Stage.advance` and its end (also when it fails)."""
    hook = _HOOK.get()
    running = Stage(hook, text, total)
    if hook is not None:
        hook(Progress(text, 0, total))
    try:
        yield running
    finally:
        running._finish()


class StderrReporter:
    """A progress hook that tells a person what the stages do, on ``stream`` (default
    stderr): at a terminal one line redrawn in place (``text [####....] k/total``) and,
    when a stage ends, ``text: done``; elsewhere (a log, a pipe) plain lines that are never
    redrawn: ``text`` when a stage starts, ``text: k/total`` at every tenth of its steps.
    Safe to call from several threads (a line is written whole)."""

    def __init__(self, stream=None):
        self.stream = sys.stderr if stream is None else stream
        isatty = getattr(self.stream, "isatty", None)
        self.tty = bool(isatty and isatty())
        self._lock = threading.Lock()
        self._last = 0.0
        self._shown: dict = {}  # text -> the tenth last written (plain lines)
        self._active: dict = {}  # text -> its last event (the terminal's line)

    def __call__(self, event: Progress) -> None:
        with self._lock:
            if self.tty:
                self._draw(event)
            else:
                self._line(event)
            self.stream.flush()

    def _draw(self, event: Progress) -> None:
        now = time.monotonic()
        if event.finished:
            self._active.pop(event.text, None)
            self.stream.write(f"\r\033[K{event.text}: done\n")
            if not self._active:
                return
        else:
            self._active[event.text] = event
            if event.done and event.done != event.total and now - self._last < _MIN_INTERVAL_S:
                return
        self._last = now
        if len(self._active) == 1:
            (event,) = self._active.values()
            if event.total:
                filled = _BAR_WIDTH * min(event.done, event.total) // event.total
                line = (f"{event.text} [{'#' * filled}{'.' * (_BAR_WIDTH - filled)}] "
                        f"{event.done}/{event.total}")
            else:
                line = event.text
        else:  # stages running at once (on threads): their counts side by side
            line = " | ".join(f"{e.text} {e.done}/{e.total}" if e.total else e.text
                              for e in self._active.values())
        width = shutil.get_terminal_size().columns - 1
        self.stream.write(f"\r\033[K{line if len(line) <= width else line[:width - 3] + '...'}")

    def _line(self, event: Progress) -> None:
        if event.finished:
            self._shown.pop(event.text, None)
            return
        if event.done == 0:
            self._shown[event.text] = 0
            self.stream.write(f"{event.text}\n")
            return
        if not event.total:
            return
        tenth = 10 * min(event.done, event.total) // event.total
        if tenth > self._shown.get(event.text, 0):
            self._shown[event.text] = tenth
            self.stream.write(f"{event.text}: {event.done}/{event.total}\n")
