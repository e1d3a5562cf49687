"""glTF 2.0 binary (``.glb``) of a face, and of a motion as morph targets and their animation.

The file follows the glTF conventions: metres, +Y up, the face looking along +Z (lipscript's
frame is the same, in centimetres). Every mesh of the face is its own glTF mesh under one
root node — ``skin`` (two primitives sharing its vertices: the ``skin`` and ``lip``
materials), ``tongue``, and each render-only part (``eye.left``, ``teeth.lower``, ...) —
with smooth normals and its vertex colours (``COLOR_0``, linear, as glTF wants them).

With a motion, every mesh that moves gets one morph target per weight column of the
motion (``mesh.extras.targetNames`` names them, as Blender and three.js read them): the
column's displacement of its vertices (a part's is ``binding @ D_j``), and the change of
its normals at the column's largest weight in the motion (exact there). One animation,
``speech``, holds one weights sampler (LINEAR) keyed at every frame time, shared by the
channels of every moving node: at frame k the file's weights are the motion's
``weights[k]`` (as float32), so ``rest + Σ w_j D_j`` reproduces each frame's positions.
A column that does not move a mesh is an accessor with no data (zeros, as the spec
allows). Fixed parts (the eyes, the upper teeth) have no targets.

Materials are the renderer's (``lipscript.render.materials``) in PBR terms: no metal;
roughness from the Blinn-Phong shininess n (Beckmann α = √(2/(n+2)), glTF roughness = √α;
a material without a highlight fully rough); the exposure that darkens the mouth's inside
as the base colour factor. The table is copied here (this package sits below the
renderer); a test keeps it equal to what the renderer's numbers give.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

#: Metres per centimetre: lipscript's unit to glTF's.
METRES = 0.01
#: PBR (roughness, base colour factor) per renderer material (see the module docstring).
PBR = {
    "skin": (0.595, 1.0),
    "lip": (0.492, 1.0),
    "eye": (0.333, 1.0),
    "iris": (0.333, 1.0),
    "teeth": (0.467, 0.85),
    "tongue": (0.479, 0.35),
    "cavity": (0.527, 1.0),
    "lash": (0.595, 1.0),
    "hair": (0.639, 1.0),
}
#: Regions of the skin drawn with the ``lip`` material (as the renderer does).
LIP_REGION_PREFIX = "lip"
#: The animation's name.
ANIMATION_NAME = "speech"

_FLOAT, _UINT16, _UINT32 = 5126, 5123, 5125
_ARRAY_BUFFER, _ELEMENT_ARRAY_BUFFER = 34962, 34963


@dataclass(frozen=True)
class MeshPart:
    """One glTF mesh to write.

    name : the mesh's (and node's) name.
    positions : (V, 3) rest positions, cm.
    primitives : [(material name, (T, 3) triangles into the V vertices)].
    colors : (V, 3) sRGB in [0, 1].
    displacement : (V, N) sparse matrix taking (N, 3) node displacements to the mesh's
        vertices' (identity rows for the skin and tongue, the binding for a part), or None
        for a mesh fixed to the skull.
    """

    name: str
    positions: np.ndarray
    primitives: list
    colors: np.ndarray
    displacement: object


def face_parts(face) -> list:
    """The meshes of ``face`` (a :class:`lipscript.face.model.Face`): skin, tongue, parts."""
    skin_count, node_count = face.skin.node_count, face.node_count
    skin_triangles = np.asarray(face.skin.triangles, dtype=np.int64)
    lip = np.zeros(len(skin_triangles), dtype=bool)
    for name, triangles in face.skin.regions.items():
        if name.startswith(LIP_REGION_PREFIX):
            lip[np.asarray(triangles, dtype=np.int64)] = True
    skin_primitives = [(m, skin_triangles[mask]) for m, mask in (("skin", ~lip), ("lip", lip))
                       if mask.any()]
    identity = sp.identity(node_count, format="csr")
    parts = [MeshPart("skin", np.asarray(face.skin.vertices, float), skin_primitives,
                      np.asarray(face.skin.colors, float), identity[:skin_count])]
    if face.tongue.node_count:
        parts.append(MeshPart("tongue", np.asarray(face.tongue.vertices, float),
                              [("tongue", np.asarray(face.tongue.triangles, dtype=np.int64))],
                              np.asarray(face.tongue.colors, float), identity[skin_count:]))
    for part in face.parts:
        binding = None if part.binding is None else sp.csr_matrix(part.binding)
        if binding is not None and binding.nnz == 0:
            binding = None
        parts.append(MeshPart(part.name, np.asarray(part.vertices, float),
                              [(part.material, np.asarray(part.triangles, dtype=np.int64))],
                              np.asarray(part.colors, float), binding))
    return parts


def vertex_normals(positions: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """(V, 3) unit area-weighted smooth normals of ``positions`` (V, 3) over ``triangles``
    (T, 3), counter-clockwise outside; an unused vertex gets +Z."""
    corners = positions[triangles]
    face_normals = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    normals = np.zeros_like(positions)
    for k in range(3):
        np.add.at(normals, triangles[:, k], face_normals)
    length = np.linalg.norm(normals, axis=1, keepdims=True)
    return np.where(length > 0, normals / np.where(length > 0, length, 1.0), [0.0, 0.0, 1.0])


def srgb_to_linear(colors: np.ndarray) -> np.ndarray:
    """sRGB components in [0, 1] to linear light (IEC 61966-2-1)."""
    c = np.clip(np.asarray(colors, float), 0.0, 1.0)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


class _Buffer:
    """The binary chunk and the accessors and buffer views pointing into it."""

    def __init__(self):
        self.data = bytearray()
        self.views, self.accessors = [], []

    def _view(self, raw: bytes, target=None) -> int:
        while len(self.data) % 4:
            self.data.append(0)
        view = {"buffer": 0, "byteOffset": len(self.data), "byteLength": len(raw)}
        if target is not None:
            view["target"] = target
        self.data.extend(raw)
        self.views.append(view)
        return len(self.views) - 1

    def floats(self, array: np.ndarray, kind: str, target=_ARRAY_BUFFER, bounds=False) -> int:
        """An accessor of float32 ``array`` ((count, n) or (count,)); ``bounds`` writes
        min and max (required for positions and animation inputs)."""
        values = np.ascontiguousarray(array, dtype=np.float32)
        accessor = {"componentType": _FLOAT, "count": int(values.shape[0]), "type": kind}
        if not values.any():
            # All zeros: no data at all (glTF 2.0 §3.6.2.1: an accessor without a buffer
            # view is zeros).
            if bounds:
                width = 1 if values.ndim == 1 else values.shape[1]
                accessor["min"] = accessor["max"] = [0.0] * width
        else:
            accessor["bufferView"] = self._view(values.tobytes(), target)
            if bounds:
                flat = values.reshape(values.shape[0], -1)
                accessor["min"] = [float(v) for v in flat.min(axis=0)]
                accessor["max"] = [float(v) for v in flat.max(axis=0)]
        self.accessors.append(accessor)
        return len(self.accessors) - 1

    def indices(self, triangles: np.ndarray, vertex_count: int) -> int:
        small = vertex_count <= 65535
        values = np.ascontiguousarray(triangles.ravel(), dtype=np.uint16 if small else np.uint32)
        self.accessors.append({"bufferView": self._view(values.tobytes(), _ELEMENT_ARRAY_BUFFER),
                               "componentType": _UINT16 if small else _UINT32,
                               "count": int(values.size), "type": "SCALAR"})
        return len(self.accessors) - 1


def glb_bytes(face, motion=None, extras: dict | None = None) -> bytes:
    """The ``.glb`` of ``face`` at rest, or of ``motion`` (a :class:`lipscript.motion.Motion`
    on that face: morph targets and the ``speech`` animation). ``extras`` go into
    ``asset.extras`` (the audio file beside it, the frame rate ...)."""
    import pygltflib  # imported on use: only exports need it

    from .. import __version__

    buffer = _Buffer()
    parts = face_parts(face)
    order = list(PBR)
    materials = sorted({m for part in parts for m, _ in part.primitives},
                       key=lambda m: (order.index(m) if m in order else len(order), m))
    material_index = {name: k for k, name in enumerate(materials)}
    columns = None
    if motion is not None:
        columns = np.asarray(motion.basis.columns, float)  # (J, N, 3) cm
        peak = np.zeros(len(columns))
        for _, block in _weight_chunks(motion):  # a chunk at a time: no F x J table
            peak = np.maximum(peak, np.abs(np.asarray(block, float)).max(axis=0, initial=0.0))
        peak = np.where(peak > 0, peak, 1.0)
    meshes, nodes, moving = [], [], []
    for part in parts:
        positions = part.positions * METRES
        all_triangles = np.concatenate([t for _, t in part.primitives])
        normals = vertex_normals(positions, all_triangles)
        attributes = {
            "POSITION": buffer.floats(positions, "VEC3", bounds=True),
            "NORMAL": buffer.floats(normals, "VEC3"),
            "COLOR_0": buffer.floats(srgb_to_linear(part.colors), "VEC3"),
        }
        targets = []
        if columns is not None and part.displacement is not None:
            for j in range(len(columns)):
                offset = np.asarray(part.displacement @ columns[j]) * METRES
                moved = vertex_normals(positions + peak[j] * offset, all_triangles)
                targets.append({"POSITION": buffer.floats(offset, "VEC3", bounds=True),
                                "NORMAL": buffer.floats((moved - normals) / peak[j], "VEC3")})
        primitives = []
        for material, triangles in part.primitives:
            primitive = {"attributes": attributes,
                         "indices": buffer.indices(triangles, len(positions)),
                         "material": material_index[material], "mode": 4}
            if targets:
                primitive["targets"] = targets
            primitives.append(primitive)
        mesh = {"name": part.name, "primitives": primitives}
        if targets:
            mesh["weights"] = [0.0] * len(targets)
            mesh["extras"] = {"targetNames": list(motion.names)}
            moving.append(len(nodes) + 1)
        meshes.append(mesh)
        nodes.append({"name": part.name, "mesh": len(meshes) - 1})
    root = {"name": "lipscript face", "children": list(range(1, len(nodes) + 1))}
    document = {
        "asset": {"version": "2.0", "generator": f"lipscript {__version__}", "extras": dict(extras or {})},
        "scene": 0,
        "scenes": [{"name": "lipscript", "nodes": [0]}],
        "nodes": [root, *nodes],
        "meshes": meshes,
        "materials": [_material(name) for name in materials],
    }
    if motion is not None and moving and motion.frame_count:
        times = np.array([float(t) for t in motion.times])
        sampler = {"input": buffer.floats(times, "SCALAR", target=None, bounds=True),
                   "output": buffer.floats(_float32_weights(motion).ravel(), "SCALAR",
                                           target=None),
                   "interpolation": "LINEAR"}
        document["animations"] = [{
            "name": ANIMATION_NAME,
            "samplers": [sampler],
            "channels": [{"sampler": 0, "target": {"node": node, "path": "weights"}}
                         for node in moving],
        }]
    while len(buffer.data) % 4:
        buffer.data.append(0)
    document["buffers"] = [{"byteLength": len(buffer.data)}]
    document["bufferViews"] = buffer.views
    document["accessors"] = buffer.accessors
    gltf = pygltflib.GLTF2().from_dict(document)
    for accessor in gltf.accessors:
        if accessor.bufferView is None:
            accessor.byteOffset = None  # pygltflib defaults it to 0, which needs a view
    gltf.set_binary_blob(bytes(buffer.data))
    return b"".join(gltf.save_to_bytes())


def _material(name: str) -> dict:
    # A material newer than this table is drawn as skin (the test of PBR names it).
    roughness, exposure = PBR.get(name, PBR["skin"])
    return {"name": name, "doubleSided": True,
            "pbrMetallicRoughness": {"baseColorFactor": [exposure, exposure, exposure, 1.0],
                                     "metallicFactor": 0.0, "roughnessFactor": roughness}}


def _weight_chunks(motion):
    """The motion's frames' weights a chunk at a time (a motion without chunks: at once)."""
    if hasattr(motion, "weight_chunks"):
        return motion.weight_chunks()
    return [(0, np.asarray(motion.weights, float))]


def _float32_weights(motion) -> np.ndarray:
    """(F, J) float32: the animation's output, assembled chunk by chunk (the file holds it
    as float32; a float64 table of every frame is never made)."""
    blocks = [np.asarray(block, dtype=np.float32) for _, block in _weight_chunks(motion)]
    return np.concatenate(blocks) if blocks else np.zeros((0, len(motion.names)), np.float32)
