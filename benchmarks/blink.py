"""Blinks on the default face: how much eyeball shows through the lids, how far the brow
moves, and whether the lids ever cut into the balls.

    python benchmarks/blink.py [--strip PATH] [--size W H]

Renders the face at blink closures 0, 25, 50, 75 and 100 % (the weights a compiled frame
gives those closures, :func:`lipscript.motion.blink.weights`) in the front, side and
three-quarter views at 1280x720, with and without the eyeball parts: a pixel where the two
frames differ (:data:`EYEBALL_PIXEL_CHANGE`) is eyeball seen. Prints, per view, the visible
eyeball's pixel count at each closure; then the brow's largest displacement over the blink
(:func:`lipscript.motion.blink.brow_nodes`) and the lids' worst clearance in front of the
drawn balls (:func:`lipscript.motion.blink.lid_clearance`, every lid triangle against the
ball's triangles) over a finely sampled closure, and each goal met or not. With --strip,
writes a close-up strip of the eye (one row per view, one column per closure) as PNG.
Figures are for whatever machine runs it; nothing here is timed.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

VIEWS = ("front", "side", "three-quarter")
PHASES = (0.0, 0.25, 0.5, 0.75, 1.0)
SIZE = (1280, 720)
#: A pixel shows eyeball when drawing the face without the balls changes it by more than
#: this (of 255, in any channel): above the anti-aliasing's rounding along a lid's edge,
#: far below the contrast of sclera or iris against what lies behind them (the head's
#: inside, the background).
EYEBALL_PIXEL_CHANGE = 12
#: Goals: the brow's largest displacement during a blink, cm; the lids' clearance in front
#: of the ball's surface, cm (at least 0: never inside).
BROW_LIMIT_CM = 0.05


#: In profile the lateral canthus lies 1-1.5 cm behind the corneal apex (adult faces).
CANTHUS_GOAL_CM = (1.0, 1.5)


def triangles_drawn(face) -> int:
    """Triangles the renderer draws per view for ``face``."""
    from lipscript.render.scene import build_scene

    return build_scene(face).triangle_count


def lash_triangles(face) -> int:
    return sum(len(p.triangles) for p in face.parts if p.name.startswith("lashes."))


def canthus_behind_cornea(face, side="right") -> float:
    """cm: how far (in z) the outer eye corner lies behind the near eyeball's corneal apex
    (the front of its iris and pupil, drawn on the cornea)."""
    from lipscript.face.parts import IRIS, IRIS_RIM, PUPIL

    ball = next(p for p in face.parts if p.name == f"eye.{side}")
    dark = np.array([IRIS, IRIS_RIM, PUPIL])
    iris = (np.abs(ball.colors[:, None, :] - dark[None]).max(axis=2) < 1e-9).any(axis=1)
    apex = ball.vertices[iris, 2].max()
    return float(apex - face.vertices[face.landmarks[f"eye.{side}.outer"], 2])


def without_eyeballs(face):
    """The face with its eyeball parts left out (the lids and everything else stay)."""
    return replace(face, parts=tuple(p for p in face.parts if not p.name.startswith("eye.")))


def blink_poses(face, columns, phases=PHASES) -> dict:
    """{closure: (N, 3) positions} of the face at each closure (0 open .. 1 shut)."""
    from lipscript.motion import blink

    rest = face.rest_positions()
    w = blink.weights(np.asarray(phases, dtype=float))
    return {float(c): rest + np.tensordot(w[k], columns, axes=1) for k, c in enumerate(phases)}


def _project(camera, points, size):
    """(k, 2) pixel coordinates (x right, y down) of ``points`` (k, 3) cm."""
    clip = np.c_[points, np.ones(len(points))] @ camera.view_matrix.T @ camera.projection_matrix.T
    ndc = clip[:, :2] / clip[:, 3:]
    x0, y0, w, h = camera.viewport
    return np.c_[x0 + (ndc[:, 0] + 1) / 2 * w, size[1] - (y0 + (ndc[:, 1] + 1) / 2 * h)]


def eye_box(face, camera, size, side="right", pad=0.6):
    """(x0, y0, x1, y1) pixels: the eye region of ``side`` (its eyeball and the lids, with
    ``pad`` cm about them) in ``camera``'s frame."""
    ball = next(p for p in face.parts if p.name == f"eye.{side}")
    rim = face.vertices[list(face.skin.chains[f"eye.{side}.rim"])]
    points = np.vstack([rim, ball.vertices])
    low, high = points.min(axis=0) - pad, points.max(axis=0) + pad
    corners = np.array([[x, y, z] for x in (low[0], high[0]) for y in (low[1], high[1]) for z in (low[2], high[2])])
    pixels = _project(camera, corners, size)
    x0, y0 = np.floor(pixels.min(axis=0)).astype(int)
    x1, y1 = np.ceil(pixels.max(axis=0)).astype(int)
    return max(x0, 0), max(y0, 0), min(x1, size[0]), min(y1, size[1])


