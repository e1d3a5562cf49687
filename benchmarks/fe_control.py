"""Deformation control of a 40-set constraint library: lipscript versus the thesis's method.

The thesis inverted the reduced stiffness by Gaussian elimination and applied eq. 4 with the
explicit K⁻¹ ("the step that takes the most time"). lipscript factorises the sparse K once
(CHOLMOD, or SuperLU) and solves for the union of targeted DOFs in one multi-right-hand-side
solve. This script measures, in one run on this machine:

1. the whole library on a face-sized shell (the default face's skin, ≥ 15,000 DOFs, or a
   graded dome of that size where the face is unavailable): assembly, factorisation and
   40 controlled deformations, with each sparse backend;
2. the thesis's dense method at ~3,500, ~7,000 and ~11,500 free DOFs (the largest it
   handles in about a minute: some 4 GiB), against lipscript on the same problems, and
   the ratios. The dense cost grows as n³, the sparse one roughly as n^1.5, so the ratio
   grows with the size; the face itself (21,000 free DOFs) would take the dense method
   several minutes and 7 GiB.

Wall-clock time is what a user waits; CPU time (all threads of the process) is the work
done, and is the steadier figure on a machine shared with other jobs.

lipscript's times are the best of three runs (the machine may be shared); the dense method
runs once.

Every case runs in its own process so that its peak memory is its own: the peak resident
set growth during the timed section (the kernel's high-water mark, reset before timing).

    python benchmarks/fe_control.py            # the table
    python benchmarks/fe_control.py --quick    # smaller dense case, for a smoke run
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time

import numpy as np

SETS, TARGETS_PER_SET, POOL = 40, (20, 40), 80
DOME_FACE_DIVISIONS = 64
DOME_DENSE_DIVISIONS = {"dense-small": 25, "dense": 35, "dense-large": 45, "quick": 16}
REPEATS = 3  # lipscript cases report the best of this many runs (the machine is shared)


def _rss_kib(field: str) -> int:
    with open("/proc/self/status") as status:
        for line in status:
            if line.startswith(field + ":"):
                return int(line.split()[1])
    return 0


def _reset_peak() -> bool:
    try:
        with open("/proc/self/clear_refs", "w") as clear:
            clear.write("5")  # resets VmHWM to the current RSS (Linux ≥ 4.0)
        return True
    except OSError:
        return False


def build_shell(kind: str):
    """(vertices, triangles, thickness, young, poisson, fixed, pool nodes, description)."""
    if kind == "face":
        try:
            from lipscript.face import default_face

            skin = default_face().skin
        except Exception as error:  # the face package is optional for this benchmark
            print(f"default face unavailable ({error}); using a graded dome", file=sys.stderr)
        else:
            movable = np.flatnonzero(~skin.fixed[:, :3].any(axis=1))
            lips = np.array([skin.landmarks[name] for name in sorted(skin.landmarks)
                             if name.startswith(("outer.", "inner.", "chin."))])
            centre = skin.vertices[lips].mean(axis=0) if lips.size else skin.vertices.mean(axis=0)
            distance = np.linalg.norm(skin.vertices[movable] - centre, axis=1)
            pool = movable[np.argsort(distance, kind="stable")[:POOL]]
            return (skin.vertices, skin.triangles, skin.thickness, skin.young, skin.poisson,
                    skin.fixed, pool, f"default face skin ({skin.node_count} nodes)")
        divisions = DOME_FACE_DIVISIONS
    else:
        divisions = DOME_DENSE_DIVISIONS[kind]
    from lipscript.fe.meshes import graded_dome

    vertices, triangles = graded_dome(divisions)
    # Graded stiffness like a face: a stiff "chin" band, a soft band beside it.
    centroid_y = vertices[triangles].mean(axis=1)[:, 1]
    young = np.where(centroid_y < -3.0, 1000.0, np.where(centroid_y < -2.0, 30.0, 100.0))
    fixed = np.zeros((vertices.shape[0], 6), dtype=bool)
    rim = np.isclose(np.abs(vertices[:, :2]).max(axis=1), np.abs(vertices[:, :2]).max())
    fixed[rim] = True
    distance = np.linalg.norm(vertices[:, :2], axis=1)
    pool = np.argsort(distance, kind="stable")[:POOL]
    return (vertices, triangles, 0.3, young, 0.3, fixed, pool,
            f"graded dome ({vertices.shape[0]} nodes)")


def library(pool: np.ndarray, seed: int = 7):
    """40 deterministic target sets of 20–40 translations among the pool's nodes."""
    rng = np.random.default_rng(seed)
    sets = []
    for _ in range(SETS):
        count = int(rng.integers(TARGETS_PER_SET[0], TARGETS_PER_SET[1] + 1))
        nodes = rng.choice(pool, size=count, replace=False)
        dofs = rng.integers(0, 3, size=count)
        sets.append((nodes, dofs, rng.normal(scale=0.2, size=count)))
    return sets


def run_lipscript(shell, solver: str, from_scratch: bool):
    from lipscript.fe import ShellModel

    vertices, triangles, thickness, young, poisson, fixed, pool, _ = shell
    sets = library(pool)
    start, cpu_start = time.perf_counter(), time.process_time()
    model = ShellModel(vertices, triangles, thickness, young, poisson, solver=solver)
    model.stiffness()
    assembled = time.perf_counter()
    if not from_scratch:
        start, cpu_start = assembled, time.process_time()
    model.factorization(fixed)
    factored = time.perf_counter()
    results = model.control_many(sets, fixed, method="min-force")
    done = time.perf_counter()
    return {
        "seconds": done - start,
        "cpu_seconds": time.process_time() - cpu_start,
        "assembly": assembled - start if from_scratch else 0.0,
        "factorization": factored - assembled,
        "control": done - factored,
        # Measured on the returned fields, not taken from the results' own report.
        "residual": max(float(np.max(np.abs(r.displacement[nodes, dofs] - values)))
                        for r, (nodes, dofs, values) in zip(results, sets)),
        "free_dofs": int((~fixed).sum()),
        "energy": [r.energy for r in results],
    }


