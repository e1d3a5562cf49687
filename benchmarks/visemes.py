"""The viseme library on the default face: its measured goals, and the cost of solving it.

    python benchmarks/visemes.py [--sheet DIR]

Prints, per pose of the library, the jaw's angle and lower-incisor opening, the lip
opening, width and protrusion, the front view's aperture (width x height), the lips'
height against rest, the worst contact depth, whether the tongue's tip shows, and the
tongue tip's distance from the lower incisors; then the issue's goals, each met or not, the
teeth's span across each open vowel's mouth opening (:func:`teeth_spans`) and what fills the
opening beyond the teeth (:func:`beyond_teeth`: the cavity, its lit lining, tongue, gums), and
the library's solve time against the FE engine solving every pose's targets at once (the
baseline, measured in the same run). With --sheet, writes ``visemes.png`` to DIR: every
pose in front, side and three-quarter view, mouth close-ups (docs/face.md).
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

VIEWS = ("front", "side", "three-quarter")
VOWELS = ("aa", "E", "ih", "oh", "ou")
#: The views and frame sizes the teeth's span across the opening is measured in.
SPAN_VIEWS = ("front", "three-quarter")
SPAN_SIZES = ((640, 480), (1280, 720))
#: A pixel shows a tooth when drawing the face without its crowns changes it by more than
#: this (of 255, in any channel): far above the anti-aliasing's rounding, far below the
#: contrast of enamel against the dark of the mouth.
TOOTH_PIXEL_CHANGE = 24


def label_of(key) -> str:
    name, state = key
    return f"{name}.{state}" if state else name


def write_sheet(face, solved, path: Path, cell=(200, 150), columns=2):
    """Mouth close-ups of every pose in the three views, ``columns`` poses a row."""
    from PIL import Image, ImageDraw

    from lipscript.render import Renderer

    size = (1280, 960)
    lm = face.landmarks
    mouth = 0.5 * (face.vertices[lm["inner.0"]] + face.vertices[lm["inner.11"]]) + (0.0, -0.5, 0.0)
    crops = {}
    for view in VIEWS:
        with Renderer(face, size=size, view=view) as renderer:
            camera = renderer._cameras[0]
            # In profile the lips are the front edge: look a little behind them.
            centre = mouth - (0.0, 0.0, 1.0 if view == "side" else 0.0)
            clip = np.r_[centre, 1.0] @ camera.view_matrix.T @ camera.projection_matrix.T
            x = (clip[0] / clip[3] + 1) / 2 * size[0]
            y = size[1] - (clip[1] / clip[3] + 1) / 2 * size[1]
            box = (int(x - 2 * cell[0] / 2 * 1.4), int(y - 2 * cell[1] / 2 * 1.4),
                   int(x + 2 * cell[0] / 2 * 1.4), int(y + 2 * cell[1] / 2 * 1.4))
            for key in solved.keys:
                image = Image.fromarray(renderer.render(solved.positions(*key))).crop(box)
                crops[(label_of(key), view)] = image.resize(cell, Image.LANCZOS)
    labels = [label_of(key) for key in solved.keys]
    rows = -(-len(labels) // columns)
    sheet = Image.new("RGB", (columns * len(VIEWS) * cell[0], rows * cell[1]), (20, 20, 24))
    draw = ImageDraw.Draw(sheet)
    for k, label in enumerate(labels):
        row, column = divmod(k, columns)
        for v, view in enumerate(VIEWS):
            origin = ((column * len(VIEWS) + v) * cell[0], row * cell[1])
            sheet.paste(crops[(label, view)], origin)
        draw.text((column * len(VIEWS) * cell[0] + 6, row * cell[1] + 4), label, fill=(255, 230, 80))
    path.parent.mkdir(parents=True, exist_ok=True)
    sheet.save(path)
    return path


def without_parts(face, prefixes):
    """The face with the render parts whose names start with any of ``prefixes`` left out."""
    from dataclasses import replace

    return replace(face, parts=tuple(p for p in face.parts if not p.name.startswith(tuple(prefixes))))


def without_teeth(face):
    """The face with its crowns left out (the gums, tongue and cavity stay)."""
    return without_parts(face, ("teeth.",))


#: The parts seen through an open mouth (with the tongue): what fills the opening. The lips'
#: inner faces (``mouth.lining.*``) are the lips': where the lips meet they show as their seam.
INTERIOR_PARTS = ("teeth.", "gum.", "mouth.cavity", "mouth.palate")
#: A cavity pixel whose red exceeds this (of 255) shows the mouth's lit lining, not its dark.
LINING_RED = 60
#: A colour no part of the mouth has, for the tongue in the frame that finds it.
MARKER = np.array([0.0, 1.0, 0.0])


def _interior_faces(face) -> dict:
    """The face variants whose frames, against the face's own, find each part: a pixel
    belongs to a part where leaving it out (or, for the tongue, recolouring it) changes it."""
    from dataclasses import replace

    marked_tongue = replace(face.tongue, colors=np.tile(MARKER, (face.tongue.node_count, 1)))
    return {
        "teeth": without_teeth(face),
        "gums": without_parts(face, ("gum.",)),
        "tongue": replace(face, tongue=marked_tongue),
        "interior": replace(without_parts(face, INTERIOR_PARTS), tongue=marked_tongue),
    }


def opening_fill(face, renderers, positions) -> dict:
    """Per-pixel masks ((h, w) bool) of what shows through the mouth in one frame: ``teeth``,
    ``gums``, ``tongue``, ``cavity`` (the rest of the inside: the dark of the mouth, the
    cheeks' and lips' inner walls), ``lining`` (the part of the cavity seen lit, red above
    :data:`LINING_RED`) and ``opening`` (all of them). ``renderers`` maps
    ``face`` and each :func:`_interior_faces` key to a renderer of the same view and size."""
    frame = renderers["face"].render(positions).astype(int)

    def changed(key):
        return np.abs(frame - renderers[key].render(positions).astype(int)).max(axis=2) > TOOTH_PIXEL_CHANGE

    masks = {key: changed(key) for key in ("teeth", "gums", "tongue", "interior")}
    opening = masks.pop("interior") | masks["tongue"] | masks["teeth"] | masks["gums"]
    masks["gums"] &= ~masks["teeth"]
    masks["tongue"] &= ~(masks["teeth"] | masks["gums"])
    masks["cavity"] = opening & ~(masks["teeth"] | masks["gums"] | masks["tongue"])
    masks["lining"] = masks["cavity"] & (frame[..., 0] > LINING_RED)
    masks["opening"] = opening
    return masks


def teeth_span(masks) -> float:
    """The share of the mouth opening's width, as the view sees it (the extent of the pixel
    columns through which any of the mouth's inside shows), that lies between the first and
    the last column in which a tooth shows."""
    columns = np.flatnonzero(masks["opening"].any(axis=0))
    seen = np.flatnonzero((masks["teeth"] & masks["opening"]).any(axis=0))
    if len(seen) == 0 or len(columns) == 0:
        return 0.0
    return float((seen.max() - seen.min() + 1) / (columns.max() - columns.min() + 1))


def beyond_teeth(masks) -> dict:
    """What fills the opening outside the columns where teeth show: share of those pixels
    per part (``tongue``, ``gums``, ``cavity``; ``lining``, the lit share of the cavity), and
    how many there are (``pixels``)."""
    seen = np.flatnonzero(masks["teeth"].any(axis=0))
    outside = np.ones(masks["opening"].shape[1], dtype=bool)
    if len(seen):
        outside[seen.min():seen.max() + 1] = False
    pixels = masks["opening"] & outside[None, :]
    total = int(pixels.sum())
    shares = {key: float((masks[key] & pixels).sum() / total) if total else 0.0 for key in ("tongue", "gums", "cavity", "lining")}
    return {**shares, "pixels": total}


def teeth_spans(face, poses, views=SPAN_VIEWS, sizes=SPAN_SIZES, fill=None) -> dict:
    """{(pose name, view, size): span} for ``poses`` {name: (N, 3) positions}: how far across
    the mouth opening teeth show (:func:`teeth_span`). A pixel shows a part of the mouth when
    the frame drawn without it differs there (:data:`TOOTH_PIXEL_CHANGE`): whatever its
    shading, and never a bright lip highlight. ``fill``, a dict, receives
    :func:`beyond_teeth` per key."""
    from contextlib import ExitStack

    from lipscript.render import Renderer

    variants = {"face": face, **_interior_faces(face)}
    spans = {}
    for view in views:
        for size in sizes:
            with ExitStack() as stack:
                renderers = {key: stack.enter_context(Renderer(variant, size=size, view=view))
                             for key, variant in variants.items()}
                for name, positions in poses.items():
                    masks = opening_fill(face, renderers, positions)
                    spans[(name, view, size)] = teeth_span(masks)
                    if fill is not None:
                        fill[(name, view, size)] = beyond_teeth(masks)
    return spans


def measure(face, solved):
    from trimesh.triangles import closest_point

    from lipscript.face.contact import Contacts
    from lipscript.measure import aperture, lip_shape

    contacts = Contacts(face)
    rest = face.rest_positions()
    marks = face.landmarks
    height = rest[marks["outer.0"], 1] - rest[marks["outer.10"], 1]
    lower = next(p for p in face.parts if p.name == "teeth.lower")
    central = np.abs(lower.vertices[:, 0]) < 0.55
    incisor_triangles = lower.triangles[central[lower.triangles].all(axis=1)]
    tip = face.skin.node_count + face.tongue.landmarks["tongue.tip"]
    rows = []
    for key in solved.keys:
        field = solved.displacements[solved.keys.index(key), :, :3]
        positions = rest + field
        shape = lip_shape(face, positions)
        opening = aperture(face, positions)
        angle = face.jaw.angle_of(field[: face.skin.node_count])
        corners = (lower.vertices + lower.binding @ field)[incisor_triangles]
        point = positions[tip]
        nearest = closest_point(corners, np.repeat(point[None], len(corners), axis=0))
        rows.append({
            "pose": label_of(key), "jaw": angle, "incisors": face.jaw.opening(angle),
            "opening": shape.opening, "width": shape.width, "protrusion": shape.protrusion,
            "aperture": (opening.width, opening.height),
            "lips": (positions[marks["outer.0"], 1] - positions[marks["outer.10"], 1]) / height,
            "penetration": max(contacts.penetration(positions).values()),
            "tip": contacts.tongue_tip_visible(positions),
            "tip_cm": float(np.linalg.norm(nearest - point, axis=1).min()),
        })
    return rows


def print_table(rows):
    print("pose | jaw ° | incisors cm | opening cm | width cm | protrusion cm | aperture cm | "
          "lips' height | worst contact mm | tongue tip | tip to incisors cm")
    print(" | ".join(["---"] * 11))
    for r in rows:
        print(f"{r['pose']} | {r['jaw']:.1f} | {r['incisors']:.2f} | {r['opening']:.2f} | {r['width']:.2f} | "
              f"{r['protrusion']:.2f} | {r['aperture'][0]:.2f} × {r['aperture'][1]:.2f} | "
              f"{100 * r['lips']:.0f} % | {10 * r['penetration']:.2f} | "
              f"{'shows' if r['tip'] else 'hidden'} | {r['tip_cm']:.2f}")


def goals(rows) -> list:
    by = {r["pose"]: r for r in rows}
    ou, ww, oh, aa = by["ou"], by["ww"], by["oh"], by["aa"]
    ratio = ou["aperture"][1] / ou["aperture"][0]
    return [
        ("ou protrusion 0.65-0.95 cm", f"{ou['protrusion']:.2f}", 0.65 <= ou["protrusion"] <= 0.95),
        ("ou aperture width 1.0-1.6 cm", f"{ou['aperture'][0]:.2f}", 1.0 <= ou["aperture"][0] <= 1.6),
        ("ou aperture height/width >= 0.4", f"{ratio:.2f}", ratio >= 0.4),
        ("ww width <= ou width", f"{ww['width']:.2f} vs {ou['width']:.2f}", ww["width"] <= ou["width"]),
        ("oh opening > ou opening", f"{oh['opening']:.2f} vs {ou['opening']:.2f}", oh["opening"] > ou["opening"]),
        ("oh protrusion >= 0.4 cm", f"{oh['protrusion']:.2f}", oh["protrusion"] >= 0.4),
        ("aa opening 1.0-2.0 cm", f"{aa['opening']:.2f}", 1.0 <= aa["opening"] <= 2.0),
        ("aa jaw 4-10 degrees", f"{aa['jaw']:.1f}", 4.0 <= aa["jaw"] <= 10.0),
        ("aa incisor opening 0.8-1.8 cm", f"{aa['incisors']:.2f}", 0.8 <= aa["incisors"] <= 1.8),
        ("vowels: tongue tip within 0.1 cm of the lower incisors",
         " ".join(f"{by[v]['tip_cm']:.2f}" for v in VOWELS), all(by[v]["tip_cm"] < 0.1 for v in VOWELS)),
        ("ll shows its tongue tip, nn does not", f"{by['ll']['tip']} / {by['nn']['tip']}",
         by["ll"]["tip"] and not by["nn"]["tip"]),
        ("every contact depth <= 0.02 cm", f"{max(r['penetration'] for r in rows):.4f}",
         max(r["penetration"] for r in rows) <= 0.02),
        ("PP.start lips' height reduced >= 15 %", f"{100 * (1 - by['PP.start']['lips']):.0f} %",
         by["PP.start"]["lips"] <= 0.85),
    ]


def timed_solves(face, library):
    """(seconds of the library's solve, seconds of the FE engine's one-shot solve of every
    pose's targets), each with a cold cache and fresh factorisations."""
    from lipscript.fe import ShellModel
    from lipscript.viseme import pose_constraints, solve_library

    with tempfile.TemporaryDirectory() as folder:
        os.environ["LIPSCRIPT_CACHE_DIR"] = folder
        start = time.perf_counter()
        solve_library(face, library, use_cache=False)
        ours = time.perf_counter() - start
    start = time.perf_counter()
    skin = face.skin
    model = ShellModel(skin.vertices, skin.triangles, skin.thickness, skin.young, skin.poisson)
    fixed = np.array(skin.fixed)
    fixed[face.jaw.released, 2] = False
    sets = []
    for name, state in library.pose_keys():
        targets = pose_constraints(library.visemes[name], state, face)
        if targets["jaw"] is not None:
            sets.append((targets["skin"].nodes, targets["skin"].dofs, targets["skin"].values))
    model.control_many(sets, fixed, method="min-energy")
    baseline = time.perf_counter() - start
    return ours, baseline


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sheet", metavar="DIR", type=Path, help="write the contact sheet here")
    args = parser.parse_args()
    from lipscript.face import default_face
    from lipscript.viseme import load_library, solve_library

    face = default_face()
    library = load_library()
    solved = solve_library(face, library)
    rows = measure(face, solved)
    print_table(rows)
    print()
    print("goal | measured | met")
    print("--- | --- | ---")
    for name, value, met in goals(rows):
        print(f"{name} | {value} | {'yes' if met else 'NO'}")
    print()
    fill = {}
    spans = teeth_spans(face, {name: solved.positions(name) for name in VOWELS}, fill=fill)
    print("teeth's span across the opening | " + " | ".join(VOWELS))
    print(" | ".join(["---"] * (len(VOWELS) + 1)))
    for view in SPAN_VIEWS:
        for size in SPAN_SIZES:
            print(f"{view} {size[0]}x{size[1]} | " + " | ".join(f"{100 * spans[(v, view, size)]:.0f} %" for v in VOWELS))
    print()
    print("beyond the teeth's columns: pixels, and the share that is cavity (lit lining) / tongue / gums | "
          + " | ".join(VOWELS))
    print(" | ".join(["---"] * (len(VOWELS) + 1)))
    for view in SPAN_VIEWS:
        for size in SPAN_SIZES:
            cells = []
            for v in VOWELS:
                f = fill[(v, view, size)]
                cells.append(f"{f['pixels']}: {100 * f['cavity']:.0f} ({100 * f['lining']:.0f}) / "
                             f"{100 * f['tongue']:.0f} / {100 * f['gums']:.0f} %")
            print(f"{view} {size[0]}x{size[1]} | " + " | ".join(cells))
    print()
    ours, baseline = timed_solves(face, library)
    print(f"library solve, cold: {ours:.2f} s (jaw as Dirichlet lifts, targets on top, contacts "
          f"corrected); the engine's one-shot solve of the jaw poses' targets alone: {baseline:.2f} s; "
          f"ratio {baseline / ours:.1f}")
    if args.sheet:
        print(write_sheet(face, solved, args.sheet / "visemes.png"))


if __name__ == "__main__":
    main()
