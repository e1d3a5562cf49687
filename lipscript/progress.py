"""Progress: what the slow stages and a render say they do, through one bar.

Stages that take seconds (building the default face, solving its visemes and blinks on a
first run) announce themselves through :func:`stage`, wherever they run, to the hook that
:func:`reporting` installs around a call (every ``lipc`` command that may take seconds
installs a :class:`StderrReporter` unless ``--quiet``; with no hook a stage says nothing).
A render counts its frames through :func:`progress`, a stage of its own. The reporter
draws each stage as a :func:`bar`, which ``lipc batch`` uses for its jobs too: at a terminal
a tqdm bar redrawn in place; in a log or a pipe plain lines that are never redrawn
(:class:`PlainBar`), so a long run is never silent for long::

    from lipscript.progress import reporting
    with reporting(events.append):   # each event a Progress(text, done, total, finished)
        lipscript.compile_file("loop.lips", "loop.mp4")

The hook is a context variable, so it follows the calls made in its block, also those run
on worker threads through :func:`in_context`.
"""

from __future__ import annotations

import contextlib
import contextvars
import os
import shutil
import sys
import threading
import time
from dataclasses import dataclass
from typing import Callable, Iterable, Iterator

_BAR_WIDTH = 30
_MIN_INTERVAL_S = 0.1
#: The longest a stage's plain lines (stderr not a terminal) stay silent, s: a long render
#: or solve still shows a log that it is alive between its tenths.
PLAIN_INTERVAL_S = 2.0


def progress(items: Iterable, total: int, label: str = "rendering", quiet: bool = False,
             stream=None) -> Iterator:
    """Yield ``items`` unchanged, counting them done of ``total`` as a stage ``label``:
    to the hook :func:`reporting` installed (a command's :class:`StderrReporter`: at a
    terminal ``label [####....] k/total`` redrawn in place and erased at the end, in a log
    ``label`` then ``label: k/total`` at every tenth), else as a :func:`bar` on ``stream``
    (default stderr) only when that is a terminal (a library's caller gets no lines in its
    logs unless it asks). Silent when ``quiet`` or for a single item."""
    if quiet or total <= 1:
        yield from items
        return
    hook = _HOOK.get()
    if hook is None:
        stream = sys.stderr if stream is None else stream
        isatty = getattr(stream, "isatty", None)
        if not (isatty and isatty()):
            yield from items
            return
        hook = StderrReporter(stream)
    with _stage(hook, label, total, transient=True) as running:
        for item in items:
            yield item
            running.advance()


@dataclass(frozen=True)
class Progress:
    """One event of a stage: its ``text`` (what it does, e.g. "solving the default face's
    blinks (first run only)"), ``done`` of ``total`` steps (``total`` None: not counted),
    and whether it has ``finished``; a ``transient`` stage (a render's frames) leaves no
    line at a terminal when it ends."""

    text: str
    done: int
    total: int | None
    finished: bool = False
    transient: bool = False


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

    def __init__(self, hook, text: str, total: int | None, transient: bool = False):
        self._hook, self.text, self.total, self.done = hook, text, total, 0
        self._transient = transient

    def advance(self, steps: int = 1) -> None:
        self.done += steps
        if self._hook is not None:
            self._hook(Progress(self.text, self.done, self.total, transient=self._transient))

    def _finish(self) -> None:
        if self._hook is not None:
            self._hook(Progress(self.text, self.done, self.total, finished=True,
                                transient=self._transient))


@contextlib.contextmanager
def stage(text: str, total: int | None = None) -> Iterator[Stage]:
    """Announce a stage that may take seconds, ``text`` saying what it does, ``total`` its
    steps if counted: the hook (:func:`reporting`) hears it start (0 done), each
    :meth:`Stage.advance` and its end (also when it fails)."""
    with _stage(_HOOK.get(), text, total) as running:
        yield running


@contextlib.contextmanager
def _stage(hook, text: str, total: int | None, transient: bool = False) -> Iterator[Stage]:
    """:func:`stage` told to ``hook`` (None: to nobody)."""
    running = Stage(hook, text, total, transient)
    if hook is not None:
        hook(Progress(text, 0, total, transient=transient))
    try:
        yield running
    finally:
        running._finish()


