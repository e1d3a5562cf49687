"""The jaw: the mandible's rigid motion, prescribed on the skin it carries.

An opening of the mouth is mostly a rotation of the mandible about the temporomandibular
axis (through both condyles, along x), with a little forward glide of the condyles. The FE
face has no bone, so a :class:`Jaw` says where the axis lies and which skin nodes the
mandible carries; a viseme's ``jaw`` (an angle, or a lower-incisor opening) becomes
prescribed translations of those nodes, and the lower teeth, the gums and the tongue's root
go with it (docs/face.md "The jaw").

Linearity. A pose of the face is a set of node displacements, and a blend of poses is
their weighted sum, so the jaw's motion must be a fixed displacement field per pose. For a
pose whose jaw turns by θ it is the *chord* of the rotation,

    δx = (R(θ) − I)(x − p) + g ẑ,

the exact rigid rotation at the pose itself (p a point of the axis, g the glide). A blend
with weight w scales it to w·δx: halfway along the chord instead of along the arc, which
is off by at most r (1 − cos(θ/2)) ≈ r θ²/8 (0.14 mm at 6°, 0.38 mm at 10°, 10 cm from the
axis). The tangent form θ a × (x − p) (a unit angle column) is off by r θ²/2 at the pose
itself, four times more, and a rotation-corrected pair of columns (sin θ, 1 − cos θ) would
make weights non-linear in the poses' angles; the chord keeps every pose exact and every
blend within a pixel at 640×480 (the face is ~14 cm over ~400 px: 0.35 mm a pixel).

Shares. Every carried node takes ``share`` × the rigid motion: 1 over the chin block (the
skin over the front of the mandible), falling to 0 along the lower rim of the mask toward
the ears (the mask ends there; the jaw angle lies far behind it). A jaw pose releases the
z support of the rim nodes it carries (thesis §3.2.1 (b) holds that rim in z for want of a
jaw) and prescribes their z instead.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from .easing import smoothstep

#: The mandible's lever, cm: lower incisors to the temporomandibular axis. PHONETICS.md:
#: 9–10 cm, 1 mm of incisor opening ≈ 0.6° of rotation, i.e. a radius of 9.5 cm.
INCISOR_RADIUS = 9.5
#: Height of the axis above the lower incisors' edge, cm (choice: the condyles lie about
#: 2 cm above the occlusal plane).
AXIS_HEIGHT = 2.0
#: The chin block: skin nodes below the mentolabial sulcus (``chin.0``) by at least this
#: much at the midline, cm, the line dropping by CHIN_BLOCK_DROP at the mouth corners'
#: width (choice: the skin over the front of the mandible, which moves with it).
CHIN_BLOCK_BELOW_SULCUS = 0.15
CHIN_BLOCK_DROP = 0.45
#: Along the lower rim of the mask the share of the jaw's motion falls from 1 at the mouth
#: corners' width to 0 at this multiple of it (choice: the mask's rim beside the jaw angle
#: is no part of the mandible).
RIM_SHARE_END = 2.0


def lip_share(s, lower: bool):
    """The share of the jaw's motion a lip point rides, at ``s`` = |x| / the corner's |x|
    (0 at the midline, 1 at the corner): 1 − s²/2 on the lower lip, s⁴/2 on the upper
    (choice: the lower lip rides the jaw, the corners go half-way with it, the upper lip
    stays with the skull but for its ends)."""
    s = np.clip(np.abs(s), 0.0, 1.0)
    return 1.0 - 0.5 * s**2 if lower else 0.5 * s**4


@dataclass(frozen=True, eq=False)
class Jaw:
    """The mandible of one face.

    pivot : (3,) cm, a point of the temporomandibular axis (on the midline).
    axis : (3,) unit vector; a positive angle about it opens the mouth (+x: the chin goes
        down and back).
    nodes : (k,) int, skin nodes the jaw carries.
    shares : (k,) float in (0, 1], the share of the rigid motion each carried node takes.
    released : (r,) int, the carried nodes whose z support a jaw pose releases.
    anchors : (a,) int, carried skin nodes of share 1 (a mirror-symmetric set) the jaw's
        angle is measured from (:meth:`angle_of`).
    anchor_rest : (a, 3) cm, their rest positions.
    incisor : (3,) cm, the lower incisors' edge at the midline.
    reference : (r,) int, deformable nodes (skin then tongue numbering) that move with the
        mandible and with nothing else: the parts the jaw carries (lower teeth, gum, the
        floor of the mouth) follow them (:meth:`follow`). On the default face, the
        tongue's clamped root, which rides the jaw rigidly in every viseme and stays put
        under the lip corrections of the speech model; without a tongue, the anchors.
    reference_rest : (r, 3) cm, their rest positions.
    """

    pivot: np.ndarray
    axis: np.ndarray
    nodes: np.ndarray
    shares: np.ndarray
    released: np.ndarray
    anchors: np.ndarray
    anchor_rest: np.ndarray
    incisor: np.ndarray
    reference: np.ndarray
    reference_rest: np.ndarray

    def rotation(self, angle: float) -> np.ndarray:
        """(3, 3) the rotation by ``angle`` degrees about the axis (Rodrigues)."""
        a = np.asarray(self.axis, dtype=float)
        theta = np.radians(angle)
        cross = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
        return np.eye(3) + np.sin(theta) * cross + (1.0 - np.cos(theta)) * cross @ cross

    def motion(self, points, angle: float, glide: float = 0.0) -> np.ndarray:
        """(k, 3) the rigid displacement, cm, of ``points`` (k, 3) carried by the mandible
        turned by ``angle`` degrees and glided ``glide`` cm forward (+z)."""
        offset = np.asarray(points, dtype=float) - self.pivot
        moved = offset @ (self.rotation(angle) - np.eye(3)).T
        moved[:, 2] += glide
        return moved

    def opening(self, angle: float, glide: float = 0.0) -> float:
        """How far the lower incisors' edge drops, cm, for a jaw turned by ``angle``."""
        return float(-self.motion(self.incisor[None], angle, glide)[0, 1])

    def angle_for_opening(self, opening: float, glide: float = 0.0) -> float:
        """The angle (degrees) that drops the lower incisors' edge by ``opening`` cm."""
        offset = self.incisor - self.pivot
        # -δy = r sin(θ + φ) - r sin φ with the incisor at angle φ below the axis's level.
        radius = float(np.hypot(offset[1], offset[2]))
        phi = float(np.arctan2(-offset[1], offset[2]))
        value = np.clip((opening + radius * np.sin(phi)) / radius, -1.0, 1.0)
        return float(np.degrees(np.arcsin(value) - phi))

    def carried_motion(self, skin_vertices, angle: float, glide: float = 0.0) -> np.ndarray:
        """(k, 3) the prescribed displacement of every carried node, cm (share × rigid)."""
        points = np.asarray(skin_vertices)[self.nodes]
        return self.shares[:, None] * self.motion(points, angle, glide)

    def follow(self, points, node_count: int) -> sp.csr_matrix:
        """A (k, node_count) binding that moves ``points`` (k, 3) with the mandible.

        Each row holds the weights of the affine map fitted (least squares) to the
        reference nodes' displacements, evaluated at that point, the same weights for x, y
        and z: exact for any rigid motion of the references (a rotation's chord is affine
        in x), and the best affine motion for anything else.
        """
        weights = affine_weights(self.reference_rest, points)
        r, c = np.nonzero(weights)
        return sp.csr_matrix((weights[r, c], (r, self.reference[c])), shape=(len(points), node_count))

    def lower_frame(self, positions) -> tuple:
        """(L (3, 3), t (3,)): the affine motion x' = L x + t of the mandible in a pose of
        all deformable nodes ``positions`` (N, 3), read from the reference nodes as
        :meth:`follow` reads it."""
        rest = np.asarray(self.reference_rest)
        centre = rest.mean(axis=0)
        design = np.column_stack([rest - centre, np.ones(len(rest))])
        fit = np.linalg.lstsq(design, np.asarray(positions)[self.reference], rcond=None)[0]
        linear = fit[:3].T
        return linear, fit[3] - linear @ centre

    def angle_of(self, skin_displacement) -> float:
        """The jaw angle, degrees, of a pose: the rotation about the axis of the affine
        motion fitted to the anchors' displacements ``skin_displacement`` (n, 3)."""
        anchors = np.asarray(self.anchor_rest)
        centre = anchors.mean(axis=0)
        design = np.column_stack([anchors - centre, np.ones(len(anchors))])
        moved = np.asarray(skin_displacement, dtype=float)[self.anchors]
        linear = (np.linalg.pinv(design) @ moved)[:3].T + np.eye(3)  # x' = L x + t
        a = np.asarray(self.axis, dtype=float)
        # The rotation about a of L: the angle of its action on the plane normal to a.
        e1 = np.cross(a, [0.0, 1.0, 0.0] if abs(a[1]) < 0.9 else [1.0, 0.0, 0.0])
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(a, e1)
        image = linear @ e1
        return float(np.degrees(np.arctan2(image @ e2, image @ e1)))

    def column_angles(self, columns) -> np.ndarray:
        """(J,) :meth:`angle_of` of each column of (J, n, 3) skin displacements, degrees.

        A blend's jaw is read as ``weights @ column_angles`` (the jaw's linear parameter:
        a pose's field is the chord of its rotation, so weight w of a column of angle θ is
        the jaw w·θ of the linear model, exact at every pose; docs/motion.md "Measuring").
        """
        return np.array([self.angle_of(column) for column in np.asarray(columns)], dtype=float)


