"""Posing on the GPU: pose columns uploaded once, a weight vector per frame; normals, culling,
degenerate triangles, frames in flight, several renderers, quality presets."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import scipy.sparse as sp
import trimesh

from lipscript.errors import RenderError
from lipscript.face.model import Face, RenderPart
from lipscript.motion.basis import PoseBasis
from lipscript.render import Renderer, gpu_pose
from lipscript.render.scene import build_scene

SIZE = (160, 120)


def _basis(face, count=5, seed=3):
    """A pose basis of ``count`` smooth random displacement columns of ``face``'s nodes."""
    rest = face.rest_positions()
    rng = np.random.default_rng(seed)
    columns = []
    for _ in range(count):
        centre = rest[rng.integers(len(rest))]
        falloff = np.exp(-np.sum((rest - centre) ** 2, axis=1) / 8.0)[:, None]
        columns.append(falloff * rng.normal(0.0, 0.4, 3))
    return PoseBasis(rest, np.array(columns), tuple(f"c{j}" for j in range(count)))


def _difference(a, b):
    """(H, W) the largest channel difference of two uint8 images."""
    return np.abs(a.astype(int) - b.astype(int)).max(axis=2)


def test_gpu_positions_and_normals_match_the_cpu_formulas(synthetic_face):
    basis = _basis(synthetic_face)
    scene = build_scene(synthetic_face)
    weights = np.array([0.7, 0.0, -0.4, 1.3, 0.2])
    expected = scene.vertex_positions(basis.positions(weights)[0])
    with Renderer(synthetic_face, size=SIZE) as r:
        r.use_basis(basis)
        r.render_weights(weights)
        positions, normals = r.posed_vertices()
    np.testing.assert_allclose(positions, expected, atol=2e-5)  # cm, float32
    angle = np.degrees(np.arccos(np.clip((normals * scene.vertex_normals(expected)).sum(1), -1, 1)))
    assert angle.max() < 0.05


