"""ShellModel: assembly, the ID array, static solves, and singular systems reported by DOF."""

import numpy as np
import pytest
import scipy.sparse as sp

from lipscript.errors import SolverError
from lipscript.fe import ShellModel, element_stiffness, id_array
from lipscript.fe.factorization import Factorization, NotPositiveDefinite, raise_if_singular
from lipscript.fe.meshes import cylindrical_panel, rectangle_mesh


def curved_model(young=100.0, solver="auto"):
    vertices, triangles = cylindrical_panel(3.0, 2.0, 0.8, 4, 4)
    return ShellModel(vertices, triangles, 0.1, young, 0.3, solver=solver)


def clamped_edge(model):
    fixed = np.zeros((model.node_count, 6), dtype=bool)
    fixed[np.isclose(model.vertices[:, 0], 0.0)] = True
    return fixed


def test_assembly_scatters_element_matrices():
    vertices, triangles = rectangle_mesh(1.0, 1.0, 1, 1)
    young = np.array([10.0, 30.0])
    model = ShellModel(vertices, triangles, 0.1, young, 0.3)
    stiffness = model.stiffness().toarray()
    assert stiffness.shape == (24, 24)
    expected = np.zeros((24, 24))
    for e, tri in enumerate(triangles):
        dofs = (6 * tri[:, None] + np.arange(6)).ravel()
        expected[np.ix_(dofs, dofs)] += element_stiffness(vertices[tri], young[e], 0.3, 0.1)
    np.testing.assert_allclose(stiffness, expected, rtol=0, atol=1e-14 * np.abs(expected).max())
    assert sp.issparse(model.stiffness())


def test_id_array_numbers_free_dofs_node_by_node():
    fixed = np.zeros((3, 6), dtype=bool)
    fixed[0] = True
    fixed[2, [1, 5]] = True
    ids = id_array(fixed)
    assert ids[0].tolist() == [-1] * 6
    assert ids[1].tolist() == [0, 1, 2, 3, 4, 5]
    assert ids[2].tolist() == [6, -1, 7, 8, 9, -1]


@pytest.mark.parametrize("solver", ["cholmod", "superlu"])
def test_solve_satisfies_equilibrium_and_supports(solver):
    model = curved_model(solver=solver)
    fixed = clamped_edge(model)
    rng = np.random.default_rng(0)
    loads = rng.normal(size=(model.node_count, 6))
    displacement = model.solve(loads, fixed)
    assert np.all(displacement[fixed] == 0.0)
    residual = (model.stiffness() @ displacement.ravel()).reshape(-1, 6) - loads
    assert np.max(np.abs(residual[~fixed])) < 1e-10 * np.max(np.abs(loads))


def test_backends_agree_and_factorization_is_cached():
    fixed = clamped_edge(curved_model())
    loads = np.zeros((25, 6))
    loads[24, 2] = 1.0
    cholmod, superlu = curved_model(solver="cholmod"), curved_model(solver="superlu")
    a, b = cholmod.solve(loads, fixed), superlu.solve(loads, fixed)
    np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-12 * np.abs(a).max())
    first = cholmod.factorization(fixed)
    assert cholmod.factorization(fixed.copy()) is first
    assert first[1].backend == "cholmod" and superlu.factorization(fixed)[1].backend == "superlu"


def test_free_shell_names_a_rigid_body_mode():
    model = curved_model()
    fixed = np.zeros((model.node_count, 6), dtype=bool)
    with pytest.raises(SolverError) as error:
        model.solve(np.zeros((model.node_count, 6)), fixed)
    assert str(error.value) == (
        "node 0 DOF u is unrestrained (free rigid-body mode: translation along x of the "
        "25-node connected piece containing node 0); fix more DOFs"
    )


def test_pinned_line_leaves_rotation_about_it_free():
    model = curved_model()
    fixed = np.zeros((model.node_count, 6), dtype=bool)
    line = np.isclose(model.vertices[:, 1], 0.0)  # the crown line, along x
    fixed[line, :3] = True
    with pytest.raises(SolverError) as error:
        model.solve(np.zeros((model.node_count, 6)), fixed)
    assert str(error.value) == (
        "node 0 DOF rx is unrestrained (free rigid-body mode: rotation about an axis parallel "
        "to x of the "
        "25-node connected piece containing node 0); fix more DOFs"
    )


def test_flat_plate_with_free_drilling_is_reported():
    vertices, triangles = rectangle_mesh(1.0, 1.0, 3, 3)
    model = ShellModel(vertices, triangles, 0.01, 10.0, 0.3)
    fixed = np.zeros((16, 6), dtype=bool)
    fixed[:, :5] = True
    with pytest.raises(SolverError) as error:
        model.solve(np.zeros((16, 6)), fixed)
    assert str(error.value) == (
        "node 0 DOF rz is unrestrained (free rigid-body mode: drilling rotation about the "
        "normal of the flat piece of the 16-node connected piece containing node 0); fix more DOFs"
    )


