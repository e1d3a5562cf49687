"""Faces: the built-in parametric face and user meshes, as FE bodies plus render-only parts."""

from .model import Body, Face, RenderPart

__all__ = ["Body", "Face", "RenderPart"]
