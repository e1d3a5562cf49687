"""glTF 2.0 binary (``.glb``) of a face, and of a motion as morph targets and their animation.

The file follows the glTF conventions: metres, +Y up, the face looking along +Z (lipscript's
frame is the same, in centimetres). Every mesh of the face is its own glTF mesh under one
root node — ``skin`` (two primitives sharing its vertices: the ``skin`` and ``lip``
materials), ``tongue``, and each render-only part (``eye.left``, ``teeth.lower``, ...) —
with smooth normals and its vertex colours (``COLOR_0``, linear, as glTF wants them).

With a motion, every mesh that moves gets one morph target per weight column of the
motion (``mesh.extras.targetNames`` names them, as Blender and three.js read them): the
column's displacement of its vertices (a part's is ``binding @ D_j``), and the change of
its normals at the column's largest weight in the motion (exact there). The named shapes
come first, in the motion's order (the visemes and plosive states, the jaw, the blinks and
brows, ...), then the speech model's correction columns (``lip.*``, ``tongue.*``: FE
corrections of this face's own lips and tongue, no shape an animator keys), renamed under
:data:`CORRECTION_PREFIX` (``fix.lip.y.upper.3``) so that a shape-key list reads as
shapes first (:func:`target_order`); a correction no frame uses is left out
(:func:`motion_targets`). One animation,
``speech``, holds one weights sampler (LINEAR) keyed at every frame time, shared by the
channels of every moving node: at frame k the file's weights are the motion's
``weights[k]`` (as float32), so ``rest + Σ w_j D_j`` reproduces each frame's positions.
A column that does not move a mesh is an accessor with no data (zeros, as the spec
allows). Fixed parts (the eyes, the upper teeth) have no targets.

The meshes hang under two nodes that carry the head's turn (the motion's rigid rows,
``lipscript.motion.rigid``): ``head`` at the head's pivot, whose rotation the animation's
``rotation`` channel drives (one unit quaternion per frame, LINEAR: slerp between frames),
and under it ``head.frame``, which puts the face back in place (translated by minus the
pivot), so the head turns about its pivot as the renderer turns it. Each eyeball's mesh hangs
under its own ``gaze.left`` / ``gaze.right`` node at the ball's centre, whose ``rotation``
channel turns it by the rows' gaze (:func:`gaze_quaternions`, one sampler shared by both
eyes). A still head, or still eyes, get no rotation channel.

Materials are the renderer's (``lipscript.render.materials``) in PBR terms: no metal;
roughness from the Blinn-Phong shininess n (Beckmann α = √(2/(n+2)), glTF roughness = √α;
a material without a highlight fully rough); the exposure that darkens the mouth's inside
as the base colour factor. The table is copied here (this package sits below the
renderer); a test keeps it equal to what the renderer's numbers give.
"""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

