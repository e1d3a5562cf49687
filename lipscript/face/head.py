"""The rest of the head behind the face mask: cranium, cheeks, jaw and neck, placed from the face.

The face mask is a shell open at the back. Behind it the head's shape is the zero set of an
implicit function (:func:`head_field`: negative inside, about a distance in cm) that joins,
with rounded unions, an egg-shaped cranium (its length from the glabella back, breadth and
height the conformation's), the face's sides (elliptic cross-sections by height, each
fitted to the mask's rim so the surface continues it, bounded below by the jaw's border,
which rises toward the gonion at the sides and slopes down to the throat under the chin)
and an elliptic neck down past the base of the throat, its front leaning back below the
throat (the cervicomental angle about 114 deg; 105-120 in adults).

One mesh, ``head`` (:func:`head_surface`), covers it from the mask's rim: each rim point's
strip leaves along the mask's own surface (so the shading runs on without a crease), lands
tangent to the head's surface, then runs over it (each point on a ray's crossing, found by a
scan and bisection) to a pole behind the head, so the only edge is the rim: no seam, no
intersection. Near the rim it follows its rim nodes (and, under the jaw, the mandible); the
rest is rigid with the skull: the skin under the chin stretches to the throat as the jaw
opens.

Ears (:mod:`.ears`) and the hair cap (:mod:`.hair`) are placed on the same surface.
Anthropometric sources for the defaults: Farkas (1994), *Anthropometry of the Head and
Face*: head length (glabella - opisthocranion) 18-20 cm, breadth (euryon - euryon) 14-16 cm,
vertex - menton about 22-23 cm; neck circumference 35-38 cm (adult clinical surveys).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from .ears import ears
from .easing import smoothstep
from .hair import fringe, hair_cap, hair_colors
from .model import RenderPart

#: Rounding of the unions, cm: cranium with the face's sides, and both with the neck.
JAW_BLEND, NECK_BLEND = 2.0, 1.8
#: The cranium's front stands this far behind the glabella at the eye line and slopes
#: forward above it (cm of depth per cm of height), so it stays behind the eyeballs and the
#: forehead and meets the forehead's rim where the band leaves it.
CRANIUM_FRONT_BEHIND, CRANIUM_FRONT_SLOPE = 2.6, 0.34
#: The lower border of the face's sides (the mandible's): how much it rises per cm toward
#: the back at the sides (menton to gonion: about 3 cm over 7) and falls per cm toward the
#: back at the midline (the submental skin between the mandible's halves, sloping down to
#: the throat), and the half-width, cm, over which the one turns into the other.
JAW_BORDER_RISE, SUBMENTAL_FALL, SUBMENTAL_HALF_WIDTH = 0.42, 0.05, 3.2
#: The border's rounding, cm (the jaw line seen from below and in profile; 1.2 drew a hard
#: dark line under the jaw in profile).
JAW_BORDER_ROUND = 2.2
#: How far the neck runs below the chin, cm (past the base of the throat, 10-12 cm below
#: the menton: the frame cuts it); the neck front's depth behind the chin's rim at
#: :data:`NECK_REFERENCE_BELOW` cm below the chin (where its cross-section is the
#: conformation's circumference), and how far its front leans back per cm down (the neck
#: inclines forward from the shoulders: its front falls back below the throat, and with
#: the submental slope gives the cervicomental angle, 105-120 deg in adults: Ellenbogen &
#: Karlin 1980, Plast. Reconstr. Surg. 66:826).
NECK_BELOW_CHIN, THROAT_BEHIND_CHIN, NECK_REFERENCE_BELOW, NECK_LEAN = 13.0, 5.0, 5.0, 0.15
#: The rim nodes whose side fits the cheeks' cross-sections: those leaving the mask
#: sideways (the outward direction's x at least this), not up over the brow or down under
#: the jaw.
SIDE_FIT_MIN_OUT = 0.3
#: How much wider than its rim node each cheek section reaches, cm: the wider, the more
#: gently the side turns from the mask's slope at the rim to facing sideways (0.35 turned
#: it over 0.7 cm: a light mask against a dark band, a line down the cheek in profile).
CHEEK_REACH = 0.9
#: ... and below the mouth (the jaw: wider sections there made the lower face square in
#: front, the gonion 12.6 cm across instead of about 10), blending over the 2.5 cm from
#: 1.5 cm below the mouth's slit.
CHEEK_REACH_JAW = 0.35
#: The cheek sections' smoothing along the height, cm (a Gaussian's standard deviation).
SECTION_SMOOTHING = 0.6
#: Passes of smoothing of the rim's normals and directions along the loop.
RIM_SMOOTHING = 3
#: The closing cone's colour: the mouth's deep dark (parts.CAVITY_DEEP), as a line of sight
#: into the head past the mouth's inside would find it.
PLUG_COLOR = np.array([0.03, 0.01, 0.01])
#: Strips of the head's mesh per rim node (the rim's 72 nodes give the back of the head too
#: coarse a mesh for the hairline's colour).
STRIPS_PER_NODE = 2
#: The band's reach along the mask's direction before it is laid onto the surface, cm.
BAND_REACH = 2.0
#: ... and how much further it reaches per unit of the direction's downward part (under the
#: chin and the jaw: the band there is what follows the jaw, and over 2 cm an opened jaw's
#: chin dropped below the rigid floor behind it, folding the band inside out), cm.
BAND_REACH_DOWN = 3.0
#: Where along the band (from the rim, as a share of it) its curve starts to be laid onto
#: the head's surface, and over how much: near the rim it leaves along the mask, further on
#: it lies on the surface (the submental slope), so the mesh draws the profile the field has.
BAND_ONTO_SURFACE = (0.3, 0.5)


@dataclass(frozen=True)
class HeadShape:
    """Where the parts of the head go, cm (x right, y up, z toward the viewer).

    ``glabella`` (3,) the forehead's most forward point between the brows; ``chin_y`` the
    menton's height; ``eye_y`` the eye line; ``nose_base_y`` the subnasale's height;
    ``mouth_z`` the lips' front; ``jaw_half_width`` the mask's half-width below the mouth.
    The rest are the conformation's (:data:`lipscript.face.conformation.PARAMETERS`).
    """

    glabella: np.ndarray
    chin_y: float
    chin_z: float
    eye_y: float
    nose_base_y: float
    mouth_z: float
    jaw_half_width: float
    length: float = 18.8
    breadth: float = 14.8
    height: float = 22.5
    neck_circumference: float = 36.5
    ear_length: float = 6.3
    ear_protrusion: float = 1.8
    #: The cheeks' elliptic cross-sections by height: (heights (k,) ascending, half-widths
    #: (k,), half-depths (k,), centre depths (k,)), cm (:func:`_cheek_sections`).
    cheek: tuple = ((0.0,), (6.9,), (3.7,), (-4.7,))

    @property
    def cranium_centre(self) -> np.ndarray:
        """(3,) the cranium's centre: half its length behind the glabella, 1 cm above it."""
        return self.glabella + (0.0, 1.0, -0.5 * self.length)

    @property
    def tragion_z(self) -> float:
        """Depth of the ear's front (the tragion): about 9 cm behind the glabella (the
        tragion - nasion distance, 11-12 cm, less the head's half-breadth across)."""
        return float(self.glabella[2] - 9.0 * self.length / 19.0)

    @property
    def ear_top_y(self) -> float:
        """Height of the ear's top: at the brows' level (2 cm above the eye line, the brows'
        upper edge: the ear, 5.5-7 cm long, then ends near the nose's base)."""
        return self.eye_y + 2.0

    @property
    def vertex_y(self) -> float:
        """Height of the top of the head (vertex)."""
        return self.chin_y + self.height

    @property
    def neck_axes(self) -> tuple:
        """(half-width, half-depth) of the neck's ellipse, cm: depth 0.95 of the width and
        the circumference (Ramanujan's approximation) the conformation's."""
        ratio = 0.95
        h = ((1 - ratio) / (1 + ratio)) ** 2
        half_width = self.neck_circumference / (np.pi * (1 + ratio) * (1 + 3 * h / (10 + np.sqrt(4 - 3 * h))))
        return float(half_width), float(ratio * half_width)

    @property
    def neck_centre_z(self) -> float:
        """Depth of the neck's axis, cm (its front :data:`THROAT_BEHIND_CHIN` behind the
        chin at :attr:`neck_reference_y`)."""
        return self.chin_z - THROAT_BEHIND_CHIN - self.neck_axes[1]

    @property
    def neck_reference_y(self) -> float:
        """Height where the neck's cross-section is the conformation's ellipse, cm."""
        return self.chin_y - NECK_REFERENCE_BELOW


