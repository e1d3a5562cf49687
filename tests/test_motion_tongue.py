"""Tongue targets in running speech (docs/motion.md "Tongue targets"): every th brings the
tongue's tip to the upper incisal edge and every l to the ridge behind the upper incisors, in
sentences at 165 words a minute, without the tongue entering the teeth."""

from __future__ import annotations

import numpy as np
import pytest

import lipscript
from lipscript.compiler import plan, resolve_face, solve
from lipscript.face.contact import Contacts
from lipscript.motion import pose
from lipscript.motion.basis import library_basis
from lipscript.motion.measures import (LipProbe, incisal_edge, phone_frames, tongue_ridge,
                                       tongue_tip)
from lipscript.motion.tongue_targets import TongueTargets, controlled_dofs

#: Quoted words at 165 wpm: the issue's words, and sentences with th and l next to open
#: and close vowels, after a pause and before one.
SENTENCES = ('"thank you"', '"the bath"', '"Hello, Lily"', '"thank"', '"the"', '"bath"',
             '"Hello"', '"with the lather"', '"I think the little lamb is there."')
FPS = 30


@pytest.fixture(scope="module")
def face_and_library():
    face = resolve_face()
    return face, solve(face)


@pytest.fixture(scope="module")
def contacts(face_and_library):
    return Contacts(face_and_library[0])


def _motion(face_and_library, text, interpolation="speech"):
    script = lipscript.parse(f"@fps {FPS}\n@rate 165wpm\n{text}\n", filename="<test>")
    timeline = plan(script)
    return timeline, pose(timeline, face_and_library[1], interpolation)


@pytest.fixture(scope="module")
def frames(face_and_library):
    """Per sentence: (timeline, (F, N, 3) positions of its 30 fps frames, (F,) openings)."""
    face = face_and_library[0]
    out = {}
    for text in SENTENCES:
        timeline, motion = _motion(face_and_library, text)
        positions = np.array(list(motion.positions()))
        opening = LipProbe(face, motion.basis).shapes(motion.weights)["opening"]
        out[text] = (timeline, positions, opening)
    return out


@pytest.mark.slow
@pytest.mark.parametrize("text", SENTENCES)
def test_every_th_brings_its_tip_to_the_upper_incisal_edge(face_and_library, frames, text):
    face = face_and_library[0]
    timeline, positions, _ = frames[text]
    _, thickness = incisal_edge(face)
    tip = tongue_tip(face, positions)  # (F, 2) forward, up of the upper incisal edge
    for indices in phone_frames(timeline, "TH", len(positions)):
        forward, up = tip[indices].T
        # Within 0.15 cm of the edge's plane, and not behind the incisors' back.
        held = (np.abs(up) <= 0.15) & (forward >= -thickness)
        assert held.any(), (text, indices, tip[indices])


@pytest.mark.slow
@pytest.mark.parametrize("text", SENTENCES)
def test_every_l_brings_its_tip_to_the_ridge_and_shows_it(face_and_library, frames,
                                                           contacts, text):
    face = face_and_library[0]
    timeline, positions, opening = frames[text]
    tip = positions[:, face.skin.node_count + face.tongue.landmarks["tongue.tip"]]
    distance = np.linalg.norm(tip - tongue_ridge(face), axis=1)
    for indices in phone_frames(timeline, "ll", len(positions)):
        assert distance[indices].min() <= 0.2, (text, indices, distance[indices])
        for f in indices:
            if distance[f] <= 0.2 and opening[f] >= 0.5:
                assert contacts.tongue_tip_visible(positions[f]), (text, f)


@pytest.mark.slow
@pytest.mark.parametrize("text", SENTENCES)
def test_no_frame_of_the_targets_interpenetrates(frames, contacts, text):
    _, positions, _ = frames[text]
    worst = {}
    for p in positions:
        for pair, depth in contacts.penetration(p).items():
            worst[pair] = max(worst.get(pair, 0.0), depth)
    assert max(worst.values()) <= 0.02, worst