def test_each_texel_row_sums_only_the_columns_that_move_it(synthetic_face, monkeypatch):
    """The posing pass runs a texel row at a time, each row summing the non-zero weights of
    the columns that move one of its vertices: the positions are those of every column."""
    monkeypatch.setattr(gpu_pose, "TEXEL_ROW", 64)  # the small face over many rows
    rest = synthetic_face.rest_positions()
    columns = []
    for k, node in enumerate((0, len(rest) // 3, len(rest) // 2, len(rest) - 1)):
        distance = np.linalg.norm(rest - rest[node], axis=1)
        columns.append(np.where(distance < 1.5, 1.5 - distance, 0.0)[:, None] * (0.3, -0.2, 0.4 * k))
    basis = PoseBasis(rest, np.array(columns), tuple(f"c{j}" for j in range(4)))
    weights = np.array([0.8, -1.1, 0.0, 0.6])
    expected = build_scene(synthetic_face).vertex_positions(basis.positions(weights)[0])
    with Renderer(synthetic_face, size=SIZE) as r:
        r.use_basis(basis)
        rows = r._pose._moves_row  # (columns, texel rows)
        assert rows.shape[1] > 4 and rows.any(axis=1).all() and not rows.all()
        r.render_weights(np.ones(4))  # every row posed, then fewer columns in some
        r.render_weights(weights)
        positions, _ = r.posed_vertices()
    np.testing.assert_allclose(positions, expected, atol=2e-5)  # cm, float32


def test_weights_and_positions_draw_the_same_frame(synthetic_face):
    basis = _basis(synthetic_face)
    weights = np.array([0.0, 1.0, 0.5, 0.0, -0.3])
    with Renderer(synthetic_face, size=SIZE) as r:
        by_positions = r.render(basis.positions(weights)[0])
        r.use_basis(basis)
        by_weights = r.render_weights(weights)
        rest = r.render_weights(np.zeros(5))
    # Summed in float32 on the GPU rather than float64 on the CPU: a level at most, rarely.
    difference = _difference(by_positions, by_weights)
    assert difference.max() <= 2 and (difference > 0).mean() < 0.002
    assert _difference(by_weights, rest).max() > 50  # the weights did move the face
    with Renderer(synthetic_face, size=SIZE) as r:
        assert np.array_equal(rest, r.render(synthetic_face.rest_positions()))


def test_a_sequence_in_flight_equals_frame_by_frame(synthetic_face):
    basis = _basis(synthetic_face)
    weights = np.random.default_rng(1).uniform(-0.5, 1.0, (5, 5))
    with Renderer(synthetic_face, size=SIZE, view="both") as r:
        r.use_basis(basis)
        sequence = list(r.render_weights_sequence(weights))
        single = [r.render_weights(w) for w in weights]
    assert len(sequence) == 5
    for a, b in zip(sequence, single):
        np.testing.assert_array_equal(a, b)
    assert len({frame.tobytes() for frame in sequence}) == 5


def test_two_renderers_alive_draw_as_each_would_alone(synthetic_face):
    rest = synthetic_face.rest_positions()
    with Renderer(synthetic_face, size=SIZE, view="front") as front:
        alone = front.render(rest)
    with Renderer(synthetic_face, size=SIZE, view="front") as front, \
            Renderer(synthetic_face, size=SIZE, view="side") as side:
        side.render(rest)
        np.testing.assert_array_equal(front.render(rest), alone)
        assert not np.array_equal(side.render(rest), alone)


def test_basis_and_weight_errors(synthetic_face):
    basis = _basis(synthetic_face)
    with Renderer(synthetic_face, size=(32, 24)) as r:
        with pytest.raises(RenderError) as error:
            r.render_weights(np.zeros(5))
        assert str(error.value) == ("render_weights needs a basis: call "
                                    "use_basis(motion.basis) first")
        r.use_basis(basis)
        with pytest.raises(RenderError) as error:
            r.render_weights(np.zeros(4))
        assert str(error.value) == ("a weight vector must have the basis's 5 entries, got "
                                    "shape (4,)")
        with pytest.raises(RenderError) as error:
            r.render_weights([0, 0, np.inf, 0, 0])
        assert str(error.value) == "weight of column 'c2' is not finite"
        other = PoseBasis(basis.rest[:-1], basis.columns[:, :-1], basis.names)
        with pytest.raises(RenderError) as error:
            r.use_basis(other)
        n = synthetic_face.node_count
        assert str(error.value) == f"the motion's basis has {n - 1} nodes, the face {n}"
        moved = PoseBasis(basis.rest + 0.5, basis.columns, basis.names)
        with pytest.raises(RenderError, match="solved on another face"):
            r.use_basis(moved)
        broken = PoseBasis(basis.rest, basis.columns.copy(), basis.names)
        broken.columns[1, 3, 0] = np.nan
        with pytest.raises(RenderError, match="non-finite displacement"):
            r.use_basis(broken)


def test_column_memory_is_the_dynamic_vertices_of_every_column(synthetic_face):
    scene = build_scene(synthetic_face)
    with Renderer(synthetic_face, size=(32, 24)) as r:
        assert r.column_bytes == 0
        r.use_basis(_basis(synthetic_face, count=7))
        width = 1024
        rows = -(-int(scene.dynamic.sum()) // width)
        assert r.column_bytes == 7 * rows * width * 3 * 4


def test_only_vertices_a_pose_can_reach_are_dynamic(synthetic_face):
    scene = build_scene(synthetic_face)
    starts = np.cumsum([scene.node_count] + [len(p.vertices) for p in synthetic_face.parts])
    by_name = {p.name: slice(starts[i], starts[i + 1]) for i, p in enumerate(synthetic_face.parts)}
    assert scene.dynamic[: scene.node_count].all()
    assert scene.dynamic[by_name["teeth.lower"]].all()  # bound to the chin
    for fixed in ("eye.left", "eye.right", "teeth.upper", "mouth.cavity"):
        assert not scene.dynamic[by_name[fixed]].any()


@pytest.mark.parametrize("quality", ["draft", "normal", "best"])
def test_static_meshes_drawn_once_give_the_frames_of_drawing_everything(synthetic_face, quality):
    basis = _basis(synthetic_face)
    rows = np.array([[0.0, 1.0, 0.5, 0.0, -0.3], [0.8, -0.6, 0.0, 1.2, 0.4], [0.0] * 5])
    frames = {}
    for layered in (True, False):
        with Renderer(synthetic_face, size=SIZE, view="both", quality=quality) as r:
            assert r.static_meshes == ("eye.left", "eye.right", "teeth.upper", "mouth.cavity")
            if not layered:
                r._static_layer = None  # every mesh drawn in every frame
            by_positions = r.render(basis.positions(rows[0])[0])
            r.use_basis(basis)
            frames[layered] = [by_positions, *r.render_weights_sequence(rows)]
    for a, b in zip(frames[True], frames[False]):
        np.testing.assert_array_equal(a, b)


class WeightsRenderer:
    """Records what the compiler sends: the basis once, then the distinct weight rows."""

    size = (8, 6)

    def __init__(self, sequence):
        self.bases, self.rows = [], []
        if sequence:
            self.render_weights_sequence = lambda rows: map(self.render_weights, rows)

    def use_basis(self, basis):
        self.bases.append(basis)

    def render_weights(self, weights):
        self.rows.append(np.array(weights))
        image = np.zeros((6, 8, 3), np.uint8)
        image[0, 0, 0] = len(self.rows)
        return image

    def render(self, positions):  # pragma: no cover - the compiler must not call it
        raise AssertionError("a weights renderer was given positions")


@pytest.mark.parametrize("sequence", [False, True])
@pytest.mark.parametrize("lookahead", [None, 2])
def test_the_compiler_sends_a_weights_renderer_the_basis_once_and_each_change(
        sequence, lookahead, monkeypatch):
    import lipscript
    from lipscript import compiler
    from lipscript.video import MemorySink

    if lookahead is not None:  # more distinct frames than the compiler reads ahead
        monkeypatch.setattr(compiler, "USED_COLUMNS_LOOKAHEAD", lookahead)
    script = lipscript.parse("@interp linear\n@default 0.1\n@head still\nl a p.start p.end _(0.2)\n",
                             filename="<memory>")
    renderer = WeightsRenderer(sequence)
    sink = MemorySink(10, WeightsRenderer.size)
    result = compiler.compile_script(script, sink=sink, renderer=renderer, quiet=True)
    motion = result.motion
    (basis,) = renderer.bases
    if lookahead is None:  # the columns the frames weight, in order, and the rows over them
        used = np.flatnonzero(motion.weights.any(axis=0))
        assert 0 < len(used) < motion.basis.column_count
        assert basis.names == tuple(motion.basis.names[k] for k in used)
        np.testing.assert_array_equal(basis.columns, motion.basis.columns[used])
        assert basis.rest is motion.basis.rest
    else:
        assert basis is motion.basis
        used = np.arange(motion.basis.column_count)
    # Six frames, the last two the held rest pose: five drawn, the image repeated.
    assert [int(f[0, 0, 0]) for f in sink.frames] == [1, 2, 3, 4, 5, 5]
    np.testing.assert_array_equal(np.array(renderer.rows), motion.weights[:5][:, used])


# -- drawing less ------------------------------------------------------------------------


def _with_part(face, part):
    return Face(skin=face.skin, tongue=face.tongue, parts=(*face.parts, part))


def _uv_sphere(centre, radius, segments=12, rings=6):
    """A UV sphere with duplicated pole vertices: each pole row's triangles of zero area."""
    theta = np.linspace(0, np.pi, rings + 1)
    phi = np.linspace(0, 2 * np.pi, segments + 1)[:-1]
    t, p = np.meshgrid(theta, phi, indexing="ij")
    vertices = np.stack([np.sin(t) * np.cos(p), np.cos(t), np.sin(t) * np.sin(p)], -1)
    vertices = vertices.reshape(-1, 3) * radius + centre
    vertices[np.abs(vertices - centre) < 1e-12] = np.broadcast_to(centre, vertices.shape)[
        np.abs(vertices - centre) < 1e-12]
    triangles = []
    for i in range(rings):
        for j in range(segments):
            a, b = i * segments + j, i * segments + (j + 1) % segments
            c, d = a + segments, b + segments
            triangles += [[a, c, b], [b, c, d]]
    return vertices, np.array(triangles)


def test_triangles_of_zero_area_in_every_pose_are_not_drawn(synthetic_face):
    vertices, triangles = _uv_sphere(np.array([0.0, 6.0, 3.0]), 1.0)
    part = RenderPart("ball", vertices, triangles, np.full((len(vertices), 3), 0.8), "eye")
    face = _with_part(synthetic_face, part)
    scene = build_scene(face)
    base = build_scene(synthetic_face)
    # Each pole's ring of 12 triangles has two corners at the pole: 24 dropped.
    assert scene.triangle_count == base.triangle_count + len(triangles) - 24
    # Corners that coincide at rest but move apart make a triangle that can open: kept.
    binding = sp.lil_matrix((len(vertices), face.node_count))
    binding[0, 0] = 1.0  # one north-pole copy follows skin node 0, its twins stay
    moving = _with_part(synthetic_face, dataclasses.replace(part, binding=binding.tocsr()))
    assert build_scene(moving).triangle_count == scene.triangle_count + 2


def test_closed_parts_are_culled_without_changing_a_pixel(synthetic_face):
    scene = build_scene(synthetic_face)
    closed = sum(len(p.triangles) for p in synthetic_face.parts)  # icospheres and boxes
    assert scene.triangle_count - scene.culled_from == closed
    rest = synthetic_face.rest_positions()
    images = {}
    for cull in (True, False):
        with Renderer(synthetic_face, size=SIZE, view="three-quarter", quality="draft") as r:
            if not cull:
                r._scene = dataclasses.replace(r._scene, culled_from=r._scene.triangle_count)
            images[cull] = r.render(rest)
    np.testing.assert_array_equal(images[True], images[False])


def test_hidden_parts_are_skipped_without_changing_a_pixel(synthetic_face):
    basis = _basis(synthetic_face)
    weights = np.array([0.0, 1.0, 0.5, 0.0, -0.3])
    images, hidden = {}, {}
    for culling in (False, True):
        with Renderer(synthetic_face, size=SIZE, view="both") as r:
            r.occlusion_culling = culling
            by_positions = r.render(basis.positions(weights)[0])
            hidden_by_positions = r.hidden_blocks()
            r.use_basis(basis)
            images[culling] = (by_positions, r.render_weights(weights))
            hidden[culling] = (hidden_by_positions, r.hidden_blocks())
    for a, b in zip(images[True], images[False]):
        np.testing.assert_array_equal(a, b)
    # The synthetic face's tongue, teeth and cavity lie under its dome: hidden from the
    # front, where the eyes show; in profile the tongue's and cavity's boxes reach past the
    # dome's edge. The exact boxes of a posed frame hide the lower teeth too, the weights'
    # conservative boxes (grown by every column's reach) do not.
    (front, side), (front_w, side_w) = hidden[True]
    assert front == ["tongue", "teeth.upper", "teeth.lower", "mouth.cavity"]
    assert front_w == ["tongue", "teeth.upper", "mouth.cavity"]
    assert (side, side_w) == (["teeth.upper", "teeth.lower"], ["teeth.upper"])


def test_open_or_inward_parts_are_not_culled(synthetic_face):
    box = trimesh.creation.box((1.0, 1.0, 1.0))
    open_box = RenderPart("lid", box.vertices, box.faces[2:], np.full((8, 3), 0.5), "skin")
    inward = RenderPart("bowl", box.vertices, box.faces[:, ::-1], np.full((8, 3), 0.5), "cavity")
    for part in (open_box, inward):
        scene = build_scene(_with_part(synthetic_face, part))
        assert scene.triangle_count - scene.culled_from == sum(
            len(p.triangles) for p in synthetic_face.parts)


# -- quality presets -----------------------------------------------------------------------


def _psnr(image, reference):
    error = np.mean((image.astype(float) - reference) ** 2)
    return 10 * np.log10(255.0 ** 2 / error)


@pytest.fixture(scope="module")
def reference(synthetic_face):
    """The rest pose at 8 x 8 samples a pixel, box-filtered: the anti-aliasing target."""
    factor = 8
    width, height = SIZE
    with Renderer(synthetic_face, size=(width * factor, height * factor), view="both",
                  quality="draft") as r:
        big = r.render(synthetic_face.rest_positions()).astype(float)
    return big.reshape(height, factor, width, factor, 3).mean(axis=(1, 3))


def test_quality_presets_approach_the_many_sample_reference(synthetic_face, reference):
    psnr = {}
    for quality in ("draft", "normal", "best"):
        with Renderer(synthetic_face, size=SIZE, view="both", quality=quality) as r:
            psnr[quality] = _psnr(r.render(synthetic_face.rest_positions()), reference)
            assert r.quality == quality
            assert r.samples == (4 if quality == "best" else 0)
    # Measured on llvmpipe: draft 33.8, normal 37.2, best 53.6 dB.
    assert psnr["draft"] + 2.0 < psnr["normal"] < psnr["best"] - 5.0, psnr
    assert psnr["best"] > 43.0, psnr


def test_the_edge_filter_only_touches_edges(synthetic_face):
    rest = synthetic_face.rest_positions()
    with Renderer(synthetic_face, size=SIZE, quality="draft") as r:
        draft = r.render(rest)
    with Renderer(synthetic_face, size=SIZE, quality="normal") as r:
        normal = r.render(rest)
    changed = _difference(draft, normal) > 0
    assert 0 < changed.mean() < 0.1
    # Every changed pixel has a neighbour of clearly different brightness in the draft.
    luma = draft.astype(float) @ [0.299, 0.587, 0.114]
    padded = np.pad(luma, 1, mode="edge")
    contrast = np.max([np.abs(padded[1 + dy:1 + dy + luma.shape[0], 1 + dx:1 + dx + luma.shape[1]]
                              - luma) for dy in (-1, 0, 1) for dx in (-1, 0, 1)], axis=0)
    assert contrast[changed].min() >= 0.0312 * 255 * 0.99


def test_the_edge_filter_covers_each_frame_s_own_rectangle(synthetic_face):
    basis = _basis(synthetic_face)
    rows = np.array([[0.0] * 5, [0.0, 1.0, 0.5, 0.0, -0.3], [1.5, -1.0, 0.0, 1.2, 0.8]])
    frames = {}
    for tight in (True, False):
        with Renderer(synthetic_face, size=SIZE, view="both", quality="normal") as r:
            r.use_basis(basis)
            if not tight:  # the rectangle of any pose in every frame
                r._frame_rectangles = lambda slot: r._filter_rectangles
            else:
                r.render_weights(rows[0])
                own = r._frame_rectangles(0)
                assert len(own) == 2
                for (x, y, w, h), (ax, ay, aw, ah) in zip(own, r._filter_rectangles):
                    assert ax <= x and ay <= y and x + w <= ax + aw and y + h <= ay + ah
                assert sum(w * h for *_, w, h in own) < sum(
                    w * h for *_, w, h in r._filter_rectangles)
            frames[tight] = list(r.render_weights_sequence(rows))
    for a, b in zip(frames[True], frames[False]):
        np.testing.assert_array_equal(a, b)
