"""Export a face's rest pose as OBJ, PLY or GLB (region colours), optionally with a sidecar.

``export_face(face, path)`` writes the skin and tongue in region colours plus the render
parts in their own colours as one mesh for OBJ/PLY; a GLB is glTF as other tools expect it
(metres, one named mesh per part with the renderer's materials and normals,
:mod:`lipscript.interchange.gltf`).
``export_face(face, path, sidecar=True)`` instead writes exactly what :func:`load_face`
reads back: the skin mesh, the tongue as ``<stem>.tongue<suffix>`` and the YAML sidecar.
Every file is written to a temporary name and renamed.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..atomic import refuse_input
from ..errors import FaceError
from ..options import DOF_NAMES
from . import sidecar as S
from .files import write_atomically
from .model import Body, Face
from .regions import REGION_TINTS
from .tongue import TONGUE_COLOR

FORMATS = {".obj": "obj", ".ply": "ply", ".glb": "glb"}


def region_colors(body: Body) -> np.ndarray:
    """(n, 3) per-node colours that tell the regions apart: each node gets the mean tint of
    the regions of its triangles (known regions have fixed tints, others a hashed one)."""
    n = body.node_count
    total = np.zeros((n, 3))
    weight = np.zeros(n)
    for name, tris in body.regions.items():
        if name in REGION_TINTS:
            tint = np.array(REGION_TINTS[name])
        elif name.startswith("tongue."):
            tint = TONGUE_COLOR * (1.0 if name == "tongue.front" else 0.75)
        else:
            seed = sum(ord(c) * (k + 1) for k, c in enumerate(name))
            tint = 0.35 + 0.6 * np.array([(seed * 37) % 101, (seed * 59) % 103, (seed * 83) % 107]) / 107.0
        nodes = body.triangles[np.asarray(tris)].ravel()
        np.add.at(total, nodes, tint)
        np.add.at(weight, nodes, 1.0)
    colors = total / np.maximum(weight, 1.0)[:, None]
    colors[weight == 0] = body.colors[weight == 0]
    return colors


def _trimesh(vertices, triangles, colors):
    """A trimesh.Trimesh with per-vertex colours, node order kept (``process=False``)."""
    import trimesh  # imported on use: it costs half a second at start-up

    rgba = np.column_stack([np.clip(np.round(np.asarray(colors) * 255), 0, 255), np.full(len(vertices), 255)])
    return trimesh.Trimesh(vertices=vertices, faces=triangles, vertex_colors=rgba.astype(np.uint8), process=False)


def _encode(geometry, file_type: str) -> bytes:
    data = geometry.export(file_type=file_type)
    return data.encode("utf-8") if isinstance(data, str) else bytes(data)


def _tongue_path(path: Path) -> Path:
    """The tongue's mesh beside a skin mesh exported with a sidecar: ``<stem>.tongue<suffix>``."""
    return path.with_name(f"{path.stem}.tongue{path.suffix}")


def _format_of(path: Path) -> str:
    file_type = FORMATS.get(path.suffix.lower())
    if file_type is None:
        raise FaceError(f"{path}: unsupported export format '{path.suffix}' (use {', '.join(FORMATS)})")
    return file_type


def export_face(face: Face, path, *, sidecar: bool = False) -> list[Path]:
    """Write the face's rest pose to ``path`` (.obj, .ply or .glb); returns the files written."""
    path = Path(path)
    file_type = _format_of(path)
    targets = [path, _tongue_path(path), S.sidecar_path(path)] if sidecar else [path]
    for target in targets:
        refuse_input(target, face.inputs, FaceError)
    if sidecar:
        return _export_with_sidecar(face, path, file_type)
    if file_type == "glb":
        # glTF's conventions (metres, the renderer's materials, normals): see
        # lipscript.interchange.gltf, which also writes the animated export.
        from ..interchange.gltf import glb_bytes

        write_atomically(path, glb_bytes(face))
        return [path]
    meshes = [("skin", _trimesh(face.skin.vertices, face.skin.triangles, region_colors(face.skin)))]
    if face.tongue.node_count:
        meshes.append(("tongue", _trimesh(face.tongue.vertices, face.tongue.triangles, region_colors(face.tongue))))
    for part in face.parts:
        meshes.append((part.name, _trimesh(part.vertices, part.triangles, part.colors)))
    import trimesh

    data = _encode(trimesh.util.concatenate([mesh for _, mesh in meshes]), file_type)
    write_atomically(path, data)
    return [path]


def _body_sidecar(body: Body) -> dict:
    fixed = np.asarray(body.fixed)
    supports = {}
    for mask in np.unique(fixed[fixed.any(axis=1)], axis=0):
        nodes = np.flatnonzero((fixed == mask).all(axis=1))
        key = "all" if mask.all() else " ".join(name for name, on in zip(DOF_NAMES, mask) if on)
        supports[key] = nodes.tolist()
    young = np.asarray(body.young)
    return {
        "poisson": float(body.poisson),
        "thickness": float(body.thickness),
        "regions": {name: {"young": float(young[np.asarray(tris)][0]), "triangles": np.asarray(tris).tolist()}
                    for name, tris in body.regions.items() if len(tris)},
        "landmarks": {name: int(node) for name, node in body.landmarks.items()},
        "chains": {name: [int(i) for i in nodes] for name, nodes in body.chains.items()},
        "supports": supports,
        "mirror": np.asarray(body.mirror).tolist(),
    }


def _export_with_sidecar(face: Face, path: Path, file_type: str) -> list[Path]:
    data = {"format": S.FORMAT}
    skin = _body_sidecar(face.skin)
    skin["landmarks"] = {k: v for k, v in skin["landmarks"].items()
                         if k in S.REQUIRED_LANDMARKS or k in S.OPTIONAL_LANDMARKS}
    skin["chains"] = {k: v for k, v in skin["chains"].items() if k in S.KNOWN_CHAINS}
    data.update(skin)
    written = [path]
    write_atomically(path, _encode(_trimesh(face.skin.vertices, face.skin.triangles, face.skin.colors), file_type))
    if face.tongue.node_count:
        tongue_path = _tongue_path(path)
        write_atomically(tongue_path, _encode(_trimesh(face.tongue.vertices, face.tongue.triangles,
                                                       face.tongue.colors), file_type))
        data["tongue"] = {"mesh": tongue_path.name, **_body_sidecar(face.tongue)}
        written.append(tongue_path)
    side = S.sidecar_path(path)
    S.write_sidecar(side, data)
    written.append(side)
    return written
