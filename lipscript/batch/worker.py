"""What runs on a Dask worker: one job -> its output's bytes, and the worker's caches.

A job is a pure function of its :class:`Task` (the script's bytes, the options): it
compiles into a private scratch folder (the Dask worker's local directory, which Dask
clears of a dead worker's leftovers) and returns the output's bytes, which the client
writes into OUTDIR atomically. So nothing half-written ever reaches OUTDIR, whichever
process dies, and the workers need no access to OUTDIR.

The face's meshes and a script's ``@audio`` sound are opened here (at the same paths as on
the client) and their digests returned, so that the client's record can tell when they
change. Each worker process keeps, between jobs (:class:`WorkerState`): every face it has
loaded (re-read when its files change), the viseme library's files, the library solved on
each face, and one :class:`~lipscript.render.Renderer` (one GL context) per face, size,
view and background for each thread that renders. The viseme library is FE-solved once per
face — or read from the on-disk cache (``LIPSCRIPT_CACHE_DIR``, shared by local workers)
when another worker solved it first — and kept in memory for the worker's later jobs.

An error in the job's input (a :class:`~lipscript.errors.LipscriptError`: a script's
diagnostics, a bad face) is returned as a failed :class:`Outcome` and not retried; any
other exception passes to Dask, which runs the job again (``--retries``).
"""

from __future__ import annotations

import os
import shutil
import tempfile
import threading
import time
from collections import Counter, OrderedDict
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import LipscriptError, ScriptError
from ..options import BATCH_FORMATS
from ..settings import Settings
from .digest import file_digest

#: Renderers (GL contexts) one worker thread keeps; the least recently used is released.
MAX_RENDERERS = 4


@dataclass(frozen=True)
class Task:
    """What a worker needs for one job: the job, its script's bytes and absolute folder
    (where ``@face`` is looked up), and the job's content hash."""

    job: object
    source: bytes
    folder: str
    hash: str


@dataclass(frozen=True)
class Outcome:
    """A job's result. ``status`` ``"done"`` or ``"failed"`` (with ``error``, the message
    ``lipc compile`` would print); ``files``: (name, bytes) pairs, one with name ``""``
    for a file output, one per frame for a PNG folder; ``input_files``: path -> SHA-256 of
    the face's mesh files (none for the built-in face); ``seconds`` the worker's wall
    time; ``worker`` its address."""

    status: str
    error: str | None = None
    frames: int = 0
    fps: str | None = None
    size: tuple | None = None
    view: str | None = None
    seconds: float = 0.0
    worker: str = "local"
    files: tuple = ()
    input_files: dict = field(default_factory=dict)


class WorkerState:
    """One worker process's faces, viseme library and renderers, kept between jobs."""

    def __init__(self):
        self._lock = threading.Lock()
        self._faces = {}
        self._digests = {}
        self._library = None
        self._solved = {}
        self._renderers = threading.local()
        #: What this process has done: ``jobs`` started, ``running`` now, ``faces``
        #: loaded, ``renderers`` (GL contexts) opened, ``libraries`` read, ``solves``
        #: (libraries solved on a face, or read from the disk cache).
        self.counts = Counter()

    def face(self, path):
        """The face at ``path`` (None: the built-in default), loaded once while its files
        are unchanged; and its files' digests."""
        from ..compiler import resolve_face

        key = None if path is None else str(Path(path).resolve())
        with self._lock:
            cached = self._faces.get(key)
            if cached is not None and cached[1] == _signature(cached[0].inputs):
                return cached[0], self._digests[key]
            face = resolve_face(key)
            self.counts["faces"] += 1
            self._faces[key] = (face, _signature(face.inputs))
            self._digests[key] = {str(p): file_digest(p) for p in face.inputs}
            return face, self._digests[key]

    def library(self):
        """The built-in viseme library, read once."""
        from ..viseme import load_library

        with self._lock:
            if self._library is None:
                self._library = load_library()
                self.counts["libraries"] += 1
            return self._library

    def solved(self, face, method=None):
        """The viseme library solved on ``face`` (an object :meth:`face` returned) with
        ``method`` (None: each file's), solved or read from the disk cache once while that
        face object lives."""
        from ..compiler import solve

        library = self.library()
        with self._lock:
            cached = self._solved.get((id(face), method))
            if cached is not None and cached.face is face:
                return cached
            # A face re-read after its files changed replaces the old one: drop its solves.
            live = {id(entry[0]) for entry in self._faces.values()}
            for key in [key for key in self._solved if key[0] not in live]:
                del self._solved[key]
            solved = self._solved[(id(face), method)] = solve(face, library, method)
            self.counts["solves"] += 1
            return solved

    def renderer(self, face, size, view, background, quality):
        """This thread's renderer for ``face`` at ``size``, ``view``, ``background`` and
        render ``quality``."""
        from ..render import Renderer

        cache = getattr(self._renderers, "cache", None)
        if cache is None:
            cache = self._renderers.cache = OrderedDict()
        key = (id(face), tuple(size), view, background, quality)
        renderer = cache.get(key)
        if renderer is not None and renderer.face is face:
            cache.move_to_end(key)
            return renderer.renderer
        renderer = _Held(face, Renderer(face, size=size, view=view, background=background,
                                        quality=quality))
        with self._lock:
            self.counts["renderers"] += 1
        cache[key] = renderer
        while len(cache) > MAX_RENDERERS:
            _, oldest = cache.popitem(last=False)
            oldest.renderer.release()
        return renderer.renderer



