"""Faces: the built-in parametric face and user meshes, as FE bodies plus render-only parts.

- :func:`default_face` — the parametric default face (``resolution``, conformation).
- :func:`load_face` — a user mesh (OBJ, PLY, GLB) with its YAML sidecar.
- :func:`export_face` — write a face's rest pose (optionally with a sidecar).
- :func:`mesh_quality` — triangle-shape statistics.
"""

from .conformation import PARAMETERS
from .export import export_face, region_colors
from .importer import load_face
from .model import Body, Face, RenderPart
from .build_default import default_face
from .quality import mesh_quality

__all__ = [
    "Body",
    "Face",
    "PARAMETERS",
    "RenderPart",
    "default_face",
    "export_face",
    "load_face",
    "mesh_quality",
    "region_colors",
]