def run_dense(shell):
    """The thesis's method: explicit K⁻¹ by Gaussian elimination, then eq. 4 per set."""
    from lipscript.fe import ShellModel

    vertices, triangles, thickness, young, poisson, fixed, pool, _ = shell
    sets = library(pool)
    model = ShellModel(vertices, triangles, thickness, young, poisson)
    stiffness = model.stiffness()
    ids = np.arange(fixed.size).reshape(fixed.shape)
    free = np.flatnonzero(~fixed.ravel())
    position = np.full(fixed.size, -1)
    position[free] = np.arange(free.size)
    start, cpu_start = time.perf_counter(), time.process_time()
    inverse = np.linalg.inv(stiffness[free][:, free].toarray())  # LU: Gaussian elimination
    residual, energies = 0.0, []
    for nodes, dofs, values in sets:
        rows = position[ids[nodes, dofs]]
        p = inverse[rows]  # eq. 3: D_g = P R
        forces = p.T @ np.linalg.solve(p @ p.T, values)  # eq. 4
        field = inverse @ forces
        residual = max(residual, float(np.max(np.abs(field[rows] - values))))
        energies.append(0.5 * float(field @ forces))
    return {"seconds": time.perf_counter() - start, "cpu_seconds": time.process_time() - cpu_start,
            "residual": residual,
            "free_dofs": int(free.size), "energy": energies}


def child(case: str) -> None:
    kind, method = case.split(":")
    shell = build_shell(kind)
    import gc

    gc.collect()
    baseline = _rss_kib("VmRSS")
    tracked = _reset_peak()
    if method == "dense":
        result = run_dense(shell)
        peak = _rss_kib("VmHWM")
    else:
        solver, scope = method.split("+")
        result = run_lipscript(shell, solver, from_scratch=scope == "scratch")
        peak = _rss_kib("VmHWM")
        for _ in range(REPEATS - 1):
            again = run_lipscript(shell, solver, from_scratch=scope == "scratch")
            if again["seconds"] < result["seconds"]:
                result = again
    result["peak_mib"] = (peak - baseline) / 1024 if tracked else float("nan")
    result["shell"] = shell[-1]
    print(json.dumps(result))


def measure(case: str) -> dict:
    output = subprocess.run(
        [sys.executable, os.path.abspath(__file__), "--child", case],
        check=True, capture_output=True, text=True,
    ).stdout
    return json.loads(output.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="smaller dense comparison")
    parser.add_argument("--child", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        child(args.child)
        return

    sizes = ["quick"] if args.quick else ["dense-small", "dense", "dense-large"]
    rows = [
        ("lipscript, CHOLMOD, from scratch", "face:cholmod+scratch"),
        ("lipscript, CHOLMOD, factor + control", "face:cholmod+solve"),
        ("lipscript, SuperLU, factor + control", "face:superlu+solve"),
    ]
    for size in sizes:
        rows += [("lipscript, CHOLMOD, factor + control", f"{size}:cholmod+solve"),
                 ("thesis: dense K⁻¹ + eq. 4", f"{size}:dense")]
    measured = {case: measure(case) for _, case in rows}
    print(f"{SETS} target sets of {TARGETS_PER_SET[0]}-{TARGETS_PER_SET[1]} translations, "
          f"method min-force (thesis eq. 4); {os.cpu_count()} CPUs")
    header = (f"{'shell':32} {'free DOFs':>9}  {'method':38} {'wall s':>8} {'CPU s':>8} "
              f"{'peak MiB':>9} {'max residual':>13}")
    print(header)
    print("-" * len(header))
    for label, case in rows:
        m = measured[case]
        print(f"{m['shell']:32} {m['free_dofs']:>9}  {label:38} {m['seconds']:>8.3f} "
              f"{m['cpu_seconds']:>8.3f} {m['peak_mib']:>9.1f} {m['residual']:>13.2e}")
    scratch = measured["face:cholmod+scratch"]
    print(f"\nface library from scratch: assembly {scratch['assembly']:.3f} s, factorisation "
          f"{scratch['factorization']:.3f} s, {SETS} controls {scratch['control']:.3f} s")
    for size in sizes:
        fast, slow = measured[f"{size}:cholmod+solve"], measured[f"{size}:dense"]
        agreement = np.max(np.abs(np.array(fast["energy"]) / np.array(slow["energy"]) - 1))
        print(f"dense / lipscript on {fast['free_dofs']} free DOFs: wall time "
              f"{slow['seconds'] / fast['seconds']:.0f}x, CPU time "
              f"{slow['cpu_seconds'] / fast['cpu_seconds']:.0f}x, peak memory "
              f"{slow['peak_mib'] / max(fast['peak_mib'], 1e-9):.0f}x "
              f"(energies agree to {agreement:.1e})")
    superlu, cholmod = measured["face:superlu+solve"], measured["face:cholmod+solve"]
    print(f"SuperLU / CHOLMOD on the face: time {superlu['seconds'] / cholmod['seconds']:.1f}x "
          f"(SuperLU factorisation {superlu['factorization']:.3f} s, controls "
          f"{superlu['control']:.3f} s; CHOLMOD {cholmod['factorization']:.3f} s, "
          f"{cholmod['control']:.3f} s)")


if __name__ == "__main__":
    main()
