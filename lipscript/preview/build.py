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

import hashlib
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import LipscriptError, ScriptError

#: The views the page draws (the renderer's single views).
VIEWS = ("front", "side", "three-quarter")
#: Metres per centimetre: the ``.glb`` is in metres, lipscript's frame in centimetres.
METRES = 0.01
#: The highest rate (frames a second) of the curves the page gets: a script planned at 100
#: fps (the phoneme table's 10 ms grid) is sent every other frame, halving the work of a
#: rebuild (the page draws at the display's rate, blending between samples).
PAGE_FPS = 50
#: A script with more curve samples than this gets each edit in two versions: first the
#: curves of (before, after) s around the page's play head, at once, then all of them.
#: The window's version costs the plan, the pose's set-up and a few hundred samples,
#: not a minute's.
WINDOW_SAMPLES = 250
WINDOW = (1.5, 3.5)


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
    curves: bytes | None = None


def packed(**arrays) -> tuple:
    """(layout, bytes): ``arrays`` as one little-endian float32 buffer, row-major, one after
    another; ``layout[name]`` = [first element, element count] (the page views each as a
    Float32Array on the one ArrayBuffer it fetched: no parsing)."""
    layout, parts, at = {}, [], 0
    for name, array in arrays.items():
        flat = np.ascontiguousarray(array, dtype="<f4").ravel()
        layout[name] = [at, int(flat.size)]
        parts.append(flat.tobytes())
        at += flat.size
    return layout, b"".join(parts)


def own_tokens(script) -> set:
    """The (line, column) of every pose token whose source span is the token itself (a
    phoneme written by hand, or a phone a ``say``/``sync`` script times after its word),
    not a quoted word that expands into several phones: the tokens a drag can retime."""
    return {(t.span.line, t.span.column) for t in script.poses
            if t.span.line == t.span.end_line and t.span.end_column - t.span.column == len(t.text)}


def phones_and_words(timeline_json: dict, script) -> tuple:
    """(phones, words) for the timeline from ``lipc plan --json``'s keyframes.

    A phone is one token of the script (:func:`own_tokens`: a bare plosive's start and end
    states are one token) or one keyframe of a quoted word's phones. Each is ``{"label",
    "phoneme", "start", "end", "line", "column", "word", "retime"}`` (s; ``retime``: whether
    its duration is the token's own text, which a drag rewrites). A word is ``{"text",
    "index", "start", "end"}``."""
    keyframes = timeline_json["keyframes"]
    end_of = [k["time"] + (k["duration"] or 0.0) for k in keyframes]
    own = own_tokens(script)
    phones = []
    for k, end in zip(keyframes, end_of):
        place = (k["line"], k["column"])
        last = phones[-1] if phones else None
        if last is not None and place in own and (last["line"], last["column"]) == place:
            last["end"] = end  # the end state of a bare plosive: the same token
            continue
        phones.append({"label": k["token"], "phoneme": k["phoneme"], "start": k["time"],
                       "end": end, "line": k["line"], "column": k["column"],
                       "word": k["word"], "retime": place in own})
    # A hand-written script's words are its `|` boundaries' groups (where it has any).
    bounded = any(k["word_index"] for k in keyframes)
    words = []
    for k, end in zip(keyframes, end_of):
        if k["word"] is None and not (bounded and k["phoneme"] != "_"):
            continue
        if words and words[-1]["index"] == k["word_index"] and words[-1]["named"] == (k["word"] is not None):
            words[-1]["end"] = end
            words[-1]["places"].append((k["line"], k["column"], k["token"]))
        else:
            words.append({"text": k["word"], "index": k["word_index"], "start": k["time"],
                          "end": end, "named": k["word"] is not None,
                          "places": [(k["line"], k["column"], k["token"])]})
    lines = getattr(script, "source", "").splitlines()
    groups: dict = {}  # line -> the word indices with phones on it
    for k in keyframes:
        groups.setdefault(k["line"], set()).add(k["word_index"])
    for word in words:
        places = word.pop("places")
        if not word.pop("named"):
            alone = len({line for line, _, _ in places}) == 1 and len(groups[places[0][0]]) == 1
            word["text"] = _group_label(places, lines[places[0][0] - 1] if alone else "")
    return phones, words


