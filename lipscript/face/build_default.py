"""The default face: a parametric thin-shell FE face (Parke 1982's idea on the thesis's model).

``default_face(resolution, **conformation)`` builds the skin shell from the canonical plane
mesh (:mod:`.plane_mesh`), warps and lifts it into 3D (:mod:`.plane_to_3d`), attaches
regions, supports, landmarks and colours, adds the tongue and the render-only parts, and
caches the result.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from . import parts, plane_to_3d, regions
from .conformation import Conformation, resolve_conformation
from .plane_mesh import CanonicalMesh, canonical_mesh
from .landmarks import skin_landmarks
from .model import Body, Face
from .supports import skin_supports
from .tongue import build_tongue

#: Relaxation sweeps that even out the 3D edge lengths (see :func:`plane_to_3d.relax_plane`).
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
        return plane_to_3d.to_space(plane_to_3d.warp_plane(points, mesh.lower_side, conf),
                                    plane_to_3d.relief(points, mesh.lower_side, conf))

    return plane_to_3d.relax_plane(mesh.points, mesh.triangles, ~pinned, sliding, mesh.mirror,
                                   surface, RELAX_SWEEPS)


def _readonly(array: np.ndarray) -> np.ndarray:
    array = np.ascontiguousarray(array)
    array.flags.writeable = False
    return array


def build_skin(mesh: CanonicalMesh, conf: Conformation, advance=None) -> Body:
    """The skin body of one conformation; ``advance()`` is called once its shape is made,
    before its colour map is baked (progress)."""
    plane = _relaxed_plane(mesh, conf)
    vertices = plane_to_3d.to_space(plane_to_3d.warp_plane(plane, mesh.lower_side, conf),
                                    plane_to_3d.relief(plane, mesh.lower_side, conf))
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
    if advance is not None:
        advance()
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
        # The colour map lives in the canonical plane, so it moves with the skin.
        texture=regions.skin_texture(),
        texture_uv=_readonly(regions.texture_coordinates(mesh.points)),
    )


@lru_cache(maxsize=16)
def _build(resolution: str, conformation: tuple, tongue_support: str) -> Face:
    from ..progress import stage

    # Seconds on a first run (the built face is kept in the cache folder after it): a step
    # for the skin, its colour map, the tongue and jaw, and the render-only parts.
    with stage("building the default face (first run only)", 4) as running:
        return _assemble(resolution, conformation, tongue_support, running.advance)


def _assemble(resolution: str, conformation: tuple, tongue_support: str, advance) -> Face:
    conf = resolve_conformation(dict(conformation))
    mesh = canonical_mesh(resolution)
    skin = build_skin(mesh, conf, advance)
    advance()
    lm = skin.landmarks
    dent = parts.mouth_dentition(skin)
    tongue = build_tongue(dent.tongue_tip(), resolution, tongue_support, room=dent.lingual_room)
    jaw = parts.standard_jaw(skin, dent, tongue)
    advance()
    drawn = parts.standard_parts(skin, tongue, dent, jaw, head=conf.head())
    advance()
    return Face(
        skin=skin,
        tongue=tongue,
        parts=drawn,
        reference_node=lm["nose.tip"],
        conformation=conf.as_dict(),
        source=f"default:{resolution}",
        jaw=jaw,
    )


def default_face(resolution: str = "default", tongue_support: str = "root", **conformation) -> Face:
    """The parametric default face.

    Parameters
    ----------
    resolution : ``"coarse"`` (fast tests, ~1,400 skin nodes), ``"default"`` (rendering,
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
