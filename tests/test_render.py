"""The headless renderer: framing, views, posing, normals, determinism, errors."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
import trimesh

from lipscript.errors import RenderError
from lipscript.face.model import Body, Face, RenderPart
from lipscript.render import Renderer, render_face_png
from lipscript.render.camera import POSE_MARGIN_CM
from lipscript.images import read_png
from lipscript.render.scene import build_scene

BACKGROUND = (16, 32, 48)
BACKGROUND_HEX = "#102030"
SIZE = (160, 120)


def _border(image):
    return np.concatenate([image[0], image[-1], image[:, 0], image[:, -1]])


def _covered(image):
    """(H, W) bool: pixels that are not the background."""
    return np.any(image != BACKGROUND, axis=2)


@pytest.fixture(scope="module")
def images(synthetic_face):
    out = {}
    for view in ("front", "side", "both", "three-quarter"):
        with Renderer(synthetic_face, size=SIZE, view=view, background=BACKGROUND_HEX) as r:
            out[view] = r.render(synthetic_face.rest_positions())
    return out


@pytest.mark.parametrize("view", ["front", "side", "both", "three-quarter"])
def test_every_view_frames_the_whole_face(images, view):
    image = images[view]
    assert image.shape == (SIZE[1], SIZE[0], 3) and image.dtype == np.uint8
    assert (_border(image) == BACKGROUND).all(), "the face touches the frame edge"
    assert _covered(image).mean() > 0.05, "the face is drawn too small or not at all"


def test_both_view_is_front_beside_side(synthetic_face):
    # Without the edge filter, whose bilinear taps round with the texture's size.
    half = (SIZE[0] // 2, SIZE[1])
    rest = synthetic_face.rest_positions()
    drawn = {}
    for view, size in (("both", SIZE), ("front", half), ("side", half)):
        with Renderer(synthetic_face, size=size, view=view, background=BACKGROUND_HEX,
                      quality="draft") as r:
            drawn[view] = r.render(rest)
    for part, single in ((drawn["both"][:, : half[0]], drawn["front"]),
                         (drawn["both"][:, half[0]:], drawn["side"])):
        # A viewport's offset moves every vertex by whole pixels, which can round an
        # interpolated colour differently by one level.
        difference = np.abs(part.astype(int) - single).max(axis=2)
        assert difference.max() <= 1 and (difference > 0).mean() < 0.001


def test_side_view_is_a_profile(images):
    # The face is 12 cm wide and 4 cm deep: in profile it covers far fewer columns.
    front_columns = _covered(images["front"]).any(axis=0).sum()
    side_columns = _covered(images["side"]).any(axis=0).sum()
    three_quarter_columns = _covered(images["three-quarter"]).any(axis=0).sum()
    assert side_columns < 0.6 * front_columns
    assert side_columns < three_quarter_columns


def test_jaw_dropped_by_the_margin_stays_in_view(synthetic_face):
    rest = synthetic_face.rest_positions()
    pose = rest.copy()
    lower = rest[:, 1] < -3.0
    # Lower face down by the whole downward margin, and forward by the forward margin.
    pose[lower, 1] -= POSE_MARGIN_CM[2] * 0.99
    pose[lower, 2] += POSE_MARGIN_CM[5] * 0.99
    with Renderer(synthetic_face, size=SIZE, view="front", background=BACKGROUND_HEX) as r:
        front = r.render(pose)
        front_rest = r.render(rest)
    with Renderer(synthetic_face, size=SIZE, view="side", background=BACKGROUND_HEX) as r:
        side = r.render(pose)
    assert (_border(front) == BACKGROUND).all()
    assert (_border(side) == BACKGROUND).all()
    # The camera did not move: the lowest covered row moved down, the top stayed.
    rows_pose = np.flatnonzero(_covered(front).any(axis=1))
    rows_rest = np.flatnonzero(_covered(front_rest).any(axis=1))
    assert rows_pose[-1] > rows_rest[-1]
    assert rows_pose[0] == rows_rest[0]


def test_materials_read_as_lips_eyes_and_skin(synthetic_face, images):
    image = images["front"].astype(int)
    with Renderer(synthetic_face, size=SIZE, view="front") as r:
        project = _projector(r)
    lip = image[project([0.0, -3.5, 3.6])]
    skin = image[project([-3.5, -1.0, 3.0])]
    eye = image[project([-2.5, 2.5, 4.2])]
    assert lip[0] - lip[1] > skin[0] - skin[1] + 25, (lip, skin)  # lips redder than skin
    assert eye.min() > 150  # eyeballs light


def _projector(renderer):
    """World point (cm) -> (row, col) pixel of the renderer's first camera."""
    camera = renderer._cameras[0]
    width, height = renderer.size

    def project(point):
        clip = camera.projection_matrix @ camera.view_matrix @ np.append(point, 1.0)
        ndc = clip[:3] / clip[3]
        x0, y0, w, h = camera.viewport
        col = int(x0 + (ndc[0] + 1) / 2 * w)
        row = int(height - 1 - (y0 + (ndc[1] + 1) / 2 * h))
        return row, col

    return project


