"""Faces: the built-in parametric face and user meshes, as FE bodies plus render-only parts.

- :func:`default_face` — the parametric default face (``resolution``, conformation).
- :func:`load_face` — a user mesh (OBJ, PLY, GLB) with its YAML sidecar.
- :func:`export_face` — write a face's rest pose (optionally with a sidecar).
- :func:`mesh_quality` — triangle-shape statistics.
"""

from importlib import import_module

#: Each name's submodule, imported on first use (``lipscript.face.model`` alone, which a
#: cached face needs, leaves the builder's SciPy imports out of a start-up).
_EXPORTS = {
    "PARAMETERS": ".conformation",
    "export_face": ".export",
    "region_colors": ".export",
    "load_face": ".importer",
    "Body": ".model",
    "Face": ".model",
    "RenderPart": ".model",
    "default_face": ".build_default",
    "mesh_quality": ".quality",
}


def __getattr__(name):
    if name not in _EXPORTS:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(import_module(_EXPORTS[name], __name__), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_EXPORTS))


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
