"""Render-only parts of the default face: eyeballs, teeth and the mouth cavity.

They are drawn, not solved. Each is a :class:`~lipscript.face.model.RenderPart` whose
binding maps the deformable nodes' displacements to its vertices: the eyeballs and the
upper teeth are fixed to the skull (binding ``None``), the lower teeth follow the chin, and
the mouth cavity's rim follows the lips it hides behind so an open mouth shows teeth,
tongue and darkness, never the background.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from .model import RenderPart

#: Eyeball radius, cm (choice: a little above the anatomical 1.2 so the ball fills the
#: whole 3 cm eye opening, corners included).
EYEBALL_RADIUS = 1.55
SCLERA = np.array([0.92, 0.90, 0.87])
IRIS = np.array([0.36, 0.25, 0.16])
IRIS_RIM = np.array([0.18, 0.13, 0.09])
PUPIL = np.array([0.03, 0.03, 0.03])
#: Half-angles (radians, from the gaze axis) of the pupil and the iris on the eyeball.
PUPIL_ANGLE = 0.21
IRIS_ANGLE = 0.5
#: The eyeball is drawn from its front pole back to this angle (radians): a deep cap.
BACK_ANGLE = 1.9
TOOTH = np.array([0.93, 0.91, 0.84])
TOOTH_GAP = np.array([0.62, 0.58, 0.50])
CAVITY = np.array([0.16, 0.05, 0.06])
CAVITY_DEEP = np.array([0.03, 0.01, 0.01])
#: Tooth widths along the arch from the midline, cm (central incisor, lateral incisor,
#: canine, two premolars, molar: average adult crowns).
TOOTH_WIDTHS = (0.86, 0.66, 0.76, 0.7, 0.68, 1.0)


def _grid_triangles(rows: int, columns: int) -> np.ndarray:
    """Triangles of a (rows+1) x (columns+1) vertex grid, row-major (t, 3)."""
    index = np.arange((rows + 1) * (columns + 1)).reshape(rows + 1, columns + 1)
    a = index[:-1, :-1].ravel()
    b = index[:-1, 1:].ravel()
    c = index[1:, 1:].ravel()
    d = index[1:, :-1].ravel()
    return np.vstack([np.column_stack([a, b, c]), np.column_stack([a, c, d])])


def eyeball_centre(rim: np.ndarray, radius: float = EYEBALL_RADIUS, proud: float = 0.03) -> np.ndarray:
    """Centre (3,) of the eyeball behind an eye opening whose margin nodes are ``rim`` (k, 3).

    The ball is centred behind the opening's centroid at the depth where, on average, its
    surface meets the lid margins, then moved ``proud`` cm forward: the lids lie on the ball
    and no gap opens at the corners.
    """
    centre = rim.mean(axis=0)
    lateral2 = ((rim[:, :2] - centre[:2]) ** 2).sum(axis=1)
    surface_above_centre = np.sqrt(np.clip(radius**2 - lateral2, 0.0, None))
    centre[2] = float(np.mean(rim[:, 2] - surface_above_centre)) + proud
    return centre


def eyeball(name: str, centre: np.ndarray, radius: float = EYEBALL_RADIUS, segments: int = 40) -> RenderPart:
    """The front of a sphere looking along +z (a cap to :data:`BACK_ANGLE`), coloured sclera
    / iris / pupil by the angle from its gaze."""
    rings = segments // 2
    # Only the front of the ball is ever seen through the opening; leaving out the back
    # keeps it from showing behind the face mask in side views.
    theta = np.linspace(0.0, BACK_ANGLE, rings + 1)  # 0 at the front pole (the gaze)
    phi = np.linspace(0.0, 2.0 * np.pi, segments + 1)
    tt, pp = np.meshgrid(theta, phi, indexing="ij")
    # Latitude rings placed at the iris and pupil edges keep the colour borders crisp.
    tt = np.where(np.abs(tt - IRIS_ANGLE) < 0.5 * BACK_ANGLE / rings, IRIS_ANGLE, tt)
    tt = np.where(np.abs(tt - PUPIL_ANGLE) < 0.5 * BACK_ANGLE / rings, PUPIL_ANGLE, tt)
    direction = np.stack([np.sin(tt) * np.cos(pp), np.sin(tt) * np.sin(pp), np.cos(tt)], axis=-1).reshape(-1, 3)
    vertices = centre + radius * direction
    angle = tt.ravel()
    colors = np.where(
        (angle <= PUPIL_ANGLE)[:, None],
        PUPIL,
        np.where((angle < IRIS_ANGLE - 0.05)[:, None], IRIS, np.where((angle <= IRIS_ANGLE)[:, None], IRIS_RIM, SCLERA)),
    )
    triangles = _grid_triangles(rings, segments)[:, [0, 2, 1]]
    return RenderPart(name=name, vertices=vertices, triangles=triangles, colors=colors.astype(float), material="eye")


#: The socket backing shows only at the inner eye corners, where the caruncle is: pink.
SOCKET = np.array([0.72, 0.44, 0.44])


def eye_socket(name: str, rim: np.ndarray, centre: np.ndarray, depth: float = 0.4) -> RenderPart:
    """A pink lining behind an eye opening: a fan from the eyeball's centre to the lid
    margins (``rim`` (k, 3), in order) pushed ``depth`` cm back and spread 25 % outward.

    The eyeball stands in front of it in the middle; at the eye corners, where the ball
    cannot reach, a line of sight through the opening ends on it instead of the
    background, and what shows is pink like the inner eye corner. The margins are fixed
    supports, so the lining never moves.
    """
    middle = rim[:, :2].mean(axis=0)
    ring = rim.copy()
    ring[:, :2] = middle + 1.25 * (rim[:, :2] - middle)
    ring[:, 2] -= depth
    vertices = np.vstack([centre[None, :], ring])
    k = np.arange(len(rim))
    triangles = np.column_stack([np.zeros(len(rim), dtype=int), 1 + k, 1 + (k + 1) % len(rim)])
    normals = np.cross(vertices[triangles[:, 1]] - vertices[triangles[:, 0]],
                       vertices[triangles[:, 2]] - vertices[triangles[:, 0]])
    if normals[:, 2].sum() < 0:  # face the viewer whichever way the rim runs
        triangles = triangles[:, [0, 2, 1]]
    colors = np.tile(SOCKET, (len(vertices), 1))
    # Shaded as skin: what shows of it is the pink inner eye corner, not a dark hole.
    return RenderPart(name=name, vertices=vertices, triangles=triangles, colors=colors, material="skin")


def _tooth_shading(arc: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per arc position (cm from the midline): (edge rounding 0..1, gap darkness 0..1)."""
    edges = np.concatenate([[0.0], np.cumsum(TOOTH_WIDTHS)])
    a = np.abs(arc)
    k = np.clip(np.searchsorted(edges, a) - 1, 0, len(TOOTH_WIDTHS) - 1)
    left, width = edges[k], np.asarray(TOOTH_WIDTHS)[k]
    t = np.clip((a - left) / width, 0.0, 1.0)
    distance = np.minimum(t, 1.0 - t) * width  # to the nearest tooth border, cm
    rounding = 1.0 - np.clip(distance / 0.12, 0.0, 1.0)
    gap = np.exp(-((distance / 0.03) ** 2))
    return rounding, gap


