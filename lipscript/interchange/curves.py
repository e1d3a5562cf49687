"""Per-frame weight curves: the motion's weights by pose name, or as ARKit coefficients.

The columns are the motion's library poses — each viseme class and plosive state
(``sil``, ``PP``, ``PP.start``, ``PP.end``, ``FF``, ... ``ou``) — whose weights sum to 1 in
every frame; the speech model's lip-contact columns (``lip.*``: FE corrections on this
face's own lips) are left out, as they mean nothing to another rig (the glTF export
carries them as morph targets). The ARKit variant maps them through
``visemes/maps/arkit.yaml``: coefficient k = clamp(Σ_j w_j · M[j, k], 0, 1).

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


def pose_curves(motion) -> tuple:
    """(names, (F, K) weights) of the motion's library poses, in the motion's order."""
    poses = set(pose_names(load_table()))
    columns = [j for j, name in enumerate(motion.names) if name in poses]
    if hasattr(motion, "weight_chunks"):  # a chunk at a time: only the K columns are kept
        blocks = [block[:, columns] for _, block in motion.weight_chunks()]
        values = np.concatenate(blocks) if blocks else np.zeros((0, len(columns)))
    else:
        values = np.asarray(motion.weights)[:, columns]
    return tuple(motion.names[j] for j in columns), values


def arkit_curves(motion) -> tuple:
    """(ARKit names, (F, K) coefficients in [0, 1]) of the motion."""
    arkit = load_arkit_map()
    names, weights = pose_curves(motion)
    return arkit.names, np.clip(weights @ arkit.matrix(names), 0.0, 1.0)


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
