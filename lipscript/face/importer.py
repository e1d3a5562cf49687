"""Bring your own face: a user mesh (OBJ, PLY, GLB) plus its YAML sidecar.

The mesh is read with trimesh with ``process=False`` so the node numbering the sidecar
refers to is kept exactly. The sidecar (:mod:`.sidecar`) names landmarks, chains, regions,
supports, the mirror map and optionally a tongue mesh. Everything is validated; problems
are :class:`~lipscript.errors.FaceError` messages naming the file and the key.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import FaceError
from . import sidecar as S
from .model import Body, Face
from .parts import standard_jaw, standard_parts
from .quality import edge_use
from .regions import POISSON, SKIN, THICKNESS

MESH_SUFFIXES = (".obj", ".ply", ".glb")


def load_mesh(path: Path) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """(vertices (n, 3), triangles (m, 3), colours (n, 3) or None) of a mesh file.

    Raises FaceError for a missing or unreadable file, an empty mesh, a non-manifold or
    inconsistently oriented mesh, or degenerate triangles.
    """
    path = Path(path)
    if path.suffix.lower() not in MESH_SUFFIXES:
        raise FaceError(f"{path}: unsupported mesh format '{path.suffix}' (use {', '.join(MESH_SUFFIXES)})")
    if not path.is_file():
        raise FaceError(f"{path}: no such mesh file")
    import trimesh  # imported on use: it costs half a second at start-up

    try:
        mesh = trimesh.load(str(path), process=False, force="mesh")
    except Exception as error:  # trimesh raises many kinds for malformed files
        raise FaceError(f"{path}: cannot read the mesh: {error}") from None
    vertices = np.asarray(mesh.vertices, dtype=float)
    triangles = np.asarray(mesh.faces, dtype=np.int64)
    if len(vertices) == 0 or len(triangles) == 0:
        raise FaceError(f"{path}: the mesh has no triangles")
    if not np.isfinite(vertices).all():
        raise FaceError(f"{path}: node {int(np.flatnonzero(~np.isfinite(vertices).all(axis=1))[0])} has a non-finite position")
    check_surface(path, vertices, triangles)
    colors = None
    visual = getattr(mesh, "visual", None)
    if visual is not None and getattr(visual, "kind", None) == "vertex":
        colors = np.asarray(visual.vertex_colors, dtype=float)[:, :3] / 255.0
    return vertices, triangles, colors


def check_surface(path: Path, vertices: np.ndarray, triangles: np.ndarray) -> None:
    """Raise FaceError unless the triangles form a consistently oriented manifold surface."""
    repeated = np.flatnonzero((triangles[:, 0] == triangles[:, 1]) | (triangles[:, 1] == triangles[:, 2])
                              | (triangles[:, 0] == triangles[:, 2]))
    if repeated.size:
        t = int(repeated[0])
        raise FaceError(f"{path}: triangle {t} repeats a node {triangles[t].tolist()}")
    p = vertices[triangles]
    area = 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)
    scale = float(np.ptp(vertices, axis=0).max()) or 1.0
    flat = np.flatnonzero(area <= 1e-12 * scale**2)
    if flat.size:
        t = int(flat[0])
        raise FaceError(f"{path}: triangle {t} (nodes {triangles[t].tolist()}) is degenerate (zero area)")
    edges, counts, orientation = edge_use(triangles)
    shared = np.flatnonzero(counts > 2)
    if shared.size:
        a, b = edges[shared[0]]
        raise FaceError(f"{path}: the mesh is not manifold: edge ({a}, {b}) is shared by {counts[shared[0]]} triangles")
    flipped = np.flatnonzero((counts == 2) & (orientation != 0))
    if flipped.size:
        a, b = edges[flipped[0]]
        raise FaceError(f"{path}: inconsistent triangle orientation across edge ({a}, {b}); "
                        "wind all triangles counter-clockwise seen from outside")


def _read_body(reader: S.SidecarReader, mesh_path: Path, landmark_sets, chain_names, midline) -> Body:
    vertices, triangles, colors = load_mesh(mesh_path)
    count = len(vertices)
    poisson = reader.number("poisson", POISSON)
    if not poisson < 0.5:
        raise reader.error("poisson", f"must be below 0.5, got {poisson}")
    thickness = reader.number("thickness", THICKNESS)
    default_young = reader.number("young", 100.0)
    regions, young = S.read_regions(reader, len(triangles), default_young)
    required, optional = landmark_sets
    landmarks = S.read_landmarks(reader, count, required, optional)
    chains = S.read_chains(reader, count, chain_names)
    fixed = S.read_supports(reader, count)
    mirror = S.read_mirror(reader, vertices, landmarks, midline)
    if colors is None:
        colors = np.tile(SKIN, (count, 1))
    return Body(
        vertices=vertices, triangles=triangles, young=young, poisson=poisson, thickness=thickness,
        fixed=fixed, landmarks=landmarks, chains=chains, regions=regions, colors=colors, mirror=mirror,
    )


def empty_body() -> Body:
    """A body with no nodes (a user face without a tongue)."""
    return Body(
        vertices=np.zeros((0, 3)), triangles=np.zeros((0, 3), dtype=np.int64), young=np.zeros(0),
        poisson=POISSON, thickness=THICKNESS, fixed=np.zeros((0, 6), dtype=bool), landmarks={}, chains={},
        regions={}, colors=np.zeros((0, 3)), mirror=np.zeros(0, dtype=np.int64),
    )


def load_face(path) -> Face:
    """A face from a mesh file and its sidecar ``path.with_suffix(".yaml")``.

    The sidecar names the skin's landmarks (the full contract set is required), chains,
    regions, supports, mirror map and optionally a tongue mesh (``tongue.mesh``, relative to
    the sidecar). The render-only parts (eyeballs where the eye rims are named, teeth, the
    mouth cavity) are placed from the landmarks as on the default face.
    """
    path = Path(path)
    if path.suffix.lower() in MESH_SUFFIXES and not path.is_file():
        raise FaceError(f"{path}: no such mesh file")  # the mesh, before its sidecar
    sidecar = S.sidecar_path(path)
    data = S.read_sidecar(sidecar)
    reader = S.SidecarReader(sidecar, data)
    reader.check_keys(S.SKIN_KEYS)
    if data.get("format", S.FORMAT) != S.FORMAT:
        raise reader.error("format", f"unsupported format {data.get('format')!r} (expected '{S.FORMAT}')")
    skin = _read_body(reader, path, (S.REQUIRED_LANDMARKS, S.OPTIONAL_LANDMARKS), S.KNOWN_CHAINS, S.MIDLINE_LANDMARKS)
    tongue = empty_body()
    inputs = [path.resolve(), sidecar.resolve()]
    if data.get("tongue") is not None:
        sub = S.SidecarReader(sidecar, data["tongue"], "tongue.")
        sub.check_keys(S.TONGUE_KEYS)
        mesh_name = data["tongue"].get("mesh")
        if not isinstance(mesh_name, str):
            raise sub.error("mesh", "must name the tongue's mesh file (relative to the sidecar)")
        tongue = _read_body(sub, sidecar.parent / mesh_name, (S.TONGUE_LANDMARKS, S.TONGUE_OPTIONAL_LANDMARKS), S.TONGUE_CHAINS, ())
        inputs.append((sidecar.parent / mesh_name).resolve())
    jaw = standard_jaw(skin, tongue=tongue)
    return Face(skin=skin, tongue=tongue, parts=standard_parts(skin, tongue, jaw=jaw),
                reference_node=skin.landmarks["nose.tip"], source=str(path), inputs=tuple(inputs), jaw=jaw)
