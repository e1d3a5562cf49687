"""The dentition: two dental arches of individual teeth with their gums.

Each arch is a curve in the occlusal plane (the labial surface at the biting edge, from the
midline back to the first molar), and each tooth a convex solid standing on it: a stack of
rounded cross-sections whose width and thickness vary along the crown, so the incisors are
chisels with rounded corners, the canines blunt points, the premolars and molars rounded
blocks. Teeth are drawn as separate closed meshes with hairline gaps, so the embrasures
between them show dark as they do in a mouth; the gum is a pink ridge over the crowns'
necks. The arch runs 2.6 cm back from the incisors, so a three-quarter view into an open
mouth finds teeth on its far side.

Sizes are average adult crowns (mesiodistal width, crown height, labiolingual thickness,
cm; Wheeler's dental anatomy tables, rounded). Placement (choices): the upper incisors'
labial face 0.55 cm behind the inner lip edges, their edge 0.22 cm below the mouth slit;
overjet 0.33 cm and overbite 0.15 cm (the lower incisors' edge above and behind the upper).

Every tooth is convex, so "is this point inside a tooth, and how deep" is a few plane tests
(:func:`tooth_solids`, used by :mod:`lipscript.face.contact`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .easing import smoothstep
from .model import RenderPart

#: Upper incisors' labial face behind the midpoint of the inner lip edges, and their edge
#: below the slit, cm (choices: the lips close over them with room for the lip's thickness;
#: parted lips at rest show 1.9-3.4 mm of the upper incisors, Vig & Brundo 1978, so the
#: edge stands below the line where the closed lips meet, and an open mouth shows the upper
#: row out to the corners, where the lips' gap lies a little below the slit).
UPPER_BEHIND_LIPS = 0.55
UPPER_EDGE_BELOW_SLIT = 0.22
#: Overjet (lower incisors' labial face behind the upper's at the edge) and overbite (the
#: lower edge above the upper edge), cm: a normal occlusion.
OVERJET = 0.33
OVERBITE = 0.15
#: Hairline gap between neighbouring teeth, cm (contact points, drawn apart so each tooth
#: reads as one).
INTERDENTAL_GAP = 0.02
#: Where the tongue's tip rests below the lower incisors' edge, cm (choice: mid-crown).
TONGUE_TIP_BELOW_EDGE = 0.35
#: How far a crown continues into its gum, cm (hidden; no seam shows at the gum line).
ROOT_DEPTH = 0.35


@dataclass(frozen=True)
class Tooth:
    """One crown: ``width`` along the arch, ``height`` from the edge to the gum,
    ``thickness`` labial to lingual (cm), its ``kind`` (incisor, canine, premolar, molar)
    and ``lift``: how far its edge stands back from the occlusal plane toward its gum."""

    name: str
    width: float
    height: float
    thickness: float
    kind: str
    lift: float = 0.0


#: Midline to the first molar, one side (Wheeler's averages, rounded; lifts are choices:
#: the upper laterals' and premolars' edges sit a little higher, the smile line).
UPPER_TEETH = (
    Tooth("central incisor", 0.86, 1.05, 0.70, "incisor"),
    Tooth("lateral incisor", 0.66, 0.90, 0.60, "incisor", 0.03),
    Tooth("canine", 0.76, 1.00, 0.80, "canine"),
    Tooth("first premolar", 0.70, 0.85, 0.90, "premolar", 0.03),
    Tooth("second premolar", 0.68, 0.80, 0.90, "premolar", 0.04),
    Tooth("first molar", 1.00, 0.75, 1.05, "molar", 0.05),
)
LOWER_TEETH = (
    Tooth("central incisor", 0.53, 0.90, 0.58, "incisor"),
    Tooth("lateral incisor", 0.59, 0.92, 0.62, "incisor"),
    Tooth("canine", 0.69, 1.00, 0.75, "canine", 0.08),
    Tooth("first premolar", 0.70, 0.82, 0.80, "premolar", 0.2),
    Tooth("second premolar", 0.71, 0.80, 0.82, "premolar", 0.22),
    Tooth("first molar", 1.10, 0.75, 1.05, "molar", 0.24),
)

#: The arch's heading, radians from +x toward -z, at arc lengths from the midline (cm):
#: nearly straight across the incisors, turning at the canines, running back and outward
#: along the premolars and molars (a parabolic-catenary arch form): canines 3.4 cm apart,
#: the first molars' buccal faces 5.9 cm (adult averages 5.5-6.2), so in a three-quarter
#: view the far premolars stand out beside the far canine instead of behind it.
ARCH_HEADING = ((0.0, 0.0), (0.4, 0.08), (0.9, 0.3), (1.5, 0.7), (2.1, 0.9), (2.8, 1.03), (5.0, 1.12))

ENAMEL = np.array([0.95, 0.93, 0.86])
ENAMEL_EDGE = np.array([0.84, 0.86, 0.86])   # the translucent biting edge
ENAMEL_NECK = np.array([0.88, 0.82, 0.66])   # warmer toward the gum
GUM = np.array([0.66, 0.34, 0.36])


@dataclass(frozen=True)
class Arch:
    """A dental arch's labial curve on the +x half, sampled densely.

    s : (m,) arc length from the midline, cm; points : (m, 3) on the curve (y the occlusal
    plane); tangent : (m, 3) unit, away from the midline; outward : (m, 3) unit, labial.
    """

    s: np.ndarray
    points: np.ndarray
    tangent: np.ndarray
    outward: np.ndarray

    def at(self, s) -> tuple:
        """(points, tangent, outward), each (k, 3), at arc lengths ``s`` (k,)."""
        s = np.atleast_1d(np.asarray(s, dtype=float))
        pick = lambda a: np.column_stack([np.interp(s, self.s, a[:, i]) for i in range(3)])  # noqa: E731
        tangent, outward = pick(self.tangent), pick(self.outward)
        tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
        outward /= np.linalg.norm(outward, axis=1, keepdims=True)
        return pick(self.points), tangent, outward


def _heading(s: np.ndarray) -> np.ndarray:
    from scipy.interpolate import PchipInterpolator

    knots = np.array(ARCH_HEADING)
    return PchipInterpolator(knots[:, 0], knots[:, 1])(np.clip(s, 0.0, knots[-1, 0]))


def labial_arch(front: np.ndarray, length: float = 5.0, inset: float = 0.0, samples: int = 400) -> Arch:
    """The arch through ``front`` (3,) (labial surface at the midline, on the occlusal
    plane), ``inset`` cm inside the standard curve (the lower arch sits inside the upper)."""
    s = np.linspace(0.0, length + inset, samples)
    heading = _heading(s)
    step = np.diff(s)
    mid = 0.5 * (heading[1:] + heading[:-1])
    x = np.concatenate([[0.0], np.cumsum(np.cos(mid) * step)])
    z = np.concatenate([[0.0], -np.cumsum(np.sin(mid) * step)])
    tangent = np.column_stack([np.cos(heading), np.zeros_like(s), -np.sin(heading)])
    outward = np.column_stack([np.sin(heading), np.zeros_like(s), np.cos(heading)])
    # The inset curve is the standard one moved inward along its normals; its midline
    # point goes to ``front`` and its arc length is measured anew.
    points = np.column_stack([x, np.zeros_like(s), z]) - inset * outward
    points += np.asarray(front, dtype=float) - points[0]
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))])
    return Arch(arc, points, tangent, outward)


def _profile(kind: str, width: float, thickness: float, h: np.ndarray) -> tuple:
    """Half-width and thickness (cm) of a crown at heights ``h`` (cm from its edge).

    Incisors: a chisel, 0.12 thick at the edge thickening to full within 60 % of the crown,
    its incisal corners rounded (radius 0.1); canines: a blunt point (radius 0.3);
    premolars and molars: blocks with rounded occlusal edges (radius 0.15). All narrow a
    little toward the neck (the cervical constriction).
    """
    radius = {"incisor": 0.1, "canine": 0.3, "premolar": 0.15, "molar": 0.15}[kind]
    edge_thickness = {"incisor": 0.12, "canine": 0.3, "premolar": 0.45, "molar": 0.5}[kind]
    height = h.max()
    neck = 1.0 - 0.22 * smoothstep((h - 0.55 * height) / (0.45 * height))
    rounding = np.sqrt(np.clip(1.0 - ((radius - np.minimum(h, radius)) / radius) ** 2, 0.0, 1.0))
    half_width = 0.5 * width * neck * (1.0 - (1.0 - rounding) * (2.0 * radius / width))
    if kind == "canine":
        # A blunt point, not a needle: the tip keeps a fifth of the width, so the crown
        # stays a closed solid with no two vertices of its edge ring at one point.
        half_width = 0.5 * width * neck * np.maximum(rounding, 0.2)
    grow = np.clip(h / (0.7 * height), 0.0, 1.0)
    thick = edge_thickness + (thickness - edge_thickness) * grow * (2.0 - grow)
    thick = thick * np.where(h < radius, 0.4 + 0.6 * rounding, 1.0)
    return half_width, thick


#: Cross-section segments per crown, by kind: the front teeth are seen close; the premolars
#: and molars show, if at all, far back and foreshortened.
SEGMENTS = {"incisor": 16, "canine": 16, "premolar": 12, "molar": 12}
#: Rings along a crown, from its edge to its root.
RINGS = 7


def tooth_mesh(tooth: Tooth, base, tangent, outward, up, rings: int = RINGS, segments: int | None = None) -> tuple:
    """(vertices (k, 3), triangles (t, 3), heights (k,)) of one crown, closed.

    ``base`` (3,) is the labial point of its edge's centre on the arch; ``tangent``,
    ``outward`` and ``up`` (3,) unit are along the arch, labial, and toward its gum. The
    crown leans back (lingually) 15 degrees from its edge to its neck, as incisors do.
    """
    segments = SEGMENTS[tooth.kind] if segments is None else segments
    height = tooth.height + ROOT_DEPTH
    # Rings crowd toward the edge, where the rounding is.
    h = height * np.linspace(0.0, 1.0, rings + 1) ** 1.6
    h[0] = 0.0
    half_width, thick = _profile(tooth.kind, tooth.width - INTERDENTAL_GAP, tooth.thickness, h)
    angle = np.linspace(0.0, 2.0 * np.pi, segments, endpoint=False)
    # A superellipse cross-section (exponent 3: a rounded rectangle), labial face forward.
    c, s = np.cos(angle), np.sin(angle)
    across = np.sign(c) * np.abs(c) ** (2.0 / 3.0)
    depth = np.sign(s) * np.abs(s) ** (2.0 / 3.0)
    lean = np.tan(np.radians(15.0)) * h
    u = half_width[:, None] * across[None, :]
    n = 0.5 * thick[:, None] * (depth[None, :] - 1.0) - lean[:, None]
    vertices = (base[None, None, :] + u[..., None] * tangent + n[..., None] * outward
                + h[:, None, None] * up).reshape(-1, 3)
    heights = np.repeat(h, segments)
    count = rings + 1
    index = np.arange(count * segments).reshape(count, segments)
    a, b = index[:-1], np.roll(index[:-1], -1, axis=1)
    cc, d = np.roll(index[1:], -1, axis=1), index[1:]
    triangles = np.vstack([np.column_stack([a.ravel(), b.ravel(), cc.ravel()]),
                           np.column_stack([a.ravel(), cc.ravel(), d.ravel()])])
    # Caps: a fan around the centre of the edge ring and of the neck ring.
    centres = np.array([base + n[0].mean() * outward, base + n[-1].mean() * outward + h[-1] * up])
    first, last = len(vertices), len(vertices) + 1
    vertices = np.vstack([vertices, centres])
    heights = np.concatenate([heights, [0.0, h[-1]]])
    ring0, ring1 = index[0], index[-1]
    caps = np.vstack([np.column_stack([np.full(segments, first), np.roll(ring0, -1), ring0]),
                      np.column_stack([np.full(segments, last), ring1, np.roll(ring1, -1)])])
    triangles = np.vstack([triangles, caps])
    # The sides and caps wind alike; face them out (a positive enclosed volume).
    corners = vertices[triangles] - vertices.mean(axis=0)
    if np.einsum("ij,ij->i", corners[:, 0], np.cross(corners[:, 1], corners[:, 2])).sum() < 0:
        triangles = triangles[:, [0, 2, 1]]
    return vertices, triangles, heights


def _enamel(heights: np.ndarray, crown: float) -> np.ndarray:
    """(k, 3) enamel colours: translucent at the edge, warmer toward the neck."""
    t = np.clip(heights / crown, 0.0, 1.0)[:, None]
    edge = np.exp(-((heights / 0.08) ** 2))[:, None]
    colour = ENAMEL + smoothstep((t - 0.45) / 0.55) * (ENAMEL_NECK - ENAMEL)
    return np.clip(colour + 0.6 * edge * (ENAMEL_EDGE - colour), 0.0, 1.0)


#: How much darker a crown is at its sides (mesial and distal, toward its neighbours) than
#: in its middle: the embrasures between crowns are in shadow, so each crown reads as one
#: even where the view looks down on the row (the lower teeth in three-quarter view, which
#: read as one white lump), not only across the hairline gaps.
EMBRASURE_SHADE = 0.3
#: The lower row's share of the light: it stands deeper in the mouth, under the upper lip
#: and the upper teeth.
LOWER_ROW_LIGHT = 0.86


def _embrasure_shade(vertices: np.ndarray, point: np.ndarray, tangent: np.ndarray, width: float) -> np.ndarray:
    """(k,) factors darkening a crown's vertices (k, 3) toward its sides: 1 over its middle,
    1 - EMBRASURE_SHADE at its mesial and distal faces (``point`` its edge's centre,
    ``tangent`` along the arch, ``width`` cm)."""
    across = np.abs((vertices - point) @ tangent) / (0.5 * width)
    return 1.0 - EMBRASURE_SHADE * smoothstep((across - 0.6) / 0.4)


def arch_teeth(name: str, teeth, arch: Arch, up: np.ndarray, light: float = 1.0) -> RenderPart:
    """Both sides of one arch's teeth as one part (each tooth a closed convex mesh), their
    colours times ``light`` and darkened toward each crown's sides (:func:`_embrasure_shade`)."""
    edges = np.concatenate([[0.0], np.cumsum([t.width for t in teeth])])
    vertices, triangles, colors = [], [], []
    count = 0
    for side in (1.0, -1.0):
        for k, tooth in enumerate(teeth):
            middle = 0.5 * (edges[k] + edges[k + 1])
            point, tangent, outward = (a[0] for a in arch.at([middle]))
            point = point + tooth.lift * up
            if side < 0:
                point, tangent, outward = (a * (-1.0, 1.0, 1.0) for a in (point, tangent, outward))
            v, t, h = tooth_mesh(tooth, point, tangent, outward, up)
            vertices.append(v)
            triangles.append(t + count)
            shade = light * _embrasure_shade(v, point, tangent, tooth.width)
            colors.append(_enamel(h, tooth.height) * shade[:, None])
            count += len(v)
    vertices = np.vstack(vertices)
    triangles = np.vstack(triangles)
    return RenderPart(name=name, vertices=vertices, triangles=triangles, colors=np.vstack(colors),
                      material="teeth")


