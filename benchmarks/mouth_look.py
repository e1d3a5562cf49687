"""The look around the mouth, measured (issue 24): lip size, lip gloss, the jaw line's facets
and seam, and the shading across the cheek (the "muzzle" bands and the nose-to-chin crease).

Every figure is of the default face's rest pose (no viseme solve):

- lips, cm, on the mesh: upper and lower vermilion heights at the midline (labrale superius
  ``outer.0`` to the stomion, the stomion to labrale inferius ``outer.10``), the mouth's
  width (cheilion to cheilion, ``outer.5`` and its mirror), and each lip's distance to
  Ricketts' E-line (nose tip to the chin's most forward point, in profile; negative behind);
- gloss, front view 1280x720: the lips' specular (the frame less the same frame with the
  lips' specular off) at its peak and over how much of the lips it exceeds 0.05, in linear
  luminance, against the lit skin's 95th percentile;
- the rim, where the mask meets the head: the angle between the shading normals the two
  sides draw at each rim point (the mask's vertex against the head's nearest-facing one),
  and the dihedral angle of the surface across each rim edge (the geometry's own crease);
- the jaw line: the turning angle of the jaw outline's polygon (``jaw.outline``) as the
  front and three-quarter views project it;
- the cheek: luminance along rows of pixels from the mouth corner toward the ear (at the
  corner's level and 1 cm above and below) in the front and three-quarter views: the
  steepest change (per cent of the row's mean per cm) and the row's bump, the most its
  luminance rises above the straight line between its two ends (per cent of the mean);
- where the face meets the head, side view 1280x960 (the mask's rim runs down the cheek
  there): luminance along rows from 1 cm behind the mouth corner's depth (past its own shadow) to 0.5 cm before
  the ear (at the nose wing's level, the corner's, 1 and 2 cm below it: across the rim, the
  band and the jaw) and along columns from the corner's level down the neck (5, 6.5 and
  8 cm behind the chin: across the jaw line and down the neck), each to
  0.3 cm inside the silhouette: the steepest change (%/cm), the bump and the dip (the most
  it rises above and falls below the chord, % of the mean: a dark band is a dip); the
  reference is the same row over the temple's skin (2 cm above the eye line), where
  the skin has only its own shading; and the cervicomental angle, degrees, of the head's
  profile at the midline (menton, the deepest point of the profile under the chin, the
  neck's front 9 cm below the chin; adults 105-120: Ellenbogen & Karlin 1980).

    python benchmarks/mouth_look.py [--images DIR]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from lipscript.face import default_face
from lipscript.face.head import cervicomental_angle, head_shape
from lipscript.images import write_png
from lipscript.render import Renderer, materials
from lipscript.render.scene import build_scene

SIZE = (1280, 720)
SIDE_SIZE = (1280, 960)


def luminance(image: np.ndarray) -> np.ndarray:
    """(H, W) relative linear luminance of an sRGB (H, W, 3) uint8 image."""
    linear = (image.astype(float) / 255.0) ** 2.2
    return linear @ np.array([0.2126, 0.7152, 0.0722])


def project(camera, points: np.ndarray, size=SIZE) -> np.ndarray:
    """(k, 2) pixel coordinates (x right, y down) of ``points`` (k, 3) cm in ``camera``."""
    clip = np.c_[points, np.ones(len(points))] @ camera.view_matrix.T @ camera.projection_matrix.T
    ndc = clip[:, :2] / clip[:, 3:]
    x0, y0, w, h = camera.viewport
    return np.c_[x0 + (ndc[:, 0] + 1) / 2 * w, size[1] - (y0 + (ndc[:, 1] + 1) / 2 * h)]


def lip_sizes(face) -> dict:
    """Lip measures at rest, cm (see the module's docstring)."""
    v, marks = np.asarray(face.vertices, dtype=float), face.landmarks
    stomion = 0.5 * (v[marks["inner.0"], 1] + v[marks["inner.11"], 1])
    chin = v[list(face.skin.chains["chin.midline"])]
    pogonion = chin[np.argmax(chin[:, 2])]
    tip = v[marks["nose.tip"]]
    line = (pogonion - tip)[1:] / np.linalg.norm((pogonion - tip)[1:])

    def e_line(point):  # signed distance in the (y, z) profile, - behind the line
        d = (point - tip)[1:]
        return float(line[0] * d[1] - line[1] * d[0]) * np.sign(line[0])

    # Each lip's most prominent point: the midline's most forward between the stomion and
    # its vermilion border (in real lips the border itself, labrale superius / inferius).
    midline = v[list(face.skin.chains["face.midline"])]
    upper = midline[(midline[:, 1] >= stomion) & (midline[:, 1] <= v[marks["outer.0"], 1] + 1e-9)]
    lower = midline[(midline[:, 1] <= stomion) & (midline[:, 1] >= v[marks["outer.10"], 1] - 1e-9)]
    upper, lower = upper[np.argmax(upper[:, 2])], lower[np.argmax(lower[:, 2])]
    return {"upper vermilion": float(v[marks["outer.0"], 1] - stomion),
            "lower vermilion": float(stomion - v[marks["outer.10"], 1]),
            "mouth width": float(2 * abs(v[marks["outer.5"], 0])),
            "upper lip before its border": float(upper[2] - v[marks["outer.0"], 2]),
            "lower lip before its border": float(lower[2] - v[marks["outer.10"], 2]),
            "upper lip to E-line": e_line(upper),
            "lower lip to E-line": e_line(lower)}


def _render(face, view: str, size=SIZE) -> tuple:
    with Renderer(face, size=size, view=view) as renderer:
        return renderer.render(face.rest_positions()), renderer._cameras[0]


def gloss(face) -> dict:
    """The lips' specular in a front view at rest (linear luminance; see the docstring)."""
    image, _ = _render(face, "front")
    shading = materials.MATERIAL_SHADING["lip"]
    materials.MATERIAL_SHADING["lip"] = (0.0,) + tuple(shading[1:])
    try:
        matt, _ = _render(face, "front")
    finally:
        materials.MATERIAL_SHADING["lip"] = shading
    f = matt.astype(float) / 255.0
    redness = (f[..., 0] - f[..., 1]) / np.maximum(f[..., 0], 1e-6)
    lips = redness > 0.33
    lit, dull = luminance(image), luminance(matt)
    skin = (redness > 0.1) & (redness < 0.3) & (lit > 0.05)
    specular = (lit - dull)[lips]
    return {"lip highlight peak": float(specular.max()),
            "lip highlight area %": float(100 * (specular > 0.05).mean()),
            "lip peak luminance": float(lit[lips].max()),
            "skin p95 luminance": float(np.percentile(lit[skin], 95))}


def rim_seam(face) -> dict:
    """Degrees: the shading normals' jump at the mask's rim points (median, max) and the
    surface's dihedral angle across the rim edges (median, max)."""
    scene = build_scene(face)
    rest = scene.rest_vertices
    normals = scene.vertex_normals(rest)
    head = next(b for b in scene.blocks if b.name == "head")
    triangles = scene.triangles[head.first:head.first + head.count].astype(np.int64)
    loop = np.asarray(face.skin.chains["face.boundary"])
    used = np.unique(triangles)
    jumps = []
    for node in loop:
        at = used[np.linalg.norm(rest[used] - rest[node], axis=1) < 1e-6]
        cosine = np.clip(normals[at] @ normals[node], -1.0, 1.0)
        jumps.append(np.degrees(np.arccos(cosine.max())) if len(at) else np.nan)
    # The dihedral across each rim edge: the mask's triangle on it against the head's
    # triangle that touches the edge's midpoint (the head's strips split each rim edge).
    skin_tri = np.asarray(face.skin.triangles)
    face_normal = lambda t: np.cross(rest[t[:, 1]] - rest[t[:, 0]], rest[t[:, 2]] - rest[t[:, 0]])  # noqa: E731
    head_n = face_normal(triangles)
    head_n /= np.linalg.norm(head_n, axis=1, keepdims=True)
    centroids = rest[triangles].mean(axis=1)
    dihedral = []
    for a, b in zip(loop, np.roll(loop, -1)):
        on = np.flatnonzero(np.isin(skin_tri, [a, b]).sum(axis=1) == 2)
        if not len(on):
            continue
        n = face_normal(skin_tri[on[:1]])[0]
        mid = 0.5 * (rest[a] + rest[b])
        near = np.argsort(np.linalg.norm(centroids - mid, axis=1))[:4]
        best = near[np.argmax(head_n[near] @ n)]
        dihedral.append(np.degrees(np.arccos(np.clip(head_n[best] @ n / np.linalg.norm(n), -1, 1))))
    jumps, dihedral = np.asarray(jumps), np.asarray(dihedral)
    return {"normal jump median": float(np.nanmedian(jumps)), "normal jump max": float(np.nanmax(jumps)),
            "rim dihedral median": float(np.median(dihedral)), "rim dihedral max": float(np.max(dihedral))}


def jaw_turning(face, camera) -> float:
    """Degrees: the largest turning angle between neighbouring edges of the jaw outline's
    projection in ``camera`` (the silhouette polygon's facets)."""
    points = project(camera, np.asarray(face.vertices, dtype=float)[list(face.skin.chains["jaw.outline"])])
    edges = np.diff(points, axis=0)
    heading = np.unwrap(np.arctan2(edges[:, 1], edges[:, 0]))
    return float(np.degrees(np.abs(np.diff(heading)).max()))


def cheek_rows(face, image: np.ndarray, camera) -> list:
    """Per row (the mouth corner's level, 1 cm above, 1 cm below): (steepest change, % of
    the mean per cm; bump, % of the mean) of the luminance from 0.3 cm beside the +x mouth
    corner to 0.4 cm inside the silhouette, toward the ear."""
    v, marks = np.asarray(face.vertices, dtype=float), face.landmarks
    corner = v[marks["outer.5"]]
    corner = corner if corner[0] > 0 else corner * [-1, 1, 1]
    scale = np.linalg.norm(np.diff(project(camera, np.array([corner, corner + [0, 1, 0]])), axis=0))
    lit = luminance(image)
    background = image[0, 0].astype(int)  # the frame's corner shows the background
    rim = project(camera, v[list(face.skin.chains["face.boundary"])])
    out = []
    for dy in (0.0, 1.0, -1.0):
        x0, y = project(camera, (corner + [0, dy, 0])[None])[0]
        row = int(round(y))
        inside = np.flatnonzero(np.abs(image[row].astype(int) - background).max(axis=1) > 2)
        end = min(inside[inside > x0].max(), _rim_crossing(rim, y, x0)) - 0.4 * scale
        xs = np.arange(int(x0 + 0.3 * scale), int(end))
        values = lit[row, xs]
        mean = values.mean()
        steep = np.abs(np.gradient(values)).max() * scale / mean * 100
        chord = np.linspace(values[0], values[-1], len(values))
        out.append((float(steep), float((values - chord).max() / mean * 100)))
    return out


def _rim_crossing(rim: np.ndarray, y: float, x0: float) -> float:
    """The first x > ``x0`` where the closed polygon ``rim`` (k, 2) pixels crosses the row
    ``y`` (the mask's edge: beyond it the head's band, or the jaw's outline over the neck)."""
    a, b = rim, np.roll(rim, -1, axis=0)
    crosses = (a[:, 1] - y) * (b[:, 1] - y) <= 0
    t = (y - a[crosses, 1]) / np.where(b[crosses, 1] != a[crosses, 1], b[crosses, 1] - a[crosses, 1], 1)
    x = a[crosses, 0] + t * (b[crosses, 0] - a[crosses, 0])
    x = x[x > x0]
    return float(x.min()) if len(x) else np.inf


def _line_stats(values: np.ndarray, px_per_cm: float) -> tuple:
    """(steepest change %/cm, bump %, dip %) of a line of luminance ``values`` (k,)."""
    mean = values.mean()
    steep = np.abs(np.gradient(values)).max() * px_per_cm / mean * 100
    chord = np.linspace(values[0], values[-1], len(values))
    return (float(steep), float((values - chord).max() / mean * 100), float((chord - values).max() / mean * 100))


def _inside(image: np.ndarray) -> np.ndarray:
    """(H, W) bool: pixels that are not the background (the frame's corner's colour)."""
    return np.abs(image.astype(int) - image[0, 0].astype(int)).max(axis=2) > 2


def side_lines(face, image: np.ndarray, camera, size=SIDE_SIZE) -> dict:
    """The side view's rows and columns (see the module's docstring), by label: (steepest
    %/cm, bump %, dip %)."""
    v, marks = np.asarray(face.vertices, dtype=float), face.landmarks
    shape = head_shape(face.skin)
    eye = -camera.view_matrix[:3, :3].T @ camera.view_matrix[:3, 3]
    side = np.sign(eye[0]) * 6.0  # the seen cheek's x, about (the perspective barely cares)
    corner = v[marks["outer.5"]]
    scale = np.linalg.norm(np.diff(project(camera, np.array([[side, 0, 0], [side, 1, 0]]), size), axis=0))
    lit, inside = luminance(image), _inside(image)
    out = {}

    def run(a, b, label):  # along the segment from 3D point a to b, inside the silhouette
        count = int(np.linalg.norm(b - a) * scale)
        points = project(camera, a + np.linspace(0, 1, count)[:, None] * (b - a), size)
        x, y = np.round(points).astype(int).T
        ok = (x >= 0) & (x < size[0]) & (y >= 0) & (y < size[1])
        ok[ok] &= inside[y[ok], x[ok]]
        margin = int(0.3 * scale)
        # The longest inside stretch from the start, less the margin at the silhouette.
        first_out = np.flatnonzero(~ok)
        stop = (first_out[0] if len(first_out) else len(ok)) - margin
        if stop > 10:
            out[label] = _line_stats(lit[y[:stop], x[:stop]], scale)

    for label, height in (("nose wing", shape.nose_base_y), ("corner", corner[1]), ("-1 cm", corner[1] - 1.0),
                          ("-2 cm", corner[1] - 2.0), ("temple (reference)", shape.eye_y + 2.0)):
        run(np.array([side, height, corner[2] - 1.0]), np.array([side, height, shape.tragion_z + 0.5]),
            f"row {label}")
    for behind in (5.0, 6.5, 8.0):
        z = shape.chin_z - behind
        run(np.array([0.6 * side, corner[1] - 1.0, z]), np.array([0.6 * side, shape.chin_y - 8.0, z]),
            f"column {behind:g} cm behind the chin")
    return out


def measure(face, images: Path | None = None) -> dict:
    """Every figure of the module, by name."""
    figures = {**lip_sizes(face), **gloss(face), **rim_seam(face)}
    for view in ("front", "three-quarter"):
        image, camera = _render(face, view)
        if images is not None:
            write_png(images / f"rest-{view}.png", image)
        figures[f"jaw outline turning max, {view}"] = jaw_turning(face, camera)
        for label, (steep, bump) in zip(("corner", "+1 cm", "-1 cm"), cheek_rows(face, image, camera)):
            figures[f"cheek steepest %/cm, {view}, {label}"] = steep
            figures[f"cheek bump %, {view}, {label}"] = bump
    image, camera = _render(face, "side", SIDE_SIZE)
    if images is not None:
        write_png(images / "rest-side.png", image)
    for label, (steep, bump, dip) in side_lines(face, image, camera).items():
        figures[f"side {label}: steepest %/cm"] = steep
        figures[f"side {label}: bump %"] = bump
        figures[f"side {label}: dip %"] = dip
    figures["cervicomental angle, deg"] = cervicomental_angle(head_shape(face.skin))
    return figures


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--images", type=Path, help="write the rest frames here")
    args = parser.parse_args()
    if args.images:
        args.images.mkdir(parents=True, exist_ok=True)
    for name, value in measure(default_face(), args.images).items():
        print(f"{name:58s} {value:8.3f}")


if __name__ == "__main__":
    main()