class PlainBar:
    """:func:`bar` where ``stream`` is not a terminal (a log, a pipe): plain lines that are
    never redrawn, ``label`` at the start, ``label: k/total`` at every tenth of ``total``
    and at least every :data:`PLAIN_INTERVAL_S` seconds of work (``total`` None or 0: the
    start only). The methods :func:`bar`'s callers use of a tqdm bar."""

    def __init__(self, total: int | None, label: str, stream, clock=time.monotonic):
        self.total, self.label, self.stream, self._clock = total, label, stream, clock
        self.n = 0
        self._tenth = 0
        self._postfix = ""
        self._said = clock()
        self._print(label)

    def update(self, steps: int = 1) -> None:
        self.n += steps
        if not self.total:
            return
        tenth = 10 * min(self.n, self.total) // self.total
        now = self._clock()
        if tenth > self._tenth or now - self._said >= PLAIN_INTERVAL_S:
            self._tenth = tenth
            self._print(f"{self.label}: {self.n}/{self.total}{self._postfix}")

    def set_postfix_str(self, text: str = "", refresh: bool = True) -> None:
        self._postfix = f", {text}" if text else ""

    def write(self, text: str, file=None) -> None:
        self._print(text)

    def close(self) -> None:
        pass

    def _print(self, line: str) -> None:
        self._said = self._clock()
        self.stream.write(line + "\n")
        self.stream.flush()


def bar(total: int | None, label: str, stream=None, unit: str = "it", leave: bool = False):
    """A progress bar over ``total`` steps on ``stream`` (default stderr): at a terminal a
    tqdm bar redrawn in place, ``label [####....] k/total``, erased when it is closed unless
    ``leave``; elsewhere a :class:`PlainBar`. Either has ``update(steps)``,
    ``set_postfix_str(text)``, ``write(text, file=stream)`` (a line above the bar; give
    ``file``, tqdm's default is stdout) and ``close()``. The one bar of the render, the
    stages and ``lipc batch``."""
    stream = sys.stderr if stream is None else stream
    isatty = getattr(stream, "isatty", None)
    if not (isatty and isatty()):
        return PlainBar(total, label, stream)
    from tqdm import tqdm

    counted = "{desc} [{bar:%d}] {n_fmt}/{total_fmt}{postfix}" % _BAR_WIDTH
    width = _unknown_width(stream)
    return tqdm(total=total, desc=label, file=stream, unit=unit, leave=leave, ascii=".#",
                mininterval=_MIN_INTERVAL_S, disable=False,
                bar_format=counted if total else "{desc}{postfix}",
                **({"dynamic_ncols": True} if width is None else
                   {"ncols": width.columns, "nrows": width.lines}))


def _unknown_width(stream):
    """The size to draw in on a terminal that reports none (0 columns: a pseudo-terminal
    nobody sized, as some CI runners and editors give; tqdm would draw nothing there), from
    $COLUMNS and $LINES or 80 x 24; None when the terminal tells its size (tqdm follows it
    as it changes)."""
    try:
        if os.get_terminal_size(stream.fileno()).columns > 0:
            return None
    except (AttributeError, OSError, ValueError):  # no file descriptor (io.StringIO)
        return None
    return shutil.get_terminal_size()


class StderrReporter:
    """A progress hook that tells a person what the stages do, on ``stream`` (default
    stderr), a :func:`bar` per stage: at a terminal a line redrawn in place
    (``text [####....] k/total``; stages running at once, on threads, one line each) and,
    when a stage ends, ``text: done`` (a transient one's line is erased);
    elsewhere (a log, a pipe) plain lines that are never redrawn: ``text`` when a stage
    starts, ``text: k/total`` at every tenth of its steps and at least every
    :data:`PLAIN_INTERVAL_S` seconds. Safe to call from several threads (a line is written
    whole)."""

    def __init__(self, stream=None):
        self.stream = sys.stderr if stream is None else stream
        isatty = getattr(self.stream, "isatty", None)
        self.tty = bool(isatty and isatty())
        self._lock = threading.Lock()
        self._bars: dict = {}  # text -> its bar

    def __call__(self, event: Progress) -> None:
        with self._lock:
            running = self._bars.get(event.text)
            if event.finished:
                if running is not None:
                    self._update(running, event)
                    running.close()
                    del self._bars[event.text]
                    if self.tty and not event.transient:
                        _write_above(f"{event.text}: done", self.stream)
                return
            if running is None:
                running = self._bars[event.text] = bar(event.total, event.text, self.stream)
            self._update(running, event)

    @staticmethod
    def _update(running, event: Progress) -> None:
        if event.done > running.n:
            running.update(event.done - running.n)


def _write_above(text: str, stream) -> None:
    """A line above the terminal's bars (tqdm clears and redraws them)."""
    from tqdm import tqdm

    tqdm.write(text, file=stream)
