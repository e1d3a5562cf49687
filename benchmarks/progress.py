"""What counting a render's frames costs: the progress bar's time per frame.

Prints, for ``--frames`` items passed through :func:`lipscript.progress.progress` under a
command's :class:`~lipscript.progress.StderrReporter` (plain lines into a log, and a tqdm
bar at a terminal, both into memory), the time per item against the same loop without
progress (the baseline, measured in the same run, best of ``--repeat``).

Goal (issue 22): under 20 µs a frame either way, against the 3 to 50 ms a frame takes to
render and encode, so the bar never shows in a compile's time.

    python benchmarks/progress.py [--frames 20000] [--repeat 3]
"""

from __future__ import annotations

import argparse
import io
import time


class _Terminal(io.StringIO):
    def isatty(self):
        return True


def per_item(run, frames: int, repeat: int) -> float:
    """The best time of ``run(frames)`` over ``repeat`` runs, per item, s."""
    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        run(frames)
        best = min(best, time.perf_counter() - start)
    return best / frames


def main() -> None:
    from lipscript.progress import StderrReporter, progress, reporting

    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--frames", type=int, default=20000)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()

    def bare(frames):
        for _ in range(frames):
            pass

    def counted(stream):
        def run(frames):
            with reporting(StderrReporter(stream)):
                for _ in progress(range(frames), frames, label="compiling"):
                    pass
        return run

    baseline = per_item(bare, args.frames, args.repeat)
    print(f"{args.frames} frames, best of {args.repeat}")
    print(f"  no progress (baseline)   {baseline * 1e6:8.3f} µs/frame")
    for name, stream in (("plain lines (a log)", io.StringIO()),
                         ("tqdm bar (a terminal)", _Terminal())):
        cost = per_item(counted(stream), args.frames, args.repeat)
        print(f"  {name:<24} {cost * 1e6:8.3f} µs/frame  (+{(cost - baseline) * 1e6:.3f} µs)")


if __name__ == "__main__":
    main()
