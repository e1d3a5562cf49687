"""The jaw: the mandible's rigid motion about the temporomandibular axis, prescribed on the
skin it carries, with the lower teeth, the gum and the tongue riding it; the chord's
linearisation error; the jaw in viseme files."""

import re

import numpy as np
import pytest

from lipscript.errors import VisemeError
from lipscript.face.jaw import INCISOR_RADIUS
from lipscript.viseme import load_viseme, pose_constraints
from lipscript.viseme.solve import solve_pose


def test_the_mandible_turns_about_an_axis_behind_the_incisors(face):
    jaw = face.jaw
    offset = jaw.incisor - jaw.pivot
    assert np.linalg.norm(offset) == pytest.approx(INCISOR_RADIUS)
    np.testing.assert_array_equal(jaw.axis, [1.0, 0.0, 0.0])
    # PHONETICS.md: 1 mm of incisor opening is about 0.6 degrees.
    assert jaw.angle_for_opening(0.1) == pytest.approx(0.6, abs=0.02)
    for opening in (0.3, 1.0, 1.8):
        assert jaw.opening(jaw.angle_for_opening(opening)) == pytest.approx(opening, abs=1e-12)
    # An opening turns the chin down and back; the motion is an exact rotation (distances
    # between carried points are kept), with x untouched.
    points = face.vertices[jaw.nodes]
    moved = points + jaw.motion(points, 9.0)
    assert (moved[:, 1] < points[:, 1]).all() and (moved[:, 2] < points[:, 2]).all()
    pairs = np.random.default_rng(0).integers(0, len(points), (200, 2))
    np.testing.assert_allclose(np.linalg.norm(moved[pairs[:, 0]] - moved[pairs[:, 1]], axis=1),
                               np.linalg.norm(points[pairs[:, 0]] - points[pairs[:, 1]], axis=1), atol=1e-12)
    np.testing.assert_array_equal(moved[:, 0], points[:, 0])
    # The glide is a forward translation on top.
    np.testing.assert_allclose(jaw.motion(points, 3.0, 0.1) - jaw.motion(points, 3.0), [[0, 0, 0.1]] * len(points))


def test_the_carried_skin_is_the_chin_and_the_lower_rim(face):
    jaw = face.jaw
    v = face.vertices
    assert set(np.flatnonzero(jaw.shares == 1.0)) >= set()  # shares are 0 < s <= 1
    assert (jaw.shares > 0).all() and (jaw.shares <= 1).all()
    block = jaw.nodes[jaw.shares == 1.0]
    chin = face.landmarks
    # The chin's landmarks below the sulcus ride the jaw whole; the lips do not.
    assert {chin[f"chin.{k}"] for k in range(2, 6)} <= set(block.tolist())
    lips = set(face.skin.chains["lip.outer"]) | set(face.skin.chains["lip.lower_inner"])
    assert not lips & set(jaw.nodes.tolist())
    # Released: rim nodes held in z only, below the mouth, each carried; nothing above the
    # mandible is carried, and the rim's share falls to 0 toward the ears.
    rim = set(face.skin.chains["face.boundary"])
    assert set(jaw.released.tolist()) <= rim & set(jaw.nodes.tolist())
    assert face.fixed[jaw.released, 2].all() and not face.fixed[jaw.released, :2].any()
    assert v[jaw.nodes, 1].max() < v[chin["outer.5"], 1]
    shares = dict(zip(jaw.nodes.tolist(), jaw.shares))
    far = [n for n in jaw.released if abs(v[n, 0]) > 4.0]
    assert all(shares[n] < 0.5 for n in far)
    # Anchors (the angle is read from them) are mirror-symmetric and ride the jaw whole.
    assert set(face.mirror[jaw.anchors].tolist()) == set(jaw.anchors.tolist())
    assert all(shares[n] == 1.0 for n in jaw.anchors)


