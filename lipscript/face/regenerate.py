"""Regenerate the default face's shipped half meshes: ``python -m lipscript.face.regenerate``.

A development step (it needs Shewchuk's Triangle, the ``triangle`` package, which is not a
runtime dependency): run it after changing the anatomy's outline, lids, lip chains or the
gradings, look at the face, and commit the new ``data/half-*.npz`` files.

``python -m lipscript.face.regenerate --check`` writes nothing: it triangulates every
resolution on this machine and compares the result exactly with the shipped data, one line
per resolution, exit status 1 if any differs. Triangle's floating-point output depends on
the CPU (the same inputs gave 4,723 nodes on one machine and 4,677 on another), so a
difference on a machine other than the one that made the data is expected; the test suite
checks the data's inputs and properties instead (``tests/test_face_mesh_data.py``).
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

from .plane_mesh import RESOLUTIONS, half_mesh_path, load_half, triangulate_half, write_half


def differences(resolution: str) -> list[str]:
    """How the shipped half mesh of ``resolution`` differs from this machine's
    triangulation of it (empty when they are identical)."""
    points, triangles, sets = triangulate_half(RESOLUTIONS[resolution])
    shipped_points, shipped_triangles, shipped_sets = load_half(resolution)
    found = []
    if shipped_points.shape != points.shape or shipped_triangles.shape != triangles.shape:
        found.append(f"{len(shipped_points)} nodes and {len(shipped_triangles)} triangles shipped, "
                     f"{len(points)} and {len(triangles)} made here")
    else:
        if not np.array_equal(shipped_points, points):
            moved = np.abs(shipped_points - points).max()
            found.append(f"node positions differ by up to {moved:.3g} cm")
        if not np.array_equal(shipped_triangles, triangles):
            found.append(f"{int((shipped_triangles != triangles).any(axis=1).sum())} triangles differ")
    if sorted(shipped_sets) != sorted(sets):
        found.append(f"node sets {sorted(shipped_sets)} shipped, {sorted(sets)} made here")
    else:
        found.extend(f"node set '{name}' differs" for name in sorted(sets)
                     if not np.array_equal(shipped_sets[name], np.asarray(sets[name])))
    return found


def check() -> int:
    """Print one line per resolution; 1 if any shipped mesh differs from this machine's."""
    status = 0
    for resolution in RESOLUTIONS:
        name = half_mesh_path(resolution).name
        found = differences(resolution)
        if found:
            status = 1
            print(f"{name}: differs from this machine's triangulation: {'; '.join(found)}")
        else:
            print(f"{name}: identical to this machine's triangulation")
    return status


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m lipscript.face.regenerate",
                                     description="Remake the default face's shipped half meshes.")
    parser.add_argument("--check", action="store_true",
                        help="write nothing; compare the shipped meshes exactly with this "
                             "machine's triangulation (exit status 1 if any differs)")
    args = parser.parse_args(argv)
    if args.check:
        return check()
    for resolution in RESOLUTIONS:
        print(write_half(resolution))
    return 0


if __name__ == "__main__":
    sys.exit(main())
