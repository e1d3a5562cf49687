"""``lipc``'s start-up: how long each command takes before (and, for a compile, with) its
work, against baselines measured in the same run.

    python benchmarks/startup.py [--repeat 5] [--baseline-tree DIR] [--commands help,check,...]

Each command runs as a subprocess (``python -m lipscript.cli ...``: the interpreter, the
imports, the command), best of ``--repeat`` after one warm-up run (which fills the cache
folder: the face, the solved visemes, blink and tongue columns), the runs of every variant
interleaved so that a load on the machine falls on all of them alike. Printed per command:
wall-clock seconds and CPU seconds (user + system of the process and its children: ffmpeg,
the GL driver's threads), and the modules of note it imported (``-X importtime``, one more
run). Baselines: ``python -c pass`` (the interpreter alone) and ``python -c "import numpy"``;
with ``--baseline-tree DIR`` (a checkout of an earlier commit, e.g. ``git worktree add DIR
HEAD~3``) every command again from that tree's ``lipscript``, beside this tree's.

The compile is of a 0.5 s script (25 frames at 50 fps, 640x480, ``normal``) into an .mp4:
its figures are the start-up a user waits for plus 25 frames and the encoder's finish.
Goal (issue 24's start-up): that compile in <= 1.5 s on an idle core; ``lipc --help``,
``check`` and ``plan`` importing no GL, no SciPy and no speech library.

The machine may be shared: the CPU seconds are the steadier figure. ``PYTHONDONTWRITEBYTECODE``
(set in some CI images) makes every run compile lipscript's sources again (about 0.2 s);
the benchmark says so when it is set.
"""

from __future__ import annotations

import argparse
import os
import re
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
#: A 0.5 s script: 25 frames at 50 fps (the planner's exact period).
HALF_SECOND = "m(0.1) a(0.2) p(0.1) a(0.1)\n"
#: Libraries whose import says a command pays for more than it needs.
NOTED = ("numpy", "scipy", "scipy.sparse", "scipy.spatial", "scipy.optimize", "lark", "yaml",
         "moderngl", "PIL", "imageio_ffmpeg", "threadpoolctl", "librosa", "numba",
         "pocketsphinx", "praatio", "dask", "espeakng_loader")


def commands(folder: Path) -> dict:
    """name -> lipc arguments, on a 0.5 s script written into ``folder``."""
    script = folder / "half.lips"
    script.write_text(HALF_SECOND)
    return {
        "help": ["--help"],
        "version": ["--version"],
        "check": ["check", str(script)],
        "plan": ["plan", str(script)],
        "compile": ["compile", str(script), "-o", str(folder / "half.mp4"), "--quiet"],
    }


def run(argv: list, tree: Path | None) -> tuple:
    """(wall s, CPU s of the child and its children) of one subprocess ``argv``, its
    ``lipscript`` imported from ``tree`` (default: this one)."""
    environment = dict(os.environ)
    environment["PYTHONPATH"] = os.pathsep.join(
        [str(tree or ROOT), *filter(None, [os.environ.get("PYTHONPATH")])])
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    done = subprocess.run(argv, cwd=tree or ROOT, env=environment, stdout=subprocess.DEVNULL,
                          stderr=subprocess.PIPE, text=True)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode:
        raise SystemExit(f"{' '.join(argv)} exited with {done.returncode}:\n{done.stderr}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def imported(argv: list, tree: Path | None) -> list:
    """The :data:`NOTED` modules one run of ``argv`` imports (``-X importtime``)."""
    environment = dict(os.environ, PYTHONPATH=str(tree or ROOT))
    done = subprocess.run([argv[0], "-X", "importtime", *argv[1:]], cwd=tree or ROOT,
                          env=environment, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                          text=True)
    names = set(re.findall(r"\|\s+([\w.]+)\s*$", done.stderr, flags=re.M))
    return [name for name in NOTED if name in names]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--baseline-tree", type=Path,
                        help="a checkout of an earlier commit, measured beside this tree")
    parser.add_argument("--commands", default="help,version,check,plan,compile")
    args = parser.parse_args()
    if os.environ.get("PYTHONDONTWRITEBYTECODE") and not os.environ.get("PYTHONPYCACHEPREFIX"):
        print("note: PYTHONDONTWRITEBYTECODE is set: every run compiles lipscript's sources "
              "(set PYTHONPYCACHEPREFIX to a folder, or unset it, to measure as installed)")
    trees = [("this tree", None)]
    if args.baseline_tree is not None:
        trees.insert(0, ("baseline", args.baseline_tree.resolve()))
    python = sys.executable
    with tempfile.TemporaryDirectory() as folder:
        table = commands(Path(folder))
        variants = [("python -c pass", None, [python, "-c", "pass"]),
                    ("import numpy", None, [python, "-c", "import numpy"])]
        for name in args.commands.split(","):
            for label, tree in trees:
                variants.append((f"lipc {name} ({label})", tree,
                                 [python, "-m", "lipscript.cli", *table[name]]))
        for _, tree, argv in variants:  # warm-up: the cache folder, the OS's file cache
            run(argv, tree)
        best = {label: (float("inf"), float("inf")) for label, _, _ in variants}
        for _ in range(args.repeat):
            for label, tree, argv in variants:
                wall, cpu = run(argv, tree)
                best[label] = (min(best[label][0], wall), min(best[label][1], cpu))
        print(f"best of {args.repeat}, s (CPU: the process and its children)")
        print(f"{'':34} {'wall':>6} {'CPU':>6}  imports of note")
        for label, tree, argv in variants:
            wall, cpu = best[label]
            noted = ", ".join(imported(argv, tree)) if label.startswith("lipc") else ""
            print(f"{label:34} {wall:6.2f} {cpu:6.2f}  {noted}")


if __name__ == "__main__":
    main()
