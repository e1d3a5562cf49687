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

The measurements run in ``--repeat`` interleaved rounds (every configuration once a round,
so that all meet the same background load) and the best of each is kept (other work on the
machine only ever slows a run down); ``lipc compile`` runs once.

    python benchmarks/batch.py [--jobs 24] [--size 320x240] [--repeat 3]
"""

from __future__ import annotations

import argparse
import logging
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


class SerialWork:
    """compile_script in this process, one renderer for all the scripts: the work itself."""

    def __init__(self, size):
        from lipscript.compiler import resolve_face
        from lipscript.render import Renderer

        self.face = resolve_face()
        self.renderer = Renderer(self.face, size=size)

    def run(self, paths, outdir: Path) -> float:
        from lipscript.compiler import compile_script
        from lipscript.language import load_script

        outdir.mkdir(parents=True, exist_ok=True)
        start = time.perf_counter()
        for path in paths:
            compile_script(load_script(path), outdir / f"{path.stem}.mp4",
                           renderer=self.renderer, face=self.face, quiet=True)
        return time.perf_counter() - start

    def close(self):
        self.renderer.release()


def _check(report) -> None:
    failures = [e["error"] for e in report.entries if e["status"] != "done"]
    if failures:
        raise SystemExit("the batch failed:\n" + "\n".join(failures))


class WarmCluster:
    """A started LocalCluster whose workers have run a few jobs (lipscript imported, the
    face built, a renderer open)."""

    def __init__(self, workers: int, warm_jobs, outdir: Path):
        from distributed import Client

        from lipscript.batch import run_batch
        from lipscript.batch.driver import local_cluster

        started = time.perf_counter()
        self.cluster = local_cluster(workers)
        self.client = Client(self.cluster, set_as_default=False)
        self.client.wait_for_workers(workers, timeout=120)
        self.startup = time.perf_counter() - started
        _check(run_batch(warm_jobs, outdir / "warm", client=self.client, quiet=True,
                         force=True))

    def run(self, jobs, outdir: Path) -> float:
        from lipscript.batch import run_batch

        seconds, report = _timed(run_batch, jobs, outdir, client=self.client, quiet=True,
                                 force=True)
        _check(report)
        return seconds

    def close(self):
        self.client.close()
        self.cluster.close()


def batch_cold(jobs, outdir: Path, workers: int) -> float:
    """``run_batch`` as ``lipc batch`` runs it: its own cluster started and stopped."""
    from lipscript.batch import run_batch

    seconds, report = _timed(run_batch, jobs, outdir, workers=workers, quiet=True, force=True)
    _check(report)
    return seconds


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--jobs", type=int, default=24, help="scripts in the corpus")
    parser.add_argument("--size", default="320x240")
    parser.add_argument("--repeat", type=int, default=3,
                        help="rounds; each round runs every configuration once")
    args = parser.parse_args(argv)
    import distributed  # noqa: F401 (its import sets its loggers' levels; then quiet them)

    # Clusters overlap here, and each one restores the level it found when it closes.
    logging.getLogger("distributed").setLevel(logging.ERROR)
    from lipscript.batch import JobOptions, read_manifests
    from lipscript.compiler import resolve_face, solve
    from lipscript.options import parse_size

    size = parse_size(args.size)
    with tempfile.TemporaryDirectory(prefix="lipscript-batch-bench-") as scratch:
        root = Path(scratch)
        os.environ.setdefault("LIPSCRIPT_CACHE_DIR", str(root / "cache"))
        solve(resolve_face())  # a warm viseme cache for every measurement
        paths = make_corpus(root / "corpus", args.jobs)
        options = JobOptions(size=size)
        jobs = read_manifests([str(root / "corpus")], options)
        warm_jobs = read_manifests([str(make_corpus(root / "warm", 4)[0].parent)], options)
        n = len(jobs)

        lipc = serial_lipc(paths, root / "lipc", args.size)
        serial = SerialWork(size)
        serial.run(paths[:2], root / "serial-warm")
        one = WarmCluster(1, warm_jobs, root / "one")
        two = WarmCluster(2, warm_jobs, root / "two")
        # Rounds in which every configuration runs once, so that all of them meet the
        # same background load; the best of each is kept.
        best = {"work": [], "one": [], "two": [], "cold one": [], "cold two": []}
        try:
            for round_ in range(args.repeat):
                best["work"].append(serial.run(paths, root / f"serial{round_}"))
                best["one"].append(one.run(jobs, root / f"one{round_}"))
                best["two"].append(two.run(jobs, root / f"two{round_}"))
                best["cold one"].append(batch_cold(jobs, root / f"cold-one{round_}", 1))
                best["cold two"].append(batch_cold(jobs, root / f"cold-two{round_}", 2))
        finally:
            serial.close()
            one.close()
            two.close()
        work, warm_one, warm_two, cold_one, cold_two = (min(best[k]) for k in best)
        ratios = [a / b for a, b in zip(best["one"], best["two"])]

    print(f"{n} jobs, {args.size}, mp4, LP_NUM_THREADS=1, {os.cpu_count()} cores, "
          f"best of {args.repeat} interleaved rounds, load average now "
          f"{os.getloadavg()[0]:.1f}")
    print(f"{'run':<46} {'seconds':>8} {'jobs/s':>7} {'s/job':>7}")
    rows = [("lipc compile, serially (subprocesses, once)", lipc),
            ("compile_script in one process (the work)", work),
            ("run_batch, 1 worker (warm)", warm_one), ("run_batch, 2 workers (warm)", warm_two),
            ("run_batch, 1 worker (cluster start included)", cold_one),
            ("run_batch, 2 workers (cluster start included)", cold_two)]
    for label, seconds in rows:
        print(f"{label:<46} {seconds:8.2f} {n / seconds:7.2f} {seconds / n:7.3f}")
    print(f"cluster start-up: {one.startup:.2f} s (1 worker), {two.startup:.2f} s (2 workers)")
    speedup = warm_one / warm_two
    overhead = (warm_one - work) / n
    print(f"speed-up, 2 workers over 1 (warm, best of each): {speedup:.2f}x (goal >= 1.7) "
          f"{'met' if speedup >= 1.7 else 'NOT MET'}; round by round: "
          + ", ".join(f"{r:.2f}x" for r in ratios))
    print(f"speed-up, 2 workers over 1 (cluster start included): {cold_one / cold_two:.2f}x")
    print(f"overhead per job, 1-worker batch over the work itself: {overhead:+.3f} s "
          f"(goal <= 0.2) {'met' if overhead <= 0.2 else 'NOT MET'}")
    print(f"per job: lipc compile serially {lipc / n:.3f} s, 1-worker batch "
          f"{cold_one / n:.3f} s with its cluster start ({cold_one / n - lipc / n:+.3f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
