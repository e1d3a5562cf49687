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
from .easing import smoothstep
from .mouth import MUCOSA

#: Eyeball radius, cm (choice: a ball of anatomical size, 1.2, would leave the corners of
#: the 3 cm eye opening empty; this one reaches every lid margin node).
EYEBALL_RADIUS = 2.0
#: How far the ball sits behind the lid margins, cm: the lids lie on it and overlap it.
EYEBALL_SINK = 0.035
#: Iris and pupil diameters, cm (adult irises 1.1-1.25 cm, mean about 1.17; a pupil in
#: daylight about 0.4), as the renderer draws them (docs/face.md "Gaze"): in the 1 cm high
#: opening the upper lid covers the iris's top 1.5-2 mm and the lower lid its foot.
IRIS_DIAMETER = 1.16
PUPIL_DIAMETER = 0.40
#: The cornea's base on the ball (the limbus), cm, and the pupil's circle of the part's own
#: colours: its rings (the colour borders) and its iris and pupil vertex colours follow them,
#: as a viewer that draws vertex colours shows them (an export); the renderer draws the
#: iris and pupil above instead, inside them (the dark limbal ring just within the limbus).
CORNEA_DIAMETER, RING_PUPIL_DIAMETER = 1.2, 0.45
#: The radius the iris turns about with the gaze, cm: the anatomical eyeball's (about
#: 1.2), not the fitted ball's, so a gaze of a degrees moves the iris 1.2 sin a cm across.
EYE_TURN_RADIUS = 1.2
#: The cornea's radius of curvature, cm (adult: about 0.78): a spherical cap over the iris,
#: meeting the ball at the limbus (:data:`CORNEA_DIAMETER`), so its apex stands 0.19 cm in front of
#: the ball's sphere and 0.28 cm in front of the limbus's plane (2.5-3 mm in adults); the
#: iris's and pupil's colours are drawn on it.
CORNEA_RADIUS = 0.78
#: Where an eyelid lies over the cornea the bulge eases to nothing over this angle, radians
#: about the ball's centre (0.06: 1.2 mm), ending CORNEA_CLEAR_RAD (1.4 mm) short of its margin,
#: so the lid's edge and its lashes' roots ride on the ball's sphere (the lids press on the
#: cornea: it stands no higher under them than at their edge).
CORNEA_UNDER_LID_RAD, CORNEA_CLEAR_RAD = 0.06, 0.07
#: Gap between the iris and the lower lid's lowest point, cm: the lower lid just touches
#: the iris; with the opening ~1 cm high the upper lid covers its top 1-2 mm at rest.
IRIS_ABOVE_LOWER_LID = 0.0
#: The sclera: off-white (a touch warm), and the pinker, duller white it goes to at the lid
#: margins and corners (the conjunctiva's vessels, the caruncle).
SCLERA = np.array([0.95, 0.93, 0.90])
SCLERA_SHADED = np.array([0.86, 0.74, 0.71])
#: How far the sclera's colour goes toward SCLERA_SHADED at the lid margins (0 to 1).
SCLERA_DARKENING = 0.7
#: The upper lid's shadow on the ball: how much it darkens at the margin, and how far below
#: the margin it fades out, radians about the ball's centre (0.08: 1.6 mm).
LID_SHADOW, LID_SHADOW_RAD = 0.35, 0.08
#: The iris: brown, lighter about the pupil (the collarette), a dark limbal ring at its edge.
IRIS = np.array([0.36, 0.25, 0.16])
IRIS_INNER = np.array([0.50, 0.37, 0.21])
IRIS_RIM = np.array([0.18, 0.13, 0.09])
PUPIL = np.array([0.03, 0.03, 0.03])
#: The ball is drawn as a cap around the gaze this far (radians) past the farthest lid
#: margin node, so every line of sight through the opening ends on it.
CAP_MARGIN = 0.3
#: How far the cap falls inside the lid margins' sphere by its edge, cm (from nothing at
#: the margin, along each meridian): the lids' skin curves in over the ball just past the
#: margin, and their triangles, chords of it, must stay in front of it.
CAP_TUCK = 0.04
#: The angular width of the colour borders (pupil, iris, iris rim, sclera), radians: 0.08 mm.
BORDER_RAD = 0.004
#: The back of the mouth (the pharynx's wall behind the tongue and the soft palate): dark
#: but not black, as the light through an open mouth reaches it (was near black, 0.03).
CAVITY_DEEP = np.array([0.26, 0.08, 0.09])
#: The throat's opening below the soft palate, behind the tongue's root: the darkest place,
#: a soft spot of THROAT_RADIUS cm (half-axes across and up) low in the back wall.
THROAT = np.array([0.09, 0.022, 0.026])
THROAT_RADIUS = (0.7, 0.45)
#: The lining of the mouth (the lips' and cheeks' inner walls, the vestibule: ``MUCOSA``,
#: a dark, wet red, :mod:`.mouth`) darkens with depth behind the cavity's rim to CAVITY_DEEP
#: by MUCOSA_DEPTH cm.
MUCOSA_DEPTH = 2.6
def _grid_triangles(rows: int, columns: int) -> np.ndarray:
    """Triangles of a (rows+1) x (columns+1) vertex grid, row-major (t, 3)."""
    index = np.arange((rows + 1) * (columns + 1)).reshape(rows + 1, columns + 1)
    a = index[:-1, :-1].ravel()
    b = index[:-1, 1:].ravel()
    c = index[1:, 1:].ravel()
    d = index[1:, :-1].ravel()
    return np.vstack([np.column_stack([a, b, c]), np.column_stack([a, c, d])])


