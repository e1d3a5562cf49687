"""The face's measured goals (docs/face.md "Measured"): rounding, the jaw, the tongue, no
interpenetration in any library pose or any frame of the samples, the phonetic order, a
pressed bilabial, and teeth seen across the mouth in every view."""

from pathlib import Path

import numpy as np
import pytest

from lipscript.compiler import prepare
from lipscript.face.contact import Contacts
from lipscript.measure import aperture, lip_shape

SAMPLES = sorted((Path(__file__).resolve().parent.parent / "samples").glob("*.lips"))
VOWELS = ("aa", "E", "ih", "oh", "ou")


@pytest.fixture(scope="module")
def contacts(face):
    return Contacts(face)


@pytest.fixture(scope="module")
def measures(face, solved):
    out = {}
    for name, state in solved.keys:
        positions = solved.positions(name, state)
        label = f"{name}.{state}" if state else name
        out[label] = (lip_shape(face, positions), aperture(face, positions), positions)
    return out


def test_rounding_looks_round(measures):
    ou_shape, ou_open, _ = measures["ou"]
    assert 0.65 <= ou_shape.protrusion <= 0.95
    assert 1.0 <= ou_open.width <= 1.6
    assert ou_open.height / ou_open.width >= 0.4
    ww_shape, ww_open, _ = measures["ww"]
    assert ww_shape.width <= ou_shape.width and ww_open.width <= ou_open.width
    oh_shape, oh_open, _ = measures["oh"]
    assert oh_shape.opening > ou_shape.opening and oh_open.height > ou_open.height
    assert oh_shape.protrusion >= 0.4


def test_the_open_vowel_is_a_jaw(face, solved, measures):
    shape, _, _ = measures["aa"]
    assert 1.0 <= shape.opening <= 2.0
    angle = face.jaw.angle_of(solved.displacement("aa")[: face.skin.node_count])
    assert 4.0 <= angle <= 10.0
    assert 0.8 <= face.jaw.opening(angle) <= 1.8


def test_the_tongue_tip_stays_behind_the_lower_incisors_in_every_vowel(face, solved):
    from trimesh.triangles import closest_point

    lower = next(p for p in face.parts if p.name == "teeth.lower")
    central = np.abs(lower.vertices[:, 0]) < 0.55
    triangles = lower.triangles[central[lower.triangles].all(axis=1)]
    tip = face.skin.node_count + face.tongue.landmarks["tongue.tip"]
    for vowel in VOWELS:
        field = solved.displacement(vowel)
        corners = (lower.vertices + lower.binding @ field)[triangles]
        point = face.rest_positions()[tip] + field[tip]
        nearest = closest_point(corners, np.repeat(point[None], len(corners), axis=0))
        assert np.linalg.norm(nearest - point, axis=1).min() < 0.1, vowel


def test_no_library_pose_interpenetrates(solved, contacts):
    for name, state in solved.keys:
        depths = contacts.penetration(solved.positions(name, state))
        assert max(depths.values()) <= 0.02, (name, state, depths)


@pytest.mark.slow
@pytest.mark.parametrize("sample", SAMPLES, ids=lambda p: p.stem)
def test_no_frame_of_a_sample_interpenetrates(sample, face, contacts):
    motion = prepare(sample, fps=30).motion
    worst = {}
    for start in range(0, motion.frame_count, 64):
        for positions in motion.positions(start, start + 64):
            for pair, depth in contacts.penetration(positions).items():
                worst[pair] = max(worst.get(pair, 0.0), depth)
    assert max(worst.values()) <= 0.02, worst


def test_the_phonetic_order_of_the_first_wave(measures):
    opening = {v: measures[v][0].opening for v in ("aa", "ih", "ou", "PP")}
    protrusion = {v: measures[v][0].protrusion for v in ("oh", "ou", "aa", "ih")}
    width = {v: measures[v][0].width for v in ("ih", "oh", "ou")}
    assert opening["aa"] > max(opening["ih"], opening["ou"]) > min(opening["ih"], opening["ou"]) > opening["PP"]
    assert min(protrusion["oh"], protrusion["ou"]) > max(protrusion["aa"], protrusion["ih"])
    assert width["ih"] > max(width["oh"], width["ou"])


def test_a_bilabial_closure_is_pressed(face, measures):
    marks = face.landmarks
    rest = face.rest_positions()
    pressed = measures["PP.start"][2]

    def height(x):
        return x[marks["outer.0"], 1] - x[marks["outer.10"], 1]

    assert height(pressed) <= 0.85 * height(rest)
    assert measures["PP.start"][0].opening < 0.01


def test_tongue_tips_of_l_n_and_th(solved, contacts):
    assert contacts.tongue_tip_visible(solved.positions("l"))
    assert not contacts.tongue_tip_visible(solved.positions("n"))
    assert contacts.tongue_tip_visible(solved.positions("th"))