def head_shape(skin, **conformation) -> HeadShape:
    """The :class:`HeadShape` of a skin (its landmarks and midline) and conformation values
    (``head_length``, ``head_breadth``, ``head_height``, ``neck_circumference``,
    ``ear_length``, ``ear_protrusion``; missing ones take their defaults)."""
    v = np.asarray(skin.vertices, dtype=float)
    marks = skin.landmarks
    nose = v[marks["nose.tip"]]
    corners = [v[marks[k]] for k in ("eye.left.inner", "eye.right.inner", "eye.left.outer", "eye.right.outer")
               if k in marks]
    # Without eye landmarks: the eye line lies about 2.9 cm above the nose tip (the default face's).
    eye_y = float(np.mean([c[1] for c in corners])) if corners else float(nose[1] + 2.9)
    midline = v[np.abs(v[:, 0]) < 0.15 * max(1.0, np.ptp(v[:, 0]) / 13.0)]
    brow = midline[(midline[:, 1] > eye_y + 0.2) & (midline[:, 1] < eye_y + 2.0)]
    glabella = brow[np.argmax(brow[:, 2])] if len(brow) else nose + (0.0, 3.5, -2.0)
    glabella = np.array([0.0, glabella[1], glabella[2]])
    chin = v[np.argmin(v[:, 1])]
    under_nose = midline[(midline[:, 1] < nose[1]) & (midline[:, 1] > nose[1] - 1.5)]
    nose_base_y = float(under_nose[np.argmin(under_nose[:, 2]), 1]) if len(under_nose) else float(nose[1] - 0.8)
    lips = [v[marks[k]] for k in ("inner.0", "inner.11") if k in marks]
    mouth_z = float(max(p[2] for p in lips)) if lips else float(nose[2] - 1.0)
    lower = v[v[:, 1] < 0.5 * (nose[1] + chin[1])]
    names = {"head_length": "length", "head_breadth": "breadth", "head_height": "height",
             "neck_circumference": "neck_circumference", "ear_length": "ear_length",
             "ear_protrusion": "ear_protrusion"}
    values = {field: float(conformation[name]) for name, field in names.items() if name in conformation}
    values["cheek"] = _cheek_sections(skin)
    return HeadShape(glabella=glabella, chin_y=float(chin[1]), chin_z=float(chin[2]), eye_y=eye_y,
                     nose_base_y=nose_base_y, mouth_z=mouth_z, jaw_half_width=float(np.abs(lower[:, 0]).max()),
                     **values)