def test_sequence_matches_single_renders_and_reuses_one_context(synthetic_face):
    rest = synthetic_face.rest_positions()
    frames = np.stack([rest + [0.0, -0.3 * k, 0.0] * (rest[:, 1:2] < -3) for k in range(4)])
    with Renderer(synthetic_face, size=SIZE, view="front") as r:
        sequence = list(r.render_sequence(frames))
        singles = [r.render(pose) for pose in frames]
    assert len(sequence) == 4
    for a, b in zip(sequence, singles):
        np.testing.assert_array_equal(a, b)
    assert not np.array_equal(sequence[0], sequence[3])


def test_same_input_gives_byte_identical_png(synthetic_face, tmp_path):
    first = render_face_png(synthetic_face, tmp_path / "a.png", size=SIZE, view="both")
    second = render_face_png(synthetic_face, tmp_path / "b.png", size=SIZE, view="both")
    assert first.read_bytes() == second.read_bytes()
    assert read_png(first).shape == (SIZE[1], SIZE[0], 3)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.png", "b.png"]


def _sphere_face(subdivisions=3):
    sphere = trimesh.creation.icosphere(subdivisions=subdivisions, radius=5.0)
    n, m = len(sphere.vertices), len(sphere.faces)

    def body(vertices, triangles):
        k, t = len(vertices), len(triangles)
        return Body(np.asarray(vertices, float), np.asarray(triangles), np.full(t, 100.0), 0.3,
                    0.2, np.zeros((k, 6), bool), {}, {}, {"all": np.arange(t)},
                    np.full((k, 3), 0.8), np.arange(k))

    tongue = body([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
    return Face(skin=body(sphere.vertices, sphere.faces), tongue=tongue), n, m


def test_smooth_normals_of_a_sphere_are_radial():
    face, _, _ = _sphere_face()
    scene = build_scene(face)
    vertices = scene.vertex_positions(face.rest_positions())
    normals = scene.vertex_normals(vertices)
    radial = vertices[:-3] / np.linalg.norm(vertices[:-3], axis=1, keepdims=True)
    assert np.allclose(np.linalg.norm(normals, axis=1), 1.0)
    assert np.degrees(np.arccos(np.clip((normals[:-3] * radial).sum(1), -1, 1))).max() < 1.0
    # Normals follow the pose: stretch the sphere into an ellipsoid x/10 + y/5 + z/5.
    stretched = vertices * [2.0, 1.0, 1.0]
    expected = stretched[:-3] / [4.0, 1.0, 1.0]  # gradient of (x/2)^2 + y^2 + z^2
    expected /= np.linalg.norm(expected, axis=1, keepdims=True)
    got = scene.vertex_normals(stretched)[:-3]
    assert np.degrees(np.arccos(np.clip((got * expected).sum(1), -1, 1))).mean() < 2.0


def test_bound_parts_follow_their_nodes_and_fixed_parts_stay(synthetic_face):
    scene = build_scene(synthetic_face)
    rest = synthetic_face.rest_positions()
    chin = synthetic_face.conformation["chin_node"]
    pose = rest.copy()
    pose[chin] += [0.1, -1.5, 0.4]
    moved = scene.vertex_positions(pose) - scene.vertex_positions(rest)
    starts = np.cumsum([scene.node_count] + [len(p.vertices) for p in synthetic_face.parts])
    by_name = {p.name: slice(starts[i], starts[i + 1]) for i, p in enumerate(synthetic_face.parts)}
    np.testing.assert_allclose(moved[by_name["teeth.lower"]], [[0.1, -1.5, 0.4]] * 8, atol=1e-12)
    assert not moved[by_name["teeth.upper"]].any()
    assert not moved[by_name["eye.left"]].any()
    np.testing.assert_allclose(moved[chin], [0.1, -1.5, 0.4], atol=1e-12)


def test_background_colour_forms(synthetic_face):
    with Renderer(synthetic_face, size=(32, 24), background=(1.0, 0.0, 0.0), quality="draft") as r:
        image = r.render(synthetic_face.rest_positions())
    assert tuple(image[0, 0]) == (255, 0, 0)


def test_bad_pose_shape_is_a_render_error(synthetic_face):
    n = synthetic_face.node_count
    with Renderer(synthetic_face, size=(32, 24)) as r:
        with pytest.raises(RenderError) as error:
            r.render(np.zeros((n - 1, 3)))
        assert str(error.value) == (
            f"a pose must be an ({n}, 3) array of node positions (skin then tongue), "
            f"got shape ({n - 1}, 3)"
        )
        pose = synthetic_face.rest_positions()
        pose[7, 1] = np.nan
        with pytest.raises(RenderError, match="non-finite position at deformable node 7$"):
            r.render(pose)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"view": "top"}, "unknown view 'top': choose one of front, side, both, three-quarter"),
        ({"background": "#12345"}, "background colour '#12345' is not of the form #rrggbb "
                                   "(e.g. #202020)"),
        ({"background": (0.5, 2.0, 0.0)}, "background colour (0.5, 2.0, 0.0) must be '#rrggbb' "
                                          "or three floats in [0, 1]"),
        ({"size": (1, 100)}, "frame size 1x100 must be between 2x2 and 8192x8192 pixels"),
        ({"quality": "ultra"}, "render quality 'ultra' must be one of draft, normal, best"),
        ({"quality": 4}, "render quality 4 must be one of draft, normal, best"),
    ],
)
def test_bad_options_are_render_errors(synthetic_face, kwargs, message):
    with pytest.raises(RenderError) as error:
        Renderer(synthetic_face, **kwargs)
    assert str(error.value) == message