@pytest.mark.parametrize("view", ["front", "side", "three-quarter", "both"])
@pytest.mark.parametrize("size", [(640, 480), (1280, 720)])
def test_no_part_of_any_pose_is_cut_off(face, solved, view, size):
    """Every drawn vertex of every library pose projects inside its view's viewport, framed
    as the renderer frames it: the face in every view; the head (its skin, ears and hair)
    down to the face's lowest point in the views that frame it (the side ones), while in
    the front view its top and the neck may leave the frame."""
    from lipscript.render.camera import FACE_VIEWS, HEAD_PARTS, cameras, framed_sets, framing_points
    from lipscript.render.scene import build_scene

    scene = build_scene(face)
    rest = scene.vertex_positions(scene.rest_positions)
    face_set, head_set = framed_sets(rest, scene.blocks)
    views = cameras(view, size, framing_points(face_set), framing_points(head_set))
    names = ["front", "side"] if view == "both" else [view]
    head = np.zeros(len(rest), dtype=bool)
    for block in scene.blocks:
        head[block.vertices] |= block.name in HEAD_PARTS
    for name, state in solved.keys:
        vertices = scene.vertex_positions(solved.positions(name, state))
        for camera, seen in zip(views, names):
            framed = ~head if seen in FACE_VIEWS else ~head | (rest[:, 1] >= face_set[:, 1].min())
            clip = np.c_[vertices[framed], np.ones(framed.sum())] @ camera.view_matrix.T @ camera.projection_matrix.T
            ndc = clip[:, :3] / clip[:, 3:]
            assert (np.abs(ndc[:, :2]) <= 1.0).all(), (name, state, view, size)


#: The teeth's span across the mouth opening (benchmarks/visemes.py's measure), floors
#: per view: the achieved figures (docs/face.md) less a little for the rasteriser. In the
#: three-quarter view the far corner of every opening lies beyond the far canine, which no
#: arch of normal width reaches (the buccal corridor seen obliquely): the far cheek's and
#: lips' lit lining shows there, and in oh and ou the far inside of the protruded lips' tube.
SPAN_FLOORS = {
    "front": {"aa": 0.8, "E": 0.8, "ih": 0.8, "oh": 0.8, "ou": 0.8},
    "three-quarter": {"aa": 0.85, "E": 0.82, "ih": 0.8, "oh": 0.75, "ou": 0.75},
}


@pytest.mark.slow
@pytest.mark.parametrize("view", ["front", "three-quarter"])
@pytest.mark.parametrize("size", [(640, 480), (1280, 720)])
def test_teeth_show_across_the_whole_mouth_opening(face, solved, view, size, benchmark_module):
    """Through every open vowel, teeth show across the opening seen in the view: the span
    of pixel columns in which a pixel changes when the crowns are left out, against the
    width of the columns through which the mouth's inside shows. Beyond the teeth, the
    opening shows the mouth's lit lining, not a black void (three-quarter view)."""
    fill = {}
    spans = benchmark_module("visemes").teeth_spans(face, {name: solved.positions(name) for name in VOWELS},
                                     views=(view,), sizes=(size,), fill=fill)
    for name in VOWELS:
        assert spans[(name, view, size)] >= SPAN_FLOORS[view][name], (name, view, size, spans)
        beyond = fill[(name, view, size)]
        if view == "three-quarter":
            assert beyond["lining"] >= 0.5 * beyond["cavity"], (name, size, beyond)


@pytest.mark.slow
def test_the_span_measure_sees_teeth_and_only_teeth(face, solved, benchmark_module):
    """The measure itself: at rest (lips closed) no teeth show; in aa they show across."""
    bench = benchmark_module("visemes")
    bare = bench.without_teeth(face)
    assert [p.name for p in face.parts if p.name.startswith("teeth.")] == ["teeth.upper", "teeth.lower"]
    assert not any(p.name.startswith("teeth.") for p in bare.parts)
    fill = {}
    spans = bench.teeth_spans(face, {"rest": face.rest_positions(), "aa": solved.positions("aa")},
                              views=("front",), sizes=((320, 240),), fill=fill)
    assert spans[("rest", "front", (320, 240))] == 0.0
    assert fill[("rest", "front", (320, 240))]["pixels"] == 0
    assert spans[("aa", "front", (320, 240))] > 0.8


@pytest.mark.slow
def test_the_opening_is_what_shows_through_the_mouth(face, solved, benchmark_module):
    """The measure's masks: closed lips show nothing of the inside; aa's opening shows
    teeth, tongue and cavity, each pixel counted once, all inside the opening."""
    from contextlib import ExitStack

    from lipscript.render import Renderer

    bench = benchmark_module("visemes")
    variants = {"face": face, **bench._interior_faces(face)}
    with ExitStack() as stack:
        renderers = {key: stack.enter_context(Renderer(variant, size=(320, 240), view="three-quarter"))
                     for key, variant in variants.items()}
        closed = bench.opening_fill(face, renderers, face.rest_positions())
        opened = bench.opening_fill(face, renderers, solved.positions("aa"))
    assert not closed["opening"].any()
    parts = [opened[key] for key in ("teeth", "gums", "tongue", "cavity")]
    assert all(part.any() for part in (opened["teeth"], opened["tongue"], opened["cavity"]))
    assert (sum(part.astype(int) for part in parts) == opened["opening"]).all()
    assert (opened["lining"] <= opened["cavity"]).all()