def iris_position(rim: np.ndarray) -> np.ndarray:
    """Front-view centre (2,) of the iris in an eye opening with margin nodes ``rim`` (k, 3):
    across, the middle of the opening; up, just clear of the lower lid
    (:data:`IRIS_ABOVE_LOWER_LID`), so the upper lid covers its top at rest."""
    return np.array([rim[:, 0].mean(), rim[:, 1].min() + 0.5 * CORNEA_DIAMETER + IRIS_ABOVE_LOWER_LID])


def eyeball_centre(rim: np.ndarray, radius: float = EYEBALL_RADIUS, sink: float = EYEBALL_SINK) -> np.ndarray:
    """Centre (3,) of the eyeball behind an eye opening whose margin nodes are ``rim`` (k, 3).

    The eye looks along +z, so the centre lies straight behind the iris
    (:func:`iris_position`); its depth is the one whose sphere of radius ``radius + sink``
    passes closest to the margin nodes (least squares).
    """
    from scipy.optimize import least_squares

    x, y = iris_position(rim)
    lateral2 = (rim[:, 0] - x) ** 2 + (rim[:, 1] - y) ** 2
    start = float(np.mean(rim[:, 2] - np.sqrt(np.clip((radius + sink) ** 2 - lateral2, 0.0, None))))
    fit = least_squares(lambda z: np.sqrt(lateral2 + (rim[:, 2] - z[0]) ** 2) - (radius + sink), [start])
    return np.array([x, y, fit.x[0]])


def cornea_bulge(theta: np.ndarray, radius: float = EYEBALL_RADIUS) -> np.ndarray:
    """How far (cm, >= 0, along the gaze) the cornea stands in front of the ball's sphere of
    ``radius`` at the sphere's points ``theta`` radians from the gaze (about its centre): a
    sphere of :data:`CORNEA_RADIUS` through the limbus (the circle of :data:`CORNEA_DIAMETER`
    on the ball), 0 outside it. Along the gaze, so the iris keeps its size in the front view."""
    theta = np.asarray(theta, dtype=float)
    across = radius * np.sin(theta)  # distance from the gaze axis
    limbus = 0.5 * CORNEA_DIAMETER
    # Heights over the limbus's plane: the cornea's cap and the ball's own.
    cornea = np.sqrt(np.clip(CORNEA_RADIUS**2 - across**2, 0.0, None)) - np.sqrt(CORNEA_RADIUS**2 - limbus**2)
    ball = np.sqrt(np.clip(radius**2 - across**2, 0.0, None)) - np.sqrt(radius**2 - limbus**2)
    return np.where(across < limbus, np.clip(cornea - ball, 0.0, None), 0.0)


def _periodic_interp(x: np.ndarray, xp: np.ndarray, fp: np.ndarray) -> np.ndarray:
    """np.interp over angles (radians, period 2 pi)."""
    order = np.argsort(xp)
    return np.interp(x, xp[order], fp[order], period=2.0 * np.pi)


