"""The tongue: a separate thin-shell body lying on the floor of the mouth (thesis §4.6).

The tongue is the upper surface of the tongue, a curved sheet about 4.5 cm wide and 3.4 cm
long, tip just behind the lower incisors, arched along its length and rounded across.
It is meshed as a structured grid on the +X half (rows from the tip back, columns from the
midline out) and mirrored, so it is exactly symmetric.

Segments: the front third (``tongue.front``, young 100) can extend and bend, the rear
(``tongue.rear``, young 300, a choice) carries it.

Supports. The thesis fixes the topmost and bottommost nodes in X, Y, Z and every other node
in Y only; on a tongue lying flat in the mouth "fixed in Y" freezes the vertical motion of
every node, so the tip could not rise for /l/. The default (``"root"``) therefore clamps
the tongue at its root (the rear row, all six DOFs) and leaves the rest free: the tip can
rise, advance and curl. The thesis's literal rule is kept as ``support="thesis"``.
"""

from __future__ import annotations

import numpy as np

from ..errors import FaceError
from .model import Body
from .symmetry import mirror_half_mesh

TONGUE_WIDTH = 4.5
TONGUE_LENGTH = 3.4
TONGUE_POISSON = 0.3
TONGUE_THICKNESS = 0.4
TONGUE_YOUNG = {"tongue.front": 100.0, "tongue.rear": 300.0}
#: Fraction of the length (from the tip) that is the front segment.
FRONT_FRACTION = 0.4
TONGUE_COLOR = np.array([0.78, 0.40, 0.42])
SUPPORTS = ("root", "thesis")
#: Clearance between the tongue's sides and the lower teeth's lingual faces, cm.
ROOM_MARGIN = 0.06


