"""The canonical 2D mesh of the face mask: graded, mirror-symmetric, with the mouth slit.

Only the +u half is triangulated (Shewchuk's Triangle, a constrained Delaunay quality
mesher) and then mirrored about u = 0, which makes the mesh exactly symmetric and gives the
mirror map for free. The half meshes of the three resolutions ship as data
(``data/half-<resolution>.npz``): Triangle is free for research but not for commercial use,
so it is a development tool here, never a runtime dependency. After changing the anatomy's
outline, lids, lip chains or the gradings, regenerate them with
``python -m lipscript.face.regenerate`` (needs the ``triangle`` package). Triangle's
output differs slightly between CPUs, so the tests check the shipped data against the
generator's inputs (:func:`half_domain`) and the properties the mesh must have, and compare
it exactly with a fresh triangulation only when asked (``python -m lipscript.face.regenerate
--check``). The vermilion border and the mouth slit are constrained chains of the
triangulation; the slit chain's nodes (all but the two mouth corners) are then duplicated,
the copies taking the triangles below the slit, so the upper and lower inner lip edges are
distinct node chains that meet only at the corners: the mouth can open.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np
from scipy.interpolate import CubicSpline

from . import anatomy as A
from .easing import smoothstep
from ..errors import FaceError
from .symmetry import mirror_half_mesh


@dataclass(frozen=True)
class Grading:
    """Target edge lengths (cm) of one resolution: densest at the lips."""

    lips: float
    eyes: float
    nose: float
    far: float


RESOLUTIONS = {
    "coarse": Grading(lips=0.30, eyes=0.42, nose=0.5, far=1.2),
    "default": Grading(lips=0.16, eyes=0.26, nose=0.3, far=0.85),
    "fine": Grading(lips=0.1, eyes=0.18, nose=0.2, far=0.55),
}


def edge_length(grading: Grading, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Target edge length (cm) at canonical points (u, v): finest at the lips, growing away."""
    au = np.abs(u)
    mouth = np.sqrt((au / 2.7) ** 2 + (v / 1.35) ** 2)
    h = grading.lips + (grading.far - grading.lips) * smoothstep((mouth - 1.0) / 3.2)
    eye_u, eye_v = 0.5 * (A.EYE_INNER_CORNER[0] + A.EYE_OUTER_CORNER[0]), A.EYE_LINE
    eye = np.sqrt(((au - eye_u) / 2.0) ** 2 + ((v - eye_v) / 0.9) ** 2)
    h = np.minimum(h, grading.eyes + (grading.far - grading.eyes) * smoothstep((eye - 1.0) / 1.5))
    nose = np.sqrt((au / 1.9) ** 2 + ((v - 2.6) / 1.4) ** 2)
    h = np.minimum(h, grading.nose + (grading.far - grading.nose) * smoothstep((nose - 1.0) / 1.5))
    # The nose's underside is steep (the columella and nostril wings): finer still there.
    under = np.sqrt((au / 1.5) ** 2 + ((v - 1.95) / 0.35) ** 2)
    h = np.minimum(h, 0.6 * grading.nose + (grading.far - grading.nose) * smoothstep((under - 1.0) / 1.5))
    return h


