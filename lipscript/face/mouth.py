"""The inside of the mouth: the lips' inner faces, the palate, the throat and the tongue's root.

Render-only parts (:class:`~lipscript.face.model.RenderPart`) that stand between the lips
and the mouth cavity's cup (:func:`lipscript.face.parts.mouth_cavity`):

- **The lips' inner faces** (:func:`lip_linings`, ``mouth.lining.upper`` / ``.lower``). The
  skin is a shell whose inner lip edges end 0.16 cm behind the lips' front; behind them lay
  the teeth, so a seam a hair apart (at rest the slit's edges are 0.05 mm apart, in pauses
  and the closures of speech 0.1-0.5 mm) showed a line of enamel. A real lip is thick: its
  wet inner face runs from the edge back to the gum (the vestibule), and where the lips meet
  they press together over a few millimetres. Each lining leaves its edge toward the other
  lip by :data:`LINING_OVERLAP` (the contact bulge) and then turns back and away to the gum
  in front of its arch; so lips closer than twice the overlap show the linings' dark seam,
  never a tooth, in any view. Near the edge a lining moves with its lip edge node; its far
  side stays on the skull (upper) or rides the jaw (lower), as the vestibule does.
- **The palate** (:func:`palate`, ``mouth.palate``, fixed to the skull): the hard palate's
  vault with its rugae and raphe, the soft palate sloping down behind it and the uvula, so
  an open mouth shows a roof and the back of the mouth instead of a black hole.

Shapes: vertices (k, 3) cm, triangles (t, 3), colours (k, 3) sRGB in [0, 1]; bindings
(k, N) over the deformable nodes (docs/face.md "The mouth's inside").
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from .easing import smoothstep
from .model import RenderPart

#: The lining of the mouth (the lips' and cheeks' inner walls, the vestibule): a dark, wet red.
MUCOSA = np.array([0.42, 0.17, 0.19])
#: How far each lip's inner face bulges past its edge toward the other lip, cm: lips closer
#: than twice this (0.6 mm) are sealed behind their seam.
LINING_OVERLAP = 0.03
#: How far in front of its arch's labial curve a lining reaches the gum, cm (the gum's own
#: bulge stands about 0.07 in front of the crowns).
LINING_GUM_CLEAR = 0.12
#: The lining's cross-section from its lip edge to the gum: (depth, cm behind the edge,
#: capped at a share of the way to the gum; height toward its own side, cm, negative past
#: the edge toward the other lip; the share of the edge node's motion it follows).
LINING_SECTION = (
    (0.0, 1.0, 0.0, 1.0),
    (0.03, 0.15, -0.7, 1.0),
    (0.08, 0.3, -1.0, 1.0),
    (0.16, 0.45, -0.4, 1.0),
    (None, 0.65, 0.2, 0.6),
    (None, 0.85, 0.45, 0.25),
    (None, 1.0, 0.65, 0.0),
)
#: The lining's colours: the lip's own at its edge, a dark wet red in the seam (the bulge)
#: and the mucosa deeper in (:data:`MUCOSA`).
LINING_SEAM = np.array([0.30, 0.10, 0.11])


def _arch_xz(arch) -> np.ndarray:
    """(2m, 2) the arch's labial curve in the horizontal plane (x, z), both halves."""
    half = arch.points[:, [0, 2]]
    return np.vstack([half[::-1] * (-1.0, 1.0), half])


def _toward_arch(edge: np.ndarray, arch) -> tuple:
    """(direction (k, 3) horizontal unit vectors from each edge node toward its nearest point
    of the arch's labial curve, distance (k,) cm to it in the horizontal plane)."""
    curve = _arch_xz(arch)
    offset = curve[None, :, :] - edge[:, None, [0, 2]]
    distance = np.linalg.norm(offset, axis=2)
    nearest = np.argmin(distance, axis=1)
    step = offset[np.arange(len(edge)), nearest]
    length = np.maximum(np.linalg.norm(step, axis=1), 1e-9)
    direction = np.column_stack([step[:, 0] / length, np.zeros(len(edge)), step[:, 1] / length])
    return direction, length


