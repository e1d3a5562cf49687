"""Deformation control (thesis eq. 4 and the minimum-energy solution) against dense references."""

import numpy as np
import pytest

from lipscript.errors import SolverError
from lipscript.fe import ShellModel, Targets
from lipscript.fe.meshes import cylindrical_panel


@pytest.fixture(scope="module")
def model():
    vertices, triangles = cylindrical_panel(3.0, 2.0, 0.9, 5, 4)
    young = np.where(np.arange(40) % 7 == 0, 1000.0, 100.0)  # a few stiff triangles
    return ShellModel(vertices, triangles, 0.1, young, 0.3)


@pytest.fixture(scope="module")
def fixed(model):
    mask = np.zeros((model.node_count, 6), dtype=bool)
    mask[np.isclose(model.vertices[:, 0], 0.0)] = True
    mask[np.isclose(model.vertices[:, 1], 0.0), 2] = True  # crown held in z only
    return mask


TARGETS = ([29, 29, 17, 23, 11], ["u", "w", "v", 2, 1], [0.02, -0.05, 0.03, 0.01, -0.04])


def dense_reference(model, fixed, nodes, dofs, values, method):
    """The thesis's own computation: an explicit inverse of the reduced stiffness."""
    free = np.flatnonzero(~fixed.ravel())
    inverse = np.linalg.inv(model.stiffness().toarray()[np.ix_(free, free)])
    names = {"u": 0, "v": 1, "w": 2}
    targeted = [np.searchsorted(free, 6 * n + names.get(d, d)) for n, d in zip(nodes, dofs)]
    rows = inverse[targeted]  # P, eq. 3
    if method == "min-force":
        forces = rows.T @ np.linalg.solve(rows @ rows.T, values)  # eq. 4
    else:
        forces = np.zeros(free.size)
        forces[targeted] = np.linalg.solve(rows[:, targeted], values)
    field = np.zeros(model.dof_count)
    field[free] = inverse @ forces
    applied = np.zeros(model.dof_count)
    applied[free] = forces
    return field.reshape(-1, 6), applied.reshape(-1, 6)