@dataclass(frozen=True, eq=False)
class CanonicalMesh:
    """The full canonical mesh in the (u, v) plane, before any conformation warp.

    Attributes
    ----------
    points : (n, 2) float
        Canonical (u, v), cm. A slit node and its lower copy share a point.
    triangles : (m, 3) int
        Counter-clockwise in (u, v) (so outward, +z, once mapped to the face).
    mirror : (n,) int
    lower_side : (n,) bool
        True for the slit's lower copies (they open downward).
    upper_inner, lower_inner : tuple[int, ...]
        The inner lip edges, left corner -> right corner, sharing the two corner nodes.
    outer_border : tuple[int, ...]
        The vermilion border loop on the +u half from the top centre, clockwise as seen,
        to the bottom centre (``outer.0`` ... ``outer.10`` are a subset, see
        ``outer_landmarks``).
    outer_landmarks : tuple[int, ...]
        The 11 nodes ``outer.0`` ... ``outer.10``.
    midline : tuple[int, ...]
        Nodes on u = 0, top to bottom (slit node and its copy both present).
    outline_half : tuple[int, ...]
        The mask outline on the +u half, forehead top to chin bottom.
    eye_rim_half : tuple[int, ...]
        The +u eye opening's margin, a closed loop from the inner corner (upper lid first).
    eye_corners_half : tuple[int, int]
        Inner and outer corner nodes of the +u eye.
    midline_pinned : tuple[int, ...]
        Midline nodes at fixed heights (landmarks, chain ends); other midline nodes may
        slide along the midline when the mesh is relaxed.
    inner_landmarks : tuple[int, ...]
        The 12 nodes ``inner.0`` ... ``inner.11``.
    nose_tip : int
    chin_landmarks : tuple[int, ...]
        ``chin.0`` ... ``chin.5``, top to bottom.
    """

    points: np.ndarray
    triangles: np.ndarray
    mirror: np.ndarray
    lower_side: np.ndarray
    upper_inner: tuple
    lower_inner: tuple
    outer_border: tuple
    outer_landmarks: tuple
    midline: tuple
    outline_half: tuple
    eye_rim_half: tuple
    eye_corners_half: tuple
    midline_pinned: tuple
    inner_landmarks: tuple
    nose_tip: int
    chin_landmarks: tuple


def _resample(curve: np.ndarray, grading: Grading, closed: bool = False) -> np.ndarray:
    """Points along a densely sampled polyline (k, 2), spaced by the local edge length."""
    if closed:
        curve = np.vstack([curve, curve[:1]])
    seg = np.linalg.norm(np.diff(curve, axis=0), axis=1)
    arc = np.concatenate([[0.0], np.cumsum(seg)])
    mid = 0.5 * (curve[1:] + curve[:-1])
    # Number of steps per unit arc = 1 / h; integrate it and place a point at each integer.
    density = np.concatenate([[0.0], np.cumsum(seg / edge_length(grading, mid[:, 0], mid[:, 1]))])
    count = max(3 if closed else 1, int(np.ceil(density[-1] - 0.3)))
    targets = np.linspace(0.0, density[-1], count + 1)
    s = np.interp(targets, density, arc)
    points = np.column_stack([np.interp(s, arc, curve[:, 0]), np.interp(s, arc, curve[:, 1])])
    return points[:-1] if closed else points


def _outline_curve() -> np.ndarray:
    """The +u mask outline, densely sampled (top -> chin bottom), (k, 2)."""
    ctrl = A.OUTLINE_CONTROL
    chord = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(ctrl, axis=0), axis=1))])
    # Horizontal tangents at both midline ends make the mirrored outline smooth there.
    spline = CubicSpline(chord, ctrl, bc_type=((1, (1.0, 0.0)), (1, (-1.0, 0.0))))
    return spline(np.linspace(0.0, chord[-1], 600))


def _midline_points(grading: Grading, stops: list[float]) -> np.ndarray:
    """v values on u = 0 from the top to the chin bottom through every height in ``stops``."""
    stops = sorted(set(stops), reverse=True)
    values = [stops[0]]
    for top, bottom in zip(stops[:-1], stops[1:]):
        h = float(edge_length(grading, np.zeros(1), np.array([0.5 * (top + bottom)]))[0])
        n = max(1, int(round((top - bottom) / h)))
        values.extend(np.linspace(top, bottom, n + 1)[1:])
    return np.array(values)


def _subdivide(fractions, half_width: float, step: float) -> tuple[np.ndarray, list[int]]:
    """Chain fractions through every landmark fraction, each interval cut into pieces of
    about ``step`` cm; returns (fractions, index of each landmark in them)."""
    values, marks = [fractions[0]], [0]
    for a, b in zip(fractions[:-1], fractions[1:]):
        pieces = max(1, int(round((b - a) * half_width / step)))
        values.extend(np.linspace(a, b, pieces + 1)[1:])
        marks.append(len(values) - 1)
    return np.array(values), marks


def _border_points(grading: Grading) -> tuple[np.ndarray, list[int]]:
    """The +u vermilion border from outer.0 to outer.10, and the 11 landmark positions in it."""
    fractions, marks = _subdivide(A.OUTER_LANDMARK_FRACTIONS, A.MOUTH_HALF_WIDTH, grading.lips)
    u_upper = A.MOUTH_HALF_WIDTH * fractions
    upper = np.column_stack([u_upper, A.upper_border_height(u_upper)])
    u_lower = u_upper[::-1][1:]
    lower = np.column_stack([u_lower, A.lower_border_height(u_lower)])
    border = np.vstack([upper, lower])
    last = len(fractions) - 1
    return border, marks + [2 * last - m for m in marks[::-1][1:]]


