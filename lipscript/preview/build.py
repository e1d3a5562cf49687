"""A version of the previewed script: what the page draws, plays and retimes.

A good version holds the plan (``lipc plan --json``'s object, with the phones and words
the timeline draws), the motion's weights in the order of the face's morph targets
(:func:`lipscript.interchange.gltf.motion_targets`, as ``lipc export`` writes them into a
``.glb``), its rigid rows (head pitch, yaw, roll, gaze yaw, pitch, degrees) and the
cameras of the three views. A broken version holds the compiler's diagnostics, exactly as
``lipc check`` prints them; the page keeps playing the last good one beside them.

The face's morph targets are sent once, as a ``.glb`` (:func:`face_glb`), made from the
first good version's motion; a later version whose target names are the same reuses it
(only its curves travel), one with other targets (a correction column used for the first
time) is given a new one.
"""

from __future__ import annotations

import base64
import hashlib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import LipscriptError, ScriptError

#: The views the page draws (the renderer's single views).
VIEWS = ("front", "side", "three-quarter")
#: Metres per centimetre: the ``.glb`` is in metres, lipscript's frame in centimetres.
METRES = 0.01


@dataclass
class Version:
    """One state of the script on disk: ``number`` counts the versions the server made
    (good or broken); ``payload`` the JSON the page reads; ``glb`` the face's targets the
    payload's ``glb`` key names (None for a broken version)."""

    number: int
    ok: bool
    payload: dict
    glb: bytes | None = None
    audio: Path | None = None
    inputs: tuple = field(default_factory=tuple)


def _floats(array: np.ndarray) -> str:
    """Base64 of ``array`` as little-endian float32, row-major (the page reads it into a
    Float32Array)."""
    return base64.b64encode(np.ascontiguousarray(array, dtype="<f4").tobytes()).decode("ascii")


def phones_and_words(timeline_json: dict, script) -> tuple:
    """(phones, words) for the timeline from ``lipc plan --json``'s keyframes.

    A phone is one token of the script: the keyframes of a pose written by hand (a bare
    plosive's start and end states are one token) or one keyframe of a quoted word's
    phone. Each is ``{"label", "start", "end", "line", "column", "retime"}`` (s; ``retime``:
    whether its duration is a token's own text that a drag can rewrite, not a quoted
    word's). A word is ``{"text", "start", "end"}``."""
    keyframes = timeline_json["keyframes"]
    end_of = [k["time"] + (k["duration"] or 0.0) for k in keyframes]
    hand = {(t.span.line, t.span.column) for t in script.poses if t.word is None}
    phones = []
    for k, end in zip(keyframes, end_of):
        place = (k["line"], k["column"])
        last = phones[-1] if phones else None
        if (last is not None and k["word"] is None and last["word"] is None
                and (last["line"], last["column"]) == place):
            last["end"] = end  # the end state of a bare plosive: the same token
            continue
        phones.append({"label": k["token"], "phoneme": k["phoneme"], "start": k["time"],
                       "end": end, "line": k["line"], "column": k["column"],
                       "word": k["word"], "retime": k["word"] is None and place in hand})
    words = []
    for k, end in zip(keyframes, end_of):
        if k["word"] is None:
            continue
        if words and words[-1]["index"] == k["word_index"]:
            words[-1]["end"] = end
        else:
            words.append({"text": k["word"], "index": k["word_index"], "start": k["time"],
                          "end": end})
    return phones, words


def diagnostics_text(error: LipscriptError) -> str:
    """The compiler's message for ``error`` as ``lipc check`` prints it (every error of
    the loader and the planner, with their source lines and carets)."""
    if isinstance(error, ScriptError):
        from ..timeline import with_stage_errors

        error = with_stage_errors(error)
    return str(error)