def gum(name: str, teeth, arch: Arch, up: np.ndarray, columns: int = 40) -> RenderPart:
    """The gum of one arch: a ridge over the crowns' necks from one first molar to the
    other, its margin scalloped (higher over each crown, lower between them)."""
    length = float(sum(t.width for t in teeth))
    s = np.linspace(-length, length, 2 * columns + 1)
    edges = np.concatenate([[0.0], np.cumsum([t.width for t in teeth])])
    k = np.clip(np.searchsorted(edges, np.abs(s)) - 1, 0, len(teeth) - 1)
    crown = np.array([teeth[i].height + teeth[i].lift for i in k])
    thickness = np.array([teeth[i].thickness for i in k])
    phase = (np.abs(s) - edges[k]) / np.diff(edges)[k]
    papilla = 0.1 * (1.0 - np.sin(np.pi * phase)) ** 2  # the margin dips between teeth
    point, tangent, outward = arch.at(np.abs(s))
    point = np.where((s < 0)[:, None], point * (-1, 1, 1), point)
    outward = np.where((s < 0)[:, None], outward * (-1, 1, 1), outward)
    # Cross-section: up the labial side from the margin, over the alveolar ridge above the
    # roots, down the lingual side: (height above the margin, depth behind the labial face)
    # as fractions of (ridge, thickness).
    lean = np.tan(np.radians(15.0))
    margin = crown - 0.08 - papilla  # from the occlusal plane toward the gum, cm
    ridge = ROOT_DEPTH + 0.08 + papilla + 0.12
    section = [(0.0, -0.06), (0.35, -0.07), (0.7, -0.06), (0.9, 0.05), (1.0, 0.3), (1.0, 0.7),
               (0.9, 0.95), (0.7, 1.06), (0.3, 1.07)]
    rows = []
    for up_share, depth_share in section:
        h = margin + up_share * ridge
        depth = -depth_share * (thickness + 0.04)
        rows.append(point + (depth - lean * h)[:, None] * outward + h[:, None] * up[None])
    t = section
    vertices = np.stack(rows).reshape(-1, 3)
    count = len(s)
    index = np.arange(len(t) * count).reshape(len(t), count)
    a, b = index[:-1, :-1].ravel(), index[:-1, 1:].ravel()
    c, d = index[1:, 1:].ravel(), index[1:, :-1].ravel()
    triangles = np.vstack([np.column_stack([a, b, c]), np.column_stack([a, c, d])])
    # Face the outside of the ridge (away from the crowns' roots).
    corners = vertices[triangles]
    normals = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    if np.sum(normals * up[None]) < 0:
        triangles = triangles[:, [0, 2, 1]]
    colors = np.tile(GUM, (len(vertices), 1))
    # Shaded as the lips' wet inner side, a darker pink.
    return RenderPart(name=name, vertices=vertices, triangles=triangles, colors=colors, material="lip")