def eyeball(name: str, rim: np.ndarray, radius: float = EYEBALL_RADIUS, sink: float = EYEBALL_SINK,
            segments: int = 40, rings: int = 13) -> RenderPart:
    """The eyeball behind an eye opening (margin nodes ``rim`` (k, 3)), as the part of it
    that shows: a cap of the ball fitted to the lids (:func:`eyeball_centre`).

    The eye looks along +z; the cap is built in rings about its gaze, so the iris
    (:data:`CORNEA_DIAMETER`, placed by :func:`iris_position`) and the pupil are circles in
    the front view with crisp borders. The lid margins do not lie on one sphere (the face
    turns toward the ears, so the outer corner lies deeper than the inner), so outside the
    iris the cap's radius eases, along each meridian, to the margin's own distance less
    ``sink`` (starting inside the iris where a lid covers it):
    every margin node lies ``sink`` cm in front of the ball, the lids overlap it all round
    and no gap opens at the corners. The cap reaches :data:`CAP_MARGIN` past the margins,
    under the lids, and no further, so it never shows behind the mask.
    """
    centre = eyeball_centre(rim, radius, sink)
    gaze, e1, e2 = np.eye(3)[2], np.eye(3)[0], np.eye(3)[1]
    # Each margin node's angle from the gaze, meridian and distance from the centre.
    offset = rim - centre
    distance = np.linalg.norm(offset, axis=1)
    rim_theta = np.arccos(np.clip(offset @ gaze / distance, -1.0, 1.0))
    rim_phi = np.arctan2(offset @ e2, offset @ e1)
    iris, pupil = np.arcsin(0.5 * CORNEA_DIAMETER / radius), np.arcsin(0.5 * RING_PUPIL_DIAMETER / radius)
    # Rings about the gaze: the pupil, the iris, its dark rim (the last 10 %) and the
    # sclera. Each colour border is a pair of rings BORDER_RAD apart, the colour changing
    # between them, so the borders are crisp however few the rings; the pole is one vertex.
    # The sclera's rings follow each meridian's own lid margin: one ring lies on it, so every
    # margin node lies ``sink`` in front of the ball with few rings, and the last reaches
    # CAP_MARGIN past it.
    d = BORDER_RAD
    inner = np.array([0.5 * pupil, pupil, pupil + d, 0.5 * (pupil + 0.9 * iris), 0.9 * iris, 0.9 * iris + d, iris])
    colour_of_ring = [PUPIL, PUPIL, IRIS, IRIS, IRIS, IRIS_RIM, IRIS_RIM] + [None] * (rings - len(inner))
    phi = _meridians(rim_phi, segments)
    segments = len(phi)
    margin_theta = _periodic_interp(phi, rim_phi, rim_theta)
    margin_radius = _periodic_interp(phi, rim_phi, distance - sink)
    first = iris + d
    margin = np.maximum(margin_theta, first + 0.06)
    end = np.minimum(margin + CAP_MARGIN, 0.5 * np.pi)
    outer = rings - len(inner)  # sclera rings: up to the margin, then on to the end
    to_margin = outer - 2
    sclera_theta = np.vstack([first + (margin - first) * np.linspace(0.0, 1.0, to_margin)[:, None],
                              margin + (end - margin) * np.linspace(0.0, 1.0, 3)[1:, None]])
    inner = np.repeat(inner[:, None], segments, axis=1)
    # Where a lid crosses the iris, its free middle ring (no colour border) lies on the margin.
    free = (margin_theta > inner[2] + 0.02) & (margin_theta < inner[4] - 0.02)
    inner[3] = np.where(free, margin_theta, inner[3])
    tt = np.vstack([inner, sclera_theta])
    pp = np.broadcast_to(phi, tt.shape)
    margin_theta = np.broadcast_to(margin_theta, tt.shape)
    margin_radius = np.broadcast_to(margin_radius, tt.shape)
    # The iris keeps its sphere where it shows; where a lid covers part of it, the easing
    # starts earlier so the lid still lies in front of the ball.
    start = np.maximum(np.minimum(iris, margin_theta - 0.5 * iris), 0.3 * margin_theta)
    ease = smoothstep((tt - start) / (margin_theta - start))
    r = radius + ease * (margin_radius - radius) - CAP_TUCK * np.clip((tt - margin_theta) / CAP_MARGIN, 0.0, 1.0)
    # The cornea over the iris (its colours drawn on the bulge), easing to the ball's sphere
    # at a lid's margin where the lid covers it.
    bulge = cornea_bulge(tt, radius) * smoothstep((margin_theta - CORNEA_CLEAR_RAD - tt) / CORNEA_UNDER_LID_RAD)
    direction = (np.cos(tt)[..., None] * gaze + np.sin(tt)[..., None]
                 * (np.cos(pp)[..., None] * e1 + np.sin(pp)[..., None] * e2))
    # Where the easing swells the ball over the iris (toward a margin far outside the sphere,
    # as the inner corner's) it lifts it along the gaze (by as much from its centre), not
    # outward, so the iris stays a circle of CORNEA_DIAMETER in the front view.
    over_iris = (tt <= iris + 1e-12) & (r > radius)
    lift = np.where(over_iris, (r - radius) / np.cos(tt), 0.0) + bulge
    r = np.where(over_iris, radius, r)
    cap = (centre + r[..., None] * direction + lift[..., None] * gaze).reshape(-1, 3)
    # The sclera darkens and warms toward the lids, where the socket shades it, most toward
    # the corners (the caruncle's and the conjunctiva's pink), so in profile the opening is
    # no bright white wedge.
    toward_lids = np.clip((tt - iris) / np.maximum(margin_theta - iris, 1e-9), 0.0, 1.0)[..., None]
    corner = np.abs(np.cos(pp))[..., None] ** 2
    sclera = SCLERA + (SCLERA_DARKENING * toward_lids**1.2 * (0.6 + 0.4 * corner)) * (SCLERA_SHADED - SCLERA)
    ring_colours = np.array([c if c is not None else SCLERA for c in colour_of_ring])
    fixed = np.array([c is not None for c in colour_of_ring])[:, None, None]
    cap_colors = np.where(fixed, ring_colours[:, None, :], sclera)
    # The upper lid and its lashes shade the sclera just below its margin (the iris keeps
    # its colours: its rings are its borders).
    shade = smoothstep((tt - (margin_theta - LID_SHADOW_RAD)) / LID_SHADOW_RAD) * np.sqrt(np.clip(np.sin(pp), 0.0, 1.0))
    shade = np.where(fixed[..., 0], 0.0, shade)
    cap_colors = (cap_colors * (1.0 - LID_SHADOW * shade)[..., None]).reshape(-1, 3)
    # Closed, so it is drawn with back-face culling: the pole, the rings, and behind the last
    # ring (under the lids, inside the head) a shallow back wall fanned to the gaze axis
    # 0.05 cm behind the ring's deepest point (no deeper: the ball stays clear of the back of
    # the mask); the back wall has vertices of its own so the cap's rim keeps the cap's normals.
    count = len(tt)
    last = cap[(count - 1) * segments:]
    apex = centre + (((last - centre) @ gaze).min() - 0.05) * gaze
    vertices = np.vstack([centre + (radius + cornea_bulge(0.0, radius)) * gaze, cap, last, apex])
    colors = np.vstack([PUPIL, cap_colors, np.tile(SCLERA_SHADED, (segments + 1, 1))])
    k = np.arange(segments)
    ring = lambda i, j: 1 + i * segments + j % segments  # noqa: E731
    pole = np.column_stack([np.zeros(segments, int), ring(0, k), ring(0, k + 1)])
    i, j = np.meshgrid(np.arange(count - 1), k, indexing="ij")
    i, j = i.ravel(), j.ravel()
    quads = np.vstack([np.column_stack([ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)]),
                       np.column_stack([ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)])])
    wall = 1 + count * segments
    back_wall = np.column_stack([np.full(segments, wall + segments), wall + (k + 1) % segments, wall + k])
    triangles = np.vstack([pole, quads, back_wall])
    # Outward: phi turns counter-clockwise seen from the front, so (pole, k, k + 1) faces +z.
    return RenderPart(name=name, vertices=vertices, triangles=triangles, colors=colors.astype(float), material="eye")