_DATA = Path(__file__).resolve().parent / "data"


def half_mesh_path(resolution: str) -> Path:
    """Where the shipped +u half mesh of a resolution lives."""
    return _DATA / f"half-{resolution}.npz"


@dataclass(frozen=True, eq=False)
class HalfDomain:
    """The input of the half mesh's triangulation (a planar straight-line graph), cm.

    Attributes
    ----------
    vertices : (k, 2) float
        The chain nodes: midline (top -> bottom), outline interior, vermilion border
        interior, slit interior, eye loop. They are the first k nodes of the mesh.
    segments : (s, 2) int
        The constrained edges: every chain's consecutive nodes, the eye loop closed.
    holes : (1, 2) float
        A point inside the eye opening (not meshed).
    sets : dict[str, array of int]
        The named node sets (indices into ``vertices``), as stored with the mesh.
    """

    vertices: np.ndarray
    segments: np.ndarray
    holes: np.ndarray
    sets: dict


#: Triangle's switches: the first pass, then each refinement pass (see :func:`triangulate_half`).
FIRST_PASS, REFINE_PASS, REFINE_PASSES = "pq30YY", "rpq30YYa", 3


def half_domain(grading: Grading) -> HalfDomain:
    """The +u half domain's chains and named node sets for one grading (no mesher needed)."""
    outline = _resample(_outline_curve(), grading)
    border, border_landmarks = _border_points(grading)
    slit_fractions, slit_marks = _subdivide(A.INNER_UPPER_FRACTIONS, A.INNER_HALF_WIDTH, grading.lips)
    slit_u = A.INNER_HALF_WIDTH * slit_fractions
    # The lower edge's landmarks sit at the slit nodes nearest their fractions.
    lower_marks = [int(np.argmin(np.abs(slit_fractions - f))) for f in A.INNER_LOWER_FRACTIONS]
    eye_s = np.linspace(0.0, 1.0, 400)
    eye_u, eye_up, eye_lo = A.eye_lid_curves(eye_s)
    eye_loop = np.vstack([np.column_stack([eye_u, eye_up]), np.column_stack([eye_u[::-1], eye_lo[::-1]])[1:-1]])
    eye = _resample(eye_loop, grading, closed=True)
    # Keep the two corners exactly: they are landmarks and supports.
    corner_in = int(np.argmin(np.linalg.norm(eye - A.EYE_INNER_CORNER, axis=1)))
    eye = np.roll(eye, -corner_in, axis=0)
    eye[0] = A.EYE_INNER_CORNER
    corner_out = int(np.argmin(np.linalg.norm(eye - A.EYE_OUTER_CORNER, axis=1)))
    eye[corner_out] = A.EYE_OUTER_CORNER

    stops = [A.MASK_TOP, A.NOSE_TIP, A.UPPER_LIP_HEIGHT, 0.0, -A.LOWER_LIP_HEIGHT, *A.CHIN_LANDMARK_HEIGHTS, A.MENTON]
    mid_v = _midline_points(grading, stops)

    # Vertex order: midline (top -> bottom), outline interior points, border interior
    # points, slit interior points (slit start is on the midline), eye loop.
    mid = np.column_stack([np.zeros_like(mid_v), mid_v])
    idx_mid = np.arange(len(mid))
    find_mid = {float(v): int(i) for i, v in enumerate(mid_v)}
    parts = [mid]
    base = len(mid)
    outline_inner = outline[1:-1]
    idx_outline = np.concatenate([[idx_mid[0]], base + np.arange(len(outline_inner)), [idx_mid[-1]]])
    parts.append(outline_inner)
    base += len(outline_inner)
    border_inner = border[1:-1]
    idx_border = np.concatenate(
        [[find_mid[A.UPPER_LIP_HEIGHT]], base + np.arange(len(border_inner)), [find_mid[-A.LOWER_LIP_HEIGHT]]]
    )
    parts.append(border_inner)
    base += len(border_inner)
    slit_inner = np.column_stack([slit_u[1:], np.zeros(len(slit_u) - 1)])
    idx_slit = np.concatenate([[find_mid[0.0]], base + np.arange(len(slit_inner))])
    parts.append(slit_inner)
    base += len(slit_inner)
    idx_eye = base + np.arange(len(eye))
    parts.append(eye)
    vertices = np.vstack(parts)

    segments = np.vstack(
        [chain_edges(idx_mid), chain_edges(idx_outline), chain_edges(idx_border), chain_edges(idx_slit),
         chain_edges(idx_eye, closed=True)]
    )
    eye_centre = [[0.5 * (A.EYE_INNER_CORNER[0] + A.EYE_OUTER_CORNER[0]), A.EYE_LINE + 0.05]]
    sets = {
        "midline": idx_mid,
        "outline": idx_outline,
        "border": idx_border,
        "border_landmarks": idx_border[border_landmarks],
        "slit_upper_landmarks": idx_slit[slit_marks[:-1]],
        "slit_lower_landmarks": idx_slit[lower_marks],
        "slit": idx_slit,
        "eye": idx_eye,
        "eye_corners": (idx_eye[0], idx_eye[corner_out]),
        "midline_pinned": [find_mid[float(v)] for v in stops],
        "nose_tip": find_mid[A.NOSE_TIP],
        "chin": [find_mid[float(v)] for v in A.CHIN_LANDMARK_HEIGHTS],
    }
    return HalfDomain(vertices, segments, np.array(eye_centre), sets)


