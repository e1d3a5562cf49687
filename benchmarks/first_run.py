"""A first run: the cold ``lipc compile`` of a sample, how long it is silent, and the blink solve.

    python benchmarks/first_run.py [--script samples/loop.lips] [--repeat 1] [--no-baseline]

Prints, for ``lipc compile SCRIPT`` run as a subprocess (start-up and imports included, as a
user sees it) with an empty cache folder (cold: the default face built, its visemes and
blinks solved) and then again with it filled (warm): the wall and CPU time, and the longest
time stderr stays silent (from the start to the first line, between lines, from the last
line to the exit; stderr is a pipe, so the stages write plain lines at every tenth of their
steps). Then the blink columns' solve in this process, against the baseline measured in the
same run: the solve as it was (the deformation control's min-energy solve, a compliance
column per targeted DOF, and every sample and ball vertex ray-cast at every closure
checked), its CPU time and the largest difference between the two results' columns.

Goals (issue 22): cold <= 15 s wall on two idle cores, never silent for more than 2 s; warm
<= 3 s; the columns within 1e-6 cm of the baseline's.
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))


def run_compile(script: Path, cache: Path, output: Path) -> dict:
    """One ``lipc compile`` subprocess: its wall and CPU time, s, the longest silence on
    stderr, s, and its stderr lines."""
    environment = dict(os.environ, LIPSCRIPT_CACHE_DIR=str(cache))
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    process = subprocess.Popen([sys.executable, "-m", "lipscript.cli", "compile", str(script), "-o",
                                str(output)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               text=True, env=environment)
    stamps, lines = [start], []

    def read():
        for line in process.stderr:
            stamps.append(time.perf_counter())
            lines.append(line.rstrip("\n"))

    reader = threading.Thread(target=read)
    reader.start()
    process.stdout.read()
    process.wait()
    reader.join()
    end = time.perf_counter()
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if process.returncode:
        raise SystemExit("\n".join(lines) or f"lipc compile exited with {process.returncode}")
    stamps.append(end)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return {"wall": end - start, "cpu": cpu, "silence": float(np.diff(stamps).max()), "lines": lines}


def baseline_columns(face) -> np.ndarray:
    """The blink columns solved as before this round: ``model.control_many`` (min-energy,
    a compliance column per targeted DOF) and :func:`full_deficits` at every closure."""
    from lipscript.face.parts import eyeball_centre
    from lipscript.fe import ShellModel
    from lipscript.motion import blink

    skin = face.skin
    columns = np.zeros((2, face.node_count, 3))
    nodes, half = blink.lid_targets(face, 0.5)
    _, closed = blink.lid_targets(face, 1.0)
    fixed = np.array(skin.fixed, dtype=bool)
    fixed[nodes, :3] = False
    fixed[blink.brow_nodes(face), :3] = True
    model = ShellModel(skin.vertices, skin.triangles, skin.thickness, skin.young, skin.poisson)
    v = np.asarray(skin.vertices, dtype=float)
    centres = {side: eyeball_centre(v[list(skin.chains[f"eye.{side}.rim"])]) for side in ("left", "right")}
    targets = {int(n): [half[k], closed[k]] for k, n in enumerate(nodes)}
    mirror = np.asarray(face.mirror)[: skin.node_count]
    for _ in range(blink.CORRECTION_ROUNDS):
        order = np.array(sorted(targets))
        sets = [(np.repeat(order, 3), np.tile(np.arange(3), len(order)),
                 np.array([targets[int(n)][k] for n in order]).ravel()) for k in (0, 1)]
        for k, result in enumerate(model.control_many(sets, fixed, method="min-energy")):
            columns[k, : skin.node_count] = np.asarray(result.displacement)[:, :3]
        push = np.zeros((2, skin.node_count))
        for c, (a, b) in zip(blink.CHECK_CLOSURES, blink._through_half(blink.CHECK_CLOSURES)):
            positions = v + a * columns[0, : skin.node_count] + b * columns[1, : skin.node_count]
            deficit = full_deficits(face, positions, centres, blink.MIN_TRIANGLE_CLEARANCE)
            k = 0 if c < 0.9 else 1
            push[k] = np.maximum(push[k], deficit / max((a, b)[k], 0.25))
        push = np.maximum(push, push[:, mirror])
        if not (push > 1e-5).any():
            break
        held = np.zeros(skin.node_count, dtype=bool)
        held[blink.brow_nodes(face)] = True
        for n in np.flatnonzero((push > 1e-5).any(axis=0) & ~held):
            fixed[n, :3] = False
            centre = centres["right" if v[n, 0] * centres["right"][0] > 0 else "left"]
            entry = targets.setdefault(int(n), [columns[0, n].copy(), columns[1, n].copy()])
            for k in (0, 1):
                if push[k, n] > 0:
                    out = v[n] + entry[k] - centre
                    entry[k] = entry[k] + (push[k, n] + blink.PUSH_SLACK) * out / np.linalg.norm(out)
    return np.stack([2.0 * columns[0] - 0.5 * columns[1], columns[1]])


def full_deficits(face, positions, centres, need: float, samples: int = 3) -> np.ndarray:
    """The clearance check as before this round: every sample of every skin triangle over a
    ball, and every ball vertex against all of them, ray-cast."""
    from lipscript.motion import blink

    triangles = np.asarray(face.skin.triangles)
    bary = np.array([(i, j, samples - i - j) for i in range(samples + 1) for j in range(samples + 1)
                     if i + j <= samples]) / samples
    deficit = np.zeros(face.skin.node_count)
    for side, centre in centres.items():
        ball = np.asarray(next(p for p in face.parts if p.name == f"eye.{side}").vertices, dtype=float)
        cos_reach = np.cos(np.arccos(np.clip((ball - centre)[:, 2] / np.linalg.norm(ball - centre, axis=1),
                                             -1, 1)).max())
        corner = positions[triangles] - centre
        over = np.flatnonzero((corner[..., 2] / np.linalg.norm(corner, axis=2) > cos_reach).any(axis=1))
        points = np.einsum("sk,tkj->tsj", bary, positions[triangles[over]]).reshape(-1, 3) - centre
        distance = np.linalg.norm(points, axis=1)
        radius = blink._ball_radius(face, side, centre, points / distance[:, None], miss=np.nan)
        short = np.where(np.isfinite(radius), need - (distance - radius), 0.0).reshape(len(over), -1).max(axis=1)
        bad = short > 0
        for k in range(3):
            np.maximum.at(deficit, triangles[over[bad], k], short[bad])
        offset = ball - centre
        reach = np.linalg.norm(offset, axis=1)
        skin_distance, hit = blink._farthest_hits(offset / reach[:, None], centre, positions[triangles[over]],
                                                  which=True)
        short = need - (skin_distance - reach)
        bad = (hit >= 0) & (short > 0)
        for k in range(3):
            np.maximum.at(deficit, triangles[over[hit[bad]], k], short[bad])
    return deficit


def _met(ok: bool) -> str:
    return "met" if ok else "NOT met"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--script", type=Path, default=ROOT / "samples" / "loop.lips")
    parser.add_argument("--repeat", type=int, default=1, help="cold and warm runs (best kept)")
    parser.add_argument("--no-baseline", action="store_true", help="skip the blink solve's baseline")
    args = parser.parse_args(argv)

    with tempfile.TemporaryDirectory() as folder:
        folder = Path(folder)
        cold, warm = [], []
        for k in range(args.repeat):
            cache = folder / f"cache-{k}"
            cold.append(run_compile(args.script, cache, folder / "out.mp4"))
            warm.append(run_compile(args.script, cache, folder / "out.mp4"))
        best_cold = min(cold, key=lambda r: r["wall"])
        best_warm = min(warm, key=lambda r: r["wall"])
        print(f"lipc compile {args.script.name} (best of {args.repeat}; load {os.getloadavg()[0]:.1f} "
              f"on {os.cpu_count()} cores)")
        print(f"{'':<6} {'wall s':>7} {'CPU s':>7} {'silent s':>9}")
        for name, result in (("cold", best_cold), ("warm", best_warm)):
            print(f"{name:<6} {result['wall']:>7.2f} {result['cpu']:>7.2f} {result['silence']:>9.2f}")
        print("cold run's stderr:")
        for line in best_cold["lines"]:
            print(f"  {line}")
        print(f"goal cold <= 15 s: {best_cold['wall']:.2f} s ({_met(best_cold['wall'] <= 15)}); "
              f"never silent > 2 s: {best_cold['silence']:.2f} s ({_met(best_cold['silence'] <= 2)}); "
              f"warm <= 3 s: {best_warm['wall']:.2f} s ({_met(best_warm['wall'] <= 3)})")
        if args.no_baseline:
            return 0
        os.environ["LIPSCRIPT_CACHE_DIR"] = str(folder / "cache-0")
        from lipscript.face_cache import default_face
        from lipscript.motion import blink

        face = default_face()
        blink.lid_targets(face, 0.5)  # the imports, outside the timings
        timings = {}
        for name, solve in (("now", blink._solve_columns), ("baseline", baseline_columns)):
            start = time.process_time()
            timings[name] = (solve(face), time.process_time() - start)
        difference = float(np.abs(timings["now"][0] - timings["baseline"][0]).max())
        print(f"blink columns' solve, CPU: {timings['now'][1]:.2f} s, baseline {timings['baseline'][1]:.2f} s "
              f"({timings['baseline'][1] / timings['now'][1]:.1f}x faster); largest difference "
              f"{difference:.1e} cm (goal <= 1e-6 cm: {_met(difference <= 1e-6)})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