def lip_lining(name: str, skin, chain: str, arch, side: float, node_count: int, jaw=None,
               mucosa=None) -> RenderPart:
    """One lip's inner face, from its inner edge (the skin chain ``chain``) back to the gum
    in front of ``arch``; ``side`` +1 for the upper lip (its gum above), -1 for the lower.
    Rows follow :data:`LINING_SECTION`; the share of its edge node's motion a row does not
    follow is the skull's (``jaw`` None) or the mandible's (``jaw.follow``); ``mucosa`` (3,)
    sRGB is the lining's colour away from the edge (default :data:`MUCOSA`)."""
    mucosa = MUCOSA if mucosa is None else np.asarray(mucosa, dtype=float)
    nodes = np.asarray(skin.chains[chain])
    edge = np.asarray(skin.vertices, dtype=float)[nodes]
    direction, distance = _toward_arch(edge, arch)
    reach = np.maximum(distance - LINING_GUM_CLEAR, 0.1)
    rows, weights, colours = [], [], []
    lip = np.asarray(skin.colors, dtype=float)[nodes]
    for k, (depth, share, height, follow) in enumerate(LINING_SECTION):
        d = share * reach if depth is None else np.minimum(depth, share * reach)
        h = side * height * (LINING_OVERLAP if height < 0 else 1.0)
        rows.append(edge + d[:, None] * direction + (0.0, h, 0.0))
        weights.append(np.full(len(edge), follow))
        # The lip's colour at the edge giving way to the mucosa's, the seam's in the bulge (row 2).
        inward = smoothstep(3.0 * k / (len(LINING_SECTION) - 1))
        base = lip + inward * (mucosa - lip)
        colours.append(base + np.exp(-((k - 2) / 1.2) ** 2) * (LINING_SEAM - base))
    vertices = np.vstack(rows)
    count = len(nodes)
    index = np.arange(len(rows) * count).reshape(len(rows), count)
    a, b = index[:-1, :-1].ravel(), index[:-1, 1:].ravel()
    c, d = index[1:, 1:].ravel(), index[1:, :-1].ravel()
    triangles = np.vstack([np.column_stack([a, b, c]), np.column_stack([a, c, d])])
    weight = np.concatenate(weights)
    owner = np.tile(nodes, len(rows))
    binding = sp.csr_matrix((weight, (np.arange(len(vertices)), owner)), shape=(len(vertices), node_count))
    if jaw is not None:
        binding = binding + sp.diags(1.0 - weight) @ jaw.follow(vertices, node_count)
    return RenderPart(name=name, vertices=vertices, triangles=triangles, colors=np.vstack(colours),
                      material="cavity", binding=sp.csr_matrix(binding))


def lip_linings(skin, dent, jaw, node_count: int, mucosa=None) -> tuple:
    """(``mouth.lining.upper``, ``mouth.lining.lower``): both lips' inner faces
    (:func:`lip_lining`); the lower one's far side rides ``jaw``."""
    return (lip_lining("mouth.lining.upper", skin, "lip.upper_inner", dent.upper, 1.0, node_count, None, mucosa),
            lip_lining("mouth.lining.lower", skin, "lip.lower_inner", dent.lower, -1.0, node_count, jaw, mucosa))


#: The palate, cm above the upper arch's occlusal plane: where it leaves the lingual gum,
#: the height of its vault (the hard palate, 1.5-2 cm deep in adults) and where its soft part
#: ends at the back; its length back from behind the upper incisors, and the uvula's drop.
PALATE_SIDE = 0.95
PALATE_VAULT = 1.55
PALATE_VELUM_END = 0.1
PALATE_LENGTH = 2.6
UVULA_DROP = 0.6
UVULA_HALF_WIDTH = 0.25
#: How much darker the palate is at its back than behind the incisors (light from the mouth).
PALATE_SHADE = 0.5
#: The hard palate's share of the palate's length (then the soft palate, the velum).
HARD_PALATE = 0.68
PALATE_PINK = np.array([0.80, 0.55, 0.55])     # the hard palate: pale, keratinised
PALATE_RUGA = np.array([0.90, 0.68, 0.66])     # its transverse ridges and midline raphe
VELUM = np.array([0.70, 0.32, 0.34])           # the soft palate and uvula: redder, wetter


