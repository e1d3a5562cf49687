"""Blinks: the upper lids close over the eyeballs on a fixed schedule (``@blink on|off``)."""

import numpy as np
import pytest

from lipscript import parse
from lipscript.errors import ScriptError
from lipscript.face.parts import eyeball_centre
from lipscript.motion import blink
from lipscript.motion.model import pose
from lipscript.timeline import plan


@pytest.fixture(scope="module")
def columns(face):
    return blink.blink_basis(face)


def test_the_schedule_is_fixed_and_natural():
    starts = blink.blink_starts(20.0)
    np.testing.assert_allclose(starts, [1.9, 5.0, 9.4, 12.0, 17.2])
    # About 16 a minute over a long run; each blink 280 ms, closing faster than opening.
    many = blink.blink_starts(600.0)
    assert 14 <= len(many) / 10 <= 18
    assert blink.CLOSE_S < blink.OPEN_S and blink.CLOSE_S + blink.SHUT_S + blink.OPEN_S == pytest.approx(0.28)
    t = np.arange(0.0, 3.0, 0.001)
    c = blink.closure(t, starts)
    assert c[t < 1.9].max() == 0.0 and c[(t > 1.9 + 0.28)].max() == 0.0
    assert c.max() == 1.0 and np.abs(np.diff(c)).max() < 0.05  # continuous, no jump
    # The weights draw each node's parabola through its open, half-shut and shut places, as
    # a quadratic Bézier curve: both in [0, 1].
    w = blink.weights(np.array([0.0, 0.25, 0.5, 0.75, 1.0]))
    np.testing.assert_allclose(w, [[0, 0], [0.375, 0.0625], [0.5, 0.25], [0.375, 0.5625], [0, 1]])
    assert (blink.weights(c) >= 0).all() and (blink.weights(c) <= 1).all()


def test_the_lids_close_over_the_balls(face, columns):
    """Shut, every upper margin node reaches the risen lower lid and lies on its skin,
    the lower lid rises about its LOWER_LID_RISE, and the eyeballs hide behind the lids (but
    for the corners' last 2.5 mm)."""
    rest = face.rest_positions()
    closed = rest + columns[1]
    assert not columns[:, face.skin.node_count:].any()
    for side in ("left", "right"):
        upper, lower = blink._lids(face.skin, side)
        rise = closed[lower, 1] - rest[lower, 1]
        assert (rise > 0.3 * blink.LOWER_LID_RISE).all() and (rise < 1.2 * blink.LOWER_LID_RISE).all(), rise
        order = np.argsort(closed[lower, 0])
        lower_y = np.interp(closed[upper, 0], closed[lower, 0][order], closed[lower, 1][order])
        # Shut, the upper lid's edge passes just below the lower lid's and lies on the lower
        # lid's skin: seen from the ball's centre, in front of it (the FE solve's corrections
        # may leave it at most 0.1 mm inside), by up to 1.5 mm where it rides over the
        # ball's bulge toward the iris.
        drop = closed[upper, 1] - lower_y
        assert (drop <= blink.CLOSED_ABOVE_LOWER + 0.02).all() and (drop > -0.2).all(), drop
        centre = eyeball_centre(face.vertices[list(face.skin.chains[f"eye.{side}.rim"])])
        triangles = np.asarray(face.skin.triangles)
        lower_lid = triangles[~np.isin(triangles, upper).any(axis=1) & np.isin(triangles, lower).any(axis=1)]
        offset = closed[upper] - centre
        reach = np.linalg.norm(offset, axis=1)
        skin_reach = blink._farthest_hits(offset / reach[:, None], centre, closed[lower_lid])
        assert np.isfinite(skin_reach).all()  # every upper margin node lies over the lower lid
        gap = reach - skin_reach
        assert (gap >= -0.01).all() and (gap <= 0.15).all(), gap
        part = next(p for p in face.parts if p.name == f"eye.{side}")
        shown = _ball_in_front(closed[: face.skin.node_count], face.skin.triangles, part.vertices)
        rim = face.vertices[list(face.skin.chains[f"eye.{side}.rim"])]
        corners = rest[[face.landmarks[f"eye.{side}.inner"], face.landmarks[f"eye.{side}.outer"]]]
        away = np.linalg.norm(shown[:, None, :2] - corners[None, :, :2], axis=2).min(axis=1) > 0.25
        assert away.sum() <= 0.01 * len(part.vertices), (side, away.sum())
        assert np.abs(eyeball_centre(rim)[0]) > 1.0
    # Mirror-symmetric, like the face.
    np.testing.assert_allclose(columns[1][face.mirror] * (-1, 1, 1), columns[1][: face.skin.node_count],
                               atol=1e-9)