def affine_weights(sources: np.ndarray, points) -> np.ndarray:
    """(k, s) weights w with Σ_j w_ij d(source_j) = d(point_i) for every affine field d
    (least squares over the (s, 3) ``sources``, which must span 3D)."""
    sources = np.asarray(sources, dtype=float)
    centre = sources.mean(axis=0)
    design = np.column_stack([sources - centre, np.ones(len(sources))])  # (s, 4)
    fit = np.linalg.pinv(design)  # (4, s): affine coefficients from source displacements
    weights = np.column_stack([np.asarray(points, dtype=float) - centre, np.ones(len(points))]) @ fit
    weights[np.abs(weights) < 1e-12] = 0.0
    return weights


def _spans_3d(points: np.ndarray) -> bool:
    """Whether ``points`` (k, 3) fix an affine map well (not near a plane), cm."""
    if len(points) < 4:
        return False
    spread = np.linalg.svd(points - points.mean(axis=0), compute_uv=False)
    return bool(spread[-1] > 0.05 * np.sqrt(len(points)))


def build_jaw(skin, incisor: np.ndarray, tongue=None) -> Jaw:
    """The jaw of a skin whose lower incisors' edge lies at ``incisor`` (3,) cm.

    Needs the landmarks ``chin.0`` (the mentolabial sulcus) and ``outer.5`` (the mouth
    corner) and the ``face.boundary`` chain (the mask's rim); every face with the contract's
    landmarks has them. A ``tongue`` body whose clamped nodes (all six DOFs held) span 3D
    gives the jaw's reference nodes (they ride the jaw rigidly); otherwise the anchors do.
    """
    v = np.asarray(skin.vertices, dtype=float)
    marks = skin.landmarks
    corner = abs(float(v[marks["outer.5"], 0]))
    sulcus = float(v[marks["chin.0"], 1])
    pivot = np.array([0.0, incisor[1] + AXIS_HEIGHT,
                      incisor[2] - np.sqrt(INCISOR_RADIUS**2 - AXIS_HEIGHT**2)])
    fixed = np.asarray(skin.fixed)
    free = ~fixed[:, :3].all(axis=1)
    s = np.abs(v[:, 0]) / corner
    block = (v[:, 1] <= sulcus - CHIN_BLOCK_BELOW_SULCUS - CHIN_BLOCK_DROP * s**2) & (s <= 1.0) & free
    shares = np.zeros(len(v))
    shares[block] = 1.0
    released = np.zeros(len(v), dtype=bool)
    rim = np.zeros(len(v), dtype=bool)
    if skin.chains.get("face.boundary"):
        rim[list(skin.chains["face.boundary"])] = True
    # The lower rim: held in z only (support (b) below the mandible), below the corners.
    lower_rim = rim & fixed[:, 2] & ~fixed[:, 0] & ~fixed[:, 1] & (v[:, 1] < v[marks["outer.5"], 1])
    rim_share = smoothstep((RIM_SHARE_END - s) / (RIM_SHARE_END - 1.0))
    carried_rim = lower_rim & (rim_share > 0.0)
    shares[carried_rim] = np.maximum(shares[carried_rim], rim_share[carried_rim])
    released[carried_rim] = True
    # Carried nodes must be free in x and y; a z support is released only on the rim.
    shares[fixed[:, 0] | fixed[:, 1] | (fixed[:, 2] & ~released)] = 0.0
    nodes = np.flatnonzero(shares > 0.0)
    half = np.flatnonzero(block & (shares == 1.0) & (v[:, 0] >= 0.0))
    picked = _spread_anchors(v, half)
    anchors = np.unique(np.concatenate([picked, np.asarray(skin.mirror)[picked]]))
    reference, reference_rest = anchors, v[anchors]
    if tongue is not None and tongue.node_count:
        clamped = np.flatnonzero(np.asarray(tongue.fixed).all(axis=1))
        if _spans_3d(np.asarray(tongue.vertices)[clamped]):
            reference = skin.node_count + clamped
            reference_rest = np.asarray(tongue.vertices)[clamped]
    return Jaw(pivot=pivot, axis=np.array([1.0, 0.0, 0.0]), nodes=nodes, shares=shares[nodes],
               released=np.flatnonzero(released & (shares > 0.0)), anchors=anchors,
               anchor_rest=v[anchors], incisor=np.asarray(incisor, dtype=float),
               reference=np.asarray(reference, dtype=np.int64), reference_rest=reference_rest)