#: The longest comment taken for a word's label (longer: a remark, not the word).
LABEL_CHARS = 24


def _group_label(places: list, line: str) -> str:
    """The label of a `|` group of hand-written phones, ``places`` its (line, column,
    token) keyframes, ``line`` the source line it alone is on (or ""): the comment ending
    that line up to a ':' (``W ER1 L D |  # world``: "world"), else the group's tokens (a
    plosive's two states once)."""
    comment = line.split("#", 1)[1].split(":")[0].strip() if "#" in line else ""
    if comment and len(comment) <= LABEL_CHARS:
        return comment
    return " ".join(token for _, _, token in dict.fromkeys(places))


def diagnostics_text(error: LipscriptError) -> str:
    """The compiler's message for ``error`` as ``lipc check`` prints it (every error of
    the loader and the planner, with their source lines and carets)."""
    if isinstance(error, ScriptError):
        from ..timeline import with_stage_errors

        error = with_stage_errors(error)
    return str(error)


def camera_matrices(face, size: tuple, scene=None) -> dict:
    """Per view, ``{"view": 16 floats, "projection": 16 floats}`` (column-major, as
    three.js's ``Matrix4.fromArray`` reads them; metres, the glTF's unit) of the camera
    the renderer frames ``face`` with at ``size`` (:mod:`lipscript.render.camera`);
    ``scene``: the face's :func:`~lipscript.render.scene.build_scene`, if made already."""
    from ..render.camera import cameras, framed_sets, framing_points
    from ..render.scene import build_scene

    scene = build_scene(face) if scene is None else scene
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


def draw_blocks(scene) -> list:
    """``[[mesh name, culled], ...]``: the face's meshes (the ``.glb``'s mesh names) in the
    order the renderer draws them (:func:`lipscript.render.scene.build_scene`: the skin
    first, so that what it hides fails the depth test before it is shaded), ``culled``
    for a closed, outward-wound surface, whose back faces are always hidden: the page
    skips them as the renderer does (a software GL sets up and rasterises every triangle
    it is given)."""
    return [[block.name, bool(block.culled)] for block in scene.blocks]


def shading_tables() -> dict:
    """The renderer's per-material shading (:mod:`lipscript.render.materials`: specular
    strength, shininess, diffuse wrap, rim strength), which the page's shader reads as
    the renderer's face.frag does."""
    from ..render.materials import MATERIAL_SHADING

    return {name: list(values) for name, values in MATERIAL_SHADING.items()}


def page_times(motion, window=None) -> list:
    """The instants (exact, s) the page's curves are sampled at: the motion's frames, or
    every k-th of them (and the last) when its rate is above :data:`PAGE_FPS`; the page
    blends linearly between them, as a ``.glb``'s LINEAR sampler does. ``window`` (a, b)
    s keeps only the instants from a to b (the first, quick version of a long script's
    edit: :data:`WINDOW`)."""
    times = list(motion.times)
    if len(times) < 2:
        return times
    rate = (len(times) - 1) / float(times[-1] - times[0]) if times[-1] > times[0] else PAGE_FPS
    step = max(1, math.ceil(rate / PAGE_FPS - 1e-9))
    sampled = times[::step]
    sampled = sampled if sampled[-1] == times[-1] else sampled + [times[-1]]
    if window is not None:
        sampled = [t for t in sampled if window[0] <= t <= window[1]] or sampled[-1:]
    return sampled


