"""Still pictures of a face: the rest pose, any one pose, or one weight vector, as PNG."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..images import check_png_path, write_png
from ..options import DEFAULT_BACKGROUND, DEFAULT_RENDER_QUALITY
from .renderer import Renderer


def render_pose_png(face, positions, path, view="front", size=(640, 480),
                    background=DEFAULT_BACKGROUND, quality=DEFAULT_RENDER_QUALITY) -> Path:
    """Render the (N, 3) pose ``positions`` of ``face`` and write it to ``path`` as PNG."""
    check_png_path(path)
    with Renderer(face, size=size, view=view, background=background, quality=quality) as r:
        image = r.render(np.asarray(positions, dtype=float))
    return write_png(path, image)


def render_weights_png(face, basis, weights, path, view="front", size=(640, 480),
                       background=DEFAULT_BACKGROUND, quality=DEFAULT_RENDER_QUALITY,
                       rigid=None) -> Path:
    """Render the (J,) ``weights`` over ``basis`` (a motion's pose columns on ``face``),
    the head turned by the rigid row ``rigid`` ((5,) deg; None: still), and write the frame
    to ``path`` as PNG: the pixels a compiled frame of these weights has."""
    check_png_path(path)
    with Renderer(face, size=size, view=view, background=background, quality=quality) as r:
        r.use_basis(basis)
        image = r.render_weights(weights, rigid=rigid)
    return write_png(path, image)


def render_face_png(face, path, view="front", size=(640, 480), background=DEFAULT_BACKGROUND,
                    quality=DEFAULT_RENDER_QUALITY) -> Path:
    """Render ``face`` in its rest pose and write it to ``path`` as PNG (atomically)."""
    return render_pose_png(face, face.rest_positions(), path, view=view, size=size,
                           background=background, quality=quality)
