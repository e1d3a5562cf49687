"""What the rest of the head costs and how the framing changed (issue 24).

Renders the default face's rest pose at 640x480 ``normal`` in the front, side and
three-quarter views, with the head's parts (``head``, ears, hair) and without them (the
mask alone, as the commit before the head drew it less its 4.5 cm band), in the same run,
and prints per view the triangles drawn, the CPU time per frame (this process: the calling
thread and llvmpipe's threads) and their ratio, and the mouth's scale on screen (px/cm).

    python benchmarks/head_geometry.py [--frames N]
"""

from __future__ import annotations

import argparse
import dataclasses
import resource
import time

import numpy as np

from lipscript.face import default_face
from lipscript.face.head import head_shape
from lipscript.render import Renderer

HEAD = ("head", "ear.left", "ear.right", "hair")


def cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


def px_per_cm(renderer, face) -> float:
    """Pixels per cm at the mouth, vertically (the lips' top to bottom at the midline), in
    the renderer's first camera."""
    camera = renderer._cameras[0]
    marks = face.landmarks
    points = np.array([face.vertices[marks["outer.0"]], face.vertices[marks["outer.10"]]])
    clip = np.hstack([points, np.ones((2, 1))]) @ (camera.projection_matrix @ camera.view_matrix).T
    ndc = clip[:, :2] / clip[:, 3:4]
    height = camera.viewport[3]
    return float(abs(ndc[0, 1] - ndc[1, 1]) / 2 * height / abs(points[0, 1] - points[1, 1]))


def measure(face, view: str, frames: int) -> tuple:
    with Renderer(face, size=(640, 480), view=view, quality="normal") as renderer:
        rest = face.rest_positions()
        renderer.render(rest)
        start, wall = cpu(), time.perf_counter()
        for k in range(frames):
            # A new pose each frame (the jaw's nodes nudged) so nothing is reused.
            renderer.render(rest + 1e-4 * (k % 2))
        return (renderer.triangles_drawn, 1000 * (cpu() - start) / frames,
                1000 * (time.perf_counter() - wall) / frames, px_per_cm(renderer, face))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=30)
    args = parser.parse_args()
    face = default_face()
    mask = dataclasses.replace(face, parts=tuple(p for p in face.parts if p.name not in HEAD))
    shape = head_shape(face.skin)
    outline = np.vstack([p.vertices for p in face.parts if p.name in ("head", "hair")])
    print(f"head length {shape.glabella[2] - outline[:, 2].min():.2f} cm, breadth "
          f"{np.ptp(outline[outline[:, 1] > shape.ear_top_y, 0]):.2f} cm (skull and hair)")
    print("view           | triangles mask / head | CPU ms/frame mask / head (ratio) | wall ms | mouth px/cm mask / head")
    for view in ("front", "side", "three-quarter"):
        a, b = measure(mask, view, args.frames), measure(face, view, args.frames)
        print(f"{view:14s} | {a[0]:6d} / {b[0]:6d} | {a[1]:6.1f} / {b[1]:6.1f} ({b[1] / a[1]:.2f}) "
              f"| {a[2]:5.1f} / {b[2]:5.1f} | {a[3]:5.1f} / {b[3]:5.1f}")


if __name__ == "__main__":
    main()
