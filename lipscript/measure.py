"""The thesis's three lip-shape features (Liu 2005, §2.2), measured on a posed face, in cm.

- **opening**: the vertical gap of the mouth slit at the midline, ``y(inner.0) − y(inner.11)``
  (upper inner edge minus lower inner edge); about 0 with the lips together, negative if the
  lips pass through each other.
- **width**: the distance between the two outer mouth corners, ``outer.5`` and its mirror
  node, ``|x(outer.5) − x(mirror)|``.
- **protrusion**: how far the lips' most forward point moves toward the viewer,
  ``max z(lip nodes, posed) − max z(lip nodes, rest)``, over every node of the chains
  ``lip.outer``, ``lip.upper_inner`` and ``lip.lower_inner`` — the side-view measure of
  articulatory models (the most anterior lip point).

- **aperture**: the mouth opening seen from the front, between the inner lip edges
  (``lip.upper_inner`` above, ``lip.lower_inner`` below): its ``height``, the largest
  vertical gap, and its ``width``, how far across the gap exceeds
  :data:`APERTURE_VISIBLE_GAP` (a gap narrower than that is lips touching).

Definitions are repeated in docs/visemes.md.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

LIP_CHAINS = ("lip.outer", "lip.upper_inner", "lip.lower_inner")
#: A vertical gap between the inner lip edges at least this wide is open mouth, cm (under a
#: pixel of a 640x480 frame is lips touching; the rest pose's slit is 0.005).
APERTURE_VISIBLE_GAP = 0.02
#: Samples across the mouth for the aperture.
APERTURE_SAMPLES = 801


@dataclass(frozen=True)
class LipShape:
    """Lip opening, width and protrusion, cm."""

    opening: float
    width: float
    protrusion: float

    def as_dict(self) -> dict:
        return asdict(self)


def lip_nodes(skin) -> np.ndarray:
    """(k,) sorted skin node indices of the lip contours (outer border and inner edges)."""
    chains = [np.asarray(skin.chains[name], dtype=np.int64) for name in LIP_CHAINS
              if name in skin.chains]
    if not chains:
        names = [n for n in skin.landmarks if n.startswith(("outer.", "inner."))]
        nodes = np.array([skin.landmarks[n] for n in names], dtype=np.int64)
        chains = [nodes, np.asarray(skin.mirror)[nodes]]
    return np.unique(np.concatenate(chains))


def lip_shape(face, positions) -> LipShape:
    """Measure ``positions`` ((N, 3) all deformable nodes, or (n_skin, 3) skin only, cm)."""
    skin = face.skin
    posed = np.asarray(positions, dtype=float)[: skin.node_count]
    rest = skin.vertices
    marks = skin.landmarks
    opening = posed[marks["inner.0"], 1] - posed[marks["inner.11"], 1]
    corner = marks["outer.5"]
    width = abs(posed[corner, 0] - posed[int(skin.mirror[corner]), 0])
    lips = lip_nodes(skin)
    protrusion = posed[lips, 2].max() - rest[lips, 2].max()
    return LipShape(float(opening), float(width), float(protrusion))


@dataclass(frozen=True)
class Aperture:
    """The front view's mouth opening, cm: ``width`` across, ``height`` (largest gap)."""

    width: float
    height: float

    def as_dict(self) -> dict:
        return asdict(self)


def aperture(face, positions) -> Aperture:
    """The mouth opening of ``positions`` ((N, 3) or skin-only, cm) in the front view.

    At every x across the mouth the gap is the lowest point of the upper inner edge above
    it minus the highest point of the lower inner edge (so a lip edge that folds back on
    itself counts where it hangs lowest); ``height`` is the largest gap, ``width`` the
    length of x over which the gap exceeds :data:`APERTURE_VISIBLE_GAP`.
    """
    skin = face.skin
    posed = np.asarray(positions, dtype=float)[: skin.node_count]
    upper = posed[list(skin.chains["lip.upper_inner"])][:, :2]
    lower = posed[list(skin.chains["lip.lower_inner"])][:, :2]
    left = min(upper[:, 0].min(), lower[:, 0].min())
    right = max(upper[:, 0].max(), lower[:, 0].max())
    x = np.linspace(left, right, APERTURE_SAMPLES)
    from .face.contact import crossings

    upper_low, _ = crossings(upper, x)
    _, lower_high = crossings(lower, x)
    gap = np.nan_to_num(upper_low - lower_high, nan=0.0)
    step = (right - left) / (APERTURE_SAMPLES - 1)
    return Aperture(float(np.count_nonzero(gap > APERTURE_VISIBLE_GAP) * step), float(max(gap.max(), 0.0)))
