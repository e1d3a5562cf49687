"""lipc batch on a local Dask cluster: 1 worker against 2, and the cost of Dask per job.

For 24 short scripts (half a second of speech each, 25 fps, 320x240 mp4), measured in one
run with a warm viseme cache and ``LP_NUM_THREADS=1`` everywhere (llvmpipe rasterises on
one thread, so the measurement is of job parallelism):

- ``lipc compile``, one subprocess per script, one after another (Python start-up, imports
  and the face included each time, as a shell loop over a corpus does it);
- the work itself: :func:`lipscript.compiler.compile_script` in this process, serially,
  with one renderer for all (what a job costs without any batch machinery);
- ``run_batch`` on a LocalCluster of 1 worker and of 2 workers, each warmed first (its
  worker processes started, lipscript imported, the face built), and once cold (the
  cluster started inside the timing, as ``lipc batch`` does).

Prints jobs per second, the speed-up of 2 workers over 1 (goal >= 1.7 on 2 cores), and the
overhead per job of the 1-worker batch over the work itself (goal <= 0.2 s), beside the
per-job time of serial ``lipc compile``.

Each in-process measurement is the best of ``--repeat`` runs (other work on the machine only
ever slows a run down); ``lipc compile`` runs once.

    python benchmarks/batch.py [--jobs 24] [--size 320x240] [--repeat 3]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

os.environ["LP_NUM_THREADS"] = "1"  # before any GL context exists, here and in the workers

#: Short utterances (phoneme-table symbols), cycled to make the corpus.
WORDS = ("m a p", "l u p", "b i t", "f a m", "w u d", "s i p", "t o p", "v a n",
         "p a l", "n u m", "d i p", "k a b")


def make_corpus(folder: Path, count: int) -> list:
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for index in range(count):
        word = WORDS[index % len(WORDS)]
        path = folder / f"u{index:03d}.lips"
        # No two alike (a job per content hash), about half a second each at 25 fps.
        hold = 0.2 + 0.02 * (index % 5) + 0.01 * (index // len(WORDS))
        path.write_text(f"@fps 25\n_(0.1) {word}({hold:.2f}) _\n")
        paths.append(path)
    return paths


def _timed(function, *args, **kwargs):
    start = time.perf_counter()
    result = function(*args, **kwargs)
    return time.perf_counter() - start, result


def serial_lipc(paths, outdir: Path, size: str) -> float:
    outdir.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    for path in paths:
        subprocess.run([sys.executable, "-m", "lipscript.cli", "compile", str(path), "-o",
                        str(outdir / f"{path.stem}.mp4"), "--size", size, "--quiet"],
                       check=True, capture_output=True)
    return time.perf_counter() - start


def serial_in_process(paths, outdir: Path, size, repeat: int) -> float:
    from lipscript.compiler import compile_script, resolve_face
    from lipscript.language import load_script
    from lipscript.render import Renderer

    outdir.mkdir(parents=True, exist_ok=True)
    face = resolve_face()
    with Renderer(face, size=size) as renderer:
        compile_script(load_script(paths[0]), outdir / "warm.mp4", renderer=renderer,
                       face=face, quiet=True)
        best = float("inf")
        for _ in range(repeat):
            start = time.perf_counter()
            for path in paths:
                compile_script(load_script(path), outdir / f"{path.stem}.mp4",
                               renderer=renderer, face=face, quiet=True)
            best = min(best, time.perf_counter() - start)
        return best


def _cluster(workers: int):
    from distributed import Client

    from lipscript.batch.driver import local_cluster

    cluster = local_cluster(workers)
    return cluster, Client(cluster, set_as_default=False)


def _check(report) -> None:
    failures = [e["error"] for e in report.entries if e["status"] != "done"]
    if failures:
        raise SystemExit("the batch failed:\n" + "\n".join(failures))


def batch_warm(jobs, warm_jobs, outdir: Path, workers: int, repeat: int) -> tuple:
    """(best seconds for ``jobs`` on a warmed cluster, the cluster's start-up seconds)."""
    from lipscript.batch import run_batch

    started = time.perf_counter()
    cluster, client = _cluster(workers)
    try:
        client.wait_for_workers(workers, timeout=120)
        startup = time.perf_counter() - started
        run_batch(warm_jobs, outdir / "warm", client=client, quiet=True, force=True)
        best = float("inf")
        for _ in range(repeat):
            seconds, report = _timed(run_batch, jobs, outdir / "run", client=client,
                                     quiet=True, force=True)
            _check(report)
            best = min(best, seconds)
        return best, startup
    finally:
        client.close()
        cluster.close()


def batch_cold(jobs, outdir: Path, workers: int, repeat: int) -> float:
    from lipscript.batch import run_batch

    best = float("inf")
    for _ in range(repeat):
        seconds, report = _timed(run_batch, jobs, outdir, workers=workers, quiet=True,
                                 force=True)
        _check(report)
        best = min(best, seconds)
    return best


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--jobs", type=int, default=24, help="scripts in the corpus")
    parser.add_argument("--size", default="320x240")
    parser.add_argument("--repeat", type=int, default=3, help="runs of each measurement")
    args = parser.parse_args(argv)
    from lipscript.batch import JobOptions, read_manifests
    from lipscript.compiler import resolve_face, solve
    from lipscript.options import parse_size

    size = parse_size(args.size)
    with tempfile.TemporaryDirectory(prefix="lipscript-batch-bench-") as scratch:
        root = Path(scratch)
        os.environ.setdefault("LIPSCRIPT_CACHE_DIR", str(root / "cache"))
        solve(resolve_face())  # a warm viseme cache for every measurement
        paths = make_corpus(root / "corpus", args.jobs)
        warm_paths = make_corpus(root / "warm-corpus", 4)
        options = JobOptions(size=size)
        jobs = read_manifests([str(root / "corpus")], options)
        warm_jobs = read_manifests([str(root / "warm-corpus")], options)
        n = len(jobs)

        lipc = serial_lipc(paths, root / "lipc", args.size)
        work = serial_in_process(paths, root / "serial", size, args.repeat)
        one, start_one = batch_warm(jobs, warm_jobs, root / "one", 1, args.repeat)
        two, start_two = batch_warm(jobs, warm_jobs, root / "two", 2, args.repeat)
        cold_one = batch_cold(jobs, root / "cold-one", 1, args.repeat)
        cold_two = batch_cold(jobs, root / "cold-two", 2, args.repeat)

    print(f"{n} jobs, {args.size}, mp4, LP_NUM_THREADS=1, {os.cpu_count()} cores, "
          f"best of {args.repeat}")
    print(f"{'run':<44} {'seconds':>8} {'jobs/s':>7} {'s/job':>7}")
    rows = [("lipc compile, serially (subprocesses)", lipc),
            ("compile_script in one process (the work)", work),
            ("run_batch, 1 worker (warm)", one), ("run_batch, 2 workers (warm)", two),
            ("run_batch, 1 worker (cluster start included)", cold_one),
            ("run_batch, 2 workers (cluster start included)", cold_two)]
    for label, seconds in rows:
        print(f"{label:<44} {seconds:8.2f} {n / seconds:7.2f} {seconds / n:7.3f}")
    print(f"cluster start-up: {start_one:.2f} s (1 worker), {start_two:.2f} s (2 workers)")
    speedup = one / two
    overhead = (one - work) / n
    print(f"speed-up, 2 workers over 1 (warm): {speedup:.2f}x (goal >= 1.7) "
          f"{'met' if speedup >= 1.7 else 'NOT MET'}")
    print(f"speed-up, 2 workers over 1 (cluster start included): {cold_one / cold_two:.2f}x")
    print(f"overhead per job, 1-worker batch over the work itself: {overhead:+.3f} s "
          f"(goal <= 0.2) {'met' if overhead <= 0.2 else 'NOT MET'}")
    print(f"per job: lipc compile serially {lipc / n:.3f} s, 1-worker batch "
          f"{cold_one / n:.3f} s with its cluster start ({cold_one / n - lipc / n:+.3f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