def chain_edges(idx, closed: bool = False) -> np.ndarray:
    """The edges (e, 2) joining a chain's consecutive nodes ``idx``; closed: last to first too."""
    idx = np.asarray(idx)
    pairs = np.column_stack([idx[:-1], idx[1:]])
    return np.vstack([pairs, [[idx[-1], idx[0]]]]) if closed else pairs


def triangulate_half(grading: Grading):
    """Triangulate the +u half domain; returns (points, triangles, named vertex index sets).

    Needs Shewchuk's Triangle (the ``triangle`` package): a development-time step whose
    results ship as data (:func:`load_half`). Its floating-point output differs slightly
    between CPUs (the same inputs can give a few dozen more or fewer nodes), so the shipped
    data, not this function, is the face at run time.
    """
    import triangle
    domain = half_domain(grading)
    pslg = {"vertices": domain.vertices, "segments": domain.segments, "holes": domain.holes}
    # 'YY': no Steiner points on any segment, so every chain keeps exactly the nodes placed on
    # it (the boundaries are already spaced by the grading); 'q30': min angle 30 degrees.
    mesh = triangle.triangulate(pslg, FIRST_PASS)
    for _ in range(REFINE_PASSES):
        centroid = mesh["vertices"][mesh["triangles"]].mean(axis=1)
        h = edge_length(grading, centroid[:, 0], centroid[:, 1])
        mesh["triangle_max_area"] = (np.sqrt(3.0) / 4.0 * h**2).reshape(-1, 1)
        mesh = triangle.triangulate(
            {k: mesh[k] for k in ("vertices", "segments", "triangles", "triangle_max_area", "holes") if k in mesh},
            REFINE_PASS,
        )
    points = np.array(mesh["vertices"], dtype=float)
    if not np.allclose(points[: len(domain.vertices)], domain.vertices):
        raise FaceError("default face: the triangulator renumbered the input nodes")
    return points, np.array(mesh["triangles"], dtype=np.int64), domain.sets


def load_half(resolution: str):
    """The shipped +u half mesh: (points (p, 2), triangles (t, 3), named vertex index sets)."""
    path = half_mesh_path(resolution)
    try:
        with np.load(path, allow_pickle=False) as stored:
            arrays = {key: stored[key] for key in stored.files}
    except (OSError, ValueError) as error:
        raise FaceError(f"default face: cannot read its mesh data {path.name}: {error}") from None
    points, triangles = arrays.pop("points"), arrays.pop("triangles")
    return points, triangles, {key[len("set."):]: value for key, value in arrays.items()}


