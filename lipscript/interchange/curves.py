"""Per-frame weight curves: the motion's weights by pose name, or as ARKit coefficients.

The columns are the motion's library poses — each viseme class and plosive state
(``sil``, ``PP``, ``PP.start``, ``PP.end``, ``FF``, ... ``ou``) — whose weights sum to 1 in
every frame; the speech model's lip-contact columns (``lip.*``: FE corrections on this
face's own lips) are left out, as they mean nothing to another rig (the glTF export
carries them as morph targets). After them, the ``jaw`` channel: the jaw's angle in
degrees (positive open), read from every weight column as ``lipc measure`` reads it
(:func:`jaw_angles`). The ARKit variant maps the poses through
``visemes/maps/arkit.yaml``: coefficient k = clamp(Σ_j w_j · M[j, k], 0, 1), and its jaw
coefficient (``jawOpen``) is the jaw's angle over the face's widest viseme jaw, clamped to
0–1.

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


#: The jaw channel's name in the curve exports (degrees).
JAW = "jaw"


def jaw_angles(motion, face) -> np.ndarray:
    """(J,) each weight column's jaw angle, degrees (:meth:`lipscript.face.jaw.Jaw.column_angles`:
    a frame's jaw is ``weights @`` these); zeros for a face without a jaw."""
    jaw = getattr(face, "jaw", None)
    if jaw is None:
        return np.zeros(len(motion.names))
    return jaw.column_angles(np.asarray(motion.basis.columns)[:, :face.skin.node_count])


def _curves(motion, columns, angles) -> tuple:
    """((F, K) the weights of ``columns``, (F,) ``weights @ angles``), a chunk at a time."""
    if hasattr(motion, "weight_chunks"):  # a chunk at a time: only the K columns are kept
        blocks = [(block[:, columns], block @ angles) for _, block in motion.weight_chunks()]
    else:
        weights = np.asarray(motion.weights)
        blocks = [(weights[:, columns], weights @ angles)]
    if not blocks:
        return np.zeros((0, len(columns))), np.zeros(0)
    return np.concatenate([b[0] for b in blocks]), np.concatenate([b[1] for b in blocks])


def _pose_columns(motion) -> list:
    poses = set(pose_names(load_table()))
    return [j for j, name in enumerate(motion.names) if name in poses]


def pose_curves(motion, face=None) -> tuple:
    """(names, (F, K) values): the motion's library poses' weights, in the motion's order,
    then (with a ``face``) the :data:`JAW` channel, degrees."""
    columns = _pose_columns(motion)
    angles = jaw_angles(motion, face) if face is not None else np.zeros(len(motion.names))
    values, jaw = _curves(motion, columns, angles)
    names = tuple(motion.names[j] for j in columns)
    if face is None:
        return names, values
    return names + (JAW,), np.column_stack([values, jaw])


def arkit_curves(motion, face=None) -> tuple:
    """(ARKit names, (F, K) coefficients in [0, 1]) of the motion; the map's jaw
    coefficient is the jaw's angle over the widest angle of the library's poses."""
    arkit = load_arkit_map()
    columns = _pose_columns(motion)
    angles = jaw_angles(motion, face) if face is not None else np.zeros(len(motion.names))
    weights, jaw = _curves(motion, columns, angles)
    names = tuple(motion.names[j] for j in columns)
    values = np.clip(weights @ arkit.matrix(names), 0.0, 1.0)
    if arkit.jaw is not None:
        widest = angles[columns].max(initial=0.0)
        opening = jaw / widest if widest > 0 else np.zeros_like(jaw)
        values[:, arkit.names.index(arkit.jaw)] = np.clip(opening, 0.0, 1.0)
    return arkit.names, values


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
