"""The batch driver: jobs -> a Dask cluster -> outputs in OUTDIR and ``batch.json``.

Without a scheduler address it starts a :class:`distributed.LocalCluster` on 127.0.0.1:
``workers`` processes (default: the number of cores), one thread each, no dashboard, each
with ``LP_NUM_THREADS`` (Mesa llvmpipe's rasteriser threads) set to its share of the cores
unless the environment sets it. With ``scheduler`` it connects to that Dask scheduler; its
workers must have lipscript installed (checked before anything is sent).

The client reads each script, hashes it (:mod:`lipscript.batch.digest`), skips the jobs
whose outputs are up to date (:func:`lipscript.batch.record.is_current`), sends the rest
as tasks (the script's bytes travel with the task) and writes each result into OUTDIR
atomically as it arrives. A job that fails does not stop the others; a job whose worker
raised an unexpected error or died is run again by Dask up to ``retries`` times (for a
local cluster; a remote scheduler applies its own ``allowed-failures`` to worker deaths).
While it waits, the client asks the scheduler how many workers it has (once a second,
without blocking); when none has been left for ``lost_after`` seconds (a remote cluster
whose last worker died: the scheduler would hold the jobs forever) the jobs not run fail
with a message that says so. Ctrl-C (or SIGTERM) cancels what is pending, records it as
``cancelled`` and stops the cluster; nothing half-written is left.
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import os
import sys
import time
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path

from ..diagnostics import Source
from ..errors import LipscriptError
from ..options import (BATCH_RECORD_INTERVAL_S, DEFAULT_BATCH_RETRIES, MAX_BATCH_JOBS,
                       SCHEDULER_TIMEOUT_S)
from .digest import engine_digest, job_hash
from .outputs import write_output
from .record import RECORD_NAME, Record, is_current, load_record, output_size
from .worker import Task, lipscript_version, run_task

LOCK_NAME = ".batch.lock"
#: Seconds a batch waits with no worker in the cluster before it fails the jobs not run (a
#: nanny restarts a dead worker within a few seconds; a remote cluster's last worker that
#: died is not coming back).
NO_WORKER_GRACE_S = 20.0


@dataclass
class BatchReport:
    """What a batch did: this run's ``entries`` (batch.json's, in manifest order), its wall
    time, and the number of workers that ran it (0 when nothing needed running)."""

    outdir: Path
    entries: list
    seconds: float
    workers: int
    interrupted: bool = False

    def count(self, status: str) -> int:
        return sum(1 for entry in self.entries if entry["status"] == status)

    @property
    def failed(self) -> int:
        return self.count("failed")

    @property
    def frames(self) -> int:
        return sum(e.get("frames") or 0 for e in self.entries if e["status"] == "done")

    def summary(self) -> str:
        """``out: 24 jobs: 22 done, 1 unchanged, 1 failed; 960 frames in 12.1 s (79 frames/s
        on 2 workers)``."""
        parts = [f"{self.count('done')} done", f"{self.count('unchanged')} unchanged",
                 f"{self.failed} failed"]
        if self.count("cancelled"):
            parts.append(f"{self.count('cancelled')} cancelled")
        jobs = len(self.entries)
        text = f"{self.outdir}: {jobs} job{'' if jobs == 1 else 's'}: {', '.join(parts)}"
        if self.workers and self.frames:
            rate = self.frames / self.seconds if self.seconds > 0 else 0.0
            text += (f"; {self.frames} frames in {self.seconds:.1f} s ({rate:.0f} frames/s on "
                     f"{self.workers} worker{'' if self.workers == 1 else 's'})")
        return ("interrupted: " if self.interrupted else "") + text


def _now() -> str:
    return datetime.now(timezone.utc).isoformat(timespec="seconds")


def _entry(job, digest, status, error=None, outcome=None, size=None) -> dict:
    return {"output": job.output, "input": job.script, "text": job.text, "audio": job.audio,
            "origin": job.origin, "status": status, "error": error,
            "frames": outcome.frames if outcome else None,
            "fps": outcome.fps if outcome else None,
            "size": list(outcome.size) if outcome and outcome.size else None,
            "view": outcome.view if outcome else None,
            "seconds": round(outcome.seconds, 3) if outcome else None,
            "worker": outcome.worker if outcome else None,
            "hash": digest, "bytes": size,
            "input_files": dict(outcome.input_files) if outcome else {},
            "options": job.options.to_json()}


def _read_error(job, error: OSError) -> str:
    """The loader's message for a script that cannot be read."""
    reason = ("is a directory, not a script" if isinstance(error, IsADirectoryError)
              else f"cannot read the file: {error.strerror or error}")
    return Source("", job.script).error(None, reason).render()