def _meridians(rim_phi: np.ndarray, count: int) -> np.ndarray:
    """(m,) increasing angles in [-pi, pi): every margin node's own ``rim_phi`` (k,) (so the
    lid's sharp corners lie on meridians), then midpoints of the widest gaps until there
    are ``count`` (m = max(count, k))."""
    phi = np.sort(np.mod(np.asarray(rim_phi, dtype=float) + np.pi, 2.0 * np.pi) - np.pi)
    while len(phi) < count:
        gaps = np.diff(np.r_[phi, phi[0] + 2.0 * np.pi])
        k = int(np.argmax(gaps))
        phi = np.sort(np.r_[phi, np.mod(phi[k] + 0.5 * gaps[k] + np.pi, 2.0 * np.pi) - np.pi])
    return phi


def _mirrored(a: np.ndarray, b: np.ndarray, tolerance: float = 1e-9) -> bool:
    """True if the point sets a (k, 3) and b (k, 3) are mirror images about x = 0."""
    if a.shape != b.shape:
        return False
    flipped = a * (-1.0, 1.0, 1.0)
    # Every point of one set has a partner in the other (k is a few dozen: all pairs).
    distance = np.linalg.norm(flipped[:, None, :] - b[None, :, :], axis=2)
    return bool(distance.min(axis=1).max() < tolerance and distance.min(axis=0).max() < tolerance)


