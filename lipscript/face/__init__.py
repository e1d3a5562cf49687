"""Faces: the built-in parametric face and user meshes, as FE bodies plus render-only parts."""

from .conformation import PARAMETERS
from .model import Body, Face, RenderPart
from .parametric import default_face

__all__ = ["Body", "Face", "PARAMETERS", "RenderPart", "default_face"]
