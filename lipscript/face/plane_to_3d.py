"""From the canonical plane to the 3D face: conformation warp, depth and the head's curve.

Three smooth maps, all vectorised over nodes:

1. :func:`warp_plane` moves canonical (u, v) to the conformed (u', v') (mouth width, lip
   thicknesses, chin length, face height, face and jaw width) by monotone smooth maps, so
   the mesh stays valid and changes smoothly with every parameter.
2. :func:`relief` is the height of the face over the head's base surface, a sum of
   anatomical terms (brow, eye sockets, cheekbones and cheeks, nose, philtrum, lips,
   mentolabial sulcus, chin, jaw), evaluated at canonical (u, v) so every feature stays on
   the same nodes whatever the conformation.
3. :func:`to_space` wraps the plane around the head: u' is arc length on a vertical
   cylinder (so triangles keep their shape where the face curves back toward the ears),
   and adds the relief along +z.

:func:`relax_plane` then moves the free canonical points so the 3D triangles even out.

All sizes are centimetres. Every shape term is a choice made to look like an average
adult (marked where a figure comes from PHONETICS.md).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.interpolate import PchipInterpolator

from . import anatomy as A
from .conformation import PARAMETERS, Conformation
from .easing import smoothstep

#: Radius of the head's base cylinder, cm (choice: an average head seen from above).
HEAD_RADIUS = 7.8
#: The slit's vertical gap at the midline at rest, cm: far below a pixel in any frame, so
#: the lips look closed, but the inner edges are distinct (0 at the corners).
SLIT_GAP = 0.005
#: How far the inner lip edges curl back (-z) at rest, cm.
LIP_CURL = 0.16
#: How far the mouth's corners lie further back than the face's curve alone puts them, cm
#: (see :func:`_mouth_wrap`).
MOUTH_WRAP = 0.55
#: How far the skin around the eye's outer corner lies back from the sockets' curve, cm
#: (see :func:`_eye_recession`).
EYE_RECESSION = 0.45


def _gauss(t: np.ndarray) -> np.ndarray:
    return np.exp(-(t**2))


def warp_plane(points: np.ndarray, lower_side: np.ndarray, conf: Conformation) -> np.ndarray:
    """Conformed plane positions (n, 2) of canonical points (n, 2), cm.

    ``lower_side`` (n,) bool marks the slit's lower copies, which the slit gap moves down.
    """
    u, v = points[:, 0], points[:, 1]
    au = np.abs(u)

    # Heights: a monotone C1 map through the anatomical levels.
    menton = -(conf.lower_lip_thickness + conf.chin_length)
    subnasale = conf.upper_lip_thickness + (A.SUBNASALE - A.UPPER_LIP_HEIGHT)
    eye = subnasale + (A.EYE_LINE - A.SUBNASALE)
    top = menton + conf.face_height
    canonical_levels = [A.MENTON, -A.LOWER_LIP_HEIGHT, 0.0, A.UPPER_LIP_HEIGHT, A.SUBNASALE, A.EYE_LINE, A.MASK_TOP]
    levels = [menton, -conf.lower_lip_thickness, 0.0, conf.upper_lip_thickness, subnasale, eye, top]
    v_new = PchipInterpolator(canonical_levels, levels, extrapolate=True)(v)

    # Widths: multiplicative, each factor 1 at its default and monotone in u.
    mouth_zone = 1.0 / (1.0 + (au / 3.4) ** 8) * _gauss((v / 1.9) ** 2)
    corner_zone = 1.0 / (1.0 + (A.MOUTH_HALF_WIDTH / 3.4) ** 8)
    # The corners land where the projected mouth width (x, not arc length) is mouth_width.
    corner_arc = HEAD_RADIUS * np.arcsin(0.5 * conf.mouth_width / HEAD_RADIUS)
    mouth = 1.0 + (corner_arc / A.MOUTH_HALF_WIDTH - 1.0) / corner_zone * mouth_zone
    # The widest point of the mask (u about 7.85) lands where the projected width is
    # face_width; the scaling fades out toward the mouth and nose.
    sides = smoothstep((au - 2.5) / 4.8)
    default_width = PARAMETERS["face_width"].default
    widen = np.arcsin(0.5 * conf.face_width / HEAD_RADIUS) / np.arcsin(0.5 * default_width / HEAD_RADIUS)
    face = 1.0 + (widen - 1.0) * sides
    lower_face = smoothstep((0.8 - v) / 3.6)
    jaw = 1.0 + (conf.ratio("jaw_width") - 1.0) * lower_face * smoothstep((au - 1.0) / 5.0)
    u_new = u * mouth * face * jaw

    # The slit's rest gap, fading within a few millimetres of the slit.
    s = np.clip(au / A.INNER_HALF_WIDTH, 0.0, 1.0)
    gap = 0.5 * SLIT_GAP * (1.0 - s**2) * _gauss(v / 0.25)
    v_new = v_new + np.where(lower_side | (v < 0.0), -gap, gap)
    return np.column_stack([u_new, v_new])


def _lip_terms(u, v, lower_side, conf: Conformation) -> np.ndarray:
    """The vermilion rolls, their inner curl, the white roll and the philtrum, cm."""
    au = np.abs(u)
    s = np.clip(au / A.MOUTH_HALF_WIDTH, 0.0, 1.0)
    taper = np.sqrt(1.0 - s**2)
    on_lower = lower_side | (v < 0.0)
    top = A.upper_border_height(u)
    bottom = A.lower_border_height(u)
    # t: 0 at the inner edge (slit), 1 at the vermilion border.
    t = np.where(on_lower, v / np.minimum(bottom, -1e-9), v / np.maximum(top, 1e-9))
    t = np.clip(t, 0.0, 1.0)
    fullness = np.where(on_lower, 1.12, 1.0) * conf.lip_protrusion
    # A rounded roll, 0 at the inner edge and at the border, fullest a little inside.
    roll = fullness * taper * 6.75 * t * (1.0 - t) ** 2 * (1.0 + 0.6 * t)
    curl = -LIP_CURL * taper * (1.0 - t) ** 5
    # The white roll: a thin ridge along the vermilion border (choice: 0.05 cm).
    border = np.where(on_lower, bottom, top)
    white_roll = 0.05 * taper * _gauss((v - border) / 0.09)
    # The philtrum: two columns with a groove between, from the bow up to the nose.
    band = smoothstep((v - A.UPPER_LIP_HEIGHT + 0.1) / 0.3) * smoothstep((A.SUBNASALE - v) / 0.35)
    philtrum = band * (0.07 * _gauss((au - 0.42) / 0.16) - 0.05 * _gauss(au / 0.2))
    return roll + curl + white_roll + philtrum


def _mouth_wrap(u, v) -> np.ndarray:
    """How far (cm, >= 0) the lips and the skin around them lie back from the head's curve
    so that the mouth wraps around the dental arch.

    Lips follow the arch: nearly flat across the incisors, turning back at the canines, so
    the mouth's corners (cheilion) lie over the canine and first premolar, about 1.9 cm
    behind the lips' most anterior point in profile (1.3-2 cm in adults) and 0.4-0.6 cm in
    front of the teeth. The recession rises over |u| = 0.9-2.3 (the lateral incisor to the
    first premolar), holds beside the corner (the modiolus) and fades into the cheek by
    |u| = 4.6, as gently as it rose (the cheek over the premolars and molars lies back as
    the arch does); vertically it covers the lips and the skin from the nose's base to the
    sulcus, so the perioral skin follows the arch as the lips do.

    The fade once came back 0.55 cm over |u| = 2.5-3.5: a wall beside each corner whose
    lit face read as a pale band from the nose wing to the jaw (a "muzzle") with a crease
    along its outer foot (docs/face.md "The look around the mouth"). Nodes within |u| 2.5
    (the lips and their corners) lie where they did.
    """
    au = np.abs(u)
    across = smoothstep((au - 0.4) / 2.1) * smoothstep((4.6 - au) / 2.1)
    along = _gauss(((v + 0.1) / 1.6) ** 2)
    return MOUTH_WRAP * across * along


def _eye_recession(u, v) -> np.ndarray:
    """How far (cm, >= 0) the skin lies back toward the eye's outer corner, so that in
    profile the lateral canthus lies 1-1.5 cm behind the corneal apex (Hertel: the apex
    12-20 mm in front of the lateral orbital rim, the canthus a few mm in front of the rim):
    nothing over the iris (|u| < 2.9), the full :data:`EYE_RECESSION` from the outer corner
    (|u| = 4.7) into the temple, fading out by |u| = 7 and within about a centimetre above
    and below the eye line, so the brow and the cheekbone keep their places."""
    au = np.abs(u)
    across = smoothstep((au - 2.9) / 1.8) * smoothstep((7.0 - au) / 2.0)
    return EYE_RECESSION * across * _gauss((v - 5.15) / 0.9)


def _bump(r2: np.ndarray) -> np.ndarray:
    """A smooth compact bump of squared radius r2: 1 at the centre, 0 (C1) at r2 = 1."""
    return np.clip(1.0 - r2, 0.0, None) ** 2


def _soft_min(a: np.ndarray, b: np.ndarray, radius: float) -> np.ndarray:
    """min(a, b) with the corner rounded off (a hyperbola of size ``radius``)."""
    return 0.5 * (a + b) - np.sqrt(0.25 * (a - b) ** 2 + radius**2)


def _nose(u, v, conf: Conformation) -> np.ndarray:
    """The nose: bridge and dorsum, rounded tip, columella and nostril wings, cm.

    In profile the nose is two straight lines, the dorsum falling from the tip to the
    nasion and the columella falling from the tip to the subnasale, with the tip rounded
    off between them; across, a bell whose width grows from the bridge to the wings.
    """
    au = np.abs(u)
    tip = A.EYE_LINE - conf.nose_length
    height = conf.nose_projection - 0.3
    half_width = 0.5 * conf.nose_width
    nasion = A.EYE_LINE + 0.2
    base = A.SUBNASALE - 0.1
    dorsum = height - (v - tip) * (height - 0.25) / (nasion - tip)
    columella = height - (tip - v) * (height / (tip - base))
    profile = _soft_min(dorsum, columella, 0.32)
    profile = 0.5 * (profile + np.sqrt(profile**2 + 0.01))  # a soft max(profile, 0)
    profile = profile * smoothstep((nasion + 0.8 - v) / 1.2)
    along = np.clip((nasion - v) / (nasion - tip), 0.0, 1.0)
    width = 0.5 + (0.42 * half_width - 0.5) * along**1.5
    ridge = profile * _gauss(au / width)
    wing = _bump(((au - 0.64 * half_width) / (0.32 * half_width)) ** 2 + ((v - tip + 0.1) / 0.5) ** 2)
    return ridge + 0.55 * wing


def relief(points: np.ndarray, lower_side: np.ndarray, conf: Conformation) -> np.ndarray:
    """Height of the face over the base cylinder (n,), cm, at canonical points (n, 2)."""
    u, v = points[:, 0], points[:, 1]
    au = np.abs(u)
    z = np.zeros_like(u)
    # Forehead sloping back above the brows, and the lower face receding toward the jaw.
    z -= 0.016 * np.clip(v - 2.0, 0.0, None) ** 2
    z -= 0.055 * au**2 * smoothstep((0.0 - v) / 3.5)
    # Brow ridge and glabella; eye sockets; the eyelids' roundness over the eyeball.
    z += 0.42 * _gauss((au - 2.9) / 2.0) * _gauss((v - (A.EYE_LINE + 1.25)) / 0.6)
    z += 0.2 * _gauss(au / 1.0) * _gauss((v - (A.EYE_LINE + 1.0)) / 0.6)
    z -= 0.85 * _gauss((au - 3.15) / 1.45) * _gauss((v - A.EYE_LINE) / 1.0)
    z += 0.3 * _gauss((au - 3.2) / 1.1) * _gauss((v - A.EYE_LINE) / 0.55)
    z -= _eye_recession(u, v)
    # Cheekbones, and the cheeks' fullness below them.
    z += 0.5 * _gauss((au - 4.4) / 1.3) * _gauss((v - 3.1) / 1.0)
    z += 0.45 * conf.cheek_fullness * _gauss((au - 3.6) / 1.5) * _gauss((v - 0.7) / 1.5)
    # The muzzle: lips and teeth stand forward of the cheeks (the dental arch).
    z += 0.85 * _gauss(au / 2.3) * _gauss(((v + 0.3) / 2.5) ** 2)
    z += _nose(u, v, conf)
    z += _lip_terms(u, v, lower_side, conf)
    z -= _mouth_wrap(u, v)
    # Mentolabial sulcus under the lower lip, then the chin, then under the chin.
    z -= 0.3 * _gauss(au / 1.6) * _gauss((v - (-A.LOWER_LIP_HEIGHT - 0.5)) / 0.38)
    z += (0.2 + conf.chin_protrusion) * _gauss(au / 1.7) * _gauss((v + 2.8) / 0.95)
    z -= 1.1 * smoothstep((-3.3 - v) / 1.0) * _gauss(au / 4.5)
    return z


def relax_plane(
    points: np.ndarray,
    triangles: np.ndarray,
    movable: np.ndarray,
    sliding: np.ndarray,
    mirror: np.ndarray,
    surface,
    iterations: int = 12,
) -> np.ndarray:
    """Move the movable canonical points (n, 2) so the 3D edges even out; returns new points.

    The canonical mesh is graded in the plane, but where the face is steep (the nose's
    sides and underside, the lip rolls) a triangle that is shapely in the plane is
    stretched in space. Each sweep moves every movable node toward the weighted mean of
    its neighbours, the weight of a neighbour being their 3D distance (``surface(points)``
    gives the (n, 3) positions), which pulls nodes toward long edges until the 3D edge
    lengths even out. ``movable`` (n,) bool nodes move freely, ``sliding`` (n,) bool
    (midline) nodes only along v; all others stay put. The -u half is restored
    as the exact mirror of the +u half after every sweep, so symmetry is kept to the bit.
    """
    n = len(points)
    edges = np.vstack([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]])
    edges = np.unique(np.sort(edges, axis=1), axis=0)
    a, b = edges[:, 0], edges[:, 1]
    right = np.flatnonzero(movable & (points[:, 0] > 0.0))
    points = points.copy()
    for _ in range(iterations):
        space = surface(points)
        w = np.linalg.norm(space[a] - space[b], axis=1)
        weights = sp.coo_matrix((np.concatenate([w, w]), (np.concatenate([a, b]), np.concatenate([b, a]))), (n, n))
        weights = weights.tocsr()
        mean = (weights @ points) / np.asarray(weights.sum(axis=1))
        # Half steps keep every triangle the right way up.
        points[right] = 0.5 * (points[right] + mean[right])
        points[sliding, 1] = 0.5 * (points[sliding, 1] + mean[sliding, 1])
        points[mirror[right]] = points[right] * (-1.0, 1.0)
    return points


def to_space(plane: np.ndarray, height: np.ndarray) -> np.ndarray:
    """3D positions (n, 3) from conformed plane points (n, 2) and relief heights (n,), cm.

    u is arc length on the head cylinder (radius :data:`HEAD_RADIUS`, axis along y through
    z = -HEAD_RADIUS), and the relief is added along +z.
    """
    angle = plane[:, 0] / HEAD_RADIUS
    x = HEAD_RADIUS * np.sin(angle)
    z = HEAD_RADIUS * (np.cos(angle) - 1.0) + height
    return np.column_stack([x, plane[:, 1], z])