def camera_matrices(face, size: tuple) -> dict:
    """Per view, ``{"view": 16 floats, "projection": 16 floats}`` (column-major, as
    three.js's ``Matrix4.fromArray`` reads them; metres, the glTF's unit) of the camera
    the renderer frames ``face`` with at ``size`` (:mod:`lipscript.render.camera`)."""
    from ..render.camera import cameras, framed_sets, framing_points
    from ..render.scene import build_scene

    scene = build_scene(face)
    face_set, head_set = framed_sets(scene.rest_vertices, scene.blocks)
    out = {}
    for view in VIEWS:
        camera = cameras(view, size, framing_points(face_set), framing_points(head_set))[0]
        view_matrix = np.array(camera.view_matrix, dtype=float)
        view_matrix[:3, 3] *= METRES
        projection = np.array(camera.projection_matrix, dtype=float)
        # Near and far planes in metres: only the depth row's translation scales with them.
        projection[2, 3] *= METRES
        out[view] = {"view": view_matrix.T.ravel().tolist(),
                     "projection": projection.T.ravel().tolist()}
    return out


def shading_tables() -> dict:
    """The renderer's per-material shading (:mod:`lipscript.render.materials`: specular
    strength, shininess, diffuse wrap, rim strength), which the page's shader reads as
    the renderer's face.frag does."""
    from ..render.materials import MATERIAL_SHADING

    return {name: list(values) for name, values in MATERIAL_SHADING.items()}


def target_weights(motion) -> tuple:
    """(target names, (F, K) float32 weights): the motion's weights in the order of the
    ``.glb``'s morph targets (:func:`lipscript.interchange.gltf.motion_targets`: the named
    shapes, then the corrections some frame uses), read once."""
    from ..interchange.gltf import CORRECTION_PREFIX, _float32_weights, target_order

    order, names = target_order(motion.names)
    weights = _float32_weights(motion, order)
    peak = np.abs(weights).max(axis=0, initial=0.0) if len(weights) else np.zeros(len(order))
    keep = np.array([p > 0 or not n.startswith(CORRECTION_PREFIX) for n, p in zip(names, peak)],
                    dtype=bool)
    return [n for n, k in zip(names, keep) if k], weights[:, keep]


def good_payload(prepared, settings, audio_duration) -> tuple:
    """(payload, target names) of a prepared script (:func:`lipscript.compiler.prepare`):
    the plan, phones and words, the frame times (s), the weights (F × K, target order),
    the head's and the eyes' rotations (F × 4 quaternions each, x y z w, as the ``.glb``'s
    animation turns its ``head`` and ``gaze`` nodes) and the settings the page draws with."""
    from ..interchange.curves import rigid_rows
    from ..interchange.gltf import gaze_quaternions, head_quaternions
    from ..options import parse_color
    from ..talk import plan_audio

    timeline, motion, script = prepared.timeline, prepared.motion, prepared.script
    plan_json = {**timeline.to_json(), **plan_audio(script)}
    phones, words = phones_and_words(plan_json, script)
    names, weights = target_weights(motion)
    rows = np.asarray(rigid_rows(motion), dtype=float).reshape(-1, 5)
    times = np.array([float(t) for t in motion.times])
    payload = {
        "ok": True, "file": Path(script.filename).name,
        "plan": plan_json, "phones": phones, "words": words,
        "frames": len(times), "times": _floats(times), "targets": list(names),
        "weights": _floats(weights), "head": _floats(head_quaternions(rows)),
        "gaze": _floats(gaze_quaternions(rows)),
        "size": list(settings.size), "view": settings.view,
        "background": list(parse_color(settings.background)),
        "shading": shading_tables(), "audio_duration": audio_duration,
    }
    return payload, names


def glb_key(names) -> str:
    """The name of the face's targets for a list of target names."""
    return hashlib.sha256("\n".join(names).encode()).hexdigest()[:16]


__all__ = ["VIEWS", "Version", "camera_matrices", "diagnostics_text", "glb_key", "good_payload",
           "phones_and_words", "shading_tables", "target_weights"]