def visible_eyeball(face, columns, views=VIEWS, phases=PHASES, size=SIZE, keep_frames=False) -> dict:
    """{(view, closure): pixel count} of eyeball seen (the frame with the balls against the
    one without them); with ``keep_frames``, also {(view, closure): (frame, mask)} cropped to
    the near eye's box, under the key "frames"."""
    from lipscript.render import Renderer

    bare = without_eyeballs(face)
    poses = blink_poses(face, columns, phases)
    counts, frames = {}, {}
    for view in views:
        with Renderer(face, size=size, view=view) as renderer, Renderer(bare, size=size, view=view) as other:
            # The side and three-quarter views look from +x: the near eye is the one at +x.
            near = max(("left", "right"), key=lambda s: face.vertices[face.landmarks[f"eye.{s}.outer"], 0])
            box = eye_box(face, renderer._cameras[0], size, near if view != "front" else "right")
            for closure, positions in poses.items():
                image = renderer.render(positions)
                change = np.abs(image.astype(int) - other.render(positions).astype(int)).max(axis=2)
                seen = change > EYEBALL_PIXEL_CHANGE
                counts[(view, closure)] = int(seen.sum())
                if keep_frames:
                    x0, y0, x1, y1 = box
                    frames[(view, closure)] = (image[y0:y1, x0:x1], seen[y0:y1, x0:x1])
    if keep_frames:
        counts["frames"] = frames
    return counts


def write_strip(frames, path: Path, views=VIEWS, phases=PHASES, cell_height=260):
    """One row per view, one column per closure: the near eye close up, each crop scaled to
    ``cell_height`` pixels high (nearest neighbour, so single pixels stay visible)."""
    from PIL import Image, ImageDraw

    from lipscript.atomic import atomic_path

    rows = []
    for view in views:
        cells = []
        for c in phases:
            image, _ = frames[(view, c)]
            h, w = image.shape[:2]
            scale = cell_height / h
            cells.append(Image.fromarray(image).resize((max(1, round(w * scale)), cell_height), Image.NEAREST))
        rows.append(cells)
    width = max(sum(c.width for c in row) + 4 * (len(row) - 1) for row in rows)
    label = 22
    sheet = Image.new("RGB", (width + 120, len(rows) * (cell_height + label) + label), (255, 255, 255))
    draw = ImageDraw.Draw(sheet)
    for j, c in enumerate(phases):
        draw.text((120 + j * (width // len(phases)) + 4, 4), f"{round(100 * c)} % shut", fill=(0, 0, 0))
    for i, (view, row) in enumerate(zip(views, rows)):
        y = label + i * (cell_height + label)
        draw.text((4, y + cell_height // 2), view, fill=(0, 0, 0))
        x = 120
        for cell in row:
            sheet.paste(cell, (x, y))
            x += cell.width + 4
    path = Path(path)
    with atomic_path(path) as temporary:
        sheet.save(temporary, format="PNG")
    return path


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--strip", type=Path, help="write the close-up strip (PNG) here")
    parser.add_argument("--size", type=int, nargs=2, default=SIZE, metavar=("W", "H"))
    args = parser.parse_args(argv)

    from lipscript.face import default_face
    from lipscript.motion import blink

    face = default_face()
    columns = blink.blink_basis(face)
    result = visible_eyeball(face, columns, size=tuple(args.size), keep_frames=bool(args.strip))
    print(f"visible eyeball, pixels at {args.size[0]}x{args.size[1]} (closure 0 / 25 / 50 / 75 / 100 %)")
    print("view | " + " | ".join(f"{round(100 * c)} %" for c in PHASES) + " | falls monotonically")
    print(" | ".join(["---"] * (len(PHASES) + 2)))
    shut_ok, falls_ok = True, True
    for view in VIEWS:
        counts = [result[(view, c)] for c in PHASES]
        falls = all(b <= a for a, b in zip(counts, counts[1:]))
        shut_ok &= counts[-1] == 0
        falls_ok &= falls
        print(f"{view} | " + " | ".join(str(n) for n in counts) + f" | {'yes' if falls else 'no'}")
    if args.strip:
        write_strip(result["frames"], args.strip)
        print(f"wrote {args.strip}")
    print()
    print(f"triangles drawn per view: {triangles_drawn(face)} (the lashes: {lash_triangles(face)})")
    behind = canthus_behind_cornea(face)
    print(f"lateral canthus behind the corneal apex (the pupil's point on the cornea): {behind:.2f} cm "
          f"(goal {CANTHUS_GOAL_CM[0]}-{CANTHUS_GOAL_CM[1]})")
    fine = np.linspace(0.0, 1.0, 41)
    brow = blink.brow_motion(face, columns, fine)
    clearance = blink.lid_clearance(face, columns, fine)
    print()
    print(f"brow's largest displacement over a blink: {brow:.4f} cm (goal <= {BROW_LIMIT_CM})")
    print(f"lids' worst clearance in front of the balls: {10 * clearance:.3f} mm (goal >= 0)")
    print()
    for goal, met in (("0 visible eyeball pixels shut, every view", shut_ok),
                      ("visible eyeball falls monotonically", falls_ok),
                      (f"brow moves <= {BROW_LIMIT_CM} cm", brow <= BROW_LIMIT_CM),
                      ("lids never inside the balls", clearance >= 0.0),
                      (f"lateral canthus {CANTHUS_GOAL_CM[0]}-{CANTHUS_GOAL_CM[1]} cm behind the corneal apex",
                       CANTHUS_GOAL_CM[0] <= behind <= CANTHUS_GOAL_CM[1])):
        print(f"{'met' if met else 'NOT MET'}: {goal}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