def test_unknown_material_names_the_part(synthetic_face):
    part = RenderPart("hat", np.zeros((3, 3)), np.array([[0, 1, 2]]), np.zeros((3, 3)), "felt")
    face = Face(skin=synthetic_face.skin, tongue=synthetic_face.tongue, parts=(part,))
    with pytest.raises(RenderError) as error:
        build_scene(face)
    assert str(error.value) == ("render part 'hat' has unknown material 'felt': use one of "
                                "skin, lip, eye, iris, teeth, tongue, cavity, lash, hair")


def test_bad_binding_shape_names_the_part(synthetic_face):
    binding = sp.csr_matrix((3, 5))
    part = RenderPart("teeth.lower", np.zeros((3, 3)), np.array([[0, 1, 2]]), np.zeros((3, 3)),
                      "teeth", binding)
    face = Face(skin=synthetic_face.skin, tongue=synthetic_face.tongue, parts=(part,))
    with pytest.raises(RenderError, match=r"render part 'teeth.lower': binding is 3×5, expected "
                                          rf"3×{face.node_count} "):
        build_scene(face)


def test_missing_egl_explains_how_to_install(synthetic_face, monkeypatch):
    import moderngl

    def no_egl(**kwargs):
        raise Exception("libEGL.so.1: cannot open shared object file: No such file or directory")

    monkeypatch.setattr(moderngl, "create_standalone_context", no_egl)
    with pytest.raises(RenderError) as error:
        Renderer(synthetic_face, size=(32, 24))
    message = str(error.value)
    assert message.startswith("cannot create an OpenGL context: libEGL.so.1: cannot open shared "
                              "object file: No such file or directory. ")
    assert "apt-get install libegl1 libgl1-mesa-dri libegl-mesa0" in message
    assert "lipc doctor" in message


def test_release_is_idempotent_and_reports_gl(synthetic_face):
    r = Renderer(synthetic_face, size=(32, 24))
    assert r.gl_info["GL_RENDERER"]
    r.release()
    r.release()


@pytest.mark.parametrize("view", ["front", "side", "both", "three-quarter"])
def test_any_pose_within_the_margin_box_stays_in_view(synthetic_face, view):
    rest = synthetic_face.rest_positions()
    low = -np.array(POSE_MARGIN_CM[0::2])
    high = np.array(POSE_MARGIN_CM[1::2])
    rng = np.random.default_rng(5)
    with Renderer(synthetic_face, size=SIZE, view=view, background=BACKGROUND_HEX,
                  quality="draft") as r:
        for _ in range(3):
            # Each node jumps to a random corner of its own margin box: the worst case.
            corner = rng.integers(0, 2, rest.shape).astype(bool)
            pose = rest + np.where(corner, high, low) * 0.999
            assert (_border(r.render(pose)) == BACKGROUND).all()


def _textured_sphere(texture, uv, subdivisions=2):
    from dataclasses import replace

    face, _, _ = _sphere_face(subdivisions=subdivisions)
    return replace(face, skin=replace(face.skin, texture=texture, texture_uv=uv))


