"""The thin-shell finite-element engine: CST + DKT + drilling triangles, static solves and
the thesis's deformation control (THESIS-NOTES §2.3–3.4).

Public API::

    element_stiffness(xyz, young, poisson, thickness) -> (18, 18)
    element_stiffness_batch(xyz, young, poisson, thickness) -> (m, 18, 18)
    ShellModel(vertices, triangles, thickness, young, poisson)
        .stiffness(), .solve(loads, fixed), .control(nodes, dofs, values, fixed, method),
        .control_many(target_sets, fixed, method)
"""

from .assembly import DOF_NAMES, id_array
from .control import ControlResult, Targets
from .element import DEFAULT_DRILLING, element_stiffness, element_stiffness_batch
from .model import ShellModel

__all__ = [
    "DEFAULT_DRILLING",
    "DOF_NAMES",
    "ControlResult",
    "ShellModel",
    "Targets",
    "element_stiffness",
    "element_stiffness_batch",
    "id_array",
]