def mirrored_part(part: RenderPart, name: str, mirror: np.ndarray | None = None) -> RenderPart:
    """A part's mirror image about x = 0 (triangles turned to keep facing out, thin ribbons'
    partners kept); a bound part's binding moves to the mirror nodes: ``mirror`` (N,) int,
    each node's mirror image (needed when the part is bound)."""
    binding = None
    if part.binding is not None:
        if mirror is None:
            raise ValueError(f"mirroring the bound part {part.name!r} needs the nodes' mirror map")
        bound = sp.csr_matrix(part.binding)
        binding = sp.csr_matrix((bound.data, mirror[bound.indices], bound.indptr), shape=bound.shape)
    return RenderPart(name=name, vertices=part.vertices * (-1.0, 1.0, 1.0), triangles=part.triangles[:, [0, 2, 1]],
                      colors=part.colors, material=part.material, binding=binding, partner=part.partner)


def nodes_binding(rows: int, nodes, node_count: int, weights=None) -> sp.csr_matrix:
    """A (rows, node_count) binding where every row averages the same few nodes."""
    nodes = np.asarray(nodes)
    weights = np.full(len(nodes), 1.0 / len(nodes)) if weights is None else np.asarray(weights)
    r = np.repeat(np.arange(rows), len(nodes))
    c = np.tile(nodes, rows)
    w = np.tile(weights, rows)
    return sp.csr_matrix((w, (r, c)), shape=(rows, node_count))


#: The mouth cavity's rim (half-width, half-height about the mouth's centre, cm), how far
#: it lies behind the skin, and its depth at the centre (choices: a box-like cup that
#: encloses both dental arches, so every line of sight into the mouth ends on it).
CAVITY_RIM = (3.3, 2.3)
CAVITY_RIM_BEHIND_SKIN = 0.3
CAVITY_DEPTH = 4.3