def _lingual_half_width(arch, depth: np.ndarray, inset: float = 0.95) -> np.ndarray:
    """(k,) x of the upper arch's lingual side at depths ``depth`` (k,) cm (z), the arch's
    labial curve moved ``inset`` cm inward; beyond its last point, that point's x."""
    lingual = arch.points - inset * arch.outward
    order = np.argsort(lingual[:, 2])
    return np.interp(depth, lingual[order, 2], np.maximum(lingual[order, 0], 0.0))


def palate(arch, columns: int = 48, rows: int = 16) -> RenderPart:
    """``mouth.palate``, fixed to the skull: the roof of the mouth from behind the upper
    incisors back to the uvula (vertices (rows+1) x (columns+1), across x along depth).

    The hard palate rises from the lingual gum (:data:`PALATE_SIDE` above the occlusal
    plane of ``arch``, the upper :class:`~lipscript.face.teeth.Arch`) to its vault
    (:data:`PALATE_VAULT`) within a third of its length, pale with transverse ridges (rugae)
    and a midline raphe; behind :data:`HARD_PALATE` of its length the soft palate slopes
    down and back, redder, its sides (the palatal arches) falling toward the tongue and the
    uvula hanging :data:`UVULA_DROP` below its edge at the midline.
    """
    front = arch.points[0]
    top = front[1]
    w = np.linspace(0.0, 1.0, rows + 1)[:, None]
    u = np.linspace(-1.0, 1.0, columns + 1)[None, :]
    z = front[2] - 1.15 - PALATE_LENGTH * w
    hard_end = arch.points[:, 2].min()
    half = np.maximum(_lingual_half_width(arch, z[:, 0]), 0.35)[:, None]
    # Behind the arch the soft palate widens a little toward the cheeks' walls.
    half = half + 0.5 * smoothstep((hard_end - z) / 1.0)
    soft = smoothstep((w - HARD_PALATE) / (1.0 - HARD_PALATE))
    vault = PALATE_SIDE + (PALATE_VAULT - PALATE_SIDE) * smoothstep(w / 0.3)
    vault = vault + soft * (PALATE_VELUM_END - vault)
    side = PALATE_SIDE + soft * (PALATE_VELUM_END - 0.9 - PALATE_SIDE)
    across = np.abs(u) ** 2.2
    height = side + (vault - side) * (1.0 - across)
    # The uvula: a lobe with a rounded tip (a half-ellipse across, 0.25 cm half-wide).
    lobe = np.sqrt(np.clip(1.0 - (u * half / UVULA_HALF_WIDTH) ** 2, 0.0, 1.0))
    uvula = UVULA_DROP * smoothstep((w - 0.8) / 0.2) * lobe
    y = top + height - uvula
    x = u * half
    vertices = np.stack(np.broadcast_arrays(x, y, z), axis=-1).reshape(-1, 3)
    # Rugae: three or four ridges across the front of the hard palate, fading outward and
    # back; the raphe along its middle.
    ridges = np.clip(np.sin(np.pi * w / 0.07), 0.0, 1.0) ** 2 * (1.0 - smoothstep(w / 0.3)) * (1.0 - np.abs(u))
    raphe = np.exp(-((u * half / 0.08) ** 2)) * (1.0 - soft) * 0.6
    mark = np.clip(ridges + raphe, 0.0, 1.0)[..., None]
    colours = PALATE_PINK + mark * (PALATE_RUGA - PALATE_PINK)
    colours = colours + soft[..., None] * (VELUM - colours)
    # Less of the light through the mouth reaches further back (the lining's depth shading).
    colours = colours * (1.0 - PALATE_SHADE * smoothstep(w))[..., None]
    return RenderPart(name="mouth.palate", vertices=vertices, triangles=_grid(rows, columns),
                      colors=colours.reshape(-1, 3), material="cavity")


def _grid(rows: int, columns: int) -> np.ndarray:
    """Triangles (t, 3) of a (rows+1) x (columns+1) vertex grid, row-major."""
    index = np.arange((rows + 1) * (columns + 1)).reshape(rows + 1, columns + 1)
    a, b = index[:-1, :-1].ravel(), index[:-1, 1:].ravel()
    c, d = index[1:, 1:].ravel(), index[1:, :-1].ravel()
    return np.vstack([np.column_stack([a, b, c]), np.column_stack([a, c, d])])
