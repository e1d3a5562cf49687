"""Turn a viseme pose's landmark targets into prescribed DOFs of a face's FE bodies.

Each target names a landmark of the skin (stages outer, inner, chin, face) or of the tongue
(stage tongue). With ``mirror: true`` the thesis's symmetry rule applies (Liu 2005, §4: a
right-half displacement (a, b, c) gives the mirror node (−a, b, c)); a midline landmark is
its own mirror, so its x target must be 0. Every check names the file and the key path.

A pose with a ``jaw`` (docs/visemes.md "The jaw") turns the face's mandible
(:class:`lipscript.face.jaw.Jaw`): every skin node the jaw carries is prescribed its share
of the rigid motion, and the targets of the jaw's side of the mouth are relative to it —
a lower-lip, chin, lower-face-outline or tongue target adds to where the jaw takes that
point (the mouth corners take half of it); upper-lip targets stay relative to the skull.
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
class JawPose:
    """A pose's jaw, resolved against a face: ``angle`` degrees, ``glide`` cm."""

    angle: float
    glide: float


#: Lip landmarks by contour: the corner, and the landmarks of the lower lip.
_CORNER = {"outer": "outer.5", "inner": "inner.7"}
_LOWER_LIP = tuple(f"outer.{k}" for k in range(6, 11)) + tuple(f"inner.{k}" for k in range(8, 12))


def landmark_share(landmark: str, body) -> float:
    """The share of the jaw's motion a target of ``landmark`` (on ``body``) is relative to:
    on the lips :func:`lipscript.face.jaw.lip_share` of its place across the mouth; 1 for
    the chin, the lower-face outline and the tongue; 0 elsewhere (the skull)."""
    from ..face.jaw import lip_share

    contour = landmark.split(".")[0]
    if contour in _CORNER and _CORNER[contour] in body.landmarks:
        corner = abs(float(body.vertices[body.landmarks[_CORNER[contour]], 0]))
        x = abs(float(body.vertices[body.landmarks[landmark], 0]))
        s = 1.0 if landmark == _CORNER[contour] else x / corner if corner > 0 else 0.0
        return float(lip_share(s, landmark in _LOWER_LIP or landmark == _CORNER[contour]))
    if landmark.startswith(("chin.", "jaw.", "tongue.")):
        return 1.0
    return 0.0


def resolve_jaw(spec, face, path) -> JawPose | None:
    """The :class:`JawPose` of a pose's ``jaw`` spec on ``face`` (``None``: no jaw motion,
    or a face without a jaw)."""
    if spec is None or face.jaw is None:
        return None
    angle = spec.angle if spec.angle is not None else face.jaw.angle_for_opening(spec.opening, spec.glide)
    if angle == 0.0 and spec.glide == 0.0:
        return None
    return JawPose(float(angle), float(spec.glide))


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


def optional_tongue_landmarks() -> tuple:
    """The tongue landmarks a face may lack (:mod:`lipscript.face.sidecar`)."""
    from ..face.sidecar import TONGUE_OPTIONAL_LANDMARKS

    return TONGUE_OPTIONAL_LANDMARKS


def pose_constraints(viseme: Viseme, state, face) -> dict:
    """``{"skin": BodyTargets, "tongue": BodyTargets, "jaw": JawPose or None}`` for
    ``viseme``'s pose ``state``; target values are absolute displacements (the jaw's part
    included).

    A face without a tongue body ignores the tongue stage. Raises VisemeError for an unknown
    landmark (with close matches), a target on a DOF the face holds fixed, two targets giving
    one DOF different values (also through the mirror), or a non-zero x on a midline
    landmark under mirror.
    """
    bodies = {"skin": face.skin, "tongue": face.tongue}
    prescribed = {"skin": {}, "tongue": {}}
    path = viseme.path
    pose = viseme.pose(state)
    jaw = resolve_jaw(pose.jaw, face, path)
    released = set()
    carried_share = {}
    motions = {}
    if jaw is not None:
        released = set(int(n) for n in face.jaw.released)
        carried_share = dict(zip((int(n) for n in face.jaw.nodes), face.jaw.shares))
        for body_name, body in bodies.items():
            motions[body_name] = face.jaw.motion(body.vertices, jaw.angle, jaw.glide) if body.node_count else None
    for target in pose.targets:
        body_name = body_of_stage(target.stage)
        body = bodies[body_name]
        if body_name == "tongue" and body.node_count == 0:
            continue  # a face without a tongue (a user mesh may have none) shows lips only
        if body_name == "tongue" and target.landmark in optional_tongue_landmarks() \
                and target.landmark not in body.landmarks:
            continue  # a user mesh's tongue need not mark the tip's and blade's sides
        if target.landmark not in body.landmarks:
            raise VisemeError(
                f"{path}: {target.key}: unknown {body_name} landmark '{target.landmark}'"
                f"{close_matches(target.landmark, body.landmarks)}"
            )
        node = int(body.landmarks[target.landmark])
        image = int(body.mirror[node])
        share = 0.0
        if jaw is not None:
            share = 1.0 if body_name == "tongue" else carried_share.get(node, landmark_share(target.landmark, body))
        free = released if body_name == "skin" else set()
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
                if share:
                    amount = amount + share * motions[body_name][node_index, dof]
                _prescribe(prescribed[body_name], body, body_name, node_index, dof, amount,
                           key, target.landmark, path, free)
    if jaw is not None:
        # The carried skin nodes take their share of the rigid motion wherever no target
        # of the file gives that DOF.
        carried = face.jaw.carried_motion(face.skin.vertices, jaw.angle, jaw.glide)
        table = prescribed["skin"]
        for node, motion in zip((int(n) for n in face.jaw.nodes), carried):
            for dof in range(3):
                if (node, dof) not in table and (not face.skin.fixed[node, dof] or node in released):
                    table[(node, dof)] = (float(motion[dof]), "jaw")
    result = {name: _as_targets(table) for name, table in prescribed.items()}
    result["jaw"] = jaw
    return result


def _prescribe(table, body, body_name, node, dof, value, key, landmark, path, released=frozenset()):
    if bool(body.fixed[node, dof]) and not (dof == 2 and node in released):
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