def teeth_row(
    name: str, front: np.ndarray, top: float, bottom: float, edge_is_bottom: bool, columns: int = 48
) -> RenderPart:
    """A row of teeth on an arch: a slab with a front, a back and a biting edge.

    ``front`` (3,) is the midline point of the labial surface at the biting edge, cm; the
    arch curves back along -z (a parabola through the canines) for about 4 cm of width; the
    slab spans heights ``top`` .. ``bottom``; the biting edge is scalloped per tooth.
    """
    arc = np.linspace(-2.1, 2.1, columns + 1)
    x = arc * (1.0 - 0.03 * arc**2)
    depth = 0.22 * arc**2
    rounding, gap = _tooth_shading(arc)
    rows = 6
    heights = np.linspace(top, bottom, rows + 1)
    edge = bottom if edge_is_bottom else top
    inward = -1.0 if edge_is_bottom else 1.0  # from the biting edge toward the gum
    layers = []
    for thickness in (0.0, 0.55):
        y = np.tile(heights[:, None], (1, columns + 1))
        y_edge = edge + inward * 0.1 * rounding  # each tooth's corners rounded off
        y = np.where(np.isclose(heights, edge)[:, None], y_edge[None, :], y)
        # The back face is the lingual surface: thinner toward the biting edge.
        z = front[2] - depth[None, :] - thickness * (0.4 + 0.6 * np.abs(heights - edge)[:, None] / abs(top - bottom))
        layers.append(np.stack([np.tile(x, (rows + 1, 1)), y, z], axis=-1).reshape(-1, 3))
    front_layer, back_layer = layers
    count = (rows + 1) * (columns + 1)
    tris = _grid_triangles(rows, columns)
    # Heights run top -> bottom: as built the front faces +z.
    triangles = np.vstack([tris[:, [0, 2, 1]], count + tris])
    # Close the biting edge between the front and back layers.
    edge_row = 0 if not edge_is_bottom else rows
    i = edge_row * (columns + 1) + np.arange(columns)
    strip = np.vstack([np.column_stack([i, i + 1, count + i + 1]), np.column_stack([i, count + i + 1, count + i])])
    triangles = np.vstack([triangles, strip if edge_is_bottom else strip[:, [0, 2, 1]]])
    vertices = np.vstack([front_layer, back_layer]) + np.array([front[0], 0.0, 0.0])
    shade = np.tile(gap, rows + 1)
    color = TOOTH[None, :] + shade[:, None] * (TOOTH_GAP - TOOTH)[None, :]
    colors = np.vstack([color, color * 0.85])
    return RenderPart(name=name, vertices=vertices, triangles=triangles, colors=colors, material="teeth")