@contextlib.contextmanager
def _locked(outdir: Path):
    """Hold ``OUTDIR/.batch.lock`` so that two batches never write one folder at once."""
    try:
        import fcntl
    except ImportError:  # not POSIX: no lock
        yield
        return
    try:
        handle = open(outdir / LOCK_NAME, "a+")
    except OSError as error:
        raise LipscriptError(f"{outdir}: error: cannot write: {error.strerror or error}") from None
    try:
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            raise LipscriptError(f"{outdir}: error: another lipc batch is writing into this "
                                 "folder; wait for it or choose another -o") from None
        yield
    finally:
        handle.close()


def _prepare_outdir(outdir: Path) -> None:
    if outdir.exists() and not outdir.is_dir():
        raise LipscriptError(f"{outdir}: error: exists and is not a folder; -o names the "
                             "folder the outputs go to")
    try:
        outdir.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise LipscriptError(f"{outdir}: error: cannot write: {error.strerror or error}") from None


# -- the cluster -------------------------------------------------------------------------


def default_workers() -> int:
    """One local worker per core."""
    return max(1, min(os.cpu_count() or 1, MAX_BATCH_JOBS))


@contextlib.contextmanager
def _quiet_sigint():
    """SIGINT ignored while local worker processes are spawned: they inherit that, so a
    Ctrl-C at the terminal (sent to the whole process group) reaches only the client, which
    stops them cleanly."""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def local_cluster(workers: int, env: dict | None = None,
                  retries: int = DEFAULT_BATCH_RETRIES):
    """A :class:`distributed.LocalCluster` of ``workers`` single-threaded processes
    (environment ``env`` added to theirs), everything on 127.0.0.1: no dashboard, the
    scheduler's HTTP endpoint on a free port (so that two clusters never contend for
    8787), its logs silenced. A job whose worker dies is run again up to ``retries`` times.

    Two of Dask's defaults are turned off, for what they cost a render (CPU seconds of 24
    short jobs, measured: 9.1 in one plain process, 13.4 in a default worker): the workers'
    profiler, which samples every thread's stack every 10 ms (13.4 -> 11.6 s), and the
    nanny's ``MALLOC_TRIM_THRESHOLD_=65536``, which makes every frame-sized array a fresh
    mmap and its pages fresh faults (-> 9.1 to 9.7 s, no more than the plain process).
    """
    import dask
    from distributed import LocalCluster

    with dask.config.set({"distributed.scheduler.allowed-failures": retries,
                          "distributed.worker.profile.enabled": False,
                          "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None}):
        return LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                            host="127.0.0.1", dashboard_address=None,
                            scheduler_kwargs={"dashboard": False,
                                              "dashboard_address": "127.0.0.1:0"},
                            silence_logs=logging.CRITICAL, env=env or {})


@contextlib.contextmanager
def open_client(scheduler: str | None = None, workers: int | None = None,
                retries: int = DEFAULT_BATCH_RETRIES):
    """A :class:`distributed.Client`: of a new local cluster (``workers`` processes), or
    connected to ``scheduler``; closed (and the local cluster stopped) on leaving."""
    from distributed import Client

    if scheduler:
        try:
            client = Client(scheduler, timeout=SCHEDULER_TIMEOUT_S,
                            set_as_default=False)
        except (OSError, TimeoutError) as error:
            raise LipscriptError(f"cannot reach the Dask scheduler at {scheduler}: {error}\n"
                                 "  hint: start one with 'dask scheduler' and workers with "
                                 "'dask worker ADDRESS' (lipscript installed on each)") from None
        try:
            _check_workers(client, scheduler)
            yield client
        finally:
            client.close()
        return
    count = workers or default_workers()
    env = {}
    if "LP_NUM_THREADS" not in os.environ:
        env["LP_NUM_THREADS"] = str(max(1, (os.cpu_count() or 1) // count))
    before = _child_pids()
    # The workers' own children (their encoders' ffmpeg) outlive a worker that ends without
    # waiting for them: adopted by this process instead of the system's, _stop_children
    # finds them and waits for them, so none is left behind, running or a zombie.
    _adopt_orphans()
    cluster = None
    try:
        with _quiet_sigint():
            try:
                cluster = local_cluster(count, env, retries)
            except (OSError, RuntimeError, TimeoutError) as error:  # its processes: below
                reason = str(error).strip().splitlines()[0] if str(error).strip() else (
                    type(error).__name__)
                raise LipscriptError(f"error: the local Dask cluster of {count} worker"
                                     f"{'' if count == 1 else 's'} did not start: {reason}"
                                     "\n  hint: try fewer --jobs, or again when the machine "
                                     "is less busy") from None
        client = Client(cluster, set_as_default=False)
        try:
            yield client
        finally:
            client.close()
    finally:
        try:
            if cluster is not None:
                cluster.close()
        finally:
            _stop_children(before)


#: Seconds a local cluster's processes left after its close get to end on SIGTERM, then
#: again after SIGKILL.
_CHILD_GRACE_S = 10


def _child_pids() -> set:
    """The pids of this process's children now."""
    import psutil

    try:
        return {child.pid for child in psutil.Process().children()}
    except psutil.Error:
        return set()


def _adopt_orphans() -> None:
    """Make this process a child subreaper (Linux's ``PR_SET_CHILD_SUBREAPER``): its
    descendants whose parent ends become its children, not init's. Elsewhere, nothing."""
    import ctypes
    import sys

    if not sys.platform.startswith("linux"):
        return
    with contextlib.suppress(OSError, AttributeError):
        ctypes.CDLL(None, use_errno=True).prctl(36, 1, 0, 0, 0)  # PR_SET_CHILD_SUBREAPER


#: Seconds the cluster's leftovers are looked for after a pass found none: a worker told to
#: stop as it started an encoder ends after its ffmpeg did start, which is then adopted.
_ORPHAN_SETTLE_S = 0.3


def _stop_children(before: set) -> None:
    """:func:`_end_children` until a pass finds nothing to end twice in a row, a moment
    apart, for the processes adopted meanwhile (a worker's ffmpeg whose worker ended as it
    was stopped, or that a stopping worker started: :func:`_adopt_orphans`). Bounded: at
    most a few passes, each itself bounded by :data:`_CHILD_GRACE_S`."""
    import time

    quiet = 0
    for _ in range(8):
        if _end_children(before):
            quiet = 0
            continue
        quiet += 1
        if quiet == 2:
            return
        time.sleep(_ORPHAN_SETTLE_S)


def _end_children(before: set) -> bool:
    """End, and wait for, the processes started since ``before`` (:func:`_child_pids`) that
    are still there, their own children included: a local cluster's nannies and workers
    whose close timed out (a loaded machine), was interrupted (a second Ctrl-C), or that a
    cluster failed half-way through starting left behind. Waited for, so that none stays a
    zombie while this process lives. multiprocessing's resource tracker (one for the
    process's life, not the cluster's) is left alone. Whether there was any."""
    import psutil

    # A zombie has no command line to read (psutil raises for it): reaped first, here.
    found = _reap_zombies(before)
    try:
        left = []
        for child in psutil.Process().children():
            try:
                if child.pid in before or "resource_tracker" in " ".join(child.cmdline()):
                    continue
                left += [child, *child.children(recursive=True)]
            except psutil.Error:
                continue
    except psutil.Error:
        return found
    if not left:
        return found
    for process in left:
        with contextlib.suppress(psutil.Error):
            process.terminate()
    alive = _wait_reaping(left, before)
    for process in alive:
        with contextlib.suppress(psutil.Error):
            process.kill()
    _wait_reaping(alive, before)
    return True


def _wait_reaping(processes: list, before: set) -> list:
    """Wait up to :data:`_CHILD_GRACE_S` for ``processes`` to end, reaping meanwhile every
    child of this process not in ``before`` that has ended: a worker's ffmpeg adopted when
    its worker ended (:func:`_adopt_orphans`) is then this process's zombie, which only
    this process can reap (psutil waits for a process it did not start by polling, and a
    zombie never goes). The processes still running at the end."""
    import time

    import psutil

    deadline = time.monotonic() + _CHILD_GRACE_S
    while True:
        _reap_zombies(before)
        alive = []
        for process in processes:
            with contextlib.suppress(psutil.Error):
                if process.is_running() and process.status() != psutil.STATUS_ZOMBIE:
                    alive.append(process)
        if not alive or time.monotonic() > deadline:
            return alive
        time.sleep(0.05)


def _reap_zombies(before: set) -> bool:
    """Reap every child of this process not in ``before`` that has ended (a zombie);
    whether there was any."""
    import psutil

    reaped = False
    with contextlib.suppress(psutil.Error):
        for child in psutil.Process().children():
            with contextlib.suppress(psutil.Error, ChildProcessError, OSError):
                if child.pid not in before and child.status() == psutil.STATUS_ZOMBIE:
                    os.waitpid(child.pid, 0)
                    reaped = True
    return reaped


def _check_workers(client, scheduler: str) -> None:
    """At least one worker, and lipscript importable on every one (else a LipscriptError
    that says so); a worker with another lipscript version gets a warning."""
    try:
        client.wait_for_workers(1, timeout=SCHEDULER_TIMEOUT_S)
    except TimeoutError:
        raise LipscriptError(f"the Dask scheduler at {scheduler} has no workers (none joined "
                             f"within {SCHEDULER_TIMEOUT_S} s)\n  hint: start workers with "
                             f"'dask worker {scheduler}'") from None
    versions = client.run(lipscript_version, on_error="return")
    from .. import __version__

    broken = {w: v for w, v in versions.items() if not isinstance(v, str)}
    if broken:
        worker, error = sorted(broken.items())[0]
        raise LipscriptError(f"Dask worker {worker} cannot run lipscript ({error}); install "
                             f"lipscript {__version__} on every worker")
    others = sorted({v for v in versions.values() if v != __version__})
    if others:
        print(f"lipc: warning: some workers run lipscript {', '.join(others)}, this client "
              f"{__version__}; their outputs may differ", file=sys.stderr)


# -- the run -----------------------------------------------------------------------------


def task_key(job, digest: str) -> str:
    """The Dask key of a job's task: its output name and content hash."""
    return f"lipc-batch {job.output} {digest[:16]}"


def run_batch(jobs, outdir, *, client=None, scheduler: str | None = None,
              workers: int | None = None, retries: int = DEFAULT_BATCH_RETRIES,
              force: bool = False, quiet: bool = False, err=None,
              timeout: float | None = None,
              lost_after: float = NO_WORKER_GRACE_S) -> BatchReport:
    """Render ``jobs`` (:class:`~lipscript.batch.manifest.Job`) into ``outdir``.

    ``client``: an open :class:`distributed.Client` to use as is (not closed here); else
    one is opened on ``scheduler`` or on a new local cluster of ``workers`` processes.
    ``force`` renders every job even when its output is up to date; ``timeout`` (seconds)
    bounds the wait for the results (the unfinished jobs are then cancelled and a
    LipscriptError raised); ``lost_after`` (seconds) is how long the cluster may have no
    worker at all before the jobs not run are failed (the report then counts them as
    failed, so ``lipc batch`` exits 1). Failures are printed to ``err`` (default stderr) as
    they happen; a progress bar is drawn there unless ``quiet`` (plain lines at every tenth
    of the jobs when it is not a terminal). Returns the :class:`BatchReport`;
    ``OUTDIR/batch.json`` holds the same entries.
    """
    err = sys.stderr if err is None else err
    outdir = Path(outdir)
    started = time.perf_counter()
    _prepare_outdir(outdir)
    with _locked(outdir):
        record = Record(outdir / RECORD_NAME, load_record(outdir / RECORD_NAME), _now())
        entries, tasks = _plan(jobs, outdir, record.earlier, force)
        said = set()  # an error shared by several jobs (one script, two views) is shown once
        for entry in entries:
            if entry["status"] == "failed" and entry["error"] not in said:
                said.add(entry["error"])
                print(entry["error"], file=err)
        record.save(entries)
        if not tasks:
            report = BatchReport(outdir, entries, time.perf_counter() - started, 0)
            record.save(entries, _now())
            return report
        run = _Run(outdir, record, entries, tasks, retries, quiet, err, started, timeout,
                   lost_after)
        run.said = said
        if client is not None:
            run.execute(client)
        else:
            count = min(workers or default_workers(), len(tasks))
            with open_client(scheduler, count, retries) as own:
                run.execute(own)
        return run.report


def _plan(jobs, outdir: Path, earlier: dict, force: bool):
    """This run's entries (one per job, in order) and the tasks to send as (index, Task):
    unreadable scripts fail here, up-to-date outputs are ``unchanged``."""
    engine = engine_digest()
    face_digests = {}
    entries, tasks = [], []
    for index, job in enumerate(jobs):
        try:
            source = _input_bytes(job)
        except OSError as error:
            entries.append(_entry(job, None, "failed", _read_error(job, error)))
            continue
        digest = job_hash(job, source, engine)
        old = earlier.get(job.output)
        if not force and is_current(old, digest, outdir, face_digests):
            entries.append({**old, "status": "unchanged", "input": job.script,
                            "origin": job.origin})
            continue
        try:
            text = _script_text(job, source)
        except LipscriptError as error:
            entries.append(_entry(job, digest, "failed", str(error)))
            continue
        entries.append(_entry(job, digest, "cancelled", "not run: the batch stopped first"))
        folder = (os.getcwd() if job.text is not None and job.audio is None
                  else str(Path(job.script).resolve().parent))
        tasks.append((index, Task(job, text, folder, digest)))
    return entries, tasks


def _input_bytes(job) -> bytes:
    """The job's input as the client reads it: the file's bytes, a recording's transcript
    (the worker aligns the two, or recognises the words where there is none; the
    recording's digest is its input file), or a text job's
    script (each line of the text a quoted phrase, which the language pronounces and
    times, at ``@fps 30`` as lipc text, say, align and import write it, after a rest)."""
    if job.audio is not None:  # no transcript (b""): the worker recognises the words
        return (job.text or "").encode("utf-8")
    if job.text is None:
        return Path(job.script).read_bytes()
    from ..options import SPEECH_DEFAULT_FPS, SPEECH_REST

    lines = [line.replace('"', "").strip() for line in job.text.splitlines()]
    return (f"@fps {SPEECH_DEFAULT_FPS}\n_({SPEECH_REST:g})\n"  # from rest, as lipc text
            + "".join(f'"{line}"\n' for line in lines if line)).encode("utf-8")


def _script_text(job, source: bytes) -> bytes:
    """What the worker parses: a script's bytes, or the ``.lips`` text that another tool's
    timing (a TextGrid, Rhubarb cues, ...) imports as (the importer runs here, where the
    file is)."""
    from ..interchange import import_file, is_import

    if job.text is not None or job.audio is not None or not is_import(job.script):
        return source
    return import_file(job.script).text.encode("utf-8")


class _Run:
    """One batch's submission, collection, progress and record keeping."""

    def __init__(self, outdir, record, entries, tasks, retries, quiet, err, started, timeout,
                 lost_after=NO_WORKER_GRACE_S):
        self.outdir = outdir
        self.record = record
        self.entries = entries
        self.tasks = tasks
        self.retries = retries
        self.quiet = quiet
        self.err = err
        self.started = started
        self.timeout = timeout
        self.lost_after = lost_after
        self.said = set()
        self.report = None
        self._saved = time.monotonic()

    def execute(self, client) -> None:
        from distributed import as_completed

        workers = _worker_count(client) or 1
        bar = _progress_bar(len(self.tasks), self.quiet, self.err)
        by_key = {}
        futures = []
        frames = 0
        began = time.perf_counter()
        interrupted = False
        try:
            for index, task in self.tasks:
                future = client.submit(run_task, task, key=task_key(task.job, task.hash),
                                       retries=self.retries, pure=False)
                by_key[future.key] = (index, task)
                futures.append(future)
            finished = as_completed(futures, loop=client.loop, with_results=True,
                                    raise_errors=False)
            watch = _WorkerWatch(client, self.lost_after)
            for future, result in _until_timeout(finished, self.timeout, watch):
                index, task = by_key.pop(future.key)
                future.release()
                entry = self._collect(task, result)
                self.entries[index] = entry
                if entry["status"] == "failed":
                    self._say(bar, entry["error"])
                if entry["status"] == "done":
                    frames += entry["frames"]
                if bar is not None:
                    elapsed = time.perf_counter() - began
                    bar.set_postfix_str(f"{frames / elapsed:.0f} fps" if elapsed > 0 else "",
                                        refresh=False)
                    bar.update(1)
                self._save_now_and_then()
        except _NoWorkers as lost:
            self._fail_unrun(client, futures, by_key, lost, bar)
        except BaseException:
            interrupted = True
            try:
                client.cancel([f for f in futures if f.key in by_key], force=True)
            except Exception:  # the scheduler is gone: nothing is left to cancel
                pass
            raise
        finally:
            if bar is not None:
                bar.close()
            self.record.save(self.entries, _now())
            workers = max(workers, _worker_count(client))
            self.report = BatchReport(self.outdir, self.entries,
                                      time.perf_counter() - self.started, workers, interrupted)
            if interrupted:
                print(self.report.summary(), file=self.err)

    def _collect(self, task, result) -> dict:
        """The entry of a finished task (its output written), or of a failed one."""
        from .worker import Outcome

        job = task.job
        if isinstance(result, tuple) and len(result) == 3:  # (type, exception, traceback)
            result = result[1]
        if not isinstance(result, Outcome):
            return _entry(job, task.hash, "failed", _failure_text(job, result, self.retries))
        if result.status != "done":
            return _entry(job, task.hash, "failed", result.error, result)
        try:
            write_output(self.outdir, job.output, result.files,
                         protect=[job.script, *result.input_files])
        except LipscriptError as error:
            return _entry(job, task.hash, "failed", str(error), result)
        return _entry(job, task.hash, "done", None, result,
                      output_size(self.outdir / job.output))

    def _fail_unrun(self, client, futures, by_key, lost, bar) -> None:
        """Every job still waiting fails, recorded as such: no worker is left to run it."""
        try:
            client.cancel([f for f in futures if f.key in by_key], force=True)
        except Exception:  # the scheduler is gone too: nothing is left to cancel
            pass
        for index, task in sorted(by_key.values(), key=lambda pair: pair[0]):
            self.entries[index] = _entry(task.job, task.hash, "failed",
                                         f"{task.job.script}: error: not run: {lost.reason}")
        count = len(by_key)
        by_key.clear()
        self._say(bar, f"error: {lost.reason}: {count} job{'' if count == 1 else 's'} not "
                       f"run; start workers ('dask worker {lost.address}') and run the batch "
                       "again (the finished outputs are kept)")

    def _say(self, bar, text: str) -> None:
        if text in self.said:
            return
        self.said.add(text)
        if bar is not None:
            bar.write(text, file=self.err)
        else:
            print(text, file=self.err)

    def _save_now_and_then(self) -> None:
        now = time.monotonic()
        if now - self._saved >= BATCH_RECORD_INTERVAL_S:
            self.record.save(self.entries)
            self._saved = now


def _worker_count(client) -> int:
    """How many workers the scheduler has now (0 when it cannot be asked)."""
    try:
        return len(client.scheduler_info().get("workers", {}))
    except Exception:
        return 0


#: How often the client looks for finished jobs, s.
_POLL_S = 0.05


#: How often the client asks the scheduler how many workers it has, s.
_WATCH_S = 1.0


class _NoWorkers(Exception):
    """The cluster has had no worker for the grace period: ``reason`` in words, the
    scheduler's ``address``."""

    def __init__(self, reason: str, address: str):
        super().__init__(reason)
        self.reason = reason
        self.address = address


class _WorkerWatch:
    """Asks the scheduler for its number of workers every :data:`_WATCH_S` seconds, on the
    client's event loop so that the main thread never blocks on the answer (see
    :func:`_until_timeout`), and raises :class:`_NoWorkers` from :meth:`check` once there
    has been none for ``grace`` seconds."""

    def __init__(self, client, grace: float):
        self.client = client
        self.grace = grace
        self._pending = None
        self._asked = time.monotonic()
        self._none_since = None  # (monotonic, wall clock) of the first answer "0 workers"

    def check(self) -> None:
        now = time.monotonic()
        if self._pending is not None and self._pending.done():
            answer, self._pending = self._pending, None
            try:
                workers = answer.result()["n_workers"]
            except Exception:  # unanswered (the scheduler busy or gone): ask again
                workers = None
            if workers == 0 and self._none_since is None:
                self._none_since = (now, datetime.now(timezone.utc))
            elif workers:
                self._none_since = None
        if self._none_since is not None and now - self._none_since[0] >= self.grace:
            left = self._none_since[1].strftime("%H:%M:%S UTC")
            raise _NoWorkers(f"no Dask worker is left (the last one left at {left})",
                             self.client.scheduler.address)
        if self._pending is None and now - self._asked >= _WATCH_S:
            self._asked = now
            try:
                self._pending = asyncio.run_coroutine_threadsafe(
                    self.client.scheduler.identity(n_workers=0),
                    self.client.loop.asyncio_loop)
            except Exception:  # the client is closing: as_completed ends the wait
                self._pending = None


def _until_timeout(finished, timeout, watch=None):
    """The (future, result) pairs of ``finished`` as they come; ``timeout`` s passing first
    is a LipscriptError; ``watch`` (a :class:`_WorkerWatch`) is checked while nothing
    comes.

    Polled rather than waited for: Dask's blocking iteration waits on a
    ``threading.Condition``, and a Ctrl-C raised inside that wait (the CLI's handler raises
    KeyboardInterrupt) left the condition's lock released under it, so the batch ended in
    "RuntimeError: cannot release un-acquired lock" and a traceback instead of a clean
    cancel. A sleep can be interrupted anywhere."""
    deadline = None if timeout is None else time.monotonic() + timeout
    while True:
        ready = finished.next_batch(block=False)
        if ready:
            yield from ready
            continue
        if finished.is_empty():  # nothing computing, nothing queued
            return
        if deadline is not None and time.monotonic() > deadline:
            raise LipscriptError(f"error: the batch did not finish within {timeout:g} s; "
                                 "the unfinished jobs are cancelled")
        if watch is not None:
            watch.check()
        time.sleep(_POLL_S)


def _failure_text(job, error, retries: int) -> str:
    """An unexpected failure, in words: a worker that died, or an error that repeated."""
    name = type(error).__name__
    if name == "KilledWorker":
        return (f"{job.script}: error: the worker running this job died, and so did the "
                f"ones that ran it again (out of memory, or killed)")
    if name == "CancelledError":
        return f"{job.script}: error: the job was cancelled by the scheduler"
    text = str(error).strip().splitlines()[0] if str(error).strip() else name
    return (f"{job.script}: error: the job failed {retries + 1} time"
            f"{'' if retries == 0 else 's'}: {name}: {text}")


def _progress_bar(total: int, quiet: bool, stream):
    """The bar over the jobs on ``stream`` (:func:`lipscript.progress.bar`: redrawn at a
    terminal, plain lines in a log), or None when quiet."""
    if quiet:
        return None
    from ..progress import bar

    return bar(total, "rendering jobs", stream, unit="job")