@pytest.mark.slow
def test_the_brows_stay_and_the_lids_never_cut_into_the_balls(face, columns):
    """Over a blink sampled every 10 %, the brows (skin above the lids' crease) move at most
    0.05 cm (held: not at all), and every lid triangle stays in front of the drawn ball's
    triangles (sampled inside, and the ball's vertices against the skin over them)."""
    closures = np.linspace(0.0, 1.0, 11)
    nodes = blink.brow_nodes(face)
    rest = face.rest_positions()
    assert len(nodes) > 100 and (rest[nodes, 1] > 6.0).all()  # both brows, above the lids
    assert blink.brow_motion(face, columns, closures) <= 0.05
    assert blink.lid_clearance(face, columns, closures) >= 0.0
    # The measure sees a lid pushed into a ball: the shut lid moved 1 mm toward the centre.
    from lipscript.face.parts import eyeball_centre as centre_of
    upper, _ = blink._lids(face.skin, "right")
    skin = (rest + columns[1])[: face.skin.node_count].copy()
    centre = centre_of(face.vertices[list(face.skin.chains["eye.right.rim"])])
    inward = centre - skin[upper]
    skin[upper] += 0.2 * inward / np.linalg.norm(inward, axis=1)[:, None]
    assert blink.pose_lid_clearance(face, skin) < -0.05


def _ball_in_front(skin, triangles, ball):
    """Ball vertices that no skin triangle covers in front, among those under the eye area."""
    corners = skin[triangles]
    centre = ball.mean(axis=0)
    near = np.linalg.norm(corners.mean(axis=1)[:, :2] - centre[:2], axis=1) < 2.5
    corners = corners[near]
    a = corners[:, 0, :2]
    v0, v1 = corners[:, 1, :2] - a, corners[:, 2, :2] - a
    det = v0[:, 0] * v1[:, 1] - v0[:, 1] * v1[:, 0]
    shown = []
    for p in ball:
        v2 = p[:2] - a
        u = (v2[:, 0] * v1[:, 1] - v2[:, 1] * v1[:, 0]) / det
        w = (v0[:, 0] * v2[:, 1] - v0[:, 1] * v2[:, 0]) / det
        over = (u >= -1e-9) & (w >= -1e-9) & (u + w <= 1 + 1e-9)
        if not over.any():
            shown.append(p)
            continue
        z = corners[over, 0, 2] + u[over] * (corners[over, 1, 2] - corners[over, 0, 2]) \
            + w[over] * (corners[over, 2, 2] - corners[over, 0, 2])
        if p[2] > z.max():
            shown.append(p)
    return np.array(shown).reshape(-1, 3)


@pytest.mark.slow
@pytest.mark.parametrize("view", ["front", "side", "three-quarter"])
def test_no_eyeball_shows_through_the_shut_lids(face, columns, view, benchmark_module):
    """At 1280x720, the eyeball seen (pixels that change when the balls are left out) falls
    with every step of the closure and is none at all shut."""
    counts = benchmark_module("blink").visible_eyeball(face, columns, views=(view,))
    seen = [counts[(view, c)] for c in (0.0, 0.25, 0.5, 0.75, 1.0)]
    assert seen[0] > 500 and all(b < a for a, b in zip(seen, seen[1:]) if a), seen
    assert seen[-1] == 0, seen


