"""Turn a viseme pose's landmark targets into prescribed DOFs of a face's FE bodies.

Each target names a landmark of the skin (stages outer, inner, chin, face) or of the tongue
(stage tongue). With ``mirror: true`` the thesis's symmetry rule applies (Liu 2005, §4: a
right-half displacement (a, b, c) gives the mirror node (−a, b, c)); a midline landmark is
its own mirror, so its x target must be 0. Every check names the file and the key path.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..diagnostics import close_matches
from ..errors import VisemeError
from ..options import TRANSLATION_DOF_NAMES
from .format import AXES, Viseme

#: Tolerance (cm) under which two targets for one DOF count as the same value.
SAME_VALUE_CM = 1e-12


@dataclass(frozen=True)
class BodyTargets:
    """Prescribed translations of one FE body for one pose.

    nodes : (k,) int, node indices of the body; dofs : (k,) int in {0, 1, 2} (u, v, w);
    values : (k,) float, cm. Sorted by (node, dof), each pair once.
    """

    nodes: np.ndarray
    dofs: np.ndarray
    values: np.ndarray

    @property
    def count(self) -> int:
        return int(self.nodes.size)


def body_of_stage(stage: str) -> str:
    return "tongue" if stage == "tongue" else "skin"


def pose_constraints(viseme: Viseme, state, face) -> dict:
    """``{"skin": BodyTargets, "tongue": BodyTargets}`` for ``viseme``'s pose ``state``.

    A face without a tongue body ignores the tongue stage. Raises VisemeError for an unknown
    landmark (with close matches), a target on a DOF the face holds fixed, two targets giving
    one DOF different values (also through the mirror), or a non-zero x on a midline
    landmark under mirror.
    """
    bodies = {"skin": face.skin, "tongue": face.tongue}
    prescribed = {"skin": {}, "tongue": {}}
    path = viseme.path
    for target in viseme.pose(state).targets:
        body_name = body_of_stage(target.stage)
        body = bodies[body_name]
        if body_name == "tongue" and body.node_count == 0:
            continue  # a face without a tongue (a user mesh may have none) shows lips only
        if target.landmark not in body.landmarks:
            raise VisemeError(
                f"{path}: {target.key}: unknown {body_name} landmark '{target.landmark}'"
                f"{close_matches(target.landmark, body.landmarks)}"
            )
        node = int(body.landmarks[target.landmark])
        image = int(body.mirror[node])
        for axis, value in target.given():
            entries = [(node, axis, value, target.key)]
            if viseme.mirror:
                if image == node:
                    if axis == 0 and abs(value) > SAME_VALUE_CM:
                        raise VisemeError(
                            f"{path}: {target.key}.x: '{target.landmark}' lies on the "
                            f"midline (its own mirror image), so under 'mirror: true' its "
                            f"x displacement must be 0 or ~, got {value:g}"
                        )
                else:
                    mirrored = -value if axis == 0 else value
                    entries.append((image, axis, mirrored, f"{target.key} (mirrored)"))
            for node_index, dof, amount, key in entries:
                _prescribe(prescribed[body_name], body, body_name, node_index, dof, amount,
                           key, target.landmark, path)
    return {name: _as_targets(table) for name, table in prescribed.items()}


def _prescribe(table, body, body_name, node, dof, value, key, landmark, path):
    if bool(body.fixed[node, dof]):
        raise VisemeError(
            f"{path}: {key}.{AXES[dof]}: the face holds the {AXES[dof]} translation "
            f"({TRANSLATION_DOF_NAMES[dof]}) of {body_name} node {node} (landmark '{landmark}') fixed "
            f"by its boundary conditions; leave that axis ~"
        )
    previous = table.get((node, dof))
    if previous is not None and abs(previous[0] - value) > SAME_VALUE_CM:
        raise VisemeError(
            f"{path}: {key}.{AXES[dof]}: conflicting targets for the {AXES[dof]} displacement "
            f"of {body_name} node {node}: {value:g} here, {previous[0]:g} from {previous[1]}"
        )
    if previous is None:
        table[(node, dof)] = (value, key)


def _as_targets(table: dict) -> BodyTargets:
    if not table:
        empty = np.zeros(0, dtype=np.int64)
        return BodyTargets(empty, empty.copy(), np.zeros(0))
    keys = sorted(table)
    return BodyTargets(
        nodes=np.array([k[0] for k in keys], dtype=np.int64),
        dofs=np.array([k[1] for k in keys], dtype=np.int64),
        values=np.array([table[k][0] for k in keys], dtype=float),
    )