def test_a_skin_colour_map_is_sampled_per_pixel_and_faces_without_one_keep_vertex_colours():
    """A skin texture colours the skin pixel by pixel (its two halves show on the sphere's
    two halves whatever the vertex colours say); without one the vertex colours draw, as
    before; both are deterministic."""
    face, _, _ = _sphere_face(subdivisions=2)
    x = face.skin.vertices[:, 0]
    # Left half of the texture red, right half blue; s from the sphere's x.
    texture = np.zeros((4, 64, 3), np.uint8)
    texture[:, :32] = (230, 30, 30)
    texture[:, 32:] = (30, 30, 230)
    uv = np.column_stack([(x - x.min()) / np.ptp(x), np.full(len(x), 0.5)])
    textured = _textured_sphere(texture, uv)
    with Renderer(face, size=SIZE, view="front", background=BACKGROUND_HEX) as r:
        plain = r.render(face.rest_positions())
    with Renderer(textured, size=SIZE, view="front", background=BACKGROUND_HEX) as r:
        mapped = r.render(textured.rest_positions())
        again = r.render(textured.rest_positions())
    np.testing.assert_array_equal(mapped, again)
    row = mapped[SIZE[1] // 2].astype(int)
    covered = np.flatnonzero(_covered(mapped[SIZE[1] // 2 : SIZE[1] // 2 + 1])[0])
    # (The silhouette's outermost pixels are blended with the background.)
    left, right = row[covered[2: len(covered) // 3]], row[covered[-len(covered) // 3:-2]]
    assert (left[:, 0] > left[:, 2] + 60).all() and (right[:, 2] > right[:, 0] + 60).all()
    # The grey vertex colours (0.8) are not tinted either way.
    grey = plain[SIZE[1] // 2].astype(int)[covered]
    assert np.abs(grey[:, 0] - grey[:, 2]).max() < 30
    # The colour changes within a triangle: the sphere's triangles are ~1.6 cm, the change
    # between red and blue is a few pixels wide.
    ratio = row[covered, 0] / np.maximum(row[covered, 2], 1)
    change = np.flatnonzero((ratio > 0.5) & (ratio < 2.0))
    assert 0 < len(change) <= 6


def test_a_bad_skin_texture_is_a_render_error():
    face, _, _ = _sphere_face(subdivisions=1)
    n = face.skin.node_count
    good = np.zeros((2, 2, 3), np.uint8)
    uv = np.full((n, 2), 0.5)
    cases = [
        (good, None, "the skin has a texture without texture coordinates, or coordinates without "
                     "a texture: give both or neither"),
        (np.zeros((2, 2), np.uint8), uv, "the skin's texture must be an (H, W, 3) uint8 image, got "
                                         "uint8 of shape (2, 2)"),
        (good, uv[:-1], f"the skin's texture coordinates must be ({n}, 2), got shape ({n - 1}, 2)"),
        (good, np.vstack([uv[:3], [[0.5, 1.5]], uv[4:]]),
         "the skin's texture coordinate of node 3 is (0.5, 1.5): each must lie in [0, 1]"),
    ]
    for texture, coordinates, message in cases:
        with pytest.raises(RenderError) as error:
            build_scene(_textured_sphere(texture, coordinates, subdivisions=1))
        assert str(error.value) == message


def test_only_the_skin_over_its_maps_detail_samples_it_and_the_image_is_the_same(face, monkeypatch):
    """The default face's skin triangles over its colour map's detail (brows, lash lines,
    lips) are the ones drawn with the map; the rest, drawn from vertex colours, look as if
    sampled (within 1/255 in the front view)."""
    import lipscript.render.scene as scene_module

    scene = build_scene(face)
    skin = scene.blocks[0]
    assert skin.name == "skin" and 0.2 * skin.count < skin.mapped < 0.6 * skin.count
    mapped = scene.triangles[skin.first + skin.count - skin.mapped: skin.first + skin.count]
    centroids = scene.rest_vertices[mapped].mean(axis=1)
    brow = (np.abs(centroids[:, 0]) > 2.0) & (np.abs(centroids[:, 0]) < 4.5) & (centroids[:, 1] > 6.4)
    assert brow.sum() > 20  # the brows are mapped
    plain = scene.triangles[skin.first: skin.first + skin.count - skin.mapped]
    assert (scene.rest_vertices[plain].mean(axis=1)[:, 1] > 8.5).sum() > 20  # the forehead is not
    rest = face.rest_positions()
    with Renderer(face, size=(320, 240), view="front") as r:
        split = r.render(rest).astype(int)
    monkeypatch.setattr(scene_module, "detail_triangles", lambda texture, uv: np.ones(len(uv), bool))
    with Renderer(face, size=(320, 240), view="front") as r:
        everywhere = r.render(rest).astype(int)
    assert np.abs(split - everywhere).max() <= 1
