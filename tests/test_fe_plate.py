"""Patch tests on the MacNeal–Harder distorted patch and convergence to Kirchhoff plate theory."""

import numpy as np
import pytest
import scipy.sparse.linalg as spla

from lipscript.fe import ShellModel
from lipscript.fe.meshes import lumped_surface_load, macneal_harder_patch, rectangle_mesh

YOUNG, POISSON = 1.0e6, 0.25


def solve_prescribed(model, prescribed, values):
    """Displacements (n, 6) with DOFs ``prescribed`` (n, 6) bool set to ``values`` (n, 6)
    and zero load elsewhere, from K_ff d_f = −K_fp d_p."""
    stiffness = model.stiffness().tocsr()
    known = prescribed.ravel()
    free, fixed = np.flatnonzero(~known), np.flatnonzero(known)
    field = np.where(prescribed, values, 0.0).ravel()
    rhs = -stiffness[free][:, fixed] @ field[fixed]
    field[free] = spla.spsolve(stiffness[free][:, free].tocsc(), rhs)
    return field.reshape(-1, 6)


def test_membrane_patch_constant_strain_to_machine_precision():
    vertices, triangles, boundary = macneal_harder_patch()
    model = ShellModel(vertices, triangles, 0.001, YOUNG, POISSON)
    x, y = vertices[:, 0], vertices[:, 1]
    exact = np.zeros((8, 6))
    exact[:, 0] = 1e-3 * (x + y / 2)  # MacNeal & Harder's membrane patch field
    exact[:, 1] = 1e-3 * (y + x / 2)
    prescribed = np.zeros((8, 6), dtype=bool)
    prescribed[:, 2:] = True  # out-of-plane and rotations held at their exact value, zero
    prescribed[boundary, :2] = True
    field = solve_prescribed(model, prescribed, exact)
    assert np.max(np.abs(field - exact)) < 1e-14
    # Equilibrium: no force at the interior nodes of the exact field.
    forces = (model.stiffness() @ exact.ravel()).reshape(8, 6)
    assert np.max(np.abs(forces[4:, :2])) < 1e-9 * YOUNG * 0.001 * 1e-3


def test_plate_patch_constant_curvature_to_machine_precision():
    vertices, triangles, boundary = macneal_harder_patch()
    model = ShellModel(vertices, triangles, 0.001, YOUNG, POISSON)
    x, y = vertices[:, 0], vertices[:, 1]
    exact = np.zeros((8, 6))
    exact[:, 2] = 1e-3 * (x**2 + x * y + y**2) / 2  # MacNeal & Harder's plate patch field
    exact[:, 3] = 1e-3 * (y + x / 2)  # θx = ∂w/∂y
    exact[:, 4] = -1e-3 * (x + y / 2)  # θy = −∂w/∂x
    prescribed = np.zeros((8, 6), dtype=bool)
    prescribed[:, [0, 1, 5]] = True
    prescribed[boundary, 2:5] = True
    field = solve_prescribed(model, prescribed, exact)
    assert np.max(np.abs(field[:, 2] - exact[:, 2])) < 1e-16
    assert np.max(np.abs(field[:, 3:5] - exact[:, 3:5])) < 1e-15


# Timoshenko & Woinowsky-Krieger, square plate of side a, centre deflection coefficients.
UNIFORM = {"simply supported": 0.00406235, "clamped": 0.00126532}  # w = α q a⁴ / D
POINT = {"simply supported": 0.01160084, "clamped": 0.0056120}  # w = α P a² / D
DIVISIONS = (16, 32, 64)


@pytest.fixture(scope="module")
def plate_coefficients():
    """{(support, load): [α at each mesh in DIVISIONS]} from the FE solution."""
    side, thickness, young, poisson = 1.0, 0.01, 1.0e4, 0.3
    rigidity = young * thickness**3 / (12 * (1 - poisson**2))
    results = {}
    for divisions in DIVISIONS:
        vertices, triangles = rectangle_mesh(side, side, divisions, divisions)
        model = ShellModel(vertices, triangles, thickness, young, poisson)
        x, y = vertices[:, 0], vertices[:, 1]
        edge = np.isclose(x, 0) | np.isclose(x, side) | np.isclose(y, 0) | np.isclose(y, side)
        centre = int(np.argmin(np.hypot(x - side / 2, y - side / 2)))
        pressure = lumped_surface_load(vertices, triangles, [0.0, 0.0, -1.0])
        point = np.zeros_like(pressure)
        point[centre, 2] = -1.0
        for support in ("simply supported", "clamped"):
            fixed = np.zeros((vertices.shape[0], 6), dtype=bool)
            fixed[:, [0, 1, 5]] = True  # a flat plate: membrane and drilling play no part
            fixed[edge, 2] = True
            if support == "clamped":
                fixed[edge, 3:5] = True
            w_uniform = -model.solve(pressure, fixed)[centre, 2]
            w_point = -model.solve(point, fixed)[centre, 2]
            results.setdefault((support, "uniform"), []).append(w_uniform * rigidity / side**4)
            results.setdefault((support, "point"), []).append(w_point * rigidity / side**2)
    return results


@pytest.mark.parametrize("support", ["simply supported", "clamped"])
def test_uniform_load_converges_at_second_order(plate_coefficients, support):
    alphas = np.array(plate_coefficients[(support, "uniform")])
    errors = np.abs(alphas / UNIFORM[support] - 1)
    rates = np.log2(errors[:-1] / errors[1:])
    assert np.all(rates > 1.9) and np.all(rates < 2.1), rates
    assert errors[-1] < 0.001
    assert errors[DIVISIONS.index(32)] < 0.01


@pytest.mark.parametrize("support", ["simply supported", "clamped"])
def test_point_load_converges_at_second_order_with_log(plate_coefficients, support):
    # A concentrated load's centre deflection has error O(h² log 1/h); dividing out the log
    # leaves the second-order rate.
    alphas = np.array(plate_coefficients[(support, "point")])
    errors = np.abs(alphas / POINT[support] - 1)
    h = 1.0 / np.array(DIVISIONS)
    reduced = errors / np.log(1 / h)
    rates = np.log2(reduced[:-1] / reduced[1:])
    assert np.all(rates > 1.85) and np.all(rates < 2.15), rates
    assert np.all(alphas > POINT[support])  # DKT is flexible for point loads, from above
    assert errors[-1] < 0.001
    assert errors[DIVISIONS.index(32)] < 0.01