def test_node_outside_every_triangle_is_reported():
    vertices, triangles = cylindrical_panel(3.0, 2.0, 0.8, 4, 4)
    vertices = np.vstack([vertices, [[9.0, 9.0, 9.0]]])
    model = ShellModel(vertices, triangles, 0.1, 100.0, 0.3)
    fixed = clamped_edge(model)
    with pytest.raises(SolverError) as error:
        model.solve(np.zeros((26, 6)), fixed)
    assert str(error.value) == (
        "node 25 DOF u is unrestrained (no element gives it stiffness); 5 more DOFs likewise"
    )


def spring_chain(end_stiffness):
    """Four DOFs joined by unit springs, the last also to ground by ``end_stiffness``."""
    chain = sp.diags([[-1.0] * 3, [1.0, 2.0, 2.0, 1.0 + end_stiffness], [-1.0] * 3], [-1, 0, 1])
    return chain.tocsr()


def test_exactly_singular_matrix_fails_to_factorise():
    for backend in ("cholmod", "superlu"):
        with pytest.raises(NotPositiveDefinite):
            Factorization(spring_chain(0.0), backend)


@pytest.mark.parametrize("backend", ["cholmod", "superlu"])
def test_mechanism_is_named_by_its_dofs(backend):
    # Grounded only by a spring 1e-13 of the others: singular to round-off (node 0, farthest
    # from the ground, moves most).
    chain = spring_chain(1e-13)
    labels = ["node 0 DOF u", "node 1 DOF u", "node 2 DOF u", "node 3 DOF u"]
    with pytest.raises(SolverError) as error:
        raise_if_singular(chain, Factorization(chain, backend), labels)
    assert str(error.value) == (
        "node 0 DOF u is unrestrained (mechanism: a zero-stiffness motion of node 0 DOF u, "
        "node 1 DOF u, node 2 DOF u, node 3 DOF u); fix more DOFs"
    )
    grounded = spring_chain(1e-3)
    raise_if_singular(grounded, Factorization(grounded, backend), labels)


@pytest.mark.parametrize(
    "change, message",
    [
        (lambda v, t: (v, t[:, :2]), "triangles must be an (m, 3) array, got shape (32, 2)"),
        (
            lambda v, t: (v, np.vstack([t, [[0, 1, 99]]])),
            "triangle 32 refers to node(s) outside 0..24: [0, 1, 99]",
        ),
        (
            lambda v, t: (v, np.vstack([t, [[0, 1, 1]]])),
            "triangle 32 (nodes [0, 1, 1]) is degenerate (zero area)",
        ),
        (
            lambda v, t: (np.where(np.arange(25)[:, None] == 3, np.nan, v), t),
            "node 3 has a non-finite position [nan, nan, nan]",
        ),
    ],
)
def test_bad_meshes_are_reported(change, message):
    vertices, triangles = cylindrical_panel(3.0, 2.0, 0.8, 4, 4)
    vertices, triangles = change(vertices, triangles)
    with pytest.raises(SolverError) as error:
        ShellModel(vertices, triangles, 0.1, 100.0, 0.3)
    assert str(error.value) == message


def test_bad_materials_are_reported():
    vertices, triangles = cylindrical_panel(3.0, 2.0, 0.8, 4, 4)
    young = np.full(32, 100.0)
    young[5] = -1.0
    with pytest.raises(SolverError, match=r"^triangle 5: young must be positive and finite, got -1.0$"):
        ShellModel(vertices, triangles, 0.1, young, 0.3)
    with pytest.raises(SolverError, match=r"^young must be one number or one per triangle \(32\), got shape \(31,\)$"):
        ShellModel(vertices, triangles, 0.1, young[:31], 0.3)
    with pytest.raises(SolverError, match=r"^poisson must lie in \(-1, 0.5\), got 0.5$"):
        ShellModel(vertices, triangles, 0.1, 100.0, 0.5)


def test_wrong_shapes_of_loads_and_supports_are_reported():
    model = curved_model()
    with pytest.raises(SolverError, match=r"^fixed must be an \(25, 6\) bool array, got shape \(25, 3\)$"):
        model.solve(np.zeros((25, 6)), np.zeros((25, 3), dtype=bool))
    loads = np.zeros((25, 6))
    loads[4, 2] = np.inf
    with pytest.raises(SolverError, match=r"^load at node 4 DOF w is not finite$"):
        model.solve(loads, clamped_edge(model))


def test_same_inputs_give_identical_fields():
    # Determinism within one process (the same factorisation code on the same machine), so
    # exact; nothing here is compared with another machine's numbers.
    fixed = clamped_edge(curved_model())
    first = curved_model().control([24, 19], ["w", "u"], [0.1, -0.05], fixed)
    second = curved_model().control([24, 19], ["w", "u"], [0.1, -0.05], fixed)
    assert first.displacement.tobytes() == second.displacement.tobytes()


def test_same_loads_give_identical_displacements():
    fixed = clamped_edge(curved_model())
    loads = np.zeros((25, 6))
    loads[24, 2] = 1.0
    assert curved_model().solve(loads, fixed).tobytes() == curved_model().solve(loads, fixed).tobytes()