def mouth_cavity(skin_vertices: np.ndarray, mouth_centre: np.ndarray, node_count: int, jaw=None,
                 rings: int = 12, sectors: int = 48) -> RenderPart:
    """A dark cup behind the lips, its rim bound to the skin nodes it hides behind.

    The rim is an ellipse (:data:`CAVITY_RIM` about ``mouth_centre``)
    :data:`CAVITY_RIM_BEHIND_SKIN` behind the skin; the cup deepens to
    :data:`CAVITY_DEPTH` behind the rim, box-like (a superellipse of exponent 4 across), so
    its walls stand behind the molars. Each vertex follows its rim point's nearest skin node
    near the rim (weight 1 there, 0 inside 60 % of the radius); inside, the floor of the
    mouth goes with the ``jaw`` (its affine motion, below the occlusal plane) and the
    palate stays with the skull. So the cup opens with the mouth and stays hidden behind
    the skin at rest.
    """
    half_width, half_height = CAVITY_RIM
    radius = np.linspace(1.0, 0.0, rings + 1)
    angle = np.linspace(0.0, 2.0 * np.pi, sectors + 1)
    rr, aa = np.meshgrid(radius, angle, indexing="ij")
    rim_x = mouth_centre[0] + half_width * np.cos(angle)
    rim_y = mouth_centre[1] + half_height * np.sin(angle)
    # The rim point's nearest skin node (in the front view) gives its depth and binding.
    front = skin_vertices[:, :2]
    d2 = (front[:, 0][None, :] - rim_x[:, None]) ** 2 + (front[:, 1][None, :] - rim_y[:, None]) ** 2
    nearest = np.argmin(d2, axis=1)
    rim_z = skin_vertices[nearest, 2] - CAVITY_RIM_BEHIND_SKIN
    x = mouth_centre[0] + rr * half_width * np.cos(aa)
    y = mouth_centre[1] + rr * half_height * np.sin(aa)
    z = rim_z[None, :] - CAVITY_DEPTH * np.clip(1.0 - rr**4, 0.0, 1.0) ** 0.25
    vertices = np.stack([x, y, z], axis=-1).reshape(-1, 3)
    # The walls near the rim are the lining of the lips and cheeks, seen through the
    # mouth's corners (a three-quarter view looks past the far canine onto the far cheek's
    # inside); deeper in, the mouth is dark.
    behind = (rim_z[None, :] - z).ravel()
    colors = MUCOSA[None, :] + smoothstep(behind / MUCOSA_DEPTH)[:, None] * (CAVITY_DEEP - MUCOSA)[None, :]
    # The throat: below the middle of the back wall, behind the tongue's root.
    throat = np.exp(-(((x.ravel() - mouth_centre[0]) / THROAT_RADIUS[0]) ** 2
                      + ((y.ravel() - mouth_centre[1] + 0.45) / THROAT_RADIUS[1]) ** 2))
    colors = colors + (throat * smoothstep(behind / CAVITY_DEPTH))[:, None] * (THROAT - colors)
    triangles = _grid_triangles(rings, sectors)
    rim_weight = smoothstep((rr.ravel() - 0.6) / 0.4)
    columns = np.tile(nearest, rings + 1)
    rows = np.arange(len(vertices))
    binding = sp.csr_matrix((rim_weight, (rows, columns)), shape=(len(vertices), node_count))
    if jaw is not None:
        floor = smoothstep((mouth_centre[1] + 0.25 - vertices[:, 1]) / 0.5) * (1.0 - rim_weight)
        binding = binding + sp.diags(floor) @ jaw.follow(vertices, node_count)
    return RenderPart(name="mouth.cavity", vertices=vertices, triangles=triangles, colors=colors,
                      material="cavity", binding=sp.csr_matrix(binding))


def mouth_inside(skin, dent, jaw, node_count: int) -> tuple:
    """The parts inside the mouth besides the cup (:mod:`.mouth`): the lips' inner faces
    (when the skin has its inner lip chains) and the palate."""
    from .mouth import lip_linings, palate

    linings = ()
    if skin.chains.get("lip.upper_inner") and skin.chains.get("lip.lower_inner"):
        linings = lip_linings(skin, dent, jaw, node_count)
    return linings + (palate(dent.upper),)


def head_behind_mask(skin, node_count: int, jaw=None, **conformation) -> tuple:
    """The rest of the head behind the mask (:mod:`.head`): the ``head`` band that carries
    the mask's rim (the ``face.boundary`` chain) onto the head's surface and covers it
    (cranium, jaw block and neck), the ears and the hair cap.

    The face mask is a shell open at the back; seen in profile, the tongue, the mouth
    cavity and the eyeballs would show behind its rim. The band leaves the rim along the
    mask's own surface (so the shading runs on without a crease) and lands on the head's
    surface; near the rim it follows its rim nodes, and where the ``jaw`` carries the rim
    it turns with the mandible too, so the skin under the chin swings with the jaw while
    the rest of the head stays rigid with the skull. ``conformation``: the head's
    parameters (``head_length``, ``head_breadth``, ...; defaults where missing).
    """
    from .head import head_parts

    return head_parts(skin, node_count, jaw, **conformation)