@dataclass
class _Held:
    face: object
    renderer: object


def _signature(paths) -> tuple:
    signature = []
    for path in paths:
        try:
            stat = os.stat(path)
        except OSError:
            return ("missing", str(path))
        signature.append((str(path), stat.st_mtime_ns, stat.st_size))
    return tuple(signature)


_STATE = WorkerState()


def state() -> WorkerState:
    """This process's :class:`WorkerState`."""
    return _STATE


def worker_address() -> str:
    """The address of the Dask worker running this code, or ``local``."""
    try:
        from distributed import get_worker

        return get_worker().address
    except (ImportError, ValueError):
        return "local"


def _scratch_base() -> str:
    try:
        from distributed import get_worker

        return get_worker().local_directory
    except (ImportError, ValueError):
        return tempfile.gettempdir()


def run_task(task: Task) -> Outcome:
    """Compile one job in this process and return its output's bytes (see the module
    docstring); a LipscriptError is a failed Outcome, anything else raises."""
    started = time.perf_counter()
    worker = worker_address()
    with _STATE._lock:
        _STATE.counts["jobs"] += 1
        _STATE.counts["running"] += 1
    try:
        result, files, inputs = _compile(task)
    except ScriptError as error:
        from ..timeline import with_stage_errors

        return Outcome("failed", str(with_stage_errors(error)), worker=worker,
                       seconds=time.perf_counter() - started)
    except LipscriptError as error:
        return Outcome("failed", str(error), worker=worker,
                       seconds=time.perf_counter() - started)
    finally:
        with _STATE._lock:
            _STATE.counts["running"] -= 1
    return Outcome("done", frames=result.frame_count, fps=str(result.frame_rate),
                   size=tuple(result.size), view=result.view,
                   seconds=time.perf_counter() - started, worker=worker, files=files,
                   input_files=inputs)


def job_settings(options, script, folder: str, audio=None) -> Settings:
    """A job's :class:`~lipscript.settings.Settings`: its options (a row's cells, else the
    command line's) over the script's directives (``@face`` and ``@audio`` found in the
    script's ``folder``) over the defaults, resolved once."""
    settings = Settings.resolve(script, size=options.size, view=options.view,
                                fps=options.fps, face=options.face, interpolation=options.interp,
                                background=options.background, quality=options.quality,
                                crf=options.crf, method=options.method, audio=audio, quiet=True)
    directives = script.directives
    if options.face is None and directives.face:
        settings = settings.updated(face=os.path.join(folder, directives.face))
    if audio is None and getattr(directives, "audio", None):
        settings = settings.updated(audio=Path(folder) / directives.audio)
    return settings


def _compile(task: Task):
    from ..compiler import compile_script
    from ..language.loader import parse_bytes

    job = task.job
    options = job.options
    if job.audio is not None:
        from ..talk import align_script

        transcript = task.source.decode("utf-8")
        # A row without a transcript: its words are recognised (lipc align without --text).
        script = align_script(job.audio, transcript if transcript.strip() else None,
                              job.script, fps=options.fps).script
    else:
        script = parse_bytes(task.source, job.script, folder=task.folder)
    settings = job_settings(options, script, task.folder,
                            None if job.audio is None else Path(job.audio))
    worker_state = state()
    face, inputs = worker_state.face(settings.face)
    audio = settings.audio
    if audio is not None:
        try:
            inputs = {**inputs, str(audio.resolve()): file_digest(audio)}
        except OSError as error:
            raise LipscriptError(f"{job.script}: error: cannot read the @audio file {audio}: "
                                 f"{error.strerror or error}") from None
    renderer = worker_state.renderer(face, settings.size, settings.view, settings.background,
                                     settings.quality)
    scratch = tempfile.mkdtemp(prefix="lipc-batch-", dir=_scratch_base())
    try:
        target = Path(scratch) / ("frames" if options.format == "png"
                                  else "output" + BATCH_FORMATS[options.format])
        result = compile_script(script, target, settings=settings.updated(face=face),
                                renderer=renderer,
                                solved=worker_state.solved(face, settings.method))
        if target.is_dir():
            files = tuple((p.name, p.read_bytes()) for p in sorted(target.iterdir()))
        else:
            files = (("", target.read_bytes()),)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    return result, files, inputs


def worker_counts() -> dict:
    """This process's :attr:`WorkerState.counts` (``client.run(worker_counts)``)."""
    return dict(_STATE.counts)


def lipscript_version() -> str:
    """The lipscript version this process runs (the client asks every worker)."""
    from .. import __version__

    return __version__