def test_the_poses_alone_meet_the_goals(face_and_library, contacts):
    face, library = face_and_library
    _, thickness = incisal_edge(face)
    th = library.positions("th")
    forward, up = tongue_tip(face, th)[0]
    assert abs(up) <= 0.15 and forward >= -thickness
    assert contacts.tongue_tip_visible(th)
    l_pose = library.positions("l")
    tip = l_pose[face.skin.node_count + face.tongue.landmarks["tongue.tip"]]
    assert np.linalg.norm(tip - tongue_ridge(face)) <= 0.2
    assert contacts.tongue_tip_visible(l_pose)
    for positions in (th, l_pose):
        assert max(contacts.penetration(positions).values()) <= 0.02


def test_the_l_tongue_is_shaped_as_an_l(face_and_library):
    # Tip raised above the rest of the tongue's front, the blade scooped below the line
    # from the tip to the body, the sides lower than the midline behind the tip: not a
    # tent (a raised ridge with the tip hanging from it, as the old l was).
    face, library = face_and_library
    tongue = library.positions("l")[face.skin.node_count:]
    marks = face.tongue.landmarks
    tip, blade, dorsum = (tongue[marks[n]] for n in ("tongue.tip", "tongue.blade", "tongue.dorsum"))
    front = np.linalg.norm(face.tongue.vertices - face.tongue.vertices[marks["tongue.tip"]],
                           axis=1) < 1.5
    assert tip[1] >= tongue[front, 1].max() - 0.01  # the tip's front is rounded, 0.1 mm flat
    share = (blade[2] - dorsum[2]) / (tip[2] - dorsum[2])
    assert blade[1] < dorsum[1] + share * (tip[1] - dorsum[1]) - 0.05
    assert tongue[marks["tongue.side"], 1] < blade[1] - 0.1
    assert tongue[marks["tongue.tip_side"], 1] < tip[1]


def test_the_th_tip_is_broad(face_and_library):
    # The tip's front edge lies under the upper incisal edge out to the tip's sides, not a
    # point rising from a slope.
    face, library = face_and_library
    tongue = library.positions("th")[face.skin.node_count:]
    marks = face.tongue.landmarks
    tip, side = tongue[marks["tongue.tip"]], tongue[marks["tongue.tip_side"]]
    assert abs(side[0]) >= 0.2 and abs(side[1] - tip[1]) <= 0.05


def test_the_target_columns_move_their_coordinates_as_the_identity(face_and_library):
    face, library = face_and_library
    targets = TongueTargets(face, library_basis(library))
    nodes, axes = controlled_dofs(face.tongue)
    moved = targets.columns[:, face.skin.node_count + nodes, axes]
    assert np.allclose(moved, np.eye(len(nodes)), atol=1e-6)
    # The root (clamped, carrying the jaw's reference) and the skin never move.
    root = face.skin.node_count + np.flatnonzero(face.tongue.fixed.any(axis=1))
    assert np.abs(targets.columns[:, root]).max() < 1e-9
    assert np.abs(targets.columns[:, :face.skin.node_count]).max() == 0.0


@pytest.mark.slow
def test_the_targets_start_and_stop_without_a_jump(face_and_library):
    # Sampled every millisecond through "the bath" (a pause to th, a vowel to th, th to a
    # pause), no tongue node moves more than 0.05 cm between samples (50 cm/s).
    face = face_and_library[0]
    _, motion = _motion(face_and_library, '"the bath"')
    seconds = np.arange(0.0, 0.75, 0.001)
    tongue = motion.positions_at(seconds)[:, face.skin.node_count:]
    assert np.linalg.norm(np.diff(tongue, axis=0), axis=2).max() < 0.05


@pytest.mark.slow
def test_linear_keeps_the_thesis_blend(face_and_library):
    # `@interp linear` has no correction columns: its frames are the keyframes' blend.
    _, motion = _motion(face_and_library, '"the bath"', "linear")
    assert not any(n.startswith("tongue.") for n in motion.names)


