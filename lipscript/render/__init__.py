"""Headless rendering of faces: EGL context, cameras, the renderer, stills.

:class:`Renderer` turns (N, 3) poses of a face's deformable nodes into RGB frames;
:func:`render_face_png` writes a still of the rest pose.
"""

from ..options import VIEWS
from .renderer import Renderer


def __getattr__(name):
    # The stills' PNG writer (Pillow) is imported on first use: a compile never needs it.
    if name in ("render_face_png", "render_pose_png"):
        from . import still

        return getattr(still, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = ["Renderer", "VIEWS", "render_face_png", "render_pose_png"]
