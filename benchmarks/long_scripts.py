"""Hours-long scripts: wall time and peak memory of each stage against a 1-minute script.

Writes speech scripts of 1 minute, 10 minutes, 1 hour and 3 hours (``--hours``) into a
temporary folder: every minute the same sentence (ARPAbet phones, about 3 s) and then a
rest ``_(...)`` that holds to the minute's end, at ``@fps 30``. Each measurement runs in a
child process (Python start-up and imports included, as a user sees it), and its peak
resident memory is the child's own (``os.wait4``'s resource usage), so one run's figures
never mix with another's. The 1-minute script is the baseline, measured in the same run.

- ``lipc plan``, ``lipc measure --fps 30`` (the table, and ``--json``, to /dev/null) and
  the motion stage (``lipscript.compiler.prepare`` and then every frame's weights, a chunk
  at a time, as the render loop reads them) of each script (``--stages`` picks some);
- ``lipc compile`` of the 1- and 10-minute scripts (``--size 160x120 --quality draft``);
- ``lipc frame --at`` the middle of a 10-hour script (``--frame-hours``);
- ``lipc check`` of ``m a(99999) m`` at 30 fps: one clear error (exit status 1).

Goals (issue 22, part 6): a 3-hour script's plan, measure and motion stage each <= 60 s
and <= 500 MB peak; a 10-minute compile's peak memory <= 1.2x a 1-minute one's.

``--memory-cap MB`` caps each child's address space (``RLIMIT_AS``), so that measuring
an old version whose memory grows with the square of the duration fails in that child
(reported as failed) instead of exhausting the machine.

    python benchmarks/long_scripts.py [--hours 3] [--frame-hours 10] [--skip-compile]
        [--stages plan measure measure-json motion]
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

#: One minute's speech: "hello world | how are you | nice to meet you" (about 3 s).
SENTENCE = ("HH AH0 L OW1 | W ER1 L D | _(0.3) HH AW1 | AA1 R | Y UW1 | _(0.3) "
            "N AY1 S | T UW0 | M IY1 T | Y UW1")
#: Goals: seconds and MB for the long stages; the compile memory ratio.
TIME_GOAL_S, MEMORY_GOAL_MB, COMPILE_RATIO_GOAL = 60.0, 500.0, 1.2

MOTION_STAGE = """
import sys
from lipscript.compiler import prepare
motion = prepare(sys.argv[1]).motion
chunks = getattr(motion, "weight_chunks", None)
if chunks is None:  # a version without chunks holds every frame's weights already
    frames = len(motion.weights)
else:
    frames = sum(len(block) for _, block in chunks())