def test_the_eyeball_measure_sees_the_open_eye_only(face, columns, benchmark_module):
    """The measure itself, small and front only: the open eyes show; drawn without their
    balls nothing differs from itself."""
    bench = benchmark_module("blink")
    counts = bench.visible_eyeball(face, columns, views=("front",), phases=(0.0, 1.0), size=(320, 180))
    assert counts[("front", 0.0)] > 100
    assert not any(p.name.startswith("eye.") for p in bench.without_eyeballs(face).parts)
    assert len(bench.without_eyeballs(face).parts) == len(face.parts) - 2


def test_blinks_are_on_by_default_and_off_on_request(face, solved):
    text = "@brows off\n_(0.5) a(2.5)\n"  # the blink columns last (no brow column after them)
    on = pose(plan(parse(text, filename="<on>")), solved, "linear")
    assert on.names[-2:] == blink.NAMES
    shut = on.weights_at([2.02])[0][-2:]
    assert shut.sum() > 0.9  # the lids near shut at 2.02 s
    np.testing.assert_array_equal(on.keyframe_weights[:, -2:], 0.0)  # keyframes' own poses open
    again = pose(plan(parse(text, filename="<again>")), solved, "linear")
    np.testing.assert_array_equal(on.weights, again.weights)  # the same frames every time
    off = pose(plan(parse("@blink off\n" + text, filename="<off>")), solved, "linear")
    assert blink.NAMES[0] not in off.names
    np.testing.assert_array_equal(on.weights[:, : off.weights.shape[1]], off.weights)


def test_a_bad_blink_setting_is_a_diagnostic():
    with pytest.raises(ScriptError) as error:
        parse("@blink sometimes\n_(1)\n", filename="b.lips")
    assert str(error.value).startswith("b.lips:1:8: error: unknown blink setting 'sometimes': it is "
                                       "'on' or 'off'")


def test_the_binned_ray_cast_finds_every_crossing_a_full_scan_finds():
    # An independent scan: every ray against every triangle (Moller-Trumbore, as in any
    # text), the farthest crossing kept.
    rng = np.random.default_rng(7)
    centres = rng.normal(size=(300, 3)) * [1.0, 1.0, 0.6] + [0, 0, 1.0]  # some behind z = 0
    corners = centres[:, None, :] + rng.normal(scale=0.25, size=(300, 3, 3))
    rays = rng.normal(size=(2000, 3)) + [0, 0, 0.8]
    rays /= np.linalg.norm(rays, axis=1, keepdims=True)
    origin = np.array([0.02, -0.01, 0.0])
    t = _crossings(rays, origin, corners)
    expected = t.max(axis=1)
    found, which = blink._farthest_hits(rays, origin, corners, which=True)
    assert np.isfinite(expected).sum() > 500  # a real test: many rays cross something
    np.testing.assert_array_equal(np.isfinite(found), np.isfinite(expected))
    np.testing.assert_allclose(found[np.isfinite(found)], expected[np.isfinite(expected)],
                               rtol=0, atol=1e-12)
    named = np.flatnonzero(which >= 0)
    np.testing.assert_allclose(t[named, which[named]], found[named], rtol=0, atol=1e-12)


def _scan(rays, origin, corners):
    """Every ray against every triangle (Moller-Trumbore), the farthest crossing kept."""
    return _crossings(rays, origin, corners).max(axis=1)


