"""The mouth as drawn: teeth behind closed lips, the inside of an open mouth, and the cost.

    python benchmarks/mouth.py [--frames N] [--images DIR]

Prints, on the default face and library, against a baseline measured in the same run (the
face without the inside this work added: no lip linings, no palate):

- tooth pixels (an identification pass, :class:`lipscript.render.masks.PartPixels`) at rest,
  in the p/b/m closure (``PP`` and ``PP.start``) and with the lips 0.3 mm apart, in the
  front, side and three-quarter views at 640x480 and 1280x720 (goal: 0 whenever the lips are
  at most 0.03 cm apart);
- in /a/ at 1280x720 (front and three-quarter): the inside's pixels (``mouth.*``: the cavity,
  palate and linings), their mean RGB and the share darker than RGB 20,20,20 in every
  channel (goal: at most 15 % in front);
- triangles drawn and CPU ms per frame (the whole process, all threads; 640x480 front,
  ``normal``) over ``--frames`` frames alternating /a/ and rest.

``--images DIR`` writes DIR/mouth-before-after.png: 1280x720 close-ups (front and
three-quarter) of rest and /a/, the baseline above the face as it is (docs/face.md).
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from lipscript.compiler import solve  # noqa: E402
from lipscript.face import default_face  # noqa: E402
from lipscript.render import Renderer  # noqa: E402
from lipscript.render.masks import PartPixels  # noqa: E402

VIEWS = ("front", "side", "three-quarter")
SIZES = ((640, 480), (1280, 720))
#: The parts this work added (left out for the baseline).
ADDED = ("mouth.lining.", "mouth.palate")


def baseline(face):
    return replace(face, parts=tuple(p for p in face.parts if not p.name.startswith(ADDED)))


def hairline_gap(face, gap: float) -> np.ndarray:
    """Rest positions with the lower lip (fading out 1.5 cm below the slit) moved down ``gap`` cm."""
    rest = face.rest_positions()
    skin = rest[: face.skin.node_count]
    share = np.clip(1.0 + skin[:, 1] / 1.5, 0.0, 1.0) * ((skin[:, 1] < 0.0) & (np.abs(skin[:, 0]) < 3.2))
    positions = rest.copy()
    positions[: face.skin.node_count, 1] -= gap * share
    return positions


def tooth_pixels(face, poses: dict) -> dict:
    """{(view, size): {pose: tooth pixels}}."""
    out = {}
    for size in SIZES:
        for view in VIEWS:
            with PartPixels(face, ("teeth.",), size=size, view=view) as find:
                out[(view, size)] = {name: int(find(p).sum()) for name, p in poses.items()}
    return out


def inside(face, positions, view: str, size=(1280, 720)) -> dict:
    with Renderer(face, size=size, view=view) as renderer:
        frame = renderer.render(positions)
    with PartPixels(face, ("mouth.",), size=size, view=view) as find:
        mask = find(positions)
    pixels = frame[mask].astype(float)
    return {"pixels": int(mask.sum()), "mean": pixels.mean(axis=0), "dark": float((pixels < 20).all(axis=1).mean())}


def cost(face, poses: list, frames: int) -> tuple:
    """(triangles drawn, CPU ms per frame) at 640x480 front."""
    with Renderer(face, size=(640, 480), view="front") as renderer:
        renderer.render(poses[0])
        start = time.process_time()
        for k in range(frames):
            renderer.render(poses[k % len(poses)])
        spent = time.process_time() - start
        triangles = renderer._scene.triangle_count
    return triangles, 1000.0 * spent / frames


def close_ups(faces: dict, poses: dict, path: Path) -> None:
    from PIL import Image

    cell = (480, 288)
    sheet = Image.new("RGB", (cell[0] * 2 * len(poses), cell[1] * len(faces)), (20, 20, 24))
    any_face = next(iter(faces.values()))
    lm = any_face.landmarks
    mouth = 0.5 * (any_face.vertices[lm["inner.0"]] + any_face.vertices[lm["inner.11"]]) + (0.0, -0.3, 0.0)
    for row, face in enumerate(faces.values()):
        for v, view in enumerate(("front", "three-quarter")):
            with Renderer(face, size=(1280, 720), view=view) as renderer:
                camera = renderer._cameras[0]
                clip = np.r_[mouth, 1.0] @ camera.view_matrix.T @ camera.projection_matrix.T
                x = (clip[0] / clip[3] + 1) / 2 * 1280
                y = 720 - (clip[1] / clip[3] + 1) / 2 * 720
                box = (int(x - 130), int(y - 78), int(x + 130), int(y + 78))
                for k, positions in enumerate(poses.values()):
                    image = Image.fromarray(renderer.render(positions)).crop(box).resize(cell, Image.LANCZOS)
                    sheet.paste(image, ((2 * k + v) * cell[0], row * cell[1]))
    path.parent.mkdir(parents=True, exist_ok=True)
    sheet.save(path)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=40)
    parser.add_argument("--images", type=Path)
    args = parser.parse_args(argv)
    face = default_face()
    solved = solve(face)
    faces = {"baseline": baseline(face), "now": face}
    closed = {"rest": face.rest_positions(), "PP": solved.positions("PP"),
              "PP.start": solved.positions("PP", "start"), "gap 0.3 mm": hairline_gap(face, 0.025)}
    print("tooth pixels (rest / PP / PP.start / lips 0.3 mm apart):")
    counts = {key: tooth_pixels(f, closed) for key, f in faces.items()}
    for view, size in counts["now"]:
        line = "  ".join(f"{key} " + " / ".join(str(c) for c in counts[key][(view, size)].values()) for key in faces)
        print(f"  {view:>13} {size[0]}x{size[1]}: {line}")
    worst = max(max(c.values()) for c in counts["now"].values())
    print(f"  goal 0 tooth pixels behind closed lips: {'met' if worst == 0 else 'NOT met'} (worst {worst})")
    aa = solved.positions("aa")
    for view in ("front", "three-quarter"):
        for key, f in faces.items():
            m = inside(f, aa, view)
            print(f"/a/ {view} 1280x720 {key}: inside {m['pixels']} px, mean RGB "
                  f"{', '.join(f'{c:.0f}' for c in m['mean'])}, darker than 20,20,20: {100 * m['dark']:.1f} %")
    for key, f in faces.items():
        triangles, ms = cost(f, [aa, face.rest_positions()], args.frames)
        print(f"cost {key}: {triangles} triangles, {ms:.1f} CPU ms/frame (640x480 front, normal)")
    if args.images:
        close_ups(faces, {"rest": face.rest_positions(), "aa": aa}, args.images / "mouth-before-after.png")
        print(f"wrote {args.images / 'mouth-before-after.png'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
