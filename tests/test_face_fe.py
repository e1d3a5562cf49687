"""The default face with the FE engine: supports (thesis §3.2.1), the thesis's /o/, the tongue."""

from __future__ import annotations

import numpy as np
import pytest

from lipscript.errors import SolverError
from lipscript.face import default_face
from lipscript.fe import ShellModel

# The thesis's /o/ (THESIS-NOTES.md §4), right half, cm; None = a direction not given.
N = None
O_OUTER = [(0, 0.02, 0.23), (-0.0001, -0.007, 0.23), (-0.08, -0.07, 0.23), (-0.17, -0.2, 0.2),
           (-0.32, -0.33, 0.2), (-0.48, -0.48, 0.2), (-0.33, -0.61, 0.04), (-0.25, -0.74, -0.06),
           (-0.14, -0.86, -0.13), (-0.08, -0.97, -0.08), (0, -0.98, -0.08)]
O_INNER = [(N, N, 0.27), (N, 0.01, 0.24), (-0.02, 0, N), (-0.17, -0.18, N), (N, -0.25, 0.35),
           (-0.36, -0.31, N), (N, N, 0.19), (-0.82, -0.48, 0.62), (N, N, 0.11), (N, -0.96, 0.023),
           (N, -1, 0.028), (N, -0.98, -0.02)]
O_CHIN = [(N, -0.89, N), (N, N, -0.08), (N, N, -0.1), (N, N, -0.14), (N, N, -0.27), (N, N, -0.41)]
O_FACE = [(-0.05, N, N)] * 6


def thesis_o_targets(face):
    """{(node, dof): value} of the thesis's four /o/ stages, mirrored to the -X half."""
    stages = [("outer", O_OUTER), ("inner", O_INNER), ("chin", O_CHIN), ("jaw", O_FACE)]
    targets = {}
    for prefix, rows in stages:
        for k, row in enumerate(rows):
            node = face.landmarks[f"{prefix}.{k}"]
            for dof, value in enumerate(row):
                if value is None:
                    continue
                targets[(node, dof)] = value
                targets[(int(face.mirror[node]), dof)] = -value if dof == 0 else value
    return targets


def largest_target(targets):
    """The longest prescribed translation of any one node, cm (a free direction counts 0)."""
    vectors = {}
    for (node, dof), value in targets.items():
        vectors.setdefault(node, np.zeros(3))[dof] = value
    return max(np.linalg.norm(vector) for vector in vectors.values())


def skin_model(face):
    return ShellModel(face.vertices, face.triangles, face.thickness, face.young, face.poisson)


@pytest.fixture(scope="module", params=["coarse", "default"])
def solved_o(request):
    face = default_face(request.param)
    targets = thesis_o_targets(face)
    nodes = [key[0] for key in targets]
    dofs = [key[1] for key in targets]
    result = skin_model(face).control(nodes, dofs, list(targets.values()), face.fixed)
    return face, targets, result


def test_supports_follow_the_thesis():
    face = default_face("coarse")
    v, fixed, chains, lm = face.vertices, face.fixed, face.skin.chains, face.landmarks
    boundary = np.array(chains["face.boundary"])
    rims = np.array(chains["eye.left.rim"] + chains["eye.right.rim"])
    # (a) eyeball rims, nose bridge and the back rim above the mandible: all six DOFs.
    assert fixed[rims].all()
    eye_line = v[lm["eye.right.inner"], 1]
    bridge = np.flatnonzero((np.abs(v[:, 0]) < 0.5) & (np.abs(v[:, 1] - eye_line) < 0.5))
    assert len(bridge) and fixed[bridge].all()
    high = boundary[v[boundary, 1] > 2.0]
    low = boundary[v[boundary, 1] < 1.0]
    assert fixed[high].all()
    # (b) the back rim below the mandible: Z only.
    assert fixed[low, 2].all() and not fixed[low][:, [0, 1, 3, 4, 5]].any()
    # (c) the eye corners: X, Y, Z.
    for side in ("left", "right"):
        for corner in ("inner", "outer"):
            assert fixed[lm[f"eye.{side}.{corner}"], :3].all()
    # The upper face is held in Z (no bulging), the eyelids are not.
    forehead = np.flatnonzero(v[:, 1] > 6.5)
    assert fixed[forehead, 2].all()
    rim_nodes = set(rims.tolist())
    lids = [i for i in range(face.skin.node_count)
            if i not in rim_nodes and np.min(np.linalg.norm(v[rims] - v[i], axis=1)) < 0.5]
    assert lids and not fixed[lids].any()
    # The mouth, chin and jaw are free to move (the jaw outline only in Z).
    free = [lm[f"outer.{k}"] for k in range(11)] + [lm[f"inner.{k}"] for k in range(12)]
    free += [lm[f"chin.{k}"] for k in range(6)]
    assert not fixed[free].any()
    assert not fixed[[lm[f"jaw.{k}"] for k in range(6)], 0].any()


