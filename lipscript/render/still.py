"""Still pictures of a face: the rest pose or any one pose, written as PNG."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..images import check_png_path, write_png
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