def _spread_anchors(v: np.ndarray, candidates: np.ndarray, count: int = 7) -> np.ndarray:
    """``count`` of ``candidates`` spread over them (farthest-point sampling from the one
    nearest their centre), sorted: a well-conditioned affine fit from few nodes keeps the
    bindings of the parts the jaw carries sparse."""
    if len(candidates) <= count:
        return np.sort(candidates)
    points = v[candidates]
    chosen = [int(np.argmin(np.linalg.norm(points - points.mean(axis=0), axis=1)))]
    distance = np.linalg.norm(points - points[chosen[0]], axis=1)
    while len(chosen) < count:
        chosen.append(int(np.argmax(distance)))
        distance = np.minimum(distance, np.linalg.norm(points - points[chosen[-1]], axis=1))
    return np.sort(candidates[chosen])


#: The jaw channel's column names (their weights: sin θ and 1 − cos θ, θ the jaw angle).
JAW_NAMES = ("jaw.sin", "jaw.cos")


def jaw_weights(angles) -> np.ndarray:
    """(F, 2) the jaw columns' weights (sin θ, 1 − cos θ) of angles (F,) in degrees."""
    theta = np.radians(np.asarray(angles, dtype=float))
    return np.column_stack([np.sin(theta), 1.0 - np.cos(theta)])