def target_weights(motion, times) -> tuple:
    """(columns, (T, C) float32): the weights at ``times`` of the motion's columns that
    move in them, ``columns`` their places among the face's morph targets
    (:func:`face_targets`' order)."""
    from ..interchange.gltf import target_order

    order, _ = target_order(motion.names)
    weights = np.asarray(motion.weights_at(times), dtype=float)[:, order]
    columns = np.flatnonzero(np.abs(weights).max(axis=0, initial=0.0) > 0)
    return columns, weights[:, columns].astype(np.float32)


@dataclass(frozen=True)
class _EveryTarget:
    """A one-frame motion whose weights are all 1: :func:`~lipscript.interchange.gltf.glb_bytes`
    of it writes a morph target for every column (the corrections too), each normal's
    change at weight 1, and no rotation. So the face's ``.glb`` is the same for every
    script on it, and is sent once."""

    names: tuple
    basis: object
    rigid_curves: object
    times: tuple = (0,)
    frame_count: int = 1

    def weight_chunks(self):
        yield 0, np.ones((1, len(self.names)))


def face_targets(face, motion) -> tuple:
    """(target names, ``.glb`` bytes): the face with one morph target per weight column of
    ``motion``'s basis, in :func:`~lipscript.interchange.gltf.target_order`."""
    from ..interchange.gltf import glb_bytes, target_order

    every = _EveryTarget(tuple(motion.names), motion.basis, getattr(motion, "rigid_curves", None))
    return target_order(motion.names)[1], glb_bytes(face, every)


def good_payload(prepared, settings, audio_duration, window=None) -> tuple:
    """(payload, target names, curves) of a prepared script
    (:func:`lipscript.compiler.prepare`): the payload holds the plan, phones and words and
    the settings the page draws with; the curves (:func:`packed`, laid out in the payload's
    ``arrays``) the sampled times (s, :func:`page_times`), the weights (T × C: the
    ``columns`` that move, among the face's targets),
    the head's and the eyes' rotations (F × 4 quaternions each, x y z w, as the ``.glb``'s
    animation turns its ``head`` and ``gaze`` nodes) and the settings the page draws with."""
    from ..interchange.gltf import gaze_quaternions, head_quaternions
    from ..options import parse_color

    timeline, motion, script = prepared.timeline, prepared.motion, prepared.script
    sound = {} if audio_duration is None or not script.directives.audio else {
        "audio": script.directives.audio, "audio_duration": audio_duration}
    plan_json = {**timeline.to_json(), **sound}  # as lipc plan --json (talk.plan_audio)
    phones, words = phones_and_words(plan_json, script)
    from ..interchange.gltf import target_order

    sampled = page_times(motion, window)
    columns, weights = target_weights(motion, sampled)
    rows = np.asarray(motion.rigid_at(sampled), dtype=float).reshape(-1, 5)
    names = target_order(motion.names)[1]
    times = np.array([float(t) for t in sampled])
    payload = {
        "ok": True, "file": Path(script.filename).name,
        "plan": plan_json, "phones": phones, "words": words,
        "frames": len(times), "targets": len(names), "columns": columns.tolist(),
        "size": list(settings.size), "view": settings.view,
        "background": list(parse_color(settings.background)),
        "shading": shading_tables(), "audio_duration": audio_duration,
        "window": None if window is None else [float(window[0]), float(window[1])],
    }
    layout, curves = packed(times=times, weights=weights, head=head_quaternions(rows),
                            gaze=gaze_quaternions(rows))
    payload["arrays"] = layout
    return payload, names, curves


def glb_key(names) -> str:
    """The name of the face's targets for a list of target names."""
    return hashlib.sha256("\n".join(names).encode()).hexdigest()[:16]


__all__ = ["VIEWS", "Version", "camera_matrices", "diagnostics_text", "draw_blocks", "glb_key", "good_payload",
           "face_targets", "own_tokens", "page_times", "phones_and_words",
           "shading_tables", "target_weights"]
