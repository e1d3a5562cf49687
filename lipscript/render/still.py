"""Still pictures of a face: the rest pose or any one pose, written as PNG."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .images import check_png_path, write_png
from .renderer import DEFAULT_BACKGROUND, Renderer


def render_pose_png(face, positions, path, view="front", size=(640, 480),
                    background=DEFAULT_BACKGROUND, samples=4) -> Path:
    """Render the (N, 3) pose ``positions`` of ``face`` and write it to ``path`` as PNG."""
    check_png_path(path)
    with Renderer(face, size=size, view=view, background=background, samples=samples) as r:
        image = r.render(np.asarray(positions, dtype=float))
    return write_png(path, image)


def render_face_png(face, path, view="front", size=(640, 480), background=DEFAULT_BACKGROUND,
                    samples=4) -> Path:
    """Render ``face`` in its rest pose and write it to ``path`` as PNG (atomically)."""
    return render_pose_png(face, face.rest_positions(), path, view=view, size=size,
                           background=background, samples=samples)


def script_frame_png(script_path, path, at=None, index=None, fps=None, view="front",
                     size=(640, 480), background=DEFAULT_BACKGROUND, face=None) -> Path:
    """Render one instant of a script (``at`` seconds, or output frame ``index``) as PNG.

    The instant is checked against the script's plan (a time inside the timeline, an index
    below its frame count); the pose is the compiler's
    (:func:`lipscript.compiler.frame_positions`) on ``face`` (a Face, a mesh path, or None
    for the script's ``@face`` or the default face).
    """
    from ..compiler import frame_positions, load_face
    from ..errors import LipscriptError
    from ..language import load_script
    from ..timeline import plan

    check_png_path(path)
    if (at is None) == (index is None):
        raise LipscriptError("give exactly one of --at SECONDS or --index N")
    script = load_script(script_path)
    timeline = plan(script, fps=fps)
    if index is not None and not 0 <= index < timeline.frame_count:
        raise LipscriptError(f"{script_path}: frame index {index} is outside the script's "
                             f"{timeline.frame_count} frames (0 to {timeline.frame_count - 1})")
    if at is not None and not 0 <= at <= timeline.duration:
        raise LipscriptError(f"{script_path}: time {at:g} s is outside the script's timeline "
                             f"(0 to {float(timeline.duration):g} s)")
    face = load_face(face, script)
    positions = frame_positions(script_path, face, at=at, index=index, fps=fps)
    return render_pose_png(face, positions, path, view=view, size=size, background=background)
