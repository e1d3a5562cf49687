"""The default face: a parametric thin-shell FE face (Parke 1982's idea on the thesis's model).

``default_face(resolution, **conformation)`` builds the skin shell from the canonical mesh
(:mod:`.domain`), warps and lifts it into 3D (:mod:`.shape`), attaches regions, supports,
landmarks and colours, adds the tongue and the render-only parts, and caches the result.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from . import parts, regions, shape
from .conformation import Conformation, resolve_conformation
from .domain import CanonicalMesh, canonical_mesh
from .landmarks import skin_landmarks
from .model import Body, Face
from .supports import skin_supports
from .tongue import build_tongue

#: Relaxation sweeps that even out the 3D edge lengths (see :func:`shape.relax_plane`).
RELAX_SWEEPS = 16


def _relaxed_plane(mesh: CanonicalMesh, conf: Conformation) -> np.ndarray:
    """Canonical points moved so the 3D triangles are shapely, (n, 2) cm."""
    n = len(mesh.points)
    pinned = np.zeros(n, dtype=bool)
    for chain in (mesh.upper_inner, mesh.lower_inner, mesh.outer_border, mesh.midline, mesh.outline_half,
                  mesh.eye_rim_half):
        pinned[list(chain)] = True
    pinned[mesh.mirror[pinned]] = True
    sliding = np.zeros(n, dtype=bool)
    sliding[list(mesh.midline)] = True
    sliding[list(mesh.midline_pinned)] = False

    def surface(points):
        return shape.to_space(shape.warp_plane(points, mesh.lower_side, conf),
                              shape.relief(points, mesh.lower_side, conf))

    return shape.relax_plane(mesh.points, mesh.triangles, ~pinned, sliding, mesh.mirror, surface, RELAX_SWEEPS)


def _readonly(array: np.ndarray) -> np.ndarray:
    array = np.ascontiguousarray(array)
    array.flags.writeable = False
    return array


def build_skin(mesh: CanonicalMesh, conf: Conformation) -> Body:
    """The skin body of one conformation."""
    plane = _relaxed_plane(mesh, conf)
    vertices = shape.to_space(shape.warp_plane(plane, mesh.lower_side, conf), shape.relief(plane, mesh.lower_side, conf))
    # Exact symmetry: the -X half is the bitwise mirror of the +X half.
    right = np.flatnonzero(mesh.points[:, 0] > 0.0)
    vertices[mesh.mirror[right]] = vertices[right] * (-1.0, 1.0, 1.0)
    vertices[mesh.points[:, 0] == 0.0, 0] = 0.0

    centroids = mesh.points[mesh.triangles].mean(axis=1)
    region_sets = regions.assign_regions(centroids)
    young = regions.young_per_triangle(region_sets, len(mesh.triangles))
    landmarks, chains = skin_landmarks(mesh)
    rims = np.concatenate([chains["eye.left.rim"], chains["eye.right.rim"]])
    fixed = skin_supports(mesh.points, np.asarray(chains["face.boundary"]), rims)
    colors = regions.render_colors(mesh.points, mesh.lower_side)
    return Body(
        vertices=_readonly(vertices),
        triangles=_readonly(mesh.triangles),
        young=_readonly(young),
        poisson=regions.POISSON,
        thickness=regions.THICKNESS,
        fixed=_readonly(fixed),
        landmarks=landmarks,
        chains=chains,
        regions={name: _readonly(tris) for name, tris in region_sets.items()},
        colors=_readonly(colors),
        mirror=_readonly(mesh.mirror),
    )


def _render_parts(skin: Body, tongue: Body) -> tuple:
    """Eyeballs, teeth and the mouth cavity placed from the built skin."""
    v = skin.vertices
    lm = skin.landmarks
    node_count = skin.node_count + tongue.node_count
    result = []
    for side in ("left", "right"):
        rim = v[list(skin.chains[f"eye.{side}.rim"])]
        centre = parts.eyeball_centre(rim)
        result.append(parts.eyeball(f"eye.{side}", centre))
        result.append(parts.eye_socket(f"eye.{side}.socket", rim, centre))
    lip_front = 0.5 * (v[lm["inner.0"]] + v[lm["inner.11"]])
    upper = parts.teeth_row("teeth.upper", lip_front - (0.0, 0.0, 0.55), top=0.95, bottom=-0.05, edge_is_bottom=True)
    lower = parts.teeth_row("teeth.lower", lip_front - (0.0, 0.0, 0.68), top=0.12, bottom=-1.05, edge_is_bottom=False)
    # The lower teeth follow the jaw: the mean displacement of the top chin nodes.
    chin = [lm["chin.0"], lm["chin.1"], lm["chin.2"]]
    lower = parts.RenderPart(
        name=lower.name, vertices=lower.vertices, triangles=lower.triangles, colors=lower.colors,
        material=lower.material, binding=parts.nodes_binding(len(lower.vertices), chin, node_count),
    )
    cavity = parts.mouth_cavity(v, np.array([0.0, -0.25, 0.0]), 2.95, 1.95, node_count)
    return tuple(result) + (upper, lower, cavity)


@lru_cache(maxsize=16)
def _build(resolution: str, conformation: tuple, tongue_support: str) -> Face:
    conf = resolve_conformation(dict(conformation))
    mesh = canonical_mesh(resolution)
    skin = build_skin(mesh, conf)
    lm = skin.landmarks
    lip_front = 0.5 * (skin.vertices[lm["inner.0"]] + skin.vertices[lm["inner.11"]])
    tongue = build_tongue(np.array([0.0, lip_front[1] - 0.55, lip_front[2] - 1.45]), resolution, tongue_support)
    return Face(
        skin=skin,
        tongue=tongue,
        parts=_render_parts(skin, tongue),
        reference_node=lm["nose.tip"],
        conformation=conf.as_dict(),
        source=f"default:{resolution}",
    )


def default_face(resolution: str = "default", tongue_support: str = "root", **conformation) -> Face:
    """The parametric default face.

    Parameters
    ----------
    resolution : ``"coarse"`` (fast tests, ~1,300 skin nodes), ``"default"`` (rendering,
        ~3,900) or ``"fine"``.
    tongue_support : ``"root"`` (default: tongue clamped at its root, tip free) or
        ``"thesis"`` (the thesis's literal rule, see :mod:`.tongue`).
    **conformation
        Conformation parameters (:data:`lipscript.face.conformation.PARAMETERS`), cm.

    The result is cached per arguments; its arrays are read-only.
    """
    conf = resolve_conformation(conformation)
    canonical_mesh(resolution)  # validates the resolution name before caching
    return _build(resolution, tuple(sorted(conf.as_dict().items())), tongue_support)