print(frames)
"""


#: The per-script stages: name -> (label, the command for a script path).
STAGES = {
    "plan": ("plan", lambda f: lipc("plan", str(f))),
    "measure": ("measure --fps 30", lambda f: lipc("measure", "--fps", "30", str(f))),
    "measure-json": ("measure --fps 30 --json",
                     lambda f: lipc("measure", "--fps", "30", "--json", str(f))),
    "motion": ("motion (prepare + every frame)",
               lambda f: [sys.executable, "-c", MOTION_STAGE, str(f)]),
}


def speech_script(minutes: int) -> str:
    """A script of ``minutes`` minutes: a sentence a minute, a rest hold filling each."""
    from lipscript import parse, plan

    one = plan(parse(f"@fps 30\n{SENTENCE}\n_(1)\n"))
    rest = 60 - (float(one.duration) - 1)
    lines = ["@fps 30", "# a sentence a minute, the rest of each minute a hold"]
    lines += [f"{SENTENCE}\n_({rest:.2f})" for _ in range(minutes)]
    return "\n".join(lines) + "\n"


def run(args, cap_mb=None, stdout=subprocess.DEVNULL):
    """(wall s, peak RSS MB, exit status, stderr tail, CPU s) of a child ``args`` (its CPU
    time, user and system, is the figure to compare on a machine shared with other work)."""
    def limit():
        if cap_mb:
            size = int(cap_mb * 2**20)
            resource.setrlimit(resource.RLIMIT_AS, (size, size))

    err = tempfile.TemporaryFile()
    start = time.perf_counter()
    child = subprocess.Popen(args, stdout=stdout, stderr=err, preexec_fn=limit)
    _, status, usage = os.wait4(child.pid, 0)
    wall = time.perf_counter() - start
    child.returncode = os.waitstatus_to_exitcode(status)
    err.seek(0)
    tail = err.read().decode(errors="replace").strip().splitlines()[-1:] or [""]
    return wall, usage.ru_maxrss / 1024, child.returncode, tail[0], usage.ru_utime + usage.ru_stime


def lipc(*args):
    return [sys.executable, "-m", "lipscript.cli", *args]


def report(name, figures, baseline=None, goals=None):
    wall, peak, status, tail, cpu = figures
    line = f"{name:<34} {wall:8.1f} s {peak:8.0f} MB {cpu:8.1f} s"
    if baseline is not None:
        line += f"   x{wall / baseline[0]:6.2f} time  x{peak / baseline[1]:5.2f} memory"
    if status != 0:
        line += f"   FAILED (exit {status}: {tail[:80]})"
    elif goals:
        ok = wall <= goals[0] and peak <= goals[1]
        line += "   goal met" if ok else f"   goal MISSED (<= {goals[0]:g} s, <= {goals[1]:g} MB)"
    print(line, flush=True)
    return figures


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--hours", type=float, nargs="+", default=[1, 3],
                        help="long scripts to measure, hours (default 1 3)")
    parser.add_argument("--frame-hours", type=float, default=10,
                        help="the script lipc frame is measured on, hours (0: skip)")
    parser.add_argument("--skip-compile", action="store_true")
    parser.add_argument("--memory-cap", type=float, metavar="MB",
                        help="cap each child's address space (for old versions)")
    parser.add_argument("--stages", nargs="+", choices=list(STAGES), default=list(STAGES),
                        help="the per-script stages to measure (default: all)")
    args = parser.parse_args()
    cap = args.memory_cap
    with tempfile.TemporaryDirectory() as folder:
        folder = Path(folder)
        scripts = {}
        for minutes in sorted({1, 10, *(round(60 * h) for h in args.hours)}):
            scripts[minutes] = folder / f"speech-{minutes}min.lips"
            scripts[minutes].write_text(speech_script(minutes))
        print(f"{'stage':<34} {'wall':>10} {'peak RSS':>11} {'CPU':>10}")
        # Warm the caches (face, library, blinks) so that no figure includes a solve.
        run(lipc("measure", str(scripts[1])), cap)
        long_minutes = [round(60 * h) for h in args.hours]
        for stage, command in (STAGES[name] for name in args.stages):
            base = report(f"{stage}, 1 min", run(command(scripts[1]), cap))
            for minutes in long_minutes:
                goals = (TIME_GOAL_S, MEMORY_GOAL_MB) if minutes >= 180 else None
                report(f"{stage}, {minutes / 60:g} h", run(command(scripts[minutes]), cap), base, goals)
        if not args.skip_compile:
            out = folder / "out.mp4"
            figures = {}
            for minutes in (1, 10):
                figures[minutes] = report(
                    f"compile, {minutes} min", run(lipc("compile", str(scripts[minutes]), "-o", str(out),
                                                        "--size", "160x120", "--quality", "draft"), cap),
                    figures.get(1))
            ratio = figures[10][1] / figures[1][1]
            verdict = "goal met" if ratio <= COMPILE_RATIO_GOAL else "goal MISSED"
            print(f"compile peak memory, 10 min / 1 min: x{ratio:.2f} (<= {COMPILE_RATIO_GOAL}: {verdict})")
        if args.frame_hours:
            minutes = round(60 * args.frame_hours)
            path = folder / f"speech-{minutes}min.lips"
            path.write_text(speech_script(minutes))
            report(f"frame --at middle, {args.frame_hours:g} h",
                   run(lipc("frame", str(path), "--at", str(30 * minutes), "--size", "160x120",
                            "-o", str(folder / "still.png")), cap))
        big = folder / "big.lips"
        big.write_text("@fps 30\nm a(99999) m\n")
        check = subprocess.run(lipc("check", str(big)), capture_output=True, text=True)
        first = (check.stderr.strip().splitlines() or [""])[0]
        print(f"check 'm a(99999) m': exit {check.returncode}: {first}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
