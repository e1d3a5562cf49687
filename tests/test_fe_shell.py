"""A curved shell from the obstacle course: the Scordelis–Lo roof (MacNeal & Harder 1985)."""

import numpy as np
import pytest

from lipscript.fe import ShellModel
from lipscript.fe.meshes import cylindrical_panel, lumped_surface_load

RADIUS, LENGTH, HALF_ANGLE, THICKNESS = 25.0, 50.0, np.radians(40.0), 0.25
YOUNG, POISSON, GRAVITY = 4.32e8, 0.0, 90.0
REFERENCE = 0.3024  # vertical deflection at the midside of the free edge


def roof_deflection(divisions, drilling=None):
    """Downward deflection at the free edge's midpoint, quarter model with symmetry."""
    vertices, triangles = cylindrical_panel(RADIUS, LENGTH / 2, HALF_ANGLE, divisions, divisions)
    options = {} if drilling is None else {"drilling": drilling}
    model = ShellModel(vertices, triangles, THICKNESS, YOUNG, POISSON, **options)
    x = vertices[:, 0]
    phi = np.arctan2(vertices[:, 1], vertices[:, 2])
    fixed = np.zeros((vertices.shape[0], 6), dtype=bool)
    diaphragm = np.isclose(x, LENGTH / 2)
    fixed[np.ix_(diaphragm, [1, 2, 3])] = True  # rigid in its own (y, z) plane
    midspan = np.isclose(x, 0.0)
    fixed[np.ix_(midspan, [0, 4, 5])] = True  # symmetry about x = 0
    crown = np.isclose(phi, 0.0)
    fixed[np.ix_(crown, [1, 3, 5])] = True  # symmetry about y = 0
    loads = lumped_surface_load(vertices, triangles, [0.0, 0.0, -GRAVITY])
    displacement = model.solve(loads, fixed)
    point = np.flatnonzero(midspan & np.isclose(phi, HALF_ANGLE))
    assert point.size == 1
    return -displacement[point[0], 2]


def test_scordelis_lo_roof_within_one_and_a_half_percent():
    coarse, fine = roof_deflection(24), roof_deflection(48)
    assert coarse < fine < REFERENCE  # monotone convergence from below (stiff CST membrane)
    assert fine == pytest.approx(REFERENCE, rel=0.015)
    # Richardson extrapolation (second order) lands within 1 % of the reference.
    assert fine + (fine - coarse) / 3 == pytest.approx(REFERENCE, rel=0.01)


def test_drilling_factor_hardly_matters():
    low, high = roof_deflection(16, drilling=1e-3), roof_deflection(16, drilling=1e-2)
    assert high == pytest.approx(low, rel=0.002)