def nodes_binding(rows: int, nodes, node_count: int, weights=None) -> sp.csr_matrix:
    """A (rows, node_count) binding where every row averages the same few nodes."""
    nodes = np.asarray(nodes)
    weights = np.full(len(nodes), 1.0 / len(nodes)) if weights is None else np.asarray(weights)
    r = np.repeat(np.arange(rows), len(nodes))
    c = np.tile(nodes, rows)
    w = np.tile(weights, rows)
    return sp.csr_matrix((w, (r, c)), shape=(rows, node_count))


def mouth_cavity(skin_vertices: np.ndarray, mouth_centre: np.ndarray, half_width: float, half_height: float,
                 node_count: int, rings: int = 10, sectors: int = 48) -> RenderPart:
    """A dark cup behind the lips, its rim bound to the skin nodes it hides behind.

    The rim is an ellipse (``half_width`` x ``half_height`` cm, about ``mouth_centre``)
    0.3 cm behind the skin; the cup deepens to 2.6 cm behind the rim at its centre. Each
    vertex follows its rim point's nearest skin node with a weight that falls from 1 at the
    rim to 0.3 at the centre, so the cup opens with the mouth and stays hidden behind the
    skin at rest.
    """
    radius = np.linspace(1.0, 0.0, rings + 1)
    angle = np.linspace(0.0, 2.0 * np.pi, sectors + 1)
    rr, aa = np.meshgrid(radius, angle, indexing="ij")
    rim_x = mouth_centre[0] + half_width * np.cos(angle)
    rim_y = mouth_centre[1] + half_height * np.sin(angle)
    # The rim point's nearest skin node (in the front view) gives its depth and binding.
    front = skin_vertices[:, :2]
    d2 = (front[:, 0][None, :] - rim_x[:, None]) ** 2 + (front[:, 1][None, :] - rim_y[:, None]) ** 2
    nearest = np.argmin(d2, axis=1)
    rim_z = skin_vertices[nearest, 2] - 0.3
    x = mouth_centre[0] + rr * half_width * np.cos(aa)
    y = mouth_centre[1] + rr * half_height * np.sin(aa)
    z = rim_z[None, :] - 2.6 * np.sqrt(np.clip(1.0 - rr**2, 0.0, 1.0))
    vertices = np.stack([x, y, z], axis=-1).reshape(-1, 3)
    depth = (1.0 - rr).ravel()[:, None]
    colors = CAVITY[None, :] + depth * (CAVITY_DEEP - CAVITY)[None, :]
    triangles = _grid_triangles(rings, sectors)
    weight = (1.0 - 0.7 * (1.0 - rr)).ravel()
    columns = np.tile(nearest, rings + 1)
    binding = sp.csr_matrix((weight, (np.arange(len(weight)), columns)), shape=(len(weight), node_count))
    return RenderPart(name="mouth.cavity", vertices=vertices, triangles=triangles, colors=colors,
                      material="cavity", binding=binding)


def standard_parts(skin, tongue) -> tuple:
    """Eyeballs (with sockets), teeth and the mouth cavity placed from a skin's landmarks.

    Needs the ``inner.0``, ``inner.11`` and ``chin.0`` ... ``chin.2`` landmarks; the eyes
    need the ``eye.left.rim`` / ``eye.right.rim`` chains and are left out without them.
    Heights are taken from the mouth slit, so a user face with its own placement fits.
    """
    v = skin.vertices
    lm = skin.landmarks
    node_count = skin.node_count + tongue.node_count
    result = []
    for side in ("left", "right"):
        chain = skin.chains.get(f"eye.{side}.rim")
        if not chain:
            continue
        rim = v[list(chain)]
        centre = eyeball_centre(rim)
        result.append(eyeball(f"eye.{side}", centre))
        result.append(eye_socket(f"eye.{side}.socket", rim, centre))
    lip_front = 0.5 * (v[lm["inner.0"]] + v[lm["inner.11"]])
    slit = float(lip_front[1])
    upper = teeth_row("teeth.upper", lip_front - (0.0, 0.0, 0.55), top=slit + 0.95, bottom=slit - 0.05,
                      edge_is_bottom=True)
    lower = teeth_row("teeth.lower", lip_front - (0.0, 0.0, 0.68), top=slit + 0.12, bottom=slit - 1.05,
                      edge_is_bottom=False)
    # The lower teeth follow the jaw: the mean displacement of the top chin nodes.
    chin = [lm["chin.0"], lm["chin.1"], lm["chin.2"]]
    lower = RenderPart(name=lower.name, vertices=lower.vertices, triangles=lower.triangles, colors=lower.colors,
                       material=lower.material, binding=nodes_binding(len(lower.vertices), chin, node_count))
    cavity = mouth_cavity(v, np.array([lip_front[0], slit - 0.25, 0.0]), 2.95, 1.95, node_count)
    return tuple(result) + (upper, lower, cavity)