def jaw_angles(weights) -> np.ndarray:
    """(F,) degrees: the jaw angle of (F, 2) weights of the jaw columns, the inverse of
    :func:`jaw_weights` (the lips-only columns turn no jaw, so this is a frame's whole jaw).
    Not a weighted sum of per-column angles: sin θ and 1 − cos θ are not linear in θ."""
    weights = np.atleast_2d(np.asarray(weights, dtype=float))
    return np.degrees(np.arctan2(weights[:, 0], 1.0 - weights[:, 1]))


class JawReading:
    """A frame's jaw angle, degrees (positive open), from its weights over ``basis``: each
    column's angle read once (:meth:`lipscript.face.jaw.Jaw.column_angles`) and summed with
    the weights, and with the speech model's jaw channel (:data:`JAW_NAMES`, weights
    sin θ and 1 − cos θ) its angle θ besides (:func:`jaw_angles`: not a weighted sum).
    NaN for a face without a jaw. ``lipc measure`` and the curve exports read it.
    ``basis``: any pose basis (``columns`` (J, N, 3), ``names``, ``index``)."""

    def __init__(self, face, basis):
        jaw = getattr(face, "jaw", None)
        self._angles = None if jaw is None else \
            jaw.column_angles(np.asarray(basis.columns)[:, :face.skin.node_count])
        self._pair = None
        if self._angles is not None and set(JAW_NAMES) <= set(basis.names):
            self._pair = [basis.index(name) for name in JAW_NAMES]
            self._angles = self._angles.copy()
            self._angles[self._pair] = 0.0

    @property
    def column_angles(self) -> np.ndarray | None:
        """(J,) the columns' own angles, degrees (0 for the jaw channel's pair)."""
        return self._angles

    def __call__(self, weights) -> np.ndarray:
        """(F,) degrees for (F, J) ``weights``."""
        weights = np.atleast_2d(np.asarray(weights, dtype=float))
        if self._angles is None:
            return np.full(len(weights), np.nan)
        angles = weights @ self._angles
        if self._pair is not None:
            angles = angles + jaw_angles(weights[:, self._pair])
        return angles