def _crossings(rays, origin, corners):
    """(rays, triangles) distances along each ray to each triangle it crosses (Moller-
    Trumbore), -inf where it crosses none."""
    a, e1, e2 = (corners[:, 0], corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    p = np.cross(rays[:, None], e2[None])
    det = np.einsum("ktj,tj->kt", p, e1)
    s = origin - a
    u = np.einsum("ktj,tj->kt", p, s) / det
    q = np.cross(s, e1)
    v = rays @ q.T / det
    t = np.einsum("tj,tj->t", q, e2)[None] / det
    hit = (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 0)
    return np.where(hit, t, -np.inf)


def _random_rays_and_triangles(seed, rays=2000):
    rng = np.random.default_rng(seed)
    centres = rng.normal(size=(300, 3)) * [1.0, 1.0, 0.6] + [0, 0, 1.0]  # some behind z = 0
    corners = centres[:, None, :] + rng.normal(scale=0.25, size=(300, 3, 3))
    directions = rng.normal(size=(rays, 3)) + [0, 0, 0.8]
    return directions / np.linalg.norm(directions, axis=1, keepdims=True), corners


def test_a_few_rays_cast_by_cones_find_every_crossing_a_full_scan_finds():
    origin = np.array([0.02, -0.01, 0.0])
    for seed in range(8):
        rays, corners = _random_rays_and_triangles(seed, rays=blink._CONE_RAYS)
        expected = _scan(rays, origin, corners)
        found = blink._farthest_hits(rays, origin, corners)
        np.testing.assert_array_equal(np.isfinite(found), np.isfinite(expected))
        np.testing.assert_allclose(found[np.isfinite(found)], expected[np.isfinite(expected)],
                                   rtol=0, atol=1e-12)


def test_the_radius_bound_is_never_below_a_crossing():
    rays, corners = _random_rays_and_triangles(3)
    vertices, triangles = corners.reshape(-1, 3), np.arange(900).reshape(300, 3)
    found = _scan(rays, np.zeros(3), corners)
    bound = blink._radius_bound(rays, vertices, triangles)
    crossed = np.isfinite(found)
    assert crossed.sum() > 500
    assert (bound[crossed] >= found[crossed]).all()
    # Triangles all well in front: the bound also tells the rays that meet nothing.
    ahead = corners[(corners[..., 2] > 0.5).all(axis=1)]
    found = _scan(rays, np.zeros(3), ahead)
    bound = blink._radius_bound(rays, ahead.reshape(-1, 3), np.arange(ahead.size // 3).reshape(-1, 3))
    crossed = np.isfinite(found)
    assert crossed.sum() > 200 and (bound[crossed] >= found[crossed]).all()
    assert np.isinf(bound).sum() > 200


@pytest.mark.slow
def test_the_pruned_clearance_check_finds_what_casting_everything_finds(face):
    # The lid nodes moved to their targets, the skin around them not: the lids cut into
    # the balls. Every sample and every ball vertex cast, as the check did before it pruned.
    skin = face.skin
    v = np.asarray(skin.vertices, dtype=float)
    centres = {side: eyeball_centre(v[list(skin.chains[f"eye.{side}.rim"])]) for side in ("left", "right")}
    triangles = np.asarray(skin.triangles)
    bary = np.array([(i, j, 3 - i - j) for i in range(4) for j in range(4) if i + j <= 3]) / 3
    for fraction in (0.5, 1.0):
        nodes, moves = blink.lid_targets(face, fraction)
        positions = v.copy()
        positions[nodes] += moves * 1.3  # past the targets: deeper into the balls
        expected = np.zeros(skin.node_count)
        for side, centre in centres.items():
            part = next(p for p in face.parts if p.name == f"eye.{side}")
            ball = np.asarray(part.vertices)
            points = np.einsum("sk,tkj->tsj", bary, positions[triangles]).reshape(-1, 3) - centre
            distance = np.linalg.norm(points, axis=1)
            radius = blink._ball_radius(face, side, centre, points / distance[:, None], miss=np.nan)
            short = np.where(np.isfinite(radius), 0.01 - (distance - radius), 0.0).reshape(len(triangles), -1)
            for k in range(3):
                np.maximum.at(expected, triangles[:, k], np.maximum(short.max(axis=1), 0.0))
            reach = np.linalg.norm(ball - centre, axis=1)
            skin_distance, hit = blink._farthest_hits((ball - centre) / reach[:, None], centre,
                                                      positions[triangles], which=True)
            short = 0.01 - (skin_distance - reach)
            bad = (hit >= 0) & (short > 0)
            for k in range(3):
                np.maximum.at(expected, triangles[hit[bad], k], short[bad])
        found = blink._node_deficits(face, positions, centres, 0.01)
        assert (expected > 0).sum() > 20
        np.testing.assert_array_equal(found, expected)