@dataclass(frozen=True)
class Dentition:
    """Where the teeth of a face stand: both arches and the lower incisors' edge.

    upper, lower : :class:`Arch`; incisor : (3,) the lower incisors' edge at the midline,
    cm (the jaw's reference point).
    """

    upper: Arch
    lower: Arch
    incisor: np.ndarray

    def tongue_tip(self, below_edge: float = TONGUE_TIP_BELOW_EDGE, clearance: float = 0.04) -> np.ndarray:
        """(3,) where the tongue's tip rests: against the lower central incisors' lingual
        face, ``below_edge`` cm below their edge and ``clearance`` cm behind it."""
        tooth = LOWER_TEETH[0]
        h = np.array([0.0, below_edge, tooth.height + ROOT_DEPTH])
        _, thickness = _profile(tooth.kind, tooth.width, tooth.thickness, h)
        lean = np.tan(np.radians(15.0)) * below_edge
        front = self.incisor + (0.0, 0.0, 0.06)
        return front + (0.0, -below_edge, -(thickness[1] + lean + clearance))

    def lingual_room(self, z) -> np.ndarray:
        """(k,) the half-width, cm, inside the lower teeth's lingual faces at depths ``z``
        (k,) cm (large behind the last molar): the room the tongue lies in."""
        edges = np.concatenate([[0.0], np.cumsum([t.width for t in LOWER_TEETH])])
        s = np.linspace(0.0, edges[-1], 200)
        k = np.clip(np.searchsorted(edges, s, side="right") - 1, 0, len(LOWER_TEETH) - 1)
        tooth = [LOWER_TEETH[i] for i in k]
        # The lingual face at mid-crown: the full thickness and the crown's lean.
        reach = np.array([t.thickness + np.tan(np.radians(15.0)) * 0.5 * t.height for t in tooth])
        point, _, outward = self.lower.at(s)
        lingual = point - reach[:, None] * outward
        order = np.argsort(lingual[:, 2])
        z = np.asarray(z, dtype=float)
        room = np.interp(z, lingual[order, 2], np.maximum(lingual[order, 0], 0.0), left=10.0, right=0.0)
        return np.where(z < lingual[:, 2].min(), 10.0, room)


def dentition(lip_front: np.ndarray) -> Dentition:
    """The arches behind lips whose inner edges meet at ``lip_front`` (3,) (midline)."""
    upper_front = lip_front + (0.0, -UPPER_EDGE_BELOW_SLIT, -UPPER_BEHIND_LIPS)
    upper = labial_arch(upper_front)
    lower_front = upper_front + (0.0, OVERBITE, -OVERJET)
    lower = labial_arch(lower_front, inset=OVERJET)
    # The jaw's reference: the middle of the lower central incisors' edge.
    return Dentition(upper, lower, lower_front + (0.0, 0.0, -0.06))


def dental_parts(dent: Dentition) -> tuple:
    """(teeth.upper, gum.upper, teeth.lower, gum.lower) render parts, all unbound."""
    up, down = np.array([0.0, 1.0, 0.0]), np.array([0.0, -1.0, 0.0])
    return (arch_teeth("teeth.upper", UPPER_TEETH, dent.upper, up),
            gum("gum.upper", UPPER_TEETH, dent.upper, up),
            arch_teeth("teeth.lower", LOWER_TEETH, dent.lower, down, LOWER_ROW_LIGHT),
            gum("gum.lower", LOWER_TEETH, dent.lower, down))
