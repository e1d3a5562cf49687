"""The viseme library: YAML constraint files, validated against the phoneme table and a
face, FE-solved in one batch per body and cached (format: docs/visemes.md)."""

from .constraints import BodyTargets, pose_constraints
from .format import STAGES, PoseSpec, Target, Viseme, load_viseme
from .library import REST_CLASS, Library, load_library
from .solve import SolvedLibrary, library_key, solve_library

__all__ = [
    "STAGES", "BodyTargets", "Library", "PoseSpec", "REST_CLASS", "SolvedLibrary", "Target",
    "Viseme", "library_key", "load_library", "load_viseme", "pose_constraints",
    "solve_library",
]