@pytest.mark.parametrize("resolution", ["coarse", "default"])
def test_supports_make_the_stiffness_non_singular(resolution):
    face = default_face(resolution)
    model = skin_model(face)
    model.factorization(face.fixed)  # raises SolverError naming a DOF if singular
    loads = np.zeros((face.skin.node_count, 6))
    loads[face.landmarks["chin.2"], 1] = -1.0
    displacement = model.solve(loads, face.fixed)
    free = ~face.fixed.ravel()
    stiffness = model.stiffness()
    residual = (stiffness @ displacement.ravel() - loads.ravel())[free]
    assert np.abs(residual).max() < 1e-9 * np.abs(loads).max()
    assert displacement[face.landmarks["chin.2"], 1] < 0.0
    assert np.all(displacement[face.fixed] == 0.0)


def test_without_supports_the_stiffness_is_singular():
    face = default_face("coarse")
    with pytest.raises(SolverError):
        skin_model(face).factorization(np.zeros_like(face.fixed))


def test_thesis_o_meets_every_target(solved_o):
    face, targets, result = solved_o
    d = result.displacement
    achieved = np.array([d[node, dof] for node, dof in targets])
    np.testing.assert_allclose(achieved, list(targets.values()), atol=1e-9)
    assert result.residual < 1e-9
    # The nose tip, the thesis's reference point, barely moves: an order of magnitude less
    # than the largest target.
    assert np.linalg.norm(d[face.landmarks["nose.tip"], :3]) < 0.1 * largest_target(targets)
    # Mirror-symmetric response to mirrored targets.
    np.testing.assert_allclose(d[face.mirror, :3] * (-1.0, 1.0, 1.0), d[:, :3], atol=1e-7)


def test_thesis_o_opens_and_rounds_the_mouth_without_spikes(solved_o):
    face, targets, result = solved_o
    v, lm = face.vertices, face.landmarks
    moved = v + result.displacement[:, :3]
    opening = moved[lm["inner.0"], 1] - moved[lm["inner.11"], 1]
    width = 2 * moved[lm["outer.5"], 0]
    assert opening == pytest.approx(1.0, abs=0.05)  # the thesis: lower lip down ~1 cm
    assert width == pytest.approx(4.9 - 0.96, abs=1e-6)  # corners in by 0.48 each
    assert moved[lm["outer.0"], 2] - v[lm["outer.0"], 2] == pytest.approx(0.23)  # protrusion
    # No spike: nothing moves much further than the largest target (the soft lower cheeks
    # fall in as the lips round: with the cheek lying back over the molars, as the mouth's
    # wrap round the dental arch fades into it, 1.60 times as far on the coarse mesh and
    # 1.17 on the default one; "much further" is 1.7 times) ...
    magnitude = np.linalg.norm(result.displacement[:, :3], axis=1)
    assert magnitude.max() < 1.7 * largest_target(targets)
    # ... the upper face stays put ...
    assert magnitude[v[:, 1] > 4.0].max() < 0.25
    # ... and at most the two triangles at each inner mouth corner turn over: the thesis's
    # inner corner moves 0.34 cm further in than the outer corner 0.3 cm beside it.
    t = face.triangles
    rest = np.cross(v[t[:, 1]] - v[t[:, 0]], v[t[:, 2]] - v[t[:, 0]])
    after = np.cross(moved[t[:, 1]] - moved[t[:, 0]], moved[t[:, 2]] - moved[t[:, 0]])
    turned = np.flatnonzero(np.einsum("ij,ij->i", rest, after) < 0.0)
    assert len(turned) <= 4
    corners = {lm["inner.7"], int(face.mirror[lm["inner.7"]])}
    near = [np.min(np.linalg.norm(v[t[i]].mean(axis=0) - v[list(corners)], axis=1)) for i in turned]
    assert all(distance < 0.6 for distance in near), near