def test_a_tongue_without_the_side_landmarks_skips_their_targets(face_and_library):
    # A user mesh's sidecar need not mark tongue.tip_side and tongue.side: the TH and ll
    # files' targets on them are left out, the others kept.
    from dataclasses import replace

    from lipscript.face.sidecar import TONGUE_OPTIONAL_LANDMARKS
    from lipscript.resources import visemes_dir
    from lipscript.viseme.constraints import pose_constraints
    from lipscript.viseme.format import load_viseme

    face = face_and_library[0]
    marks = {k: v for k, v in face.tongue.landmarks.items() if k not in TONGUE_OPTIONAL_LANDMARKS}
    bare = replace(face, tongue=replace(face.tongue, landmarks=marks))
    for name in ("TH", "ll"):
        viseme = load_viseme(visemes_dir() / f"{name}.yaml")
        full = pose_constraints(viseme, None, face)["tongue"]
        kept = pose_constraints(viseme, None, bare)["tongue"]
        assert 0 < kept.count < full.count



def _contacts_plane_by_plane(teeth, points, frames, reach):
    """What :meth:`Teeth.contacts` finds (its order, depths and directions), every point
    tested against every face plane of every tooth, without its box and plane screens."""
    from lipscript.motion.tongue_contact import EDGE_SOFTNESS

    linear, shift = frames
    local_lower = np.matmul(points - shift[:, None, :],
                            np.transpose(np.linalg.inv(linear), (0, 2, 1)))
    found = []
    for index, solid in enumerate(teeth.solids):
        local = local_lower if solid.lower else points
        boxed = ((local >= solid.low - reach) & (local <= solid.high + reach)).all(axis=2)
        values = local @ solid.planes[:, :3].T + solid.planes[:, 3]
        frame, point = np.nonzero(boxed & (values.max(axis=2) < reach))
        values = values[frame, point]
        top = values.max(axis=1)
        u = np.exp((values - top[:, None]) / EDGE_SOFTNESS) @ solid.planes[:, :3]
        u /= np.linalg.norm(u, axis=1, keepdims=True)
        along = u @ solid.planes[:, :3].T
        with np.errstate(divide="ignore", invalid="ignore"):
            exit_ = np.where(along > 1e-9, -values / along, np.inf).min(axis=1)
        if solid.lower:
            u = np.einsum("mij,mj->mi", linear[frame], u)
            u /= np.linalg.norm(u, axis=1, keepdims=True)
        found.append((frame, point, np.full(len(top), index), np.where(top < 0, exit_, -top), u))
    return tuple(np.concatenate(part) for part in zip(*found))


def test_the_contact_search_finds_what_every_face_plane_of_every_tooth_finds(face_and_library):
    # The search tests a tooth's box one coordinate at a time and drops points beyond a
    # few screening face planes before evaluating all of them (a new face's or library's
    # candidate search three times quicker): the same entries as testing every plane.
    from lipscript.motion.tongue_contact import Teeth

    teeth = Teeth(face_and_library[0])
    rng = np.random.default_rng(3)
    # 30 poses of 400 points each, every point within 1 mm of some tooth's box; the lower
    # teeth turned by up to 0.1 rad and moved by up to 1 mm in each pose.
    boxes = rng.integers(len(teeth.solids), size=(30, 400))
    low, high = (np.array([getattr(s, side) for s in teeth.solids])[boxes]
                 for side in ("low", "high"))
    points = rng.uniform(low - 0.1, high + 0.1)
    turn = rng.uniform(-0.1, 0.1, (30, 3))
    linear = np.eye(3) + np.cross(np.eye(3)[None], turn[:, None, :])
    frames = (linear, rng.uniform(-0.1, 0.1, (30, 3)))
    for reach in (0.005, 0.025, 0.1):
        *entries, depth, direction = teeth.contacts(points, frames, reach)
        *expected, expected_depth, expected_direction = _contacts_plane_by_plane(
            teeth, points, frames, reach)
        assert len(expected[0]) > 100, reach  # contacts, not only misses
        for found, wanted in zip(entries, expected):
            np.testing.assert_array_equal(found, wanted)
        np.testing.assert_allclose(depth, expected_depth, rtol=0, atol=1e-12)
        np.testing.assert_allclose(direction, expected_direction, rtol=0, atol=1e-12)
