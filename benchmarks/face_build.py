"""Default-face build time per resolution, against the thesis /o/ solve on the same face.

Prints, for ``coarse``, ``default`` and ``fine``, the node count, the cold build time of
``default_face`` (triangulation cache cleared) and the time of one thesis /o/ control
solve (FE factorisation included) on that face, and their ratio. Goals: coarse well under a
second, default a couple of seconds at most, and building the face never the expensive part
of a solve (build / solve < 1 for default).

    python benchmarks/face_build.py [--repeat 3]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))

from test_face_fe import thesis_o_targets  # noqa: E402  (the thesis's /o/ set, one source)

from lipscript.face import default_face  # noqa: E402
from lipscript.face import build_default, plane_mesh  # noqa: E402
from lipscript.fe import ShellModel  # noqa: E402


def _build(resolution: str) -> float:
    plane_mesh.canonical_mesh.cache_clear()
    build_default._build.cache_clear()
    start = time.perf_counter()
    default_face(resolution)
    return time.perf_counter() - start


def _solve(resolution: str) -> float:
    face = default_face(resolution)
    targets = thesis_o_targets(face)
    start = time.perf_counter()
    model = ShellModel(face.vertices, face.triangles, face.thickness, face.young, face.poisson)
    model.control([k[0] for k in targets], [k[1] for k in targets], list(targets.values()), face.fixed)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3, help="best of N runs")
    args = parser.parse_args()
    print(f"{'resolution':>10} {'nodes':>6} {'build s':>8} {'/o/ solve s':>11} {'build/solve':>11}")
    for resolution in ("coarse", "default", "fine"):
        build = min(_build(resolution) for _ in range(args.repeat))
        solve = min(_solve(resolution) for _ in range(args.repeat))
        nodes = default_face(resolution).skin.node_count
        print(f"{resolution:>10} {nodes:>6} {build:>8.3f} {solve:>11.3f} {build / solve:>11.2f}")


if __name__ == "__main__":
    main()