def test_a_viseme_jaw_is_a_rigid_turn_of_the_chin_the_teeth_and_the_tongue(face, solved):
    for name, angle in (("aa", 7.0), ("oh", 6.0), ("ou", 3.0)):
        field = solved.displacement(name)
        rest = face.rest_positions()
        skin = field[: face.skin.node_count]
        assert face.jaw.angle_of(skin) == pytest.approx(angle, abs=1e-9)
        block = face.jaw.nodes[face.jaw.shares == 1.0]
        np.testing.assert_allclose(skin[block], face.jaw.motion(rest[block], angle), atol=1e-12)
        # The tongue's root rides the jaw; the lower teeth and gum follow it exactly.
        np.testing.assert_allclose(field[face.jaw.reference], face.jaw.motion(rest[face.jaw.reference], angle),
                                   atol=1e-12)
        for part in face.parts:
            if part.name in ("teeth.lower", "gum.lower"):
                moved = part.binding @ field
                np.testing.assert_allclose(moved, face.jaw.motion(part.vertices, angle), atol=1e-9)


def test_the_chin_has_no_skirt_in_profile(face, solved):
    """The head's band under the chin turns with the mandible (a plate), instead of hanging
    from the rim: behind every stretch of rim the jaw carries whole, each band vertex moves
    as the jaw moves it, by the band's weight (1 at the rim, falling to 0 where the band
    lands on the head, which stays with the skull: the skin under the chin stretches to
    the throat)."""
    from lipscript.face.head import STRIPS_PER_NODE

    head = next(p for p in face.parts if p.name == "head")
    field = solved.displacement("aa")
    moved = head.binding @ field
    loop = np.asarray(face.skin.chains["face.boundary"])
    shares = dict(zip(face.jaw.nodes.tolist(), face.jaw.shares))
    # The mesh: rings of strips (STRIPS_PER_NODE per rim edge) from the rim, the pole
    # behind the head, then the closing cone (copies of the rim's ring and its apex).
    count = STRIPS_PER_NODE * len(loop)
    rings = (len(head.vertices) - 2) // count - 1
    assert rings * count + count + 2 == len(head.vertices)
    grid = rings * count
    strip = np.arange(grid) % count
    first, second = loop[strip // STRIPS_PER_NODE], loop[(strip // STRIPS_PER_NODE + 1) % len(loop)]
    t = (strip % STRIPS_PER_NODE / STRIPS_PER_NODE)[:, None]
    # Each vertex's weight (a jaw's affine follow sums to 1, its turn about the rim to 0).
    weight = np.asarray(head.binding.sum(axis=1)).ravel()[:grid].reshape(rings, count)
    np.testing.assert_allclose(weight, weight[:, :1] * np.ones(count), atol=1e-12)
    weight = weight[:, 0]
    assert weight[0] == pytest.approx(1.0, abs=1e-12)
    assert np.all(np.diff(weight) <= 1e-12) and 0.0 < weight[1] < 1.0
    landed = np.flatnonzero(weight < 1e-12)
    assert 2 < landed[0] < 12
    w = np.repeat(weight, count)[:, None]

    def carried(nodes):
        return np.array([shares.get(int(n), 0.0) for n in nodes])

    whole = (carried(first) == 1.0) & (carried(second) == 1.0)
    assert whole.sum() > 2 * rings
    np.testing.assert_allclose(moved[:grid][whole], w[whole] * face.jaw.motion(head.vertices[:grid][whole], 7.0),
                               atol=1e-9)
    # Where the jaw carries nothing the band stays with its rim (fixed above the mandible).
    none = np.array([int(a) not in shares and int(b) not in shares for a, b in zip(first, second)])
    at_rim = (1 - t) * field[first] + t * field[second]
    np.testing.assert_allclose(moved[:grid][none], (w * at_rim)[none], atol=1e-12)
    # Past the band the head is rigid with the skull; the cone's ring is the rim's.
    assert np.all(moved[landed[0] * count:grid] == 0.0) and np.all(moved[grid:grid + 1] == 0.0)
    np.testing.assert_array_equal(moved[grid + 1:grid + 1 + count], moved[:count])
    assert np.all(moved[-1] == 0.0)


def test_the_chord_is_exact_at_the_pose_and_within_a_pixel_between(face):
    """The jaw's column is the chord of its rotation: exact at the pose; half-way through a
    blend with the rest pose it is off the arc by r (1 − cos(θ/2)) ≤ r θ²/8 (0.4 mm at 10
    degrees at the chin, 10.7 cm from the axis) — a quarter of the tangent form's error at the
    pose itself (r θ²/2)."""
    jaw = face.jaw
    chin = face.vertices[face.landmarks["chin.5"]][None]
    radius = np.linalg.norm((chin - jaw.pivot)[0, 1:])
    for angle in (6.0, 10.0):
        theta = np.radians(angle)
        half_chord = 0.5 * jaw.motion(chin, angle)
        on_arc = jaw.motion(chin, angle / 2)
        error = np.linalg.norm(half_chord - on_arc)
        assert error == pytest.approx(radius * (1 - np.cos(theta / 2)), rel=1e-9)
        assert error <= radius * theta**2 / 8
        offset = chin[0] - jaw.pivot
        tangent = theta * np.cross(jaw.axis, offset)
        tangent_error = np.linalg.norm(tangent - jaw.motion(chin, angle)[0])
        assert tangent_error > 3.9 * error
    assert radius * np.radians(10.0) ** 2 / 8 < 0.045


def _write(tmp_path, jaw_text):
    path = tmp_path / "aa.yaml"
    path.write_text("name: aa\nphonemes: [AA]\ndescription: test\nsource: chosen\n"
                    f"method: min-energy\n{jaw_text}\nstages:\n  outer:\n    outer.0: [~, 0.1, ~]\n")
    return path


def test_a_jaw_given_as_an_incisor_opening(face, tmp_path):
    viseme = load_viseme(_write(tmp_path, "jaw: {opening: 1.0}"))
    targets = pose_constraints(viseme, None, face)
    assert targets["jaw"].angle == pytest.approx(face.jaw.angle_for_opening(1.0))
    field, _, residual, _ = solve_pose(face, viseme)
    assert residual < 1e-9
    # The lower incisors' edge, carried as the lower teeth are, drops 1 cm.
    edge = face.jaw.follow(face.jaw.incisor[None], face.node_count) @ field[:, :3]
    assert -edge[0, 1] == pytest.approx(1.0, abs=1e-9)
    # The upper lip target is relative to the skull, a lower-lip target to the jaw.
    assert field[face.landmarks["outer.0"], 1] == pytest.approx(0.1, abs=1e-9)


@pytest.mark.parametrize("jaw_text, message", [
    ("jaw: {angle: 5, opening: 1}", "jaw: give the jaw's rotation as exactly one of 'angle' (degrees) or "
                                     "'opening' (cm of lower-incisor drop), not both"),
    ("jaw: {glide: 0.1}", "jaw: give the jaw's rotation as exactly one of 'angle' (degrees) or "
                          "'opening' (cm of lower-incisor drop)"),
    ("jaw: {angle: 40}", "jaw.angle: 40 degrees is out of range [-3, 25]"),
    ("jaw: {angle: up}", "jaw.angle: expected a number (cm) or ~ (free), got the text 'up'"),
    ("jaw: {angel: 5}", "jaw.angel: unknown jaw key 'angel' (did you mean 'angle'?); expected one of "
                        "angle, opening, glide"),
    ("jaw: 5", "jaw: expected a mapping, got int 5"),
])
def test_jaw_errors_name_the_file_and_the_key(tmp_path, jaw_text, message):
    path = _write(tmp_path, jaw_text)
    with pytest.raises(VisemeError) as error:
        load_viseme(path)
    assert re.fullmatch(rf"{re.escape(str(path))}:\d+:\d+: error: {re.escape(message)}",
                        str(error.value))


def test_a_state_may_turn_the_jaw_its_own_way(solved, face):
    assert face.jaw.angle_of(solved.displacement("p", "start")[: face.skin.node_count]) == pytest.approx(2.0)
    assert face.jaw.angle_of(solved.displacement("p", "end")[: face.skin.node_count]) == pytest.approx(2.5)


def test_a_jawless_pose_keeps_the_rims_z_support(face, tmp_path):
    viseme = load_viseme(_write(tmp_path, ""))
    targets = pose_constraints(viseme, None, face)
    assert targets["jaw"] is None
    field, _, _, _ = solve_pose(face, viseme)
    assert not field[face.jaw.released, 2].any()
    assert not field[face.skin.node_count:].any()  # the tongue stays