def write_half(resolution: str) -> Path:
    """Triangulate one resolution's half domain and store it as shipped data (atomically)."""
    points, triangles, sets = triangulate_half(RESOLUTIONS[resolution])
    path = half_mesh_path(resolution)
    path.parent.mkdir(parents=True, exist_ok=True)
    temporary = path.with_suffix(".tmp.npz")
    np.savez_compressed(temporary, points=points, triangles=triangles,
                        **{f"set.{key}": np.asarray(value) for key, value in sets.items()})
    temporary.replace(path)
    return path


@lru_cache(maxsize=None)
def canonical_mesh(resolution: str) -> CanonicalMesh:
    """The canonical mesh of one resolution (``"coarse"``, ``"default"`` or ``"fine"``)."""
    if resolution not in RESOLUTIONS:
        raise FaceError(f"default face: unknown resolution '{resolution}' (known: {', '.join(RESOLUTIONS)})")
    half_points, half_tris, sets = load_half(resolution)
    half_points = half_points.copy()
    half_points[sets["midline"], 0] = 0.0
    n_half = len(half_points)
    on_midline = np.zeros(n_half, dtype=bool)
    on_midline[sets["midline"]] = True

    # Mirror: the -u copy of every off-midline node is appended after the +u half.
    points, triangles, mirror, _ = mirror_half_mesh(half_points, half_tris, on_midline)
    mirror_of_half = mirror[:n_half]

    # Open the slit: duplicate its nodes except the mouth corners; the copies take the
    # triangles below the slit (v < 0 at their centroid).
    slit_half = np.asarray(sets["slit"][:-1])
    slit_nodes = np.unique(np.concatenate([slit_half, mirror_of_half[slit_half]]))
    copy_of = np.full(len(points), -1)
    copy_of[slit_nodes] = len(points) + np.arange(len(slit_nodes))
    below = points[triangles].mean(axis=1)[:, 1] < 0.0
    tri_lower = triangles[below]
    move = copy_of[tri_lower] >= 0
    tri_lower[move] = copy_of[tri_lower[move]]
    triangles[below] = tri_lower
    mirror = np.concatenate([mirror, copy_of[mirror[slit_nodes]]])
    points = np.vstack([points, points[slit_nodes]])
    lower_side = np.zeros(len(points), dtype=bool)
    lower_side[len(points) - len(slit_nodes) :] = True

    corner_r = int(sets["slit"][-1])
    corner_l = int(mirror[corner_r])
    slit_r = [int(i) for i in sets["slit"][:-1]]
    upper_right = slit_r + [corner_r]
    lower_right = [int(copy_of[i]) for i in slit_r] + [corner_r]

    def left_to_right(right_half):
        # right_half runs midline -> right corner; prepend the mirrored left half.
        left = [int(mirror[i]) for i in right_half[::-1]][:-1]
        return tuple(left + right_half)

    upper_inner = left_to_right(upper_right)
    lower_inner = left_to_right(lower_right)
    if upper_inner[0] != corner_l or lower_inner[0] != corner_l:
        raise FaceError("default face: the mouth slit is not closed at the left corner")

    midline = [int(i) for i in sets["midline"]]
    slit_mid = int(sets["slit"][0])
    at = midline.index(slit_mid)
    midline = tuple(midline[: at + 1] + [int(copy_of[slit_mid])] + midline[at + 1 :])
    return CanonicalMesh(
        points=points,
        triangles=triangles,
        mirror=mirror,
        lower_side=lower_side,
        upper_inner=upper_inner,
        lower_inner=lower_inner,
        outer_border=tuple(int(i) for i in sets["border"]),
        outer_landmarks=tuple(int(i) for i in sets["border_landmarks"]),
        midline=midline,
        outline_half=tuple(int(i) for i in sets["outline"]),
        eye_rim_half=tuple(int(i) for i in sets["eye"]),
        eye_corners_half=tuple(int(i) for i in sets["eye_corners"]),
        midline_pinned=tuple(int(i) for i in sets["midline_pinned"]) + (int(copy_of[slit_mid]),),
        inner_landmarks=tuple(int(i) for i in sets["slit_upper_landmarks"])
        + (corner_r,)
        + tuple(int(copy_of[i]) for i in sets["slit_lower_landmarks"])
        + (int(copy_of[slit_mid]),),
        nose_tip=int(sets["nose_tip"]),
        chin_landmarks=tuple(int(i) for i in sets["chin"]),
    )
