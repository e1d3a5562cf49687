"""Conformation parameters: validation, their effect, smoothness, validity over the range."""

from __future__ import annotations

import numpy as np
import pytest

from lipscript.errors import FaceError
from lipscript.face import PARAMETERS, default_face, mesh_quality
from lipscript.face.quality import mesh_topology


def _valid(face) -> None:
    """The mesh is still a valid, symmetric, outward-facing shell of decent triangles."""
    v, t = face.vertices, face.triangles
    np.testing.assert_array_equal(v[face.mirror], v * (-1.0, 1.0, 1.0))
    topology = mesh_topology(t, face.skin.node_count)
    assert topology.non_manifold_edges == 0 and topology.inconsistent_edges == 0
    p = v[t]
    normals = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    centre = p.mean(axis=1)
    radial = np.column_stack([centre[:, 0], np.zeros(len(t)), centre[:, 2] + 7.8])
    assert np.all(np.einsum("ij,ij->i", normals, radial) > 0.0)
    # Extreme combinations steepen the lips (a small, thick, protruding mouth): the shapes
    # degrade gracefully, never to slivers. The yardstick is the default conformation's own
    # mesh at that resolution: a conformation may cost at most half its smallest angle and
    # double its worst aspect ratio.
    base = default_face(face.source.split(":")[1])  # source is "default:<resolution>"
    reference = mesh_quality(base.vertices, base.triangles)
    quality = mesh_quality(v, t)
    assert quality.min_angle > 0.5 * reference.min_angle
    assert quality.max_aspect_ratio < 2.0 * reference.max_aspect_ratio


@pytest.mark.parametrize("name", sorted(PARAMETERS))
@pytest.mark.parametrize("end", ["low", "high"])
def test_every_parameter_keeps_the_mesh_valid_over_its_range(name, end):
    parameter = PARAMETERS[name]
    face = default_face("coarse", **{name: getattr(parameter, end)})
    _valid(face)
    reference = default_face("coarse")
    assert face.landmarks == reference.landmarks  # same nodes, whatever the conformation
    np.testing.assert_array_equal(face.triangles, reference.triangles)
    np.testing.assert_array_equal(face.fixed, reference.fixed)


def test_all_parameters_at_their_extremes_together():
    low = {name: p.low for name, p in PARAMETERS.items()}
    high = {name: p.high for name, p in PARAMETERS.items()}
    _valid(default_face("coarse", **low))
    _valid(default_face("coarse", **high))


@pytest.mark.parametrize("name", ["mouth_width", "chin_length", "nose_projection", "face_width"])
def test_parameters_change_the_mesh_smoothly(name):
    # A Lipschitz, nearly linear response: halving the step halves the change.
    base = PARAMETERS[name].default
    step = 0.02
    v0 = default_face("coarse").vertices
    d1 = default_face("coarse", **{name: base + step}).vertices - v0
    d2 = default_face("coarse", **{name: base + 2 * step}).vertices - v0
    assert np.abs(d1).max() > 0.0
    assert np.abs(d1).max() <= 1.5 * step  # no node moves much more than the parameter
    np.testing.assert_allclose(d2, 2 * d1, atol=0.1 * np.abs(d1).max() + 1e-12)


