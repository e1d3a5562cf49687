"""The face as data: the deformable FE bodies (skin, tongue) and the render-only parts.

This module is the contract between the face builders (parametric default face, mesh import),
the viseme solver, the animator and the renderer. It holds arrays only; no geometry is built
here.

Node numbering. A face's *deformable nodes* are the skin's nodes followed by the tongue's:
skin node ``i`` is deformable node ``i``, tongue node ``j`` is deformable node
``face.skin.node_count + j``. A pose of the face is one (N, 3) array of positions (or
displacements) of all N deformable nodes, in centimetres; an animation is (frames, N, 3).
Render-only parts move by a fixed linear binding to the deformable nodes, so the renderer
can pose every mesh from that one array without knowing what a chin or a tooth is.

Conventions: centimetres; +X viewer's right, +Y up, +Z toward the viewer; triangles wind
counter-clockwise seen from outside (outward normals).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp


@dataclass(frozen=True, eq=False)
class Body:
    """One finite-element thin-shell body (the skin, or the tongue).

    Attributes
    ----------
    vertices : (n, 3) float
        Rest positions, cm.
    triangles : (m, 3) int
        Node indices, counter-clockwise seen from outside.
    young : (m,) float
        Young's modulus per triangle (the thesis's units; only ratios matter for
        displacement-controlled solves).
    poisson : float
        Poisson's ratio.
    thickness : float
        Shell thickness, cm.
    fixed : (n, 6) bool
        True where a DOF (u, v, w, θx, θy, θz) is held at zero.
    landmarks : dict[str, int]
        Named nodes (``outer.0`` ... , ``tongue.tip``), indices into this body's nodes.
    chains : dict[str, tuple[int, ...]]
        Named ordered node sets (``lip.upper_inner``, ``chin.midline``, ...).
    regions : dict[str, (k,) int]
        Named triangle sets (``chin``, ``gill``, ...); every triangle is in exactly one.
    colors : (n, 3) float
        Per-node RGB in [0, 1] (skin, lip, region tint).
    mirror : (n,) int
        ``mirror[i]`` is node i's mirror image about x = 0; midline nodes map to themselves.
    texture : (H, W, 3) uint8 or None
        An optional colour map of the body (sRGB; row 0 is the texture's t = 0), which the
        renderer samples per pixel in place of ``colors`` (exports keep ``colors``).
    texture_uv : (n, 2) float or None
        Each node's (s, t) in ``texture``, in [0, 1]; given with ``texture``.
    """

    vertices: np.ndarray
    triangles: np.ndarray
    young: np.ndarray
    poisson: float
    thickness: float
    fixed: np.ndarray
    landmarks: dict
    chains: dict
    regions: dict
    colors: np.ndarray
    mirror: np.ndarray
    texture: np.ndarray | None = None
    texture_uv: np.ndarray | None = None

    @property
    def node_count(self) -> int:
        return int(self.vertices.shape[0])


@dataclass(frozen=True, eq=False)
class RenderPart:
    """A mesh that is drawn but not solved: eyeballs, irises, teeth, the mouth cavity.

    Attributes
    ----------
    name : str
        ``eye.left``, ``teeth.upper``, ``teeth.lower``, ``mouth.cavity``, ...
    vertices : (k, 3) float
        Rest positions, cm.
    triangles : (t, 3) int
    colors : (k, 3) float
        Per-vertex RGB in [0, 1].
    material : str
        A shading hint for the renderer: ``"skin"``, ``"eye"``, ``"teeth"``, ``"cavity"``.
    binding : scipy.sparse (k, N) matrix or None
        Displacement of each part vertex as a linear combination of the N deformable nodes'
        displacements (rows usually sum to 1, e.g. lower teeth follow the chin nodes).
        ``None`` means the part is fixed to the skull.
    partner : (k,) int or None
        For a part made of thin ribbons (hair strands, thinner than a pixel): each vertex's
        partner, the vertex across its ribbon at the same point along the strand (itself
        at a tip); partners come in pairs. The renderer then draws the part with its true
        coverage of each pixel. ``None`` for a solid part.
    welded : (k, 2) int or None
        For a part that continues the skin across its boundary (the head behind the mask's
        rim): per vertex the skin boundary edge (a, b) it lies on, moving as that point of
        the edge does (rest position and binding row (1 - t) a + t b), with a == b for a
        vertex on node a itself; -1, -1 for the others. The renderer draws the part's
        triangles on those nodes themselves and splits the skin's triangle at a vertex on
        an edge, so the shading normal there is one, summed over the triangles of both
        sides: no crease along the join. ``None``: none.
    """

    name: str
    vertices: np.ndarray
    triangles: np.ndarray
    colors: np.ndarray
    material: str
    binding: sp.csr_matrix | None = None
    partner: np.ndarray | None = None
    welded: np.ndarray | None = None


@dataclass(frozen=True, eq=False)
class Face:
    """A complete face: the skin shell, the tongue body, and render-only parts.

    The skin's arrays are also exposed directly (``face.vertices`` is
    ``face.skin.vertices``, and so on), as the public API promises.
    """

    skin: Body
    tongue: Body
    parts: tuple = ()
    reference_node: int = 0
    conformation: dict = field(default_factory=dict)
    source: str = "default"
    #: The files a loaded face was read from (mesh, sidecar, tongue mesh); exports refuse
    #: to overwrite them.
    inputs: tuple = ()
    #: The mandible (:class:`lipscript.face.jaw.Jaw`): which skin nodes a viseme's jaw
    #: angle turns, and about which axis. ``None``: the face has no jaw (its visemes'
    #: jaw angles are ignored).
    jaw: object = None

    # -- the skin's arrays, as the public API names them ------------------------------
    @property
    def vertices(self) -> np.ndarray:
        return self.skin.vertices

    @property
    def triangles(self) -> np.ndarray:
        return self.skin.triangles

    @property
    def landmarks(self) -> dict:
        return self.skin.landmarks

    @property
    def mirror(self) -> np.ndarray:
        return self.skin.mirror

    @property
    def young(self) -> np.ndarray:
        return self.skin.young

    @property
    def poisson(self) -> float:
        return self.skin.poisson

    @property
    def thickness(self) -> float:
        return self.skin.thickness

    @property
    def fixed(self) -> np.ndarray:
        return self.skin.fixed

    # -- all deformable nodes ---------------------------------------------------------
    @property
    def node_count(self) -> int:
        """N, the number of deformable nodes (skin then tongue)."""
        return self.skin.node_count + self.tongue.node_count

    def rest_positions(self) -> np.ndarray:
        """(N, 3) rest positions of all deformable nodes, cm."""
        return np.vstack([self.skin.vertices, self.tongue.vertices])