def _grid(rows: int, half_columns: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Half-grid parameters s (across, 0..1) and d (along, 0 tip .. 1 root) and its quads."""
    s = np.linspace(0.0, 1.0, half_columns + 1)
    d = np.linspace(0.0, 1.0, rows + 1)
    ss, dd = np.meshgrid(s, d)
    index = np.arange(ss.size).reshape(ss.shape)
    a = index[:-1, :-1].ravel()
    b = index[:-1, 1:].ravel()
    c = index[1:, 1:].ravel()
    e = index[1:, :-1].ravel()
    return ss.ravel(), dd.ravel(), index, np.column_stack([a, b, c, e])


def build_tongue(tip: np.ndarray, resolution: str, support: str = "root", room=None) -> Body:
    """The tongue body with its tip at ``tip`` (3,) cm, lying back along -z.

    ``resolution`` is the face's (``coarse`` / ``default`` / ``fine``). ``room``, if given,
    maps depths z (k,) to the half-width (k,) cm the lower teeth leave free there: the
    tongue is narrowed to lie within it (:data:`ROOM_MARGIN` clear of their lingual sides).
    """
    if support not in SUPPORTS:
        raise FaceError(f"default face: unknown tongue support '{support}' (known: {', '.join(SUPPORTS)})")
    rows, half_columns = {"coarse": (8, 4), "default": (14, 6), "fine": (20, 9)}[resolution]
    s, d, index, quads = _grid(rows, half_columns)
    # Shape: the rounded tip sits further forward at the midline; the width grows from the
    # tip to the middle; the dorsum arches up and falls toward the root.
    half_width = 0.5 * TONGUE_WIDTH * (0.55 + 0.45 * np.sqrt(np.clip(d / 0.35, 0.0, 1.0)))
    length_at = TONGUE_LENGTH * d + 0.7 * s**2 * (1.0 - d)
    if room is not None:
        # Never narrower than 40 % of its own shape: the rounded tip's sides lie back
        # where the arch has room.
        half_width = np.clip(np.asarray(room(tip[2] - length_at)) - ROOM_MARGIN, 0.4 * half_width, half_width)
    x = s * half_width
    along = np.clip(length_at / TONGUE_LENGTH, 0.0, 1.0)
    # The dorsum arches up behind the blade and the root curls down toward the throat.
    arch = 0.55 * np.sin(np.pi * along**0.8) - 1.2 * np.clip((along - 0.65) / 0.35, 0.0, 1.0) ** 2
    y = tip[1] + arch - 0.45 * s**2 - 0.15 * s**4
    z = tip[2] - length_at
    half = np.column_stack([x, y, z])

    # Diagonals alternate by column so the half is mirror-consistent and unbiased.
    a, b, c, e = quads.T
    column = np.tile(np.arange(half_columns), rows)
    flip = column % 2 == 1
    tri1 = np.where(flip[:, None], np.column_stack([a, b, e]), np.column_stack([a, b, c]))
    tri2 = np.where(flip[:, None], np.column_stack([b, c, e]), np.column_stack([a, c, e]))
    # With s across (+x) and d back (-z), (a, b, c) runs counter-clockwise seen from +y.
    half_tris = np.vstack([tri1, tri2])

    vertices, triangles, mirror, off = mirror_half_mesh(half, half_tris, s == 0.0)

    tri_d = np.concatenate([d, d[off]])[triangles].mean(axis=1)
    regions = {
        "tongue.front": np.flatnonzero(tri_d < FRONT_FRACTION),
        "tongue.rear": np.flatnonzero(tri_d >= FRONT_FRACTION),
    }
    young = np.where(tri_d < FRONT_FRACTION, TONGUE_YOUNG["tongue.front"], TONGUE_YOUNG["tongue.rear"])

    n = len(vertices)
    fixed = np.zeros((n, 6), dtype=bool)
    all_d = np.concatenate([d, d[off]])
    if support == "root":
        # The root's last two rows: a clamped base that spans depth, so the parts the jaw
        # carries can follow it (lipscript.face.jaw.Jaw.reference).
        fixed[all_d >= 1.0 - 1.0 / rows - 1e-9] = True
    else:
        top = np.flatnonzero(vertices[:, 1] >= vertices[:, 1].max() - 1e-9)
        bottom = np.flatnonzero(vertices[:, 1] <= vertices[:, 1].min() + 1e-9)
        fixed[:, 1] = True
        fixed[np.concatenate([top, bottom]), :3] = True

    midline = index[:, 0]
    front_rows = int(np.floor(FRONT_FRACTION * rows + 0.5))
    landmarks = {
        "tongue.tip": int(midline[0]),
        "tongue.blade": int(midline[max(1, int(np.floor(0.15 * rows + 0.5)))]),
        "tongue.dorsum": int(midline[int(np.floor(0.5 * rows + 0.5))]),
        "tongue.back": int(midline[int(np.floor(0.8 * rows + 0.5))]),
        # Off the midline (+x; the mirror gives the other side): the tip's front edge half
        # way out, and the blade's side near its edge, so a pose can shape the tip broad
        # (th) or raise it with the sides lowered (l).
        "tongue.tip_side": int(index[0, max(1, half_columns // 2)]),
        "tongue.side": int(index[max(1, int(np.floor(0.15 * rows + 0.5))), half_columns - 1]),
    }
    chains = {
        "tongue.front": tuple(int(i) for i in midline[: front_rows + 1]),
        "tongue.rear": tuple(int(i) for i in midline[front_rows:]),
        "tongue.midline": tuple(int(i) for i in midline),
    }
    shade = 0.9 + 0.1 * np.cos(np.pi * np.concatenate([s, s[off]]))
    colors = np.clip(TONGUE_COLOR[None, :] * shade[:, None], 0.0, 1.0)
    return Body(
        vertices=vertices,
        triangles=triangles.astype(np.int64),
        young=young.astype(float),
        poisson=TONGUE_POISSON,
        thickness=TONGUE_THICKNESS,
        fixed=fixed,
        landmarks=landmarks,
        chains=chains,
        regions=regions,
        colors=colors,
        mirror=mirror.astype(np.int64),
    )
