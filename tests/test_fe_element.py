"""The CST + DKT + drilling shell triangle: the local stiffness's symmetry and frame change,
rigid modes, invariance, exact energies."""

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.spatial.transform import Rotation

from lipscript.fe import element_stiffness, element_stiffness_batch
from lipscript.fe.element import (
    dkt_curvature_matrix,
    dkt_rotation_coefficients,
    local_frames,
    local_stiffness_batch,
)

YOUNG, POISSON, THICKNESS = 210.0, 0.3, 0.05


def random_triangles(count, seed):
    """Well-shaped random triangles anywhere in 3D (minimum angle > ~10°)."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < count:
        xyz = rng.uniform(-1.0, 1.0, size=(3, 3))
        e = [xyz[1] - xyz[0], xyz[2] - xyz[1], xyz[0] - xyz[2]]
        lengths = [np.linalg.norm(v) for v in e]
        area = 0.5 * np.linalg.norm(np.cross(e[0], -e[2]))
        if area > 0.1 * max(lengths) ** 2:
            out.append(xyz)
    return np.array(out)


def rigid_modes(xyz):
    """(18, 6) nodal fields of the 6 rigid motions of a triangle."""
    modes = []
    for axis in range(3):
        field = np.zeros((3, 6))
        field[:, axis] = 1.0
        modes.append(field.ravel())
        omega = np.eye(3)[axis]
        field = np.zeros((3, 6))
        field[:, :3] = np.cross(omega, xyz)
        field[:, 3:] = omega
        modes.append(field.ravel())
    return np.array(modes).T


def transformed_reference(xyz, young, poisson, thickness, drilling=3e-3):
    """Global stiffness Tᵀ K_local T assembled here with explicit 18 x 18 matrices, not
    symmetrised, and K_local's asymmetry relative to its largest entry.

    element.py symmetrises its result explicitly, so ``K == Kᵀ`` there is true by
    construction; what can be checked is that the local stiffness (never symmetrised) is
    symmetric and that the global one is its congruence, which the symmetrisation only
    rounds."""
    rotation, planar, area = local_frames(xyz[None])
    local = local_stiffness_batch(planar, area, np.array([young]), poisson,
                                  np.array([thickness]), drilling)[0]
    transform = np.kron(np.eye(6), rotation[0])  # local DOFs = T · global DOFs
    asymmetry = np.abs(local - local.T).max() / np.abs(local).max()
    return transform.T @ local @ transform, asymmetry


def test_batched_matches_single_and_the_transformed_local_stiffness():
    xyz = random_triangles(20, seed=1)
    young = np.linspace(10.0, 1000.0, 20)
    batch = element_stiffness_batch(xyz, young, POISSON, THICKNESS, drilling=3e-3)
    assert batch.shape == (20, 18, 18)
    for e in (0, 7, 19):
        single = element_stiffness(xyz[e], young[e], POISSON, THICKNESS, drilling=3e-3)
        # Batched and single products may round differently (BLAS kernels, the CPU's FMA):
        # an entry zero in one may be round-off in the other, hence the absolute part.
        np.testing.assert_allclose(batch[e], single, rtol=1e-13, atol=1e-13 * np.abs(single).max())
    for e in range(20):
        reference, asymmetry = transformed_reference(xyz[e], young[e], POISSON, THICKNESS)
        assert asymmetry < 1e-13
        np.testing.assert_allclose(batch[e], reference, rtol=0,
                                   atol=1e-13 * np.abs(reference).max())


def test_rigid_motions_give_zero_force():
    for xyz in random_triangles(10, seed=2):
        stiffness = element_stiffness(xyz, YOUNG, POISSON, THICKNESS)
        forces = stiffness @ rigid_modes(xyz)
        assert np.max(np.abs(forces)) < 1e-12 * np.max(np.abs(stiffness))


def test_exactly_seven_zero_energy_modes():
    # 6 rigid motions plus the uniform drilling rotation with no translation, which the
    # Cook–Malkus–Plesha term (it sees only differences of θz) leaves force-free.
    for xyz in random_triangles(5, seed=3):
        eigenvalues = np.linalg.eigvalsh(element_stiffness(xyz, YOUNG, POISSON, THICKNESS))
        assert np.sum(eigenvalues < 1e-10 * eigenvalues.max()) == 7
        assert eigenvalues.min() > -1e-10 * eigenvalues.max()


def test_eigenvalues_invariant_under_rigid_rotation():
    rotations = Rotation.random(4, random_state=4).as_matrix()
    for xyz in random_triangles(4, seed=5):
        reference = np.linalg.eigvalsh(element_stiffness(xyz, YOUNG, POISSON, THICKNESS))
        for rotation in rotations:
            moved = xyz @ rotation.T + np.array([3.0, -2.0, 7.0])
            eigenvalues = np.linalg.eigvalsh(element_stiffness(moved, YOUNG, POISSON, THICKNESS))
            np.testing.assert_allclose(eigenvalues, reference, rtol=0, atol=1e-11 * reference.max())


def placed_in_space(local_xy, seed):
    """A triangle with local planar coordinates (3, 2), placed by a random rigid motion.

    Returns the global vertices (3, 3) and the rotation Q (global = Q @ local)."""
    rotation = Rotation.random(random_state=seed).as_matrix()
    local = np.column_stack([local_xy, np.zeros(3)])
    return local @ rotation.T + np.array([0.5, 1.5, -2.0]), rotation


def planar_area(xy):
    (x1, y1), (x2, y2), (x3, y3) = xy
    return 0.5 * abs((x2 - x1) * (y3 - y1) - (x3 - x1) * (y2 - y1))


def test_constant_strain_membrane_energy_is_exact():
    local_xy = np.array([[0.0, 0.0], [1.3, 0.2], [0.4, 0.9]])
    xyz, rotation = placed_in_space(local_xy, seed=6)
    strain = np.array([2e-3, -1e-3, 3e-3])  # εx, εy, γxy in the triangle's plane
    local_u = np.column_stack(
        [
            strain[0] * local_xy[:, 0] + 0.5 * strain[2] * local_xy[:, 1],
            strain[1] * local_xy[:, 1] + 0.5 * strain[2] * local_xy[:, 0],
            np.zeros(3),
        ]
    )
    field = np.zeros((3, 6))
    field[:, :3] = local_u @ rotation.T
    energy = 0.5 * field.ravel() @ element_stiffness(xyz, YOUNG, POISSON, THICKNESS) @ field.ravel()
    area = planar_area(local_xy)
    material = YOUNG / (1 - POISSON**2) * np.array(
        [[1, POISSON, 0], [POISSON, 1, 0], [0, 0, (1 - POISSON) / 2]]
    )
    np.testing.assert_allclose(energy, 0.5 * THICKNESS * area * strain @ material @ strain, rtol=1e-12)


def test_constant_curvature_bending_energy_is_exact():
    local_xy = np.array([[0.0, 0.0], [1.1, -0.3], [0.2, 0.8]])
    xyz, rotation = placed_in_space(local_xy, seed=7)
    wxx, wxy, wyy = 0.02, -0.015, 0.01  # w = ½ wxx x² + wxy x y + ½ wyy y²
    x, y = local_xy[:, 0], local_xy[:, 1]
    w = 0.5 * wxx * x**2 + wxy * x * y + 0.5 * wyy * y**2
    theta_local = np.column_stack([wxy * x + wyy * y, -(wxx * x + wxy * y), np.zeros(3)])
    field = np.zeros((3, 6))
    field[:, :3] = np.column_stack([np.zeros(3), np.zeros(3), w]) @ rotation.T
    field[:, 3:] = theta_local @ rotation.T
    energy = 0.5 * field.ravel() @ element_stiffness(xyz, YOUNG, POISSON, THICKNESS) @ field.ravel()
    area = planar_area(local_xy)
    rigidity = YOUNG * THICKNESS**3 / (12 * (1 - POISSON**2))
    curvature = np.array([-wxx, -wyy, -2 * wxy])
    expected = 0.5 * area * rigidity * (
        curvature[0] ** 2
        + curvature[1] ** 2
        + 2 * POISSON * curvature[0] * curvature[1]
        + 0.5 * (1 - POISSON) * curvature[2] ** 2
    )
    np.testing.assert_allclose(energy, expected, rtol=1e-12)


def test_dkt_rotations_reproduce_any_quadratic_deflection():
    # Along with Kirchhoff's constraints at the vertices and mid-sides, βx = −w,x and
    # βy = −w,y hold everywhere for quadratic w: the element's defining property.
    planar = np.array([[[0.0, 0.0], [2.0, 0.0], [0.7, 1.3]]])
    rng = np.random.default_rng(8)
    c = rng.normal(size=6)
    wx = lambda x, y: c[1] + 2 * c[3] * x + c[4] * y  # noqa: E731
    wy = lambda x, y: c[2] + c[4] * x + 2 * c[5] * y  # noqa: E731
    w = lambda x, y: c[0] + c[1] * x + c[2] * y + c[3] * x * x + c[4] * x * y + c[5] * y * y  # noqa: E731
    dofs = np.concatenate([[w(x, y), wy(x, y), -wx(x, y)] for x, y in planar[0]])
    cx, cy = dkt_rotation_coefficients(planar)
    for xi, eta in rng.uniform(0, 0.5, size=(5, 2)):
        zeta = 1 - xi - eta
        shape = np.array(
            [zeta * (2 * zeta - 1), xi * (2 * xi - 1), eta * (2 * eta - 1),
             4 * xi * eta, 4 * eta * zeta, 4 * xi * zeta]
        )
        point = planar[0].T @ np.array([zeta, xi, eta])
        assert dofs @ cx[0] @ shape == pytest.approx(-wx(*point), abs=1e-13)
        assert dofs @ cy[0] @ shape == pytest.approx(-wy(*point), abs=1e-13)
        curvature = dkt_curvature_matrix(planar, xi, eta)[0] @ dofs
        np.testing.assert_allclose(curvature, [-2 * c[3], -2 * c[5], -2 * c[4]], atol=1e-13)


def test_local_frame_is_the_thesis_frame():
    xyz = random_triangles(6, seed=9)
    rotation, planar, area = local_frames(xyz)
    np.testing.assert_allclose(planar[:, 0], 0.0, atol=0)
    np.testing.assert_allclose(planar[:, 1, 1], 0.0, atol=0)
    assert np.all(planar[:, 1, 0] > 0) and np.all(planar[:, 2, 1] > 0)
    np.testing.assert_allclose(rotation @ rotation.transpose(0, 2, 1), np.broadcast_to(np.eye(3), (6, 3, 3)), atol=1e-14)
    np.testing.assert_allclose(np.linalg.det(rotation), 1.0, rtol=1e-14)
    back = (xyz - xyz[:, :1]) @ rotation.transpose(0, 2, 1)
    np.testing.assert_allclose(back[..., :2], planar, atol=1e-14)
    np.testing.assert_allclose(back[..., 2], 0.0, atol=1e-14)
    np.testing.assert_allclose(area, 0.5 * planar[:, 1, 0] * planar[:, 2, 1], rtol=1e-14)


@settings(max_examples=60, deadline=None)
@given(
    points=arrays(np.float64, (3, 3), elements=st.floats(-10.0, 10.0, allow_nan=False)),
    young=st.floats(1.0, 1e4),
    poisson=st.floats(0.0, 0.45),
    thickness=st.floats(0.01, 1.0),
)
def test_any_reasonable_triangle_is_symmetric_semidefinite_and_rigid_force_free(
    points, young, poisson, thickness
):
    edges = points[[1, 2, 0]] - points
    area = 0.5 * np.linalg.norm(np.cross(edges[0], -edges[2]))
    assume(area > 0.05 * np.max(np.sum(edges**2, axis=1)))
    stiffness = element_stiffness(points, young, poisson, thickness, drilling=3e-3)
    scale = np.abs(stiffness).max()
    reference, asymmetry = transformed_reference(points, young, poisson, thickness)
    assert asymmetry < 1e-12
    assert np.abs(stiffness - reference).max() < 1e-12 * scale
    assert np.linalg.eigvalsh(stiffness).min() > -1e-10 * scale
    assert np.abs(stiffness @ rigid_modes(points)).max() < 1e-10 * scale * max(1.0, np.abs(points).max())