#: Metres per centimetre: lipscript's unit to glTF's.
METRES = 0.01
#: PBR (roughness, base colour factor) per renderer material (see the module docstring).
PBR = {
    "skin": (0.595, 1.0),
    "lip": (0.467, 1.0),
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
#: Weight columns that are corrections, not shapes (the speech model's lip-contact and
#: tongue-contact columns), and the prefix their morph targets are named under.
CORRECTIONS = ("lip.", "tongue.")
CORRECTION_PREFIX = "fix."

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


def target_order(names) -> tuple:
    """(order, target names): the morph targets of weight columns ``names``, the named
    shapes first and the :data:`CORRECTIONS` after them (each group in column order), a
    correction named ``fix.`` + its column's name. Target k is column ``order[k]``."""
    names = list(names)
    shapes = [j for j, n in enumerate(names) if not n.startswith(CORRECTIONS)]
    fixes = [j for j, n in enumerate(names) if n.startswith(CORRECTIONS)]
    return (np.array(shapes + fixes, dtype=np.int64),
            [names[j] for j in shapes] + [CORRECTION_PREFIX + names[j] for j in fixes])


def motion_targets(motion) -> tuple:
    """(order, target names, peak |weight| (K,)): the morph targets a motion's ``.glb``
    carries, in :func:`target_order`, less the corrections no frame uses (a correction
    column at weight 0 throughout moves nothing: a script without th or l leaves every
    tongue-target column out). Every named shape stays, used or not; the frames' positions
    are the same. The weights are read a chunk at a time (no F × J table)."""
    order, names = target_order(motion.names)
    peak = np.zeros(len(order))
    for _, block in _weight_chunks(motion):
        peak = np.maximum(peak, np.abs(np.asarray(block, float)[:, order]).max(axis=0, initial=0.0))
    keep = np.array([p > 0 or not n.startswith(CORRECTION_PREFIX) for n, p in zip(names, peak)],
                    dtype=bool)
    return order[keep], [n for n, k in zip(names, keep) if k], peak[keep]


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
    from .curves import rigid_rows

    from .. import __version__

    buffer = _Buffer()
    parts = face_parts(face)
    order = list(PBR)
    materials = sorted({m for part in parts for m, _ in part.primitives},
                       key=lambda m: (order.index(m) if m in order else len(order), m))
    material_index = {name: k for k, name in enumerate(materials)}
    columns = None
    if motion is not None:
        order, target_names, peak = motion_targets(motion)
        columns = np.asarray(motion.basis.columns, float)[order]  # (J, N, 3) cm, target order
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
            mesh["extras"] = {"targetNames": target_names}
            moving.append(len(nodes) + 1)
        meshes.append(mesh)
        nodes.append({"name": part.name, "mesh": len(meshes) - 1})
    all_nodes, moving = _head_tree(face, motion, nodes, moving)
    document = {
        "asset": {"version": "2.0", "generator": f"lipscript {__version__}", "extras": dict(extras or {})},
        "scene": 0,
        "scenes": [{"name": "lipscript", "nodes": [0]}],
        "nodes": all_nodes,
        "meshes": meshes,
        "materials": [_material(name) for name in materials],
    }
    if motion is not None and motion.frame_count:
        times = np.array([float(t) for t in motion.times])
        time_input = buffer.floats(times, "SCALAR", target=None, bounds=True)
        samplers, channels = [], []
        if moving:
            samplers.append({"input": time_input, "interpolation": "LINEAR",
                             "output": buffer.floats(_float32_weights(motion, order).ravel(), "SCALAR",
                                                     target=None)})
            channels += [{"sampler": 0, "target": {"node": node, "path": "weights"}}
                         for node in moving]
        rows = rigid_rows(motion)
        gaze_nodes = [k for k, node in enumerate(all_nodes) if node["name"] in _EYES.values()]
        # The head's turn, and both eyes' (the same rotation) about their balls' centres.
        for turns, targets in ((head_quaternions(rows), [HEAD_NODE]),
                               (gaze_quaternions(rows), gaze_nodes)):
            if not targets or not (turns[:, :3] != 0).any():
                continue
            samplers.append({"input": time_input, "interpolation": "LINEAR",
                             "output": buffer.floats(turns, "VEC4", target=None)})
            channels += [{"sampler": len(samplers) - 1, "target": {"node": node, "path": "rotation"}}
                         for node in targets]
        if channels:
            document["animations"] = [{"name": ANIMATION_NAME, "samplers": samplers,
                                       "channels": channels}]
    while len(buffer.data) % 4:
        buffer.data.append(0)
    document["buffers"] = [{"byteLength": len(buffer.data)}]
    document["bufferViews"] = buffer.views
    document["accessors"] = buffer.accessors
    return glb_container(document, bytes(buffer.data))


def _json_value(value):
    """numpy scalars and arrays as JSON numbers and lists (``json.dumps``' default)."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"not JSON: {type(value).__name__}")


def glb_container(document: dict, binary: bytes) -> bytes:
    """The binary glTF file (glTF 2.0, "GLB File Format Specification"): a 12-byte header
    (magic ``glTF``, version 2, total length), the JSON chunk padded with spaces and the
    BIN chunk padded with zeros, each to 4 bytes, little-endian. Written directly: a
    document of thousands of accessors took pygltflib's dataclass round trip seconds."""
    import struct

    text = json.dumps(document, separators=(",", ":"), default=_json_value).encode("utf-8")
    text += b" " * (-len(text) % 4)
    binary += b"\0" * (-len(binary) % 4)
    chunks = struct.pack("<I4s", len(text), b"JSON") + text
    if binary:
        chunks += struct.pack("<I4s", len(binary), b"BIN\0") + binary
    return struct.pack("<4sII", b"glTF", 2, 12 + len(chunks)) + chunks


#: The index of the ``head`` node (the root is 0).
HEAD_NODE = 1


def _head_tree(face, motion, mesh_nodes: list, moving: list) -> tuple:
    """(nodes, moving): the document's nodes — the root, ``head`` at the pivot,
    ``head.frame`` back from it, the gaze nodes, then ``mesh_nodes`` — and the indices of
    the moving mesh nodes (``moving``: their places in ``mesh_nodes``, plus one) in it."""
    pivot = _pivot(face, motion) * METRES
    eyes = [k for k, node in enumerate(mesh_nodes) if node["name"] in _EYES]
    first = 3 + len(eyes)  # root, head, head.frame, the gaze nodes, then the meshes
    nodes = [{"name": "lipscript face", "children": [HEAD_NODE]},
             {"name": "head", "translation": [float(v) for v in pivot], "children": [2]},
             {"name": "head.frame", "translation": [float(-v) for v in pivot],
              "children": [3 + g for g in range(len(eyes))]
              + [first + k for k in range(len(mesh_nodes)) if k not in eyes]}]
    meshes = [dict(node) for node in mesh_nodes]
    for k in eyes:
        centre = _eye_centre(face, mesh_nodes[k]["name"]) * METRES
        nodes.append({"name": _EYES[mesh_nodes[k]["name"]], "translation": [float(v) for v in centre],
                      "children": [first + k]})
        meshes[k]["translation"] = [float(-v) for v in centre]
    return nodes + meshes, [first + node - 1 for node in moving]


#: The eyeball meshes and their gaze nodes.
_EYES = {"eye.left": "gaze.left", "eye.right": "gaze.right"}


def _pivot(face, motion) -> np.ndarray:
    """(3,) cm: the motion's head pivot (``lipscript.motion.rigid.head_pivot``); the
    origin without one (a face at rest, a motion without rigid rows: nothing turns)."""
    pivot = getattr(getattr(motion, "rigid_curves", None), "pivot", None)
    return np.zeros(3) if pivot is None else np.asarray(pivot, dtype=float)


def _eye_centre(face, name: str) -> np.ndarray:
    """(3,) cm, the centre of the eyeball mesh ``name``: the ball's centre behind its eye
    opening (``lipscript.face.parts.eyeball_centre`` of the skin's ``NAME.rim`` chain, where
    the eyes turn), else the middle of the mesh's bounding box."""
    rim = face.skin.chains.get(f"{name}.rim")
    if rim:
        from ..face.parts import eyeball_centre

        return eyeball_centre(np.asarray(face.skin.vertices, dtype=float)[list(rim)])
    part = next(p for p in face.parts if p.name == name)
    vertices = np.asarray(part.vertices, dtype=float)
    return 0.5 * (vertices.min(axis=0) + vertices.max(axis=0))


def head_quaternions(rows: np.ndarray) -> np.ndarray:
    """(F, 4) unit quaternions (x, y, z, w), glTF's order, of the head's rotation in the
    rigid rows ``rows`` (F, 5) deg: R = R_y(yaw) · R_x(pitch) · R_z(roll), as
    ``lipscript.motion.rigid.head_rotation`` (positive pitch turns the face down)."""
    rows = np.asarray(rows, dtype=float).reshape(-1, 5)
    half = np.radians(rows[:, :3]) / 2.0
    pitch, yaw, roll = half[:, 0], half[:, 1], half[:, 2]
    zero = np.zeros(len(rows))
    q_x = np.column_stack([np.sin(pitch), zero, zero, np.cos(pitch)])
    q_y = np.column_stack([zero, np.sin(yaw), zero, np.cos(yaw)])
    q_z = np.column_stack([zero, zero, np.sin(roll), np.cos(roll)])
    out = _quaternion_product(_quaternion_product(q_y, q_x), q_z)
    return out / np.linalg.norm(out, axis=1, keepdims=True)


def gaze_quaternions(rows: np.ndarray) -> np.ndarray:
    """(F, 4) unit quaternions (x, y, z, w) of the eyes' rotation in the head in the rigid
    rows ``rows`` (F, 5) deg: R_y(gaze.yaw) · R_x(gaze.pitch), the direction the renderer's
    eye shader turns the iris to (positive pitch looks down)."""
    rows = np.asarray(rows, dtype=float).reshape(-1, 5)
    zero = np.zeros(len(rows))
    return head_quaternions(np.column_stack([rows[:, 4], rows[:, 3], zero, zero, zero]))


def _quaternion_product(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(F, 4) a · b of (x, y, z, w) quaternions (F, 4) each (a after b)."""
    ax, ay, az, aw = a.T
    bx, by, bz, bw = b.T
    return np.column_stack([aw * bx + ax * bw + ay * bz - az * by,
                            aw * by - ax * bz + ay * bw + az * bx,
                            aw * bz + ax * by - ay * bx + az * bw,
                            aw * bw - ax * bx - ay * by - az * bz])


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


def _float32_weights(motion, order) -> np.ndarray:
    """(F, J) float32: the animation's output, the columns in target ``order``, assembled
    chunk by chunk (the file holds it as float32; a float64 table of every frame is never
    made)."""
    blocks = [np.asarray(block, dtype=np.float32)[:, order] for _, block in _weight_chunks(motion)]
    return np.concatenate(blocks) if blocks else np.zeros((0, len(motion.names)), np.float32)