def _cheek_sections(skin) -> tuple:
    """The cheeks' cross-sections (see :attr:`HeadShape.cheek`): at each rim node on the +x
    side leaving the mask sideways, the ellipse about the midline that passes through the
    node with the mask's own slope there (dz/dx of the outward direction, so the band leaves
    the rim onto a surface that continues it: no groove, no step) and reaches
    :data:`CHEEK_REACH` wider than the node (:data:`CHEEK_REACH_JAW` along the jaw), smoothed along the height;
    below and above the fitted nodes the nearest section holds (the jaw's border and the
    cranium bound the cylinder)."""
    _, rim, outward, _ = _rim_directions(skin)
    side = (rim[:, 0] > 0.1) & (outward[:, 0] >= SIDE_FIT_MIN_OUT)
    x0, y0, z0 = rim[side].T
    slope = np.clip(-outward[side, 2] / outward[side, 0], 0.5, 4.0)
    marks, v = skin.landmarks, np.asarray(skin.vertices, dtype=float)
    slit = float(v[marks["inner.0"], 1]) if "inner.0" in marks else float(np.median(v[:, 1]))
    reach = CHEEK_REACH_JAW + (CHEEK_REACH - CHEEK_REACH_JAW) * smoothstep((y0 - slit + 1.5) / 2.5)
    half_width = x0 + reach
    across = np.sqrt(1.0 - (x0 / half_width) ** 2)
    half_depth = slope * across * half_width * half_width / x0
    centre = z0 - half_depth * across
    # On a regular grid of heights, held beyond the fitted nodes, then smoothed with a
    # Gaussian of SECTION_SMOOTHING cm: the sections change smoothly with height, also where
    # the fit ends (held there without smoothing, the kink in the widths drew a horizontal
    # crease across the jaw's angle).
    order = np.argsort(y0)
    heights = np.arange(y0.min() - 4.0, y0.max() + 4.0, 0.25)
    sections = np.array([np.interp(heights, y0[order], c[order]) for c in (half_width, half_depth, centre)])
    kernel = np.exp(-0.5 * (np.arange(-12, 13) * 0.25 / SECTION_SMOOTHING) ** 2)
    padded = np.pad(sections, ((0, 0), (12, 12)), mode="edge")
    sections = np.array([np.convolve(row, kernel / kernel.sum(), mode="valid") for row in padded])
    return tuple(tuple(float(x) for x in row) for row in (heights, *sections))


def _smin(a: np.ndarray, b: np.ndarray, k: float) -> np.ndarray:
    """Smooth minimum (a rounded union of two implicit solids), blending over ``k``."""
    h = np.clip(k - np.abs(a - b), 0.0, None) / k
    return np.minimum(a, b) - h * h * k * 0.25