def standard_parts(skin, tongue, dent=None, jaw=None, head=None) -> tuple:
    """Eyeballs, teeth, gums, the mouth cavity and the head placed from a skin's landmarks.

    Needs the ``inner.0``, ``inner.11`` and ``chin.*`` landmarks; the eyes need the
    ``eye.left.rim`` / ``eye.right.rim`` chains and are left out without them. The
    dentition stands behind the lips' midpoint (:func:`lipscript.face.teeth.dentition`), so
    a user face with its own placement fits; ``jaw`` (default: :func:`standard_jaw`)
    carries the lower teeth, the lower gum and the floor of the cavity. The head
    (:func:`head_behind_mask`, where the skin has the ``face.boundary`` chain) takes the
    conformation's head parameters from ``head`` (a dict; defaults where missing).
    """
    from .teeth import dental_parts

    v = skin.vertices
    node_count = skin.node_count + tongue.node_count
    rims = {side: v[list(skin.chains[f"eye.{side}.rim"])] for side in ("left", "right")
            if skin.chains.get(f"eye.{side}.rim")}
    eyes = {side: eyeball(f"eye.{side}", rim) for side, rim in rims.items()}
    if len(rims) == 2 and _mirrored(rims["left"], rims["right"]):
        # A symmetric face gets exactly symmetric eyes (the fit is iterative).
        eyes["left"] = mirrored_part(eyes["right"], "eye.left")
    result = [eyes[side] for side in ("left", "right") if side in eyes]
    dent = dent if dent is not None else mouth_dentition(skin)
    jaw = jaw if jaw is not None else standard_jaw(skin, dent, tongue)
    upper_teeth, upper_gum, lower_teeth, lower_gum = dental_parts(dent)
    lower_teeth, lower_gum = (RenderPart(name=p.name, vertices=p.vertices, triangles=p.triangles, colors=p.colors,
                                         material=p.material, binding=jaw.follow(p.vertices, node_count))
                              for p in (lower_teeth, lower_gum))
    lip_front = mouth_front(skin)
    cavity = mouth_cavity(v, np.array([lip_front[0], lip_front[1] - 0.25, 0.0]), node_count, jaw)
    inside = mouth_inside(skin, dent, jaw, node_count)
    head = head_behind_mask(skin, node_count, jaw, **(head or {})) if skin.chains.get("face.boundary") else ()
    return (tuple(result) + (upper_teeth, upper_gum, lower_teeth, lower_gum, cavity) + inside + head
            + _lashes(skin, rims, node_count))


def _lashes(skin, rims: dict, node_count: int) -> tuple:
    """The eyelashes and the lid margins' strips of each eye (:mod:`.lashes`); a symmetric
    face's left ones are the right ones' mirror images, bound to the mirror nodes."""
    from .lashes import eyelashes, lid_margin_strips

    makers = (("lashes", eyelashes),
              ("lids", lambda skin, side, centre, count: lid_margin_strips(
                  skin, side, centre, count, eyeball(f"eye.{side}", rims[side]), EYEBALL_SINK)))
    result = []
    for kind, make in makers:
        parts = {side: make(skin, side, eyeball_centre(rim), node_count) for side, rim in rims.items()}
        if len(rims) == 2 and _mirrored(rims["left"], rims["right"]):
            mirror = np.r_[np.asarray(skin.mirror), np.arange(skin.node_count, node_count)]
            parts["left"] = mirrored_part(parts["right"], f"{kind}.left", mirror)
        result += [parts[side] for side in ("left", "right") if side in parts]
    return tuple(result)


def mouth_front(skin) -> np.ndarray:
    """(3,) the midpoint of the inner lip edges at the midline, cm (``inner.0``, ``inner.11``)."""
    marks = skin.landmarks
    return 0.5 * (np.asarray(skin.vertices[marks["inner.0"]]) + np.asarray(skin.vertices[marks["inner.11"]]))


def mouth_dentition(skin):
    """The dentition behind a skin's lips (:func:`lipscript.face.teeth.dentition`)."""
    from .teeth import dentition

    return dentition(mouth_front(skin))


def standard_jaw(skin, dent=None, tongue=None):
    """The jaw of a skin (:func:`lipscript.face.jaw.build_jaw`) behind the lower incisors
    of its dentition, riding on the ``tongue``'s clamped root where it has one."""
    from .jaw import build_jaw

    dent = dent if dent is not None else mouth_dentition(skin)
    return build_jaw(skin, dent.incisor, tongue)
