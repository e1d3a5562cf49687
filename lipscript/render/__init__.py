"""Headless rendering of faces: EGL context, cameras, the renderer, stills.

:class:`Renderer` turns (N, 3) poses of a face's deformable nodes into RGB frames;
:func:`render_face_png` writes a still of the rest pose.
"""

from .camera import VIEWS
from .renderer import Renderer
from .still import render_face_png, render_pose_png

__all__ = ["Renderer", "VIEWS", "render_face_png", "render_pose_png"]