def test_thesis_o_on_a_conformed_face():
    face = default_face("coarse", mouth_width=5.3, chin_length=3.8, cheek_fullness=1.6)
    targets = thesis_o_targets(face)
    result = skin_model(face).control([k[0] for k in targets], [k[1] for k in targets],
                                      list(targets.values()), face.fixed)
    assert result.residual < 1e-9
    assert np.linalg.norm(result.displacement[:, :3], axis=1).max() < 2.0


@pytest.mark.parametrize("support", ["root", "thesis"])
def test_tongue_stiffness_is_non_singular(support):
    tongue = default_face("coarse", tongue_support=support).tongue
    model = ShellModel(tongue.vertices, tongue.triangles, tongue.thickness, tongue.young, tongue.poisson)
    model.factorization(tongue.fixed)


def test_tongue_tip_rises_and_advances_for_l():
    tongue = default_face("coarse").tongue
    model = ShellModel(tongue.vertices, tongue.triangles, tongue.thickness, tongue.young, tongue.poisson)
    tip, blade = tongue.landmarks["tongue.tip"], tongue.landmarks["tongue.blade"]
    result = model.control([tip, tip], ["v", "w"], [1.0, 0.3], tongue.fixed)
    d = result.displacement
    assert d[tip, 1] == pytest.approx(1.0) and d[tip, 2] == pytest.approx(0.3)
    assert 0.3 < d[blade, 1] < 1.0  # the blade follows, less: the tongue bends
    assert np.abs(d[:, :3]).max() < 1.2
    root = tongue.fixed.all(axis=1)
    assert root.any() and np.all(d[root] == 0.0)


def test_thesis_tongue_support_holds_every_node_vertically():
    tongue = default_face("coarse", tongue_support="thesis").tongue
    assert tongue.fixed[:, 1].all()
    top = np.argmax(tongue.vertices[:, 1])
    bottom = np.argmin(tongue.vertices[:, 1])
    assert tongue.fixed[[top, bottom], :3].all()
    model = ShellModel(tongue.vertices, tongue.triangles, tongue.thickness, tongue.young, tongue.poisson)
    with pytest.raises(SolverError, match="fixed"):
        model.control([tongue.landmarks["tongue.tip"]], ["v"], [1.0], tongue.fixed)


@pytest.mark.parametrize("resolution", ["coarse", pytest.param("default", marks=pytest.mark.slow)])
def test_thesis_o_with_the_least_energy_method(resolution):
    """The thesis's /o/ numbers, literally, solved with min-energy: every target met, the
    same target-fixed opening and width as eq. 4's, at a fraction of its strain energy and
    with nothing moving further than the largest target (the library's oh differs: its own
    numbers, docs/visemes.md)."""
    face = default_face(resolution)
    targets = thesis_o_targets(face)
    nodes, dofs = [k[0] for k in targets], [k[1] for k in targets]
    model = skin_model(face)
    energy = model.control(nodes, dofs, list(targets.values()), face.fixed, method="min-energy")
    force = model.control(nodes, dofs, list(targets.values()), face.fixed, method="min-force")
    d = energy.displacement
    np.testing.assert_allclose([d[n, k] for n, k in targets], list(targets.values()), atol=1e-9)
    v, lm = face.vertices, face.landmarks
    moved = v + d[:, :3]
    assert moved[lm["inner.0"], 1] - moved[lm["inner.11"], 1] == pytest.approx(1.0, abs=0.05)
    assert 2 * moved[lm["outer.5"], 0] == pytest.approx(4.9 - 0.96, abs=1e-6)
    assert energy.energy < 0.1 * force.energy
    assert np.linalg.norm(d[:, :3], axis=1).max() <= largest_target(targets) + 1e-9
