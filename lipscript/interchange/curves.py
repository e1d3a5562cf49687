"""Per-frame weight curves: the motion's weights by pose name, or as ARKit coefficients.

The columns are the motion's library poses — each viseme class and plosive state
(``sil``, ``PP``, ``PP.start``, ``PP.end``, ``FF``, ... ``ou``) — whose weights sum to 1 in
every frame, and the brow raise ``brows.raise`` (0 to 1); the speech model's lip-contact
columns (``lip.*``: FE corrections on this face's own lips) are left out, as they mean
nothing to another rig (the glTF export carries them as morph targets). After them, the
``jaw`` channel: the jaw's angle in degrees (positive open), read from the weights as
``lipc measure`` reads it (:class:`lipscript.face.jaw.JawReading`). The ARKit
variant maps the poses through ``visemes/maps/arkit.yaml``: coefficient k = clamp(Σ_j w_j ·
M[j, k], 0, 1), and its jaw coefficient (``jawOpen``) is the jaw's angle over the face's
widest viseme jaw, clamped to 0–1; then come the brows' and the eyes' coefficients
(browInnerUp, browOuterUp*, eyeLook*) and the head's rotation in radians (HeadYaw,
HeadPitch, HeadRoll: Live Link Face's names) from the brow raise and the rigid rows
(:func:`head_curves`).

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

#: The jaw channel's name in the curve exports (degrees).
JAW = "jaw"


def _curves(motion, columns, jaw) -> tuple:
    """((F, K) the weights of ``columns``, (F,) ``jaw(weights)`` or zeros), a chunk at a
    time (only the K columns are kept)."""
    chunks = (motion.weight_chunks() if hasattr(motion, "weight_chunks")
              else [(0, np.asarray(motion.weights))])
    blocks = [(block[:, columns], jaw(block) if jaw is not None else np.zeros(len(block)))
              for _, block in chunks]
    if not blocks:
        return np.zeros((0, len(columns))), np.zeros(0)
    return np.concatenate([b[0] for b in blocks]), np.concatenate([b[1] for b in blocks])


def _pose_columns(motion, extra=EXTRA_COLUMNS) -> list:
    poses = set(pose_names(load_table())) | set(extra)
    return [j for j, name in enumerate(motion.names) if name in poses]


def _jaw_reading(motion, face):
    from ..face.jaw import JawReading

    return None if face is None or getattr(face, "jaw", None) is None \
        else JawReading(face, motion.basis)


def widest_viseme_jaw(motion, reading) -> float:
    """The widest jaw angle of the library's own poses, degrees: the speech model's
    split of its poses into lips and jaw keeps each pose's angle (``curves.split``);
    otherwise each pose column's angle as read."""
    split = getattr(getattr(motion, "curves", None), "split", None)
    if split is not None and getattr(split, "angles", None) is not None:
        return float(np.max(split.angles, initial=0.0))
    angles = reading.column_angles
    columns = _pose_columns(motion, extra=())
    return float(angles[columns].max(initial=0.0)) if columns else 0.0


def pose_curves(motion, face=None) -> tuple:
    """(names, (F, K) values): the motion's library poses' and :data:`EXTRA_COLUMNS`'
    weights, in the motion's order, then (with a ``face``) the :data:`JAW` channel,
    degrees."""
    columns = _pose_columns(motion)
    reading = _jaw_reading(motion, face)
    values, jaw = _curves(motion, columns, reading)
    names = tuple(motion.names[j] for j in columns)
    if face is None:
        return names, values
    return names + (JAW,), np.column_stack([values, jaw])


def arkit_curves(motion, face=None) -> tuple:
    """(ARKit names, (F, K) coefficients) of the motion: the mapped poses' coefficients in
    [0, 1] (the map's jaw coefficient the jaw's angle over :func:`widest_viseme_jaw`), then
    the brows', the eyes' and the head's columns (:func:`head_curves`)."""
    arkit = load_arkit_map()
    columns = _pose_columns(motion)
    reading = _jaw_reading(motion, face)
    weights, jaw = _curves(motion, columns, reading)
    names = tuple(motion.names[j] for j in columns)
    library = [k for k, name in enumerate(names) if name not in EXTRA_COLUMNS]
    values = np.clip(weights[:, library] @ arkit.matrix([names[k] for k in library]), 0.0, 1.0)
    if arkit.jaw is not None and reading is not None:
        widest = widest_viseme_jaw(motion, reading)
        opening = jaw / widest if widest > 0 else np.zeros_like(jaw)
        values[:, arkit.names.index(arkit.jaw)] = np.clip(opening, 0.0, 1.0)
    brow = (weights[:, names.index("brows.raise")] if "brows.raise" in names
            else np.zeros(len(weights)))
    head_names, head = head_curves(rigid_rows(motion), brow)
    return tuple(arkit.names) + head_names, np.hstack([values, head])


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