@pytest.mark.slow
def test_parameters_do_what_they_say():
    reference = default_face("coarse")
    lm = reference.landmarks
    v0 = reference.vertices

    def moved(**conformation):
        return default_face("coarse", **conformation).vertices

    assert 2 * moved(mouth_width=5.5)[lm["outer.5"], 0] == pytest.approx(5.5, abs=1e-9)
    assert moved(upper_lip_thickness=1.2)[lm["outer.0"], 1] == pytest.approx(1.2, abs=1e-6)
    assert moved(lower_lip_thickness=1.2)[lm["outer.10"], 1] == pytest.approx(-1.2, abs=1e-6)
    menton = reference.skin.chains["face.midline"][-1]
    assert moved(chin_length=4.0)[menton, 1] == pytest.approx(-(0.98 + 4.0), abs=1e-9)
    top = reference.skin.chains["face.midline"][0]
    assert moved(face_height=15.0)[top, 1] - moved(face_height=15.0)[menton, 1] == pytest.approx(15.0, abs=1e-9)
    assert 2 * v0[:, 0].max() == pytest.approx(13.2, abs=0.05)
    assert 2 * moved(face_width=14.5)[:, 0].max() == pytest.approx(14.5, abs=0.05)
    assert 2 * moved(face_width=12.0)[:, 0].max() == pytest.approx(12.0, abs=0.05)
    jaw = [lm[f"jaw.{k}"] for k in range(6)]
    assert np.all(moved(jaw_width=12.0)[jaw[2:], 0] > v0[jaw[2:], 0])
    tip = lm["nose.tip"]
    assert moved(nose_projection=2.8)[tip, 2] == pytest.approx(v0[tip, 2] + 0.5, abs=0.05)
    alar = np.flatnonzero((np.abs(v0[:, 1] - v0[tip, 1]) < 0.4) & (np.abs(v0[:, 0]) > 1.3) & (np.abs(v0[:, 0]) < 1.9))
    assert np.mean(moved(nose_width=4.0)[alar, 2] - v0[alar, 2]) > 0.05
    regions, chains = reference.skin.regions, reference.skin.chains
    vermilion = set(reference.triangles[np.concatenate([regions["lip.upper"], regions["lip.lower"]])].ravel().tolist())
    edges = set(chains["lip.outer"]) | set(chains["lip.upper_inner"]) | set(chains["lip.lower_inner"])
    lips = sorted(vermilion - edges)
    assert np.all(moved(lip_protrusion=0.7)[lips, 2] > v0[lips, 2])
    assert np.mean(moved(lip_protrusion=0.7)[lips, 2] - v0[lips, 2]) > 0.1
    chin = [lm["chin.3"], lm["chin.4"]]
    assert np.all(moved(chin_protrusion=1.1)[chin, 2] > v0[chin, 2] + 0.3)
    cheek = np.flatnonzero((np.abs(np.abs(v0[:, 0]) - 3.6) < 0.4) & (np.abs(v0[:, 1] - 0.7) < 0.4))
    assert np.all(moved(cheek_fullness=2.0)[cheek, 2] > v0[cheek, 2] + 0.2)
    assert np.all(moved(cheek_fullness=0.0)[cheek, 2] < v0[cheek, 2] - 0.2)
    midline = list(reference.skin.chains["face.midline"])
    def tip_height(v):  # the height of the nose's profile, weighted by how far it stands out
        profile = v[midline][(v[midline, 1] > 1.4) & (v[midline, 1] < 4.5)]
        weight = np.clip(profile[:, 2] - profile[:, 2].min(), 0.0, None) ** 4
        return float(np.sum(weight * profile[:, 1]) / np.sum(weight))

    assert tip_height(moved(nose_length=3.05)) < tip_height(v0) < tip_height(moved(nose_length=2.5))


def test_result_is_cached_and_read_only():
    face = default_face("coarse", mouth_width=5.0)
    assert default_face("coarse", mouth_width=5.0) is face
    assert default_face("coarse", mouth_width=5.0000001) is not face
    with pytest.raises(ValueError):
        face.vertices[0, 0] = 1.0
    assert face.conformation["mouth_width"] == 5.0
    assert face.conformation["chin_length"] == PARAMETERS["chin_length"].default


def test_bad_conformation_names_the_parameter():
    with pytest.raises(FaceError) as error:
        default_face("coarse", mouth_wdth=5.0)
    assert str(error.value).startswith("default face: unknown conformation parameter 'mouth_wdth' (known: face_width,")
    with pytest.raises(FaceError) as error:
        default_face("coarse", mouth_width=9.0)
    assert str(error.value) == "default face: conformation parameter 'mouth_width' = 9 cm is out of range [4.2, 5.8]"
    with pytest.raises(FaceError) as error:
        default_face("coarse", chin_length="long")
    assert str(error.value) == "default face: conformation parameter 'chin_length' must be a number, got 'long'"
    with pytest.raises(FaceError) as error:
        default_face("huge")
    assert str(error.value) == "default face: unknown resolution 'huge' (known: coarse, default, fine)"
    with pytest.raises(FaceError) as error:
        default_face("coarse", tongue_support="glued")
    assert str(error.value) == "default face: unknown tongue support 'glued' (known: root, thesis)"


def _conformations():
    from hypothesis import strategies as st

    return st.fixed_dictionaries(
        {name: st.floats(p.low, p.high, allow_nan=False) for name, p in PARAMETERS.items()}
    )


@pytest.mark.slow
def test_any_conformation_in_range_gives_a_valid_face():
    from hypothesis import HealthCheck, given, settings

    @settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
    @given(_conformations())
    def check(conformation):
        _valid(default_face("coarse", **conformation))

    check()
