"""Per-frame weight curves: the motion's weights by pose name, or as ARKit coefficients.

The columns are the motion's library poses — each viseme class and plosive state
(``sil``, ``PP``, ``PP.start``, ``PP.end``, ``FF``, ... ``ou``) — whose weights sum to 1 in
every frame, and the brow raise ``brows.raise`` (0 to 1); the speech model's lip-contact
columns (``lip.*``: FE corrections on this face's own lips) are left out, as they mean
nothing to another rig (the glTF export carries them as morph targets). The ARKit variant
maps the poses through ``visemes/maps/arkit.yaml``: coefficient k = clamp(Σ_j w_j · M[j, k],
0, 1); then come the brows' and the eyes' coefficients (browInnerUp, browOuterUp*,
eyeLook*) and the head's rotation in radians (HeadYaw, HeadPitch, HeadRoll: Live Link
Face's names) from the brow raise and the rigid rows (:func:`head_curves`).

- CSV: a header ``frame,time,NAME...``, then one row per frame (time in s, 6 decimals).
- JSON: ``{"format": "lipscript curves", "kind": "poses"|"arkit", "fps": ...,
  "frame_count": ..., "duration": ..., "interpolation": ..., "names": [...],
  "times": [...], "curves": {NAME: [...]}}``.
"""

from __future__ import annotations

import json

import numpy as np

from ..language import load_table
from .maps import load_arkit_map, pose_names

#: Decimals of the written weights and times.
PLACES = 6


#: Columns of the motion beside the library poses that the pose curves carry: the brow
#: raise (an FE column of this face, but one any rig has a counterpart of).
EXTRA_COLUMNS = ("brows.raise",)


def pose_curves(motion) -> tuple:
    """(names, (F, K) weights) of the motion's library poses and :data:`EXTRA_COLUMNS`, in
    the motion's order."""
    poses = set(pose_names(load_table())) | set(EXTRA_COLUMNS)
    columns = [j for j, name in enumerate(motion.names) if name in poses]
    if hasattr(motion, "weight_chunks"):  # a chunk at a time: only the K columns are kept
        blocks = [block[:, columns] for _, block in motion.weight_chunks()]
        values = np.concatenate(blocks) if blocks else np.zeros((0, len(columns)))
    else:
        values = np.asarray(motion.weights)[:, columns]
    return tuple(motion.names[j] for j in columns), values


def arkit_curves(motion) -> tuple:
    """(ARKit names, (F, K) coefficients) of the motion: the mapped poses' coefficients in
    [0, 1], then the brows', the eyes' and the head's columns (:func:`head_curves`)."""
    arkit = load_arkit_map()
    names, weights = pose_curves(motion)
    library = [k for k, name in enumerate(names) if name not in EXTRA_COLUMNS]
    mapped = np.clip(weights[:, library] @ arkit.matrix([names[k] for k in library]), 0.0, 1.0)
    brow = (weights[:, names.index("brows.raise")] if "brows.raise" in names
            else np.zeros(len(weights)))
    head_names, head = head_curves(rigid_rows(motion), brow)
    return tuple(arkit.names) + head_names, np.hstack([mapped, head])


#: Gaze, deg, that is a whole eyeLook coefficient (1): about the eyes' comfortable range.
EYE_LOOK_DEG = 30.0


def head_curves(rigid: np.ndarray, brow: np.ndarray) -> tuple:
    """(names, (F, 15) values) of the ARKit brow and eye-look coefficients, in [0, 1], and
    the head's rotation, radians, named as Live Link Face's CSV names them (``HeadYaw``,
    ``HeadPitch``, ``HeadRoll``), for rigid rows ``rigid`` (F, 5) deg and the ``brows.raise``
    weight ``brow`` (F,).

    The brows: browInnerUp and browOuterUp* are the raise's weight. The eyes: a gaze of
    :data:`EYE_LOOK_DEG` is a whole coefficient; positive gaze pitch looks down
    (eyeLookDown*), positive yaw toward +x, which is inward (eyeLookIn) for the eye on the
    −x side (``eye.left``) and outward for the other. The head keeps lipscript's signs
    (``lipscript.motion.rigid``: positive pitch turns the face down, positive yaw toward
    +x)."""
    rigid = np.asarray(rigid, dtype=float).reshape(-1, 5)
    yaw, pitch = rigid[:, 3] / EYE_LOOK_DEG, rigid[:, 4] / EYE_LOOK_DEG
    look = {"Down": pitch, "Up": -pitch}
    columns = {"browInnerUp": brow, "browOuterUpLeft": brow, "browOuterUpRight": brow}
    for side, inward in (("Left", yaw), ("Right", -yaw)):
        for direction, value in (("Down", look["Down"]), ("In", inward), ("Out", -inward),
                                 ("Up", look["Up"])):
            columns[f"eyeLook{direction}{side}"] = value
    values = [np.clip(v, 0.0, 1.0) for v in columns.values()]
    head = {"HeadYaw": rigid[:, 1], "HeadPitch": rigid[:, 0], "HeadRoll": rigid[:, 2]}
    values += [np.radians(v) for v in head.values()]
    return tuple(columns) + tuple(head), np.column_stack(values) if len(rigid) else np.zeros((0, len(values)))


def rigid_rows(motion) -> np.ndarray:
    """(F, 5) deg, the motion's rigid rows (``lipscript.motion.rigid``), read a chunk at a
    time; zeros for a motion without them."""
    if not hasattr(motion, "frame_rigid"):
        return np.zeros((motion.frame_count, 5))
    step = 2048
    blocks = [np.asarray(motion.frame_rigid(start, start + step), float)
              for start in range(0, motion.frame_count, step)]
    return np.concatenate(blocks) if blocks else np.zeros((0, 5))


def curves_csv(motion, names, values) -> str:
    lines = [",".join(["frame", "time", *names])]
    for index, (time, row) in enumerate(zip(motion.times, values)):
        lines.append(",".join([str(index), f"{float(time):.{PLACES}f}",
                               *(_number(v) for v in row)]))
    return "\n".join(lines) + "\n"


def curves_json(motion, names, values, kind: str) -> str:
    """The curves as JSON: one member a line, each list on its line."""
    members = {
        "format": "lipscript curves",
        "kind": kind,
        "fps": float(motion.frame_rate),
        "frame_count": motion.frame_count,
        "duration": round(float(motion.frame_count / motion.frame_rate), PLACES),
        "interpolation": motion.interpolation,
        "names": list(names),
        "times": [round(float(t), PLACES) for t in motion.times],
    }
    lines = [f"  {json.dumps(key)}: {json.dumps(value)}," for key, value in members.items()]
    curves = [f"    {json.dumps(name)}: {json.dumps([_rounded(v) for v in values[:, k]])}"
              for k, name in enumerate(names)]
    return "{\n" + "\n".join(lines) + '\n  "curves": {\n' + ",\n".join(curves) + "\n  }\n}\n"


def _rounded(value: float) -> float:
    return round(float(value), PLACES) + 0.0  # + 0.0: no -0.0


def _number(value: float) -> str:
    text = f"{value:.{PLACES}f}".rstrip("0").rstrip(".")
    return "0" if text in ("", "-0") else text