def _egg(q: np.ndarray, low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """About the distance (cm) from points ``q`` (n, 3) relative to a centre to an
    ellipsoid whose semi-axes are ``high`` (3,) on the positive side of each axis and
    ``low`` (3,) on the negative (C1 across the axes' planes); negative inside."""
    a = np.where(q >= 0.0, high, low)
    k0 = np.linalg.norm(q / a, axis=1)
    k1 = np.linalg.norm(q / (a * a), axis=1)
    return k0 * (k0 - 1.0) / np.maximum(k1, 1e-12)


def head_field(shape: HeadShape, points: np.ndarray) -> np.ndarray:
    """(n,) the head's implicit function at ``points`` (n, 3) cm: about the signed distance
    to the surface of cranium, jaw block and neck, negative inside."""
    p = np.asarray(points, dtype=float)
    # Cranium: an egg, its front cut back (a rounded intersection) behind the face.
    centre = shape.cranium_centre
    up = shape.vertex_y - centre[1]
    half = 0.5 * shape.length
    cranium = _egg(p - centre, np.array([0.5 * shape.breadth, 0.72 * up, half]),
                   np.array([0.5 * shape.breadth, up, half]))
    slope = CRANIUM_FRONT_SLOPE
    front = ((p[:, 2] - (shape.glabella[2] - CRANIUM_FRONT_BEHIND)) - slope * (p[:, 1] - shape.eye_y)) \
        / np.sqrt(1.0 + slope * slope)
    cranium = -_smin(-cranium, -front, 1.2)
    # The face's sides: elliptic cross-sections by height fitted to the mask's rim
    # (:func:`_cheek_sections`), bounded above by the temples (into the cranium) and below
    # by the jaw's border, which rises toward the gonion at the sides and falls toward the
    # throat at the midline (the submental slope), both rounded.
    heights, widths, depths, centres = (np.asarray(c, dtype=float) for c in shape.cheek)
    ca, cb, cz = (np.interp(p[:, 1], heights, c) for c in (widths, depths, centres))
    cheek = (np.sqrt((p[:, 0] / ca) ** 2 + ((p[:, 2] - cz) / cb) ** 2) - 1.0) * cb
    cheek = -_smin(-cheek, -(p[:, 1] - (shape.eye_y + 3.5)), 2.0)
    back = np.maximum(shape.chin_z - p[:, 2], 0.0)
    lateral = smoothstep(np.abs(p[:, 0]) / SUBMENTAL_HALF_WIDTH)
    border = shape.chin_y + back * (JAW_BORDER_RISE * lateral - SUBMENTAL_FALL * (1.0 - lateral))
    jaw = -_smin(-cheek, -(border - p[:, 1]), JAW_BORDER_ROUND)
    # Neck: an elliptic cylinder from inside the cranium to below the base of the throat,
    # its front half deeper above the reference height and shallower below (it leans).
    a, c = shape.neck_axes
    front = np.clip(c + NECK_LEAN * (p[:, 1] - shape.neck_reference_y), 0.5 * c, 2.0 * c)
    depth = np.where(p[:, 2] > shape.neck_centre_z, front, c)
    radial = np.sqrt((p[:, 0] / a) ** 2 + ((p[:, 2] - shape.neck_centre_z) / depth) ** 2)
    neck = (radial - 1.0) * np.minimum(depth, a)
    neck = np.maximum(neck, np.maximum(p[:, 1] - centre[1], shape.chin_y - NECK_BELOW_CHIN - p[:, 1]))
    return _smin(_smin(cranium, jaw, JAW_BLEND), neck, NECK_BLEND)


def field_normal(shape: HeadShape, points: np.ndarray, step: float = 0.01) -> np.ndarray:
    """(n, 3) unit outward normals of the head's surface near ``points`` (central differences)."""
    grad = np.stack([head_field(shape, points + d) - head_field(shape, points - d)
                     for d in np.eye(3) * step], axis=1)
    return grad / np.maximum(np.linalg.norm(grad, axis=1, keepdims=True), 1e-12)


def surface_centre(shape: HeadShape) -> np.ndarray:
    """(3,) the point the head's surface is star-shaped about (inside cranium and neck)."""
    return np.array([0.0, shape.chin_y + 4.5, shape.neck_centre_z + 0.6])


def ray_radius(shape: HeadShape, origin: np.ndarray, directions: np.ndarray, reach: float = 45.0) -> np.ndarray:
    """(n,) distance from ``origin`` (3,) or (n, 3) along unit ``directions`` (n, 3) to the head's surface
    (its outermost crossing): a scan in steps of 0.25 cm, then 30 bisections."""
    origin = np.broadcast_to(np.asarray(origin, dtype=float), directions.shape)
    steps = np.arange(0.0, reach, 0.25)
    samples = origin[:, None, :] + directions[:, None, :] * steps[None, :, None]
    inside = head_field(shape, samples.reshape(-1, 3)).reshape(len(directions), len(steps)) < 0.0
    last = len(steps) - 1 - np.argmax(inside[:, ::-1], axis=1)
    low, high = steps[last], steps[np.minimum(last + 1, len(steps) - 1)]
    for _ in range(30):
        middle = 0.5 * (low + high)
        out = head_field(shape, origin + directions * middle[:, None]) >= 0.0
        high = np.where(out, middle, high)
        low = np.where(out, low, middle)
    return 0.5 * (low + high)


def cervicomental_angle(shape: HeadShape) -> float:
    """Degrees: the head's midline profile's angle under the chin, at the cervical point (the
    profile's deepest point between the menton and the neck's front 9 cm below the chin)
    between the menton and that neck point. Adults 105-120 (Ellenbogen & Karlin 1980)."""
    menton = np.array([shape.chin_y, shape.chin_z])  # (y, z)
    origin = np.array([0.0, shape.chin_y + 1.0, shape.chin_z - 7.0])
    angle = np.radians(np.linspace(10.0, 100.0, 400))  # forward and down to straight down
    directions = np.column_stack([np.zeros_like(angle), -np.sin(angle), np.cos(angle)])
    profile = (origin + directions * ray_radius(shape, origin, directions)[:, None])[:, 1:]
    profile = profile[(profile[:, 1] < shape.chin_z - 0.2) & (profile[:, 0] > shape.chin_y - 9.0)]
    neck = profile[np.argmin(profile[:, 0])]
    chord = neck - menton
    across = np.array([-chord[1], chord[0]]) / np.linalg.norm(chord)
    cervical = profile[np.argmax(np.abs((profile - menton) @ across))]
    a, b = menton - cervical, neck - cervical
    return float(np.degrees(np.arccos(a @ b / np.linalg.norm(a) / np.linalg.norm(b))))


def vertex_normals(vertices: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """(n, 3) unit area-weighted vertex normals of a mesh."""
    corners = vertices[triangles]
    face_normals = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    normals = np.zeros_like(vertices)
    for k in range(3):
        np.add.at(normals, triangles[:, k], face_normals)
    return normals / np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-300)


def _hermite(p0, t0, p1, t1, s):
    """Points (len(s), n, 3) of cubic Hermite curves from p0 (n, 3) with tangent t0 to p1
    with tangent t1 (tangents scaled by the chord), at parameters s (m,)."""
    s = s[:, None, None]
    h00, h10 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s
    h01, h11 = -2 * s**3 + 3 * s**2, s**3 - s**2
    return h00 * p0[None] + h10 * t0[None] + h01 * p1[None] + h11 * t1[None]


#: Where the strips meet behind the head: the direction from :func:`surface_centre`
#: (back and a little up, so no strip runs from its antipode).
BACK_POLE = np.array([0.0, 0.2, -1.0]) / np.sqrt(1.04)


def _slerp(a: np.ndarray, b: np.ndarray, f: np.ndarray) -> np.ndarray:
    """(len(f), n, 3) unit vectors along the great circles from ``a`` (n, 3) to ``b`` (3,)."""
    angle = np.arccos(np.clip(a @ b, -1.0, 1.0))[None, :, None]
    f = f[:, None, None]
    sine = np.maximum(np.sin(angle), 1e-9)
    return (np.sin((1.0 - f) * angle) * a[None] + np.sin(f * angle) * b[None, None]) / sine


def _border_across(vertices: np.ndarray, triangles: np.ndarray, loop: np.ndarray) -> np.ndarray:
    """(k, 3) unit directions across each rim edge (loop[i], loop[i + 1]) away from the mask,
    in the plane of the mask's triangle on that edge (perpendicular to the edge)."""
    a, b = loop, np.roll(loop, -1)
    n = len(vertices)
    # Each triangle's three edges, either way round, keyed by their (sorted) end nodes.
    first = np.concatenate([triangles[:, 0], triangles[:, 1], triangles[:, 2]]).astype(np.int64)
    second = np.concatenate([triangles[:, 1], triangles[:, 2], triangles[:, 0]]).astype(np.int64)
    opposite = np.concatenate([triangles[:, 2], triangles[:, 0], triangles[:, 1]])
    keys = np.minimum(first, second) * n + np.maximum(first, second)
    order = np.argsort(keys)
    wanted = np.minimum(a, b).astype(np.int64) * n + np.maximum(a, b)
    inner = opposite[order[np.clip(np.searchsorted(keys[order], wanted), 0, len(keys) - 1)]]
    edge = vertices[b] - vertices[a]
    edge /= np.linalg.norm(edge, axis=1, keepdims=True)
    away = 0.5 * (vertices[a] + vertices[b]) - vertices[inner]
    away -= np.sum(away * edge, axis=1, keepdims=True) * edge
    return away / np.maximum(np.linalg.norm(away, axis=1, keepdims=True), 1e-12)


def _rim_directions(skin) -> tuple:
    """(loop, rim (k, 3), outward (k, 3), normal (k, 3)): the ``face.boundary`` nodes, their
    positions, the unit direction leaving the mask across its rim in its tangent plane,
    and the mask's unit normals there."""
    loop = np.asarray(skin.chains["face.boundary"])
    v = np.asarray(skin.vertices, dtype=float)
    rim = v[loop]
    normal = vertex_normals(v, np.asarray(skin.triangles))[loop]
    # The rim's normals come from one row of triangles and wobble node to node; smoothed
    # along the loop (a few passes of a 1-2-1 filter) the strips leave it evenly.
    for _ in range(RIM_SMOOTHING):
        normal = 0.25 * (np.roll(normal, 1, axis=0) + 2.0 * normal + np.roll(normal, -1, axis=0))
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    # Across the rim in the plane of the mask's own border triangles (each rim edge's
    # triangle, the direction from its inner corner across the edge, averaged over a node's
    # two edges, one 1-2-1 pass): the band then continues the mask's last row with no fold.
    # (Leaving in the plane of the smoothed normal instead folded the surface by up to 20 deg
    # across the rim: a lighter mask against a darker band, a line in profile.)
    across = _border_across(v, np.asarray(skin.triangles), loop)
    outward = across + np.roll(across, 1, axis=0)
    outward = 0.25 * (np.roll(outward, 1, axis=0) + 2.0 * outward + np.roll(outward, -1, axis=0))
    outward /= np.linalg.norm(outward, axis=1, keepdims=True)
    return loop, rim, outward, normal


def head_surface(skin, shape: HeadShape, node_count: int, jaw=None, band_rings: int = 8,
                 back_rings: int = 30) -> RenderPart:
    """``head``: the head's skin behind the mask, from its rim (the ``face.boundary``
    chain) round the cranium and down the neck, one mesh of strips, one per rim node.

    The band (the first ``band_rings`` rings): a cubic curve leaving the rim along the mask's
    own surface (perpendicular to the rim, in its tangent plane: no crease) and landing
    tangent to the head's surface (:func:`head_field`) at the nearest point to where the
    mask's direction, followed :data:`BAND_REACH` cm, ends. Then ``back_rings`` rings on the
    surface: the strip's direction from :func:`surface_centre` turns along a great circle to
    :data:`BACK_POLE`, where all strips meet (a fan), each point on its ray's crossing. So
    the forehead's strips run over the crown, the temples' round the sides and the chin's
    down the throat and up the back of the neck; the mesh is one surface with the mask's
    rim as its only edge. The band's vertices follow their rim node's displacement with a
    weight falling from 1 at the rim to 0 where it lands (and, where the ``jaw`` carries the
    rim, turn with the mandible, by the same weight); the rest is rigid with the skull.
    """
    loop, rim, outward, normal = _rim_directions(skin)
    # STRIPS_PER_NODE strips per rim edge: the extra ones start on the rim's straight edges
    # (so on the mask's boundary, no gap), their rim point and directions interpolated.
    m = STRIPS_PER_NODE
    share = np.tile(np.arange(m) / m, len(loop))
    first = np.repeat(np.arange(len(loop)), m)
    second = (first + 1) % len(loop)

    def between(a):
        return (1.0 - share)[:, None] * a[first] + share[:, None] * a[second]

    rim, normal = between(rim), between(normal)
    outward = between(outward)
    outward /= np.linalg.norm(outward, axis=1, keepdims=True)
    owners = (loop[first], loop[second], share)
    reach = BAND_REACH + BAND_REACH_DOWN * np.clip(-outward[:, 1], 0.0, 1.0)
    land = rim + reach[:, None] * outward
    for _ in range(8):  # Newton steps onto the surface (the field is about a distance)
        land = land - head_field(shape, land)[:, None] * field_normal(shape, land)
    # Smoothed along the loop and put back on the surface: under the jaw neighbouring strips
    # could land on either side of the border's rounding (spikes under the jaw in front).
    for _ in range(2 * STRIPS_PER_NODE):
        land = 0.25 * (np.roll(land, 1, axis=0) + 2.0 * land + np.roll(land, -1, axis=0))
    for _ in range(4):
        land = land - head_field(shape, land)[:, None] * field_normal(shape, land)
    centre = surface_centre(shape)
    start = (land - centre) / np.linalg.norm(land - centre, axis=1, keepdims=True)
    f = np.linspace(0.0, 1.0, back_rings + 1)[1:-1]
    directions = _slerp(start, BACK_POLE, f).reshape(-1, 3)
    back = centre + directions * ray_radius(shape, centre, directions)[:, None]
    back = back.reshape(len(f), len(rim), 3)
    # The band arrives along the strip's first step on the surface (tangent, no kink).
    chord = land - rim
    length = np.linalg.norm(chord, axis=1, keepdims=True)
    arrive = back[0] - land
    arrive /= np.maximum(np.linalg.norm(arrive, axis=1, keepdims=True), 1e-12)
    s = np.linspace(0.0, 1.0, band_rings + 1)
    band = _hermite(rim, outward * length, land, arrive * length, s)
    flat = band[1:].reshape(-1, 3)
    onto = flat.copy()
    for _ in range(4):
        onto = onto - head_field(shape, onto)[:, None] * field_normal(shape, onto)
    # Only the strips leaving downward (under the chin and the jaw), and past the band's
    # first rings (those leave along the mask: no fold at the rim).
    down = np.clip(-outward[:, 1] / 0.3, 0.0, 1.0)[None, :, None]
    laid = smoothstep((s[1:] - BAND_ONTO_SURFACE[0]) / BAND_ONTO_SURFACE[1])[:, None, None] * down
    # The move onto the surface smoothed along the loop (up to 1.3 cm under the jaw, where the
    # curve cuts across the border's rounding): neighbouring strips move alike, no spikes.
    move = onto.reshape(band[1:].shape) - band[1:]
    for _ in range(4 * STRIPS_PER_NODE):
        move = 0.25 * (np.roll(move, 1, axis=1) + 2.0 * move + np.roll(move, -1, axis=1))
    band[1:] = band[1:] + laid * move
    pole = centre + BACK_POLE * ray_radius(shape, centre, BACK_POLE[None])[0]
    vertices = np.vstack([band.reshape(-1, 3), back.reshape(-1, 3), pole[None]])
    count, rings = len(rim), band_rings + len(f)
    index = np.arange((rings + 1) * count).reshape(rings + 1, count)
    a, b = index[:-1], np.roll(index[:-1], -1, axis=1)
    c, d = np.roll(index[1:], -1, axis=1), index[1:]
    last = index[-1]
    fan = np.column_stack([last, np.roll(last, -1), np.full(count, len(vertices) - 1)])
    triangles = np.vstack([np.column_stack([a.ravel(), b.ravel(), c.ravel()]),
                           np.column_stack([a.ravel(), c.ravel(), d.ravel()]), fan])
    ring0 = triangles[:count]
    n = np.cross(vertices[ring0[:, 1]] - vertices[ring0[:, 0]], vertices[ring0[:, 2]] - vertices[ring0[:, 0]])
    if np.sum(n * normal) < 0:  # face out of the head, as the skin's normal does
        triangles = triangles[:, [0, 2, 1]]
    rim_colors = between(np.asarray(skin.colors, dtype=float)[loop])
    colors = _head_colors(skin, shape, rim_colors, vertices, band_rings)
    weight = np.zeros(len(vertices))
    weight[: (band_rings + 1) * count] = np.repeat(1.0 - smoothstep(s / 0.85), count)
    binding = _band_binding(skin, owners, vertices, weight, node_count, jaw)
    vertices, triangles, colors, binding = _plugged(vertices, triangles, colors, binding, count,
                                                     np.array([0.0, shape.chin_y + 1.0, shape.neck_centre_z]))
    # The first ring lies on the rim (its nodes and its edges' midpoints, moving as they do:
    # no jaw term at the rim): welded to it, the join has one shading normal, summed over the
    # mask's and the band's triangles. Each side's own normal there differed by 4.5° at the
    # median rim node and up to 22° (the mask's coarse border row against the band's): a
    # shading seam along the jaw and the cheek (benchmarks/mouth_look.py). The cone's copies keep their own (they face into the head).
    welded = np.full((len(vertices), 2), -1)
    welded[:count, 0] = owners[0]
    welded[:count, 1] = np.where(share[:count] == 0.0, owners[0], owners[1])
    return RenderPart(name="head", vertices=vertices, triangles=triangles, colors=colors, material="skin",
                      binding=binding, welded=welded)


def _plugged(vertices, triangles, colors, binding, count: int, apex: np.ndarray) -> tuple:
    """The head's mesh closed behind the mask: a cone from copies of its first ring (the
    rim's ``count`` points, the same places and bindings, so the renderer treats them as one
    point, yet the rim's normals stay the band's own) to ``apex`` (3,) inside the neck, wound
    to match. Closed and outward, the head is drawn with back-face culling, half its
    fragments; the cone stays behind the mask, under the cavity and behind the eyeballs,
    and is coloured as the mouth's dark depth (:data:`PLUG_COLOR`)."""
    n = len(vertices)
    k = np.arange(count)
    copy, following = n + k, n + (k + 1) % count
    # The first ring's edges as the band runs them; the cone runs them the other way.
    forward = np.isin(triangles[:, 0] * n + triangles[:, 1], k * n + (k + 1) % count).any() \
        or np.isin(triangles[:, 1] * n + triangles[:, 2], k * n + (k + 1) % count).any() \
        or np.isin(triangles[:, 2] * n + triangles[:, 0], k * n + (k + 1) % count).any()
    apex_index = np.full(count, n + count)
    cone = np.column_stack([following, copy, apex_index]) if forward else np.column_stack([copy, following, apex_index])
    binding = sp.csr_matrix(binding)
    binding.sum_duplicates()
    binding.sort_indices()
    extra = sp.vstack([binding[:count], sp.csr_matrix((1, binding.shape[1]))], format="csr")
    return (np.vstack([vertices, vertices[:count], apex[None]]), np.vstack([triangles, cone]),
            np.vstack([colors, np.tile(PLUG_COLOR, (count + 1, 1))]), sp.vstack([binding, extra], format="csr"))


def _head_colors(skin, shape: HeadShape, rim_colors: np.ndarray, vertices: np.ndarray, band_rings: int) -> np.ndarray:
    """(n, 3) the head's colours: the rim's on the band, blending into the skin tone as it
    lands, and a share of the hair's colour under the hair cap's edge (:func:`.hair.fringe`)."""
    count = len(rim_colors)
    tone = skin_tone(skin)
    s = np.linspace(0.0, 1.0, band_rings + 1)
    blend = np.ones(len(vertices))
    blend[: (band_rings + 1) * count] = np.repeat(smoothstep(s / 0.7), count)
    rim = np.tile(rim_colors, (band_rings + 1, 1))
    base = np.tile(tone, (len(vertices), 1))
    base[: len(rim)] = rim
    colors = base + blend[:, None] * (tone[None] - base)
    hair = fringe(shape, vertices)[:, None]
    return np.clip(colors + hair * (hair_colors(shape, vertices) - colors), 0.0, 1.0)


def _band_binding(skin, owners: tuple, vertices, weight, node_count: int, jaw) -> sp.csr_matrix:
    """(n, node_count): each band vertex follows its strip's rim point (the strips run in
    rings; ``owners`` = the two rim nodes (k,) and (k,) of each strip's rim edge and the
    share (k,) of the second) by ``weight`` (n,), and turns with the ``jaw`` by its rim
    point's share of the jaw's carrying."""
    first, second, share = owners
    count = len(first)
    strip = np.arange(len(vertices)) % count
    rows = np.flatnonzero(weight > 0)
    a, b, t = first[strip[rows]], second[strip[rows]], share[strip[rows]]
    binding = sp.csr_matrix((np.r_[weight[rows] * (1 - t), weight[rows] * t], (np.r_[rows, rows], np.r_[a, b])),
                            shape=(len(vertices), node_count))
    if jaw is None:
        return binding
    carry = np.zeros(skin.node_count)
    carry[jaw.nodes] = jaw.shares
    carried = np.zeros(len(vertices))
    carried[rows] = ((1 - t) * carry[a] + t * carry[b]) * weight[rows]
    moving = np.flatnonzero(carried > 0)
    if not len(moving):
        return binding
    v = np.asarray(skin.vertices, dtype=float)
    at_rim = (1 - share[strip[moving]])[:, None] * v[first[strip[moving]]] \
        + share[strip[moving]][:, None] * v[second[strip[moving]]]
    turn = jaw.follow(vertices[moving], node_count) - jaw.follow(at_rim, node_count)
    select = sp.csr_matrix((carried[moving], (moving, np.arange(len(moving)))), shape=(len(vertices), len(moving)))
    return sp.csr_matrix(binding + select @ turn)


def skin_tone(skin) -> np.ndarray:
    """(3,) the head's plain skin colour: the median of the mask's rim colours."""
    loop = list(skin.chains["face.boundary"])
    return np.median(np.asarray(skin.colors, dtype=float)[loop], axis=0)


def head_parts(skin, node_count: int, jaw=None, **conformation) -> tuple:
    """The head behind a skin's mask: ``head`` (:func:`head_surface`), the ears and the
    hair cap (needs the ``face.boundary`` chain and the ``nose.tip`` landmark)."""
    shape = head_shape(skin, **conformation)
    head = head_surface(skin, shape, node_count, jaw)

    def side_of_head(points):
        return ray_radius(shape, points * (0.0, 1.0, 1.0), np.tile([1.0, 0.0, 0.0], (len(points), 1)))

    normals = vertex_normals(head.vertices, head.triangles)
    # The hair first: drawn before the skin under it, that skin fails the depth test early
    # instead of being shaded and then covered (a software rasteriser pays per fragment).
    return (hair_cap(shape, head, normals), head) + ears(shape, skin_tone(skin), side_of_head)