@pytest.mark.parametrize("method", ["min-force", "min-energy"])
def test_control_matches_dense_reference_and_meets_targets(model, fixed, method):
    result = model.control(*TARGETS, fixed, method=method)
    field, forces = dense_reference(model, fixed, *TARGETS, method)
    scale = np.abs(field).max()
    np.testing.assert_allclose(result.displacement, field, rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(result.forces, forces, rtol=0, atol=1e-8 * np.abs(forces).max())
    names = {"u": 0, "v": 1, "w": 2}
    met = [result.displacement[n, names.get(d, d)] for n, d in zip(*TARGETS[:2])]
    np.testing.assert_allclose(met, TARGETS[2], rtol=0, atol=1e-13)
    assert result.residual < 1e-13
    assert np.all(result.displacement[fixed] == 0.0)
    energy = 0.5 * field.ravel() @ model.stiffness() @ field.ravel()
    assert result.energy == pytest.approx(energy, rel=1e-9)
    # The field is in equilibrium with exactly the reported forces.
    residual = (model.stiffness() @ result.displacement.ravel()).reshape(-1, 6) - result.forces
    assert np.max(np.abs(residual[~fixed])) < 1e-9 * np.abs(result.forces).max()


def test_min_energy_is_the_least_energy_and_acts_only_at_targets(model, fixed):
    force = model.control(*TARGETS, fixed, method="min-force")
    energy = model.control(*TARGETS, fixed, method="min-energy")
    assert energy.energy < force.energy
    loaded = np.argwhere(np.abs(energy.forces) > 0)
    assert sorted(map(tuple, loaded.tolist())) == sorted([(29, 0), (29, 2), (17, 1), (23, 2), (11, 1)])
    # min-force gives the smallest load vector instead.
    assert np.linalg.norm(force.forces) < np.linalg.norm(energy.forces)


@pytest.mark.parametrize("method", ["min-force", "min-energy"])
def test_control_many_equals_separate_solves(model, fixed, method):
    rng = np.random.default_rng(3)
    movable = np.flatnonzero(~fixed[:, :3].any(axis=1))
    sets = []
    for _ in range(6):
        nodes = rng.choice(movable, size=4, replace=False)
        sets.append(Targets(nodes, rng.integers(0, 3, size=4), rng.normal(scale=0.02, size=4)))
    sets.append((np.array([], dtype=int), [], []))  # a rest pose: no targets at all
    together = model.control_many(sets, fixed, method=method)
    assert len(together) == 7
    for targets, result in zip(sets, together):
        alone = model.control(*(targets if isinstance(targets, tuple) else
                                (targets.nodes, targets.dofs, targets.values)), fixed, method=method)
        scale = max(np.abs(alone.displacement).max(), 1e-300)
        np.testing.assert_allclose(result.displacement, alone.displacement, rtol=0, atol=1e-12 * scale)
        assert result.energy == pytest.approx(alone.energy, rel=1e-10, abs=1e-300)
        assert result.residual < 1e-13
    assert together[-1].energy == 0.0 and not together[-1].displacement.any()


def test_repeated_equal_target_is_merged(model, fixed):
    once = model.control([29], ["w"], [0.1], fixed)
    twice = model.control([29, 29], ["w", 2], [0.1, 0.1], fixed)
    np.testing.assert_allclose(twice.displacement, once.displacement, rtol=0, atol=1e-15)


@pytest.mark.parametrize(
    "nodes, dofs, values, message",
    [
        ([3], ["w"], [0.1], "node 3 DOF w is fixed and cannot also be a target"),
        ([29, 29], ["w", "w"], [0.1, 0.2], "node 29 DOF w has two different targets (0.1 and 0.2)"),
        ([30], ["u"], [0.1], "target node 30 is out of range (the model has 30 nodes, 0..29)"),
        ([-1], ["u"], [0.1], "target node -1 is out of range (the model has 30 nodes, 0..29)"),
        ([12], ["v"], [np.nan], "target for node 12 DOF v is not finite (nan)"),
        ([12], [1], [np.inf], "target for node 12 DOF v is not finite (inf)"),
        ([12], ["q"], [0.1], "target on node 12: unknown DOF 'q' (use 0..5 or u, v, w, rx, ry, rz)"),
        ([12], [6], [0.1], "target on node 12: unknown DOF 6 (use 0..5 or u, v, w, rx, ry, rz)"),
        ([12, 13], ["v"], [0.1, 0.2], "nodes, dofs and values differ in length (2, 1, 2)"),
    ],
)
def test_bad_targets_are_named(model, fixed, nodes, dofs, values, message):
    with pytest.raises(SolverError) as error:
        model.control(nodes, dofs, values, fixed)
    assert str(error.value) == message


def test_bad_target_in_a_library_names_its_set(model, fixed):
    sets = [([29], ["w"], [0.1]), ([6], ["u"], [0.1])]
    with pytest.raises(SolverError) as error:
        model.control_many(sets, fixed)
    assert str(error.value) == "target set 1: node 6 DOF u is fixed and cannot also be a target"


def test_unknown_method_is_reported(model, fixed):
    with pytest.raises(SolverError, match=r"^unknown control method 'least-squares'; use 'min-force' or 'min-energy'$"):
        model.control([29], ["w"], [0.1], fixed, method="least-squares")


def near_rigid_insert_targets():
    """A panel with one triangle 1e8 times stiffer than the rest, and targets that stretch it.

    The stiff triangle moves almost rigidly: in its plane it has three DOFs, so prescribing
    u and v at two of its nodes is one constraint too many for the rows of K⁻¹ (P) to stay
    independent in floating point, though K itself is well posed.
    """
    vertices, triangles = cylindrical_panel(3.0, 2.0, 0.9, 4, 4)
    young = np.full(32, 1.0)
    young[31] = 1e8
    model = ShellModel(vertices, triangles, 0.1, young, 0.3)
    fixed = np.zeros((25, 6), dtype=bool)
    fixed[np.isclose(vertices[:, 0], 0.0)] = True
    a, b, _ = triangles[31]
    direction = vertices[b] - vertices[a]
    nodes = [a, a, a, b, b, b]
    dofs = ["u", "v", "w"] * 2
    values = np.concatenate([np.zeros(3), 1e-3 * direction])  # move b away from a
    return model, fixed, (nodes, dofs, values), (a, b)


def test_dependent_targets_are_reported():
    model, fixed, targets, (a, b) = near_rigid_insert_targets()
    with pytest.raises(SolverError) as error:
        model.control(*targets, fixed, method="min-force")
    text = str(error.value)
    assert text.startswith("targets are not independent: node ")
    assert text.endswith(" is determined by the other targets (rank-deficient PPᵀ)")
    assert f"node {a} DOF" in text or f"node {b} DOF" in text


def test_min_energy_stretches_a_stiff_insert_when_asked():
    # EᵀK⁻¹E is a principal block of the positive definite K⁻¹, so for distinct DOFs it is
    # as well conditioned as K: the minimum-energy answer exists and meets the targets, at
    # the price of the stiff triangle's strain energy.
    model, fixed, targets, _ = near_rigid_insert_targets()
    result = model.control(*targets, fixed, method="min-energy")
    assert result.residual < 1e-12
    uniform = ShellModel(model.vertices, model.triangles, 0.1, 1.0, 0.3)
    soft = uniform.control(*targets, fixed, method="min-energy")
    assert result.energy > 1e6 * soft.energy > 0


def test_controlled_fields_hardly_depend_on_the_drilling_factor():
    vertices, triangles = cylindrical_panel(3.0, 2.0, 0.9, 8, 8)
    fixed = np.zeros((vertices.shape[0], 6), dtype=bool)
    fixed[np.isclose(vertices[:, 0], 0.0)] = True
    targets = ([80, 44, 62], ["w", "u", "v"], [0.1, -0.05, 0.03])
    for method, field_tolerance in (("min-energy", 0.006), ("min-force", 0.01)):
        low, high = (
            ShellModel(vertices, triangles, 0.1, 100.0, 0.3, drilling=mu).control(
                *targets, fixed, method=method
            )
            for mu in (1e-3, 1e-2)
        )
        change = np.abs(low.displacement[:, :3] - high.displacement[:, :3]).max()
        assert change < field_tolerance * np.abs(low.displacement[:, :3]).max()
        if method == "min-energy":
            assert high.energy == pytest.approx(low.energy, rel=1e-3)
