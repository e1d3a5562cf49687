"""The headless face renderer: poses or weight vectors in, RGB frames out.

The renderer draws whatever face it is given (meshes, per-vertex colours, render-only
parts) and knows nothing of phonemes. One GL context, one set of programs and buffers serve
a whole sequence. A frame is given either as node positions (:meth:`Renderer.render`: the
drawn positions are one sparse product on the CPU) or, after :meth:`Renderer.use_basis`
has uploaded a motion's pose columns, as a weight vector (:meth:`Renderer.render_weights`:
a few dozen floats; the GPU poses the vertices). Either way the GPU computes the normals
(:mod:`.gpu_pose`), draws the views, anti-aliases by the quality preset (:mod:`.quality`)
and the frame is read back.

:meth:`Renderer.render_weights_sequence` keeps two frames in flight: frame i + 1 is posed
and drawn into a second set of targets before frame i is read back, so the GPU (or a
software rasteriser's threads) works while the caller encodes.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Iterable, Iterator

import moderngl
import numpy as np

from ..errors import RenderError
from ..options import (DEFAULT_BACKGROUND, DEFAULT_RENDER_QUALITY, DEFAULT_SIZE, DEFAULT_VIEW,
                       PIXEL_FORMATS, check_size, check_view, parse_color)
from .camera import cameras, framed_sets, framing_points, screen_rectangles
from .context import create_context, gl_info
from .edges import EdgeTiles
from .gpu_pose import GpuPose
from .materials import eye_blocks, eye_uniforms, static_attributes
from .occlusion import (BOX_CORNERS, BOX_TRIANGLES, in_front_of_near_plane, rest_boxes,
                        vertex_boxes, weight_boxes)
from .quality import quality_settings
from .scene import build_scene
from ..motion.rigid import CHANNELS, HEAD_RANGE_DEG, head_pivot, head_transform, turned_points

SHADER_DIR = Path(__file__).resolve().parent / "shaders"

#: Frames in flight in :meth:`Renderer.render_weights_sequence` (sets of targets).
SLOTS = 2

#: Pixels of slack around the face's screen rectangle that the edge filter covers.
_FILTER_SLACK = 2

#: BT.601 limited range, as ffmpeg converts RGB: each plane's (r, g, b) coefficients and
#: offset, over 255, for (r, g, b) in [0, 1] (Y in 16-235, U and V in 16-240).
_YUV_ROWS = tuple(tuple(v / 255 for v in row) for row in (
    (65.481, 128.553, 24.966, 16.0), (-37.797, -74.203, 112.0, 128.0),
    (112.0, -93.786, -18.214, 128.0)))


class Renderer:
    """Render poses of ``face`` into (H, W, 3) uint8 RGB frames.

    Parameters
    ----------
    face : lipscript.face.model.Face
    size : (width, height)
        Pixels.
    view : ``"front"``, ``"side"``, ``"both"`` or ``"three-quarter"``
        See :mod:`lipscript.render.camera` for the views and the framing.
    background : ``"#rrggbb"`` or (r, g, b) floats in [0, 1]
    quality : ``"draft"``, ``"normal"`` or ``"best"``
        The anti-aliasing preset (:mod:`lipscript.render.quality`).

    Each frame may also carry a rigid row (:data:`lipscript.motion.rigid.CHANNELS`, deg):
    its head rotation turns everything drawn, skin and parts, as one rigid transform about
    the head's pivot (:func:`~lipscript.motion.rigid.head_pivot`); the camera stays where
    the rest pose framed it, so the head moves in the frame.

    Use as a context manager, or call :meth:`release`, to free the GL objects.
    """

    #: Frames may carry rigid rows (:meth:`render_weights`' ``rigid``).
    renders_rigid = True

    def __init__(self, face, size=DEFAULT_SIZE, view=DEFAULT_VIEW, background=DEFAULT_BACKGROUND,
                 quality=DEFAULT_RENDER_QUALITY):
        self.size = check_size(size)
        self.view = check_view(view)
        self.background = parse_color(background)
        self._settings = quality_settings(quality)
        self.quality = self._settings.name
        self._scene = build_scene(face)
        rest = self._scene.rest_vertices
        face_set, head_set = framed_sets(rest, self._scene.blocks)
        self._cameras = cameras(self.view, self.size, framing_points(face_set), framing_points(head_set))
        self._pivot = head_pivot(face)
        # The edge filter covers whatever may be drawn, framed or running out of the frame,
        # the head turned too.
        self._filter_rectangles = screen_rectangles(
            self._cameras, turned_points(framing_points(rest), self._pivot), self.size, _FILTER_SLACK)
        #: Per slot: the rigid row of the frame posed there ((5,) deg, all of it: the gaze
        #: channels are for the eyes), and its head transform (None: the rest's, identity).
        self._rows = [np.zeros(len(CHANNELS)) for _ in range(SLOTS)]
        self._heads = [None] * SLOTS
        #: The frames' layout (:meth:`use_pixel_format`).
        self.pixel_format = "rgb24"
        self._yuv = None
        self._quad = None  # :meth:`_quad_buffer`
        self._ctx = create_context()
        self._objects = []
        self._pose = None
        try:
            with self._ctx:
                self._setup()
        except moderngl.Error as error:
            with self._ctx:
                renderer = self._ctx.info.get("GL_RENDERER", "this OpenGL driver")
                self._release_objects()
            self._ctx.release()
            self._ctx = None
            raise RenderError(f"cannot set up rendering on {renderer}: "
                              f"{str(error).strip().splitlines()[0]}") from error
        except BaseException:
            with self._ctx:
                self._release_objects()
            self._ctx.release()
            self._ctx = None
            raise

    # -- setup --------------------------------------------------------------------------
    def _keep(self, obj):
        self._objects.append(obj)
        return obj

    def _program(self, vertex: str, fragment: str, defines=(), **uniforms) -> moderngl.Program:
        def source(name):
            # ``#define``s go right after the ``#version`` line.
            version, _, rest = (SHADER_DIR / name).read_text().partition("\n")
            return "\n".join([version] + [f"#define {d}" for d in defines] + [rest])

        program = self._keep(self._ctx.program(vertex_shader=source(vertex),
                                               fragment_shader=source(fragment)))
        for name, value in uniforms.items():
            program[name].value = value
        return program

    def _setup(self) -> None:
        ctx, scene, settings = self._ctx, self._scene, self._settings
        self.samples = (max(0, min(settings.samples, int(ctx.max_samples)))
                        if settings.samples > 1 else 0)
        programs = {
            "pose": self._program("texel.vert", "pose.frag", u_rest=0, u_columns=1, u_active=2),
            "normals": self._program("texel.vert", "normals.frag", u_positions=0, u_fans=1,
                                     u_pairs=2),
        }
        self._pose = GpuPose(ctx, scene, programs, slots=SLOTS)
        layout = self._pose.layout
        self._face_program = self._program("face.vert", "face.frag", u_positions=0,
                                           u_normals=1)
        # The skin's triangles over its colour map's detail: the same shader, sampling it.
        self._map_program = (self._program("face.vert", "face.frag", ("SKIN_MAP",), u_positions=0,
                                           u_normals=1, u_skin=2)
                             if scene.texture is not None else None)
        self._skin_texture = (self._make_skin_texture(scene.texture)
                              if scene.texture is not None else None)
        static = static_attributes(scene)
        texel = layout.texel_of_vertex.astype(np.int32)
        texels = self._keep(ctx.buffer(np.stack([texel % layout.width, texel // layout.width],
                                                axis=1).astype(np.int32).tobytes()))
        attributes = self._keep(ctx.buffer(np.ascontiguousarray(static, np.float32).tobytes()))
        indices = self._keep(ctx.buffer(np.ascontiguousarray(scene.triangles).tobytes()))
        self._face = self._keep(ctx.vertex_array(
            self._face_program,
            [(texels, "2i", "in_texel"), (attributes, "3f 4f 3x4", "in_color", "in_material")],
            index_buffer=indices, index_element_size=4))
        self._face_mapped = (self._keep(ctx.vertex_array(
            self._map_program,
            [(texels, "2i", "in_texel"),
             (attributes, "3x4 4f 3f", "in_material", "in_map")],  # colour: the map's
            index_buffer=indices, index_element_size=4))
                             if self._map_program is not None else None)

        self._thin_program, self._thin = self._make_thin(texels, attributes, indices, layout)
        self._eye_program, self._eye = self._make_eye(texels, attributes, indices)

        self._box_program = self._program("box.vert", "box.frag")
        self._box = self._keep(ctx.vertex_array(
            self._box_program, [(self._keep(ctx.buffer(BOX_CORNERS.tobytes())), "3f",
                                 "in_corner")],
            index_buffer=self._keep(ctx.buffer(BOX_TRIANGLES.tobytes())), index_element_size=4))
        self._rest_boxes = rest_boxes(scene)
        # One occlusion query per view and tested block (every block after the skin).
        self._queries = [[ctx.query(samples=True) for _ in scene.blocks[1:]]
                         for _ in self._cameras]
        self._boxes = [self._rest_boxes.copy() for _ in range(SLOTS)]
        #: Test each mesh after the skin against a box that holds it and skip the hidden
        #: ones (:mod:`.occlusion`; exact). Off by default: on llvmpipe each test waits for
        #: the rasteriser, and on the benchmark sentence that cost 5-10 % more than the
        #: hidden teeth and far eye it saved (docs/render.md "Drawing less").
        self.occlusion_culling = False

        self._make_post_filter(settings)
        #: The edge filter leaves the thin strands alone: they carry their own coverage,
        #: which the filter would only smear (its sub-pixel blend); so with the filter (and
        #: one sample a pixel, the scene's depth then the output's size) they are drawn
        #: after it, over the filtered frame.
        self._thin_after_filter = (self._thin is not None and settings.post_filter
                                   and not self.samples and settings.supersample == 1)
        self._slots = [self._make_targets() for _ in range(SLOTS)]
        # numpy is row-major, GL column-major: the transpose's bytes are GL's layout.
        self._camera_bytes = [(c.view_matrix.T.astype(np.float32).tobytes(),
                               c.projection_matrix.T.astype(np.float32).tobytes())
                              for c in self._cameras]
        # Meshes no pose can move or re-light (eyeballs, upper teeth and gums, fixed to the
        # skull) look the same in every frame: they are drawn once, with the background,
        # into a layer that each frame starts from (colour and depth) instead of a clear.
        # Thin strands are blended over whatever lies behind them, moving or not: never static.
        static = [bool(b.count) and not b.thin and not scene.dynamic[b.vertices].any()
                  for b in scene.blocks]
        self._static_blocks = tuple(i for i, s in enumerate(static) if s)
        late = [bool(b.thin and b.count) and self._thin_after_filter for b in scene.blocks]
        self._late_blocks = tuple(i for i, s in enumerate(late) if s)
        self._frame_blocks = tuple(i for i, s in enumerate(static) if not s and not late[i])
        self._static_layer = self._make_static_layer() if self._static_blocks else None

    def _quad_buffer(self) -> moderngl.Buffer:
        """The full-viewport quad's four corners (a triangle strip), one buffer for every
        pass over the frame."""
        if self._quad is None:
            self._quad = self._keep(self._ctx.buffer(
                np.array([-1, -1, 1, -1, -1, 1, 1, 1], np.float32).tobytes()))
        return self._quad

    def _make_post_filter(self, settings) -> None:
        """The passes after the scene's draw: the edge filter (``normal``: with its mask
        pass; its tiles are made on first use, :meth:`_make_edge_tiles`) or the box filter
        down from a supersampled scene (``best``)."""
        ctx = self._ctx
        quad = self._quad_buffer()
        self._post = None
        #: The edge filter runs over the tiles that may hold an edge (:mod:`.edges`), the
        #: rest of the frame copied as drawn; False: over the whole rectangle of the drawn
        #: meshes (the same pixels where the tiles hold every edge; for checks and baselines).
        #: Off by default: since the filter skips the pixels without an edge by its mask
        #: (:meth:`_filter_rectangles_masked`), the whole rectangle costs less than the
        #: tiles' search on the calling thread at every size (docs/render.md "The
        #: rasteriser's share"; :data:`.edges.MIN_PIXELS` was where the tiles paid before).
        self.edge_tiles = False
        self._edge_tiles = None
        if settings.post_filter:
            program = self._program("texel.vert", "fxaa.frag", u_frame=0)
            program["u_texel"].value = (1.0 / self.size[0], 1.0 / self.size[1])
            self._post = self._keep(ctx.vertex_array(program, [(quad, "2f", "in_corner")]))
            # Its first pass over a frame's rectangles: the pixels as drawn, and the edge
            # pixels marked in a depth buffer, against which the filter's pass is tested.
            self._edge_mask = self._keep(ctx.vertex_array(
                self._program("texel.vert", "fxaa.frag", ("EDGE_MASK",), u_frame=0),
                [(quad, "2f", "in_corner")]))
            self._filter_program = program  # the tiles' draw (:meth:`_make_edge_tiles`)
        elif settings.supersample > 1:
            program = self._program("texel.vert", "downsample.frag", u_frame=0,
                                    u_factor=settings.supersample)
            self._post = self._keep(ctx.vertex_array(program, [(quad, "2f", "in_corner")]))

    def _make_thin(self, texels, attributes, indices, layout) -> tuple:
        """(program, vertex array) for the thin blocks (docs/render.md "Thin strands"), or
        (None, None) when the face has none: the face shader compiled with THIN, reading
        each vertex's partner texel and its side of the ribbon."""
        scene = self._scene
        if scene.partners is None:
            return None, None
        program = self._program("face.vert", "face.frag", ("THIN",), u_positions=0, u_normals=1)
        partner_texel = layout.texel_of_vertex[scene.partners].astype(np.int32)
        vertex = np.arange(scene.vertex_count)
        side = np.sign(vertex - scene.partners).astype(np.float32)  # -1, +1; 0 at a tip
        partners = self._keep(self._ctx.buffer(np.stack(
            [partner_texel % layout.width, partner_texel // layout.width], axis=1)
            .astype(np.int32).tobytes()))
        sides = self._keep(self._ctx.buffer(side.tobytes()))
        array = self._keep(self._ctx.vertex_array(
            program,
            [(texels, "2i", "in_texel"), (attributes, "3f 4f 3x4", "in_color", "in_material"),
             (partners, "2i", "in_partner"), (sides, "f", "in_side")],
            index_buffer=indices, index_element_size=4))
        return program, array

    def _make_eye(self, texels, attributes, indices) -> tuple:
        """(program, vertex array) for the eyeballs whose iris is drawn where the gaze puts
        it (the face shader compiled with EYE; :func:`.materials.eye_blocks`), or
        (None, None) when the face has none; the gaze starts straight ahead."""
        poles = eye_blocks(self._scene)
        self._eye_blocks = frozenset(poles)
        self._gaze = (0.0, 0.0)
        if not poles:
            return None, None
        program = self._program("face.vert", "face.frag", ("EYE",), u_positions=0, u_normals=1)
        for name, value in eye_uniforms(list(poles.values())).items():
            if isinstance(value, bytes):
                program[name].write(value)
            else:
                program[name].value = value
        program["u_gaze"].value = (0.0, 0.0, 1.0)
        array = self._keep(self._ctx.vertex_array(
            program, [(texels, "2i", "in_texel"), (attributes, "3f 4f 3x4", "in_color", "in_material")],
            index_buffer=indices, index_element_size=4))
        return program, array

    def set_rigid(self, row) -> None:
        """Use a frame's rigid values (:data:`lipscript.motion.rigid.CHANNELS`, (5,)
        degrees) for the frames drawn from now on: the eyes look along ``gaze.yaw`` and
        ``gaze.pitch`` (the iris, pupil and cornea turn over the fixed ball). The first
        new gaze takes the eyeballs out of the static layer (:attr:`static_meshes`)."""
        from ..motion.rigid import CHANNELS

        row = np.asarray(row, dtype=float).reshape(-1)
        if row.shape != (len(CHANNELS),) or not np.isfinite(row).all():
            raise RenderError(f"a frame's rigid values must be {len(CHANNELS)} finite numbers "
                              f"({', '.join(CHANNELS)}), got {np.asarray(row).tolist()!r}")
        gaze = (float(row[CHANNELS.index("gaze.yaw")]), float(row[CHANNELS.index("gaze.pitch")]))
        if gaze == self._gaze or self._eye is None:
            return
        self._gaze = gaze
        yaw, pitch = np.radians(gaze)
        # R_y(yaw) R_x(pitch) applied to +z (motion.rigid's conventions: pitch > 0 looks down).
        direction = (np.sin(yaw) * np.cos(pitch), -np.sin(pitch), np.cos(yaw) * np.cos(pitch))
        with self._ctx:
            self._eye_program["u_gaze"].value = tuple(float(v) for v in direction)
            if self._eye_blocks & set(self._static_blocks):
                # The eyes move now: drawn in every frame from here on, no longer in the
                # static layer (drawn again without them, once).
                self._static_blocks = tuple(i for i in self._static_blocks if i not in self._eye_blocks)
                self._frame_blocks = tuple(sorted(set(self._frame_blocks) | self._eye_blocks))
                if self._static_blocks:
                    self._draw_blocks(self._static_layer, 0, self._static_blocks, clear=True)
                else:
                    self._static_layer = None

    def _make_skin_texture(self, image) -> moderngl.Texture:
        """The skin's colour map (sRGB) as a mipmapped texture (unit 2)."""
        height, width = image.shape[:2]
        texture = self._keep(self._ctx.texture((width, height), 3, np.ascontiguousarray(image).tobytes(),
                                               alignment=1))
        texture.repeat_x = texture.repeat_y = False
        texture.build_mipmaps()
        # Bilinear within the nearest mipmap level (the cheapest filter that neither
        # shimmers nor blurs at the sizes drawn); the shader picks the level from the
        # footprint's shorter axis where the skin is seen at a grazing angle (the side of
        # the face in profile), which the driver's anisotropic filter did at three times
        # the cost (docs/render.md "The rasteriser's share").
        texture.filter = (moderngl.LINEAR_MIPMAP_NEAREST, moderngl.LINEAR)
        return texture

    def _make_static_layer(self) -> moderngl.Framebuffer:
        """The background and the static meshes in every view, drawn once: colour and depth
        in the scene framebuffer's formats (so a frame starts as a plain copy of it)."""
        ctx, factor = self._ctx, self._settings.supersample
        size = (self.size[0] * factor, self.size[1] * factor)
        layer = self._keep(ctx.framebuffer(
            color_attachments=[self._keep(ctx.renderbuffer(size, components=4,
                                                           samples=self.samples))],
            depth_attachment=self._keep(ctx.depth_renderbuffer(size, samples=self.samples))))
        self._draw_blocks(layer, 0, self._static_blocks, clear=True)
        return layer

    def _make_targets(self) -> dict:
        """One frame's framebuffers: the scene (multisampled and enlarged as the preset
        says), its resolved texture for the post pass, and the output that is read back."""
        ctx, settings = self._ctx, self._settings
        factor = settings.supersample
        scene_size = (self.size[0] * factor, self.size[1] * factor)
        targets = {}
        depth = self._keep(ctx.depth_renderbuffer(scene_size, samples=self.samples))
        if self._post is None:
            # One sample a pixel: a texture, which the YUV pass (:meth:`_read_yuv420p`) reads.
            color = self._keep(ctx.renderbuffer(scene_size, components=4, samples=self.samples)
                               if self.samples else ctx.texture(scene_size, 4))
            targets["scene"] = targets["output"] = self._keep(
                ctx.framebuffer(color_attachments=[color], depth_attachment=depth))
            targets["output colour"] = color
            return targets
        frame = self._keep(ctx.texture(scene_size, 4))
        frame.filter = (moderngl.LINEAR, moderngl.LINEAR)
        frame.repeat_x = frame.repeat_y = False
        targets["frame"] = frame
        if self.samples:
            color = self._keep(ctx.renderbuffer(scene_size, components=4, samples=self.samples))
            targets["scene"] = self._keep(ctx.framebuffer(color_attachments=[color],
                                                          depth_attachment=depth))
            targets["resolved"] = self._keep(ctx.framebuffer(color_attachments=[frame]))
        else:
            targets["scene"] = self._keep(ctx.framebuffer(color_attachments=[frame],
                                                          depth_attachment=depth))
        output = self._keep(ctx.texture(self.size, 4))  # the YUV pass reads it
        targets["output colour"] = output
        if settings.post_filter:
            # Colour alone, so that a frame is copied to the output without its depth.
            targets["frame only"] = self._keep(ctx.framebuffer(color_attachments=[frame]))
            targets["output only"] = self._keep(ctx.framebuffer(color_attachments=[output]))
            # The edge pixels' mask (depth 1 on an edge, 0 elsewhere) for the filter's pass.
            targets["output masked"] = self._keep(ctx.framebuffer(
                color_attachments=[output], depth_attachment=self._keep(ctx.depth_renderbuffer(self.size))))
        if self._thin_after_filter:
            # The thin strands are drawn over the filtered frame, depth-tested against the
            # scene's depth (never written: the clear before the filter keeps it).
            targets["output"] = self._keep(ctx.framebuffer(color_attachments=[output],
                                                           depth_attachment=depth))
            targets["output"].depth_mask = False
        else:
            targets["output"] = self._keep(ctx.framebuffer(color_attachments=[output]))
        return targets

    # -- information --------------------------------------------------------------------
    @property
    def node_count(self) -> int:
        """N, the deformable nodes a pose must give."""
        return self._scene.node_count

    @property
    def gl_info(self) -> dict:
        """``GL_VENDOR``, ``GL_RENDERER``, ``GL_VERSION`` of the context in use."""
        with self._ctx:
            return gl_info(self._ctx)

    @property
    def column_bytes(self) -> int:
        """GPU memory held by the uploaded pose columns, bytes."""
        return self._pose.column_bytes

    @property
    def triangles_drawn(self) -> int:
        """Triangles per view and frame (always-degenerate ones are left out)."""
        return self._scene.triangle_count

    @property
    def static_meshes(self) -> tuple:
        """Names of the meshes drawn once into the static layer, not in every frame."""
        return tuple(self._scene.blocks[i].name for i in self._static_blocks)

    def posed_vertices(self) -> tuple:
        """(positions, normals), two (V, 3) float32 arrays: the drawn vertices of the last
        frame drawn by :meth:`render` or :meth:`render_weights`, as the GPU computed them."""
        with self._ctx:
            return self._pose.read(0)

    # -- drawing ------------------------------------------------------------------------
    def render(self, positions, rigid=None) -> np.ndarray:
        """One frame, (H, W, 3) uint8, of the (N, 3) pose ``positions`` (cm, the head's
        frame), the head turned by the rigid row ``rigid`` ((5,) deg; None: still)."""
        positions = self._check_pose(positions)
        if rigid is not None:
            self.set_rigid(rigid)
        vertices = self._scene.vertex_positions(positions)
        self._boxes[0] = self._turned(0, vertex_boxes(self._scene, vertices), rigid)
        # Several renderers may be alive: every GL call runs with this one's context current.
        with self._ctx:
            self._pose.pose_vertices(0, vertices)
            self._draw(0)
            return self._read(0)

    def use_basis(self, basis) -> None:
        """Upload the pose columns of ``basis`` (a :class:`~lipscript.motion.basis.PoseBasis`
        of this face) for :meth:`render_weights`; replaces any earlier basis."""
        with self._ctx:
            self._pose.use_basis(basis)

    def render_weights(self, weights, timings: dict | None = None, rigid=None) -> np.ndarray:
        """One frame, (H, W, 3) uint8, of the (J,) ``weights`` over the basis in use, the
        head turned by the rigid row ``rigid`` ((5,) deg; None: still).

        ``timings``, a dict, gains the seconds this frame spent in each stage: ``prepare``
        (weights, positions, normals), ``draw`` (the views), ``resolve`` (multisample
        resolve and post pass), ``read-back``. Measuring waits for the GPU after every
        stage, so a timed frame is slower than an untimed one.
        """
        if rigid is not None:
            self.set_rigid(rigid)
        with self._ctx:
            stages = _Stages(self._ctx, timings)
            self._pose_weights(0, weights, rigid)
            self._draw(0, stages)
            image = self._read(0)
            stages.mark("read-back")
            return image

    def render_weights_sequence(self, weights: Iterable, rigid: Iterable | None = None
                                ) -> Iterator[np.ndarray]:
        """Frames for (F, J) weights (or any iterable of (J,) vectors), in order, with the
        next frame drawn before the previous one is read back; ``rigid``: the frames' rigid
        rows ((F, 5) deg, or an iterable of (5,) rows read in step; None: a still head)."""
        pending = None
        rows = zip(weights, rigid) if rigid is not None else ((w, None) for w in weights)
        for index, (row, turn) in enumerate(rows):
            slot = index % SLOTS
            if turn is not None:
                self.set_rigid(turn)
            with self._ctx:
                self._pose_weights(slot, row, turn)
                self._draw(slot)
                image = None if pending is None else self._read(pending)
            if image is not None:
                yield image
            pending = slot
        if pending is not None:
            with self._ctx:
                image = self._read(pending)
            yield image

    def render_sequence(self, frames: Iterable) -> Iterator[np.ndarray]:
        """Frames for an (F, N, 3) array (or any iterable of (N, 3) poses), one at a time."""
        for positions in frames:
            yield self.render(positions)

    def _turned(self, slot: int, boxes: np.ndarray, rigid) -> np.ndarray:
        """Record the slot's head transform for the rigid row ``rigid`` (None or a still
        head: none) and return the (B, 2, 3) ``boxes`` of its blocks turned with it (each
        the box of its turned corners, so it still holds the block)."""
        rigid = np.zeros(len(CHANNELS)) if rigid is None else np.asarray(rigid, dtype=float)
        if rigid.shape != (len(CHANNELS),) or not np.isfinite(rigid).all():
            raise RenderError(f"a rigid row must be {len(CHANNELS)} finite angles "
                              f"({', '.join(CHANNELS)}), got {rigid!r}")
        self._rows[slot] = rigid
        if not rigid[:3].any():
            self._heads[slot] = None
            return boxes
        head = head_transform(rigid, self._pivot)
        self._heads[slot] = head
        corners = boxes[:, :1] + BOX_CORNERS[None] * (boxes[:, 1:] - boxes[:, :1])  # (B, 8, 3)
        turned = corners @ head[:3, :3].T + head[:3, 3]
        return np.stack([turned.min(axis=1), turned.max(axis=1)], axis=1)

    def _pose_weights(self, slot: int, weights, rigid=None) -> None:
        basis = self._pose.basis
        if basis is None:
            raise RenderError("render_weights needs a basis: call use_basis(motion.basis) first")
        weights = np.asarray(weights, dtype=float)
        if weights.shape != (basis.column_count,):
            raise RenderError(f"a weight vector must have the basis's {basis.column_count} "
                              f"entries, got shape {weights.shape}")
        if not np.isfinite(weights).all():
            column = int(np.flatnonzero(~np.isfinite(weights))[0])
            raise RenderError(f"weight of column {basis.names[column]!r} is not finite")
        self._pose.pose_weights(slot, weights)
        self._boxes[slot] = self._turned(
            slot, weight_boxes(self._rest_boxes, self._pose.column_extents, weights), rigid)

    def _draw(self, slot: int, stages=None) -> None:
        """Normals of the slot's posed positions, the views, the preset's post pass;
        ``stages`` (a :class:`_Stages`) times them."""
        stages = stages or _Stages(None, None)
        self._pose.compute_normals(slot)
        stages.mark("prepare")
        self._draw_views(slot)
        stages.mark("draw")
        self._post_process(slot)
        stages.mark("resolve")

    def _draw_views(self, slot: int) -> None:
        target = self._slots[slot]["scene"]
        # The static layer holds the meshes at rest: a turned head draws them too.
        if self._static_layer is None or self.occlusion_culling or self._heads[slot] is not None:
            self._draw_blocks(target, slot, [i for i in range(len(self._scene.blocks))
                                             if i not in self._late_blocks], clear=True)
            return
        # Colour and depth of the background and the static meshes, then the moving ones
        # over them (depth-tested against the static ones as if drawn in the same pass).
        self._ctx.copy_framebuffer(target, self._static_layer)
        self._draw_blocks(target, slot, self._frame_blocks, clear=False)

    def _draw_blocks(self, target, slot: int, blocks, clear: bool) -> None:
        """Draw the scene's ``blocks`` (indices, the skin's first) in every view into ``target`` with the slot's
        posed vertices; ``clear``: start from the background."""
        ctx = self._ctx
        factor = self._settings.supersample
        target.use()
        target.viewport = (0, 0, *target.size)
        if clear:
            target.clear(*self.background, 1.0)
        ctx.enable(moderngl.DEPTH_TEST)
        self._pose.positions[slot].use(0)
        self._pose.normals[slot].use(1)
        if self._skin_texture is not None:
            self._skin_texture.use(2)
        programs = [p for p in (self._face_program, self._map_program, self._thin_program,
                                 self._eye_program)
                    if p is not None]
        head = self._heads[slot]
        head_bytes = (np.eye(4) if head is None else head).T.astype(np.float32).tobytes()
        for program in programs:
            program["u_head"].write(head_bytes)
        thin = [i for i in blocks if self._scene.blocks[i].thin and self._scene.blocks[i].count]
        opaque = [i for i in blocks if not self._scene.blocks[i].thin]
        boxes = self._boxes[slot]
        for camera, (view, projection), queries in zip(self._cameras, self._camera_bytes,
                                                       self._queries):
            target.viewport = tuple(v * factor for v in camera.viewport)
            for program in programs:
                program["u_view"].write(view)
                program["u_projection"].write(projection)
            if thin:
                self._thin_program["u_viewport"].value = tuple(float(v * factor)
                                                               for v in camera.viewport[2:])
            testable = in_front_of_near_plane(boxes, camera) & self.occlusion_culling
            if testable.any():
                self._box_program["u_view"].write(view)
                self._box_program["u_projection"].write(projection)
            for i in opaque:
                block = self._scene.blocks[i]
                if i == 0 or not testable[i]:  # the skin is the occluder: always drawn
                    self._draw_block(block, i)
                    continue
                box, query = boxes[i], queries[i - 1]
                self._box_program["u_low"].value = tuple(box[0])
                self._box_program["u_high"].value = tuple(box[1])
                ctx.disable(moderngl.CULL_FACE)
                # moderngl applies a framebuffer's write masks when it is bound.
                target.color_mask = (False, False, False, False)
                target.depth_mask = False
                target.use()
                with query:
                    self._box.render(moderngl.TRIANGLES)
                target.color_mask = (True, True, True, True)
                target.depth_mask = True
                target.use()
                with query.crender:
                    self._draw_block(block, i)
            if thin:
                self._draw_thin(target, thin)
        ctx.disable(moderngl.CULL_FACE | moderngl.DEPTH_TEST)

    def _draw_thin(self, target, blocks) -> None:
        """The thin blocks over what is drawn: depth-tested but not written, blended by
        their coverage (one colour for all strands, so the order they overlap in barely
        matters; it is fixed, so frames are the same every run)."""
        ctx = self._ctx
        ctx.disable(moderngl.CULL_FACE)
        ctx.enable(moderngl.BLEND)
        # Colour over, the target's alpha kept.
        ctx.blend_func = (moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA, moderngl.ZERO, moderngl.ONE)
        writes_depth = target.depth_mask
        target.depth_mask = False
        target.use()
        for i in blocks:
            block = self._scene.blocks[i]
            self._thin.render(moderngl.TRIANGLES, vertices=3 * block.count, first=3 * block.first)
        target.depth_mask = writes_depth
        target.use()
        ctx.disable(moderngl.BLEND)
        ctx.blend_func = moderngl.DEFAULT_BLENDING

    def _draw_block(self, block, index: int = -1) -> None:
        if block.culled:
            self._ctx.enable(moderngl.CULL_FACE)
        else:
            self._ctx.disable(moderngl.CULL_FACE)
        plain = block.count - block.mapped
        if plain:
            array = self._eye if index in self._eye_blocks else self._face
            array.render(moderngl.TRIANGLES, vertices=3 * plain, first=3 * block.first)
        if block.mapped:
            self._face_mapped.render(moderngl.TRIANGLES, vertices=3 * block.mapped,
                                     first=3 * (block.first + plain))

    def hidden_blocks(self) -> list:
        """Per view, the names of the meshes the last frame found hidden and did not draw
        (waits for the GPU; for checks)."""
        with self._ctx:
            return [[block.name for block, query in zip(self._scene.blocks[1:], queries)
                     if query.samples == 0] for queries in self._queries]

    def _post_process(self, slot: int) -> None:
        """The multisample resolve and the preset's post pass into the output."""
        if self._post is None:
            return
        ctx, targets = self._ctx, self._slots[slot]
        if self.samples:
            ctx.copy_framebuffer(targets["resolved"], targets["scene"])
        output = targets["output"]
        output.use()
        output.viewport = (0, 0, *self.size)
        targets["frame"].use(0)
        if self._settings.post_filter and self.edge_tiles:
            # The frame as drawn, then the filter over the tiles that may hold an edge.
            ctx.copy_framebuffer(targets["output only"], targets["frame only"])
            output.use()
            self._draw_tiles(slot)
        elif self._settings.post_filter:
            # Outside the face's rectangles the frame is the background: clear, filter within.
            self._filter_rectangles_masked(targets["output masked"], self._frame_rectangles(slot))
        if self._settings.post_filter:
            if self._late_blocks:
                self._draw_blocks(output, slot, self._late_blocks, clear=False)
        else:
            self._post.render(moderngl.TRIANGLE_STRIP)

    def _filter_rectangles_masked(self, masked, rectangles) -> None:
        """The edge filter over ``rectangles`` (x, y, width, height) of the frame into
        ``masked`` (the output with the mask's depth buffer), the rest cleared to the
        background: first every pixel as drawn with its edge mark (fxaa.frag's EDGE_MASK
        pass, depth 1 on an edge), then the filter depth-tested at 0.5, so it shades only
        the groups of pixels that hold an edge. The same pixels as the filter over the
        whole rectangles, for 4 % of them at its full cost."""
        ctx = self._ctx
        masked.use()
        masked.viewport = (0, 0, *self.size)
        masked.clear(*self.background, 1.0)
        ctx.enable(moderngl.DEPTH_TEST)
        for array, test in ((self._edge_mask, "1"), (self._post, "<")):
            ctx.depth_func = test
            for rectangle in rectangles:
                masked.scissor = rectangle
                array.render(moderngl.TRIANGLE_STRIP)
        masked.scissor = None
        ctx.depth_func = "<"
        ctx.disable(moderngl.DEPTH_TEST)

    def _make_edge_tiles(self) -> None:
        """The tiles' search (:class:`.edges.EdgeTiles`) and a buffer and vertex array a
        slot for their rectangles; made when :attr:`edge_tiles` is first used, since it is
        off by default (its search takes about 0.1 s to set up)."""
        ctx = self._ctx
        self._edge_tiles = EdgeTiles(self._scene, self._cameras, self.size)
        # Two triangles a tile rectangle, one buffer a slot (rewritten every frame).
        most = 6 * self._edge_tiles.grid[0] * self._edge_tiles.grid[1]
        self._tile_buffers = [self._keep(ctx.buffer(reserve=8 * most)) for _ in range(SLOTS)]
        self._tile_arrays = [self._keep(ctx.vertex_array(self._filter_program,
                                                         [(b, "2f", "in_corner")]))
                             for b in self._tile_buffers]

    def _draw_tiles(self, slot: int) -> None:
        """The edge filter over the slot's edge tiles (:class:`.edges.EdgeTiles`, from the
        posed vertices read back), as two triangles a rectangle in one draw."""
        if self._edge_tiles is None:
            self._make_edge_tiles()
        positions, normals = self._pose.read(slot)
        rectangles = self._edge_tiles.rectangles(positions, normals, self._heads[slot],
                                                 self._frame_rectangles(slot), self._boxes[slot])
        #: The last frame's edge-filter rectangles (x, y, width, height; for checks).
        self.last_tile_rectangles = rectangles
        if not rectangles:
            return
        box = np.array(rectangles, dtype=float)  # (R, 4) x, y, width, height
        low = box[:, :2] / self.size * 2 - 1
        high = (box[:, :2] + box[:, 2:]) / self.size * 2 - 1
        corners = np.stack([low, np.stack([high[:, 0], low[:, 1]], axis=1), high,
                            low, high, np.stack([low[:, 0], high[:, 1]], axis=1)], axis=1)
        self._tile_buffers[slot].write(corners.astype(np.float32).tobytes())
        self._tile_arrays[slot].render(moderngl.TRIANGLES, vertices=6 * len(rectangles))

    def _frame_rectangles(self, slot: int) -> list:
        """Per view, the pixel rectangle the edge filter covers in this frame: the screen
        rectangle of the box that holds every drawn mesh in the slot's pose (the blocks'
        boxes, :mod:`.occlusion`), grown by the filter's slack, within the rectangle of any
        pose (:func:`.camera.screen_rectangles` of the framed set). Outside it the frame
        is the background, which the filter leaves as it is. A head turned past the range
        :data:`~lipscript.motion.rigid.HEAD_RANGE_DEG` (an imported or written rigid row) is
        not held by that rectangle: its own box's rectangle alone."""
        beyond = np.abs(self._rows[slot][:3]).max() > HEAD_RANGE_DEG
        boxes = self._boxes[slot][[i for i, b in enumerate(self._scene.blocks) if b.count]]
        union = np.array([[boxes[:, 0].min(axis=0), boxes[:, 1].max(axis=0)]])
        corners = (union[0, 0] + BOX_CORNERS * (union[0, 1] - union[0, 0]))
        rectangles = []
        for camera, any_pose in zip(self._cameras, self._filter_rectangles):
            if not in_front_of_near_plane(union, camera)[0]:
                rectangles.append(any_pose)
                continue
            (x, y, width, height), = screen_rectangles([camera], corners, self.size,
                                                       _FILTER_SLACK)
            if beyond:
                rectangles.append((x, y, width, height))
                continue
            low = np.maximum((x, y), any_pose[:2])
            high = np.minimum((x + width, y + height),
                              (any_pose[0] + any_pose[2], any_pose[1] + any_pose[3]))
            if (high > low).all():
                rectangles.append((int(low[0]), int(low[1]), int(high[0] - low[0]),
                                   int(high[1] - low[1])))
        return rectangles

    def _read(self, slot: int) -> np.ndarray:
        if self.pixel_format == "yuv420p":
            return self._read_yuv420p(slot)
        output = self._slots[slot]["output"]
        data = output.read(viewport=(0, 0, *self.size), components=3, alignment=1)
        width, height = self.size
        # GL's rows run bottom to top.
        return np.frombuffer(data, dtype=np.uint8).reshape(height, width, 3)[::-1].copy()

    def use_pixel_format(self, pixel_format: str) -> None:
        """Frames from now on as ``"rgb24"`` ((H, W, 3) uint8, the default) or
        ``"yuv420p"``: one (H + H/2, W) uint8 array, the I420 layout ffmpeg reads (the Y
        plane's rows, then the U plane's and the V plane's bytes), BT.601 limited range,
        each chroma value the mean of the 2 x 2 pixels it covers; converted on the GPU
        (:meth:`_read_yuv420p`), so the encoder gets half the bytes and converts nothing.
        Needs an even width and height."""
        if pixel_format not in PIXEL_FORMATS:
            raise RenderError(f"pixel format {pixel_format!r} is not one of "
                              f"{', '.join(PIXEL_FORMATS)}")
        width, height = self.size
        if pixel_format == "yuv420p" and (width % 2 or height % 2):
            raise RenderError(f"yuv420p frames need an even width and height, got "
                              f"{width}x{height}")
        if pixel_format == "yuv420p" and self._yuv is None:
            with self._ctx:
                self._yuv = self._make_yuv()
        self.pixel_format = pixel_format

    @property
    def frame_shape(self) -> tuple:
        """The shape of a frame in :attr:`pixel_format`: (H, W, 3) or (H + H/2, W)."""
        width, height = self.size
        return (height, width, 3) if self.pixel_format == "rgb24" else (height + height // 2, width)

    def _make_yuv(self) -> tuple:
        """(programs for the Y plane and the chroma planes, vertex arrays over one quad,
        a target per slot: an R8 texture of the Y plane with the U and V planes below)."""
        ctx = self._ctx
        width, height = self.size
        quad = self._quad_buffer()
        arrays = []
        for defines in ((), ("CHROMA",)):
            program = self._program("texel.vert", "yuv420.frag", defines, u_frame=0,
                                    u_top=height - 1)
            array = self._keep(ctx.vertex_array(program, [(quad, "2f", "in_corner")]))
            arrays.append((program, array))
        targets = [self._keep(ctx.framebuffer(color_attachments=[
            self._keep(ctx.texture((width, height + height // 2), 1))])) for _ in range(SLOTS)]
        return arrays, targets

    def _read_yuv420p(self, slot: int) -> np.ndarray:
        """The slot's output frame converted on the GPU and read back in I420 order
        (:meth:`use_pixel_format`)."""
        (luma, chroma), targets = self._yuv
        width, height = self.size
        target = targets[slot]
        target.use()
        self._slots[slot]["output colour"].use(0)
        half = (width // 2, height // 2)
        for (program, array), origin, size, row in (
                (luma, (0, 0), (width, height), _YUV_ROWS[0]),
                (chroma, (0, height), half, _YUV_ROWS[1]),
                (chroma, (half[0], height), half, _YUV_ROWS[2])):
            target.viewport = (*origin, *size)
            program["u_origin"].value = origin
            program["u_row"].value = row
            array.render(moderngl.TRIANGLE_STRIP)
        data = np.frombuffer(target.read(viewport=(0, 0, width, height + height // 2),
                                         components=1, alignment=1), dtype=np.uint8)
        # The U and V planes lie side by side in the target's rows: I420 has them one after
        # the other.
        planes = data[width * height:].reshape(height // 2, 2, width // 2)
        return np.concatenate([data[: width * height], planes[:, 0].ravel(),
                               planes[:, 1].ravel()]).reshape(height + height // 2, width)

    def _check_pose(self, positions) -> np.ndarray:
        positions = np.asarray(positions, dtype=float)
        if positions.shape != (self._scene.node_count, 3):
            raise RenderError(
                f"a pose must be an ({self._scene.node_count}, 3) array of node positions "
                f"(skin then tongue), got shape {positions.shape}"
            )
        if not np.isfinite(positions).all():
            node = int(np.flatnonzero(~np.isfinite(positions).all(axis=1))[0])
            raise RenderError(f"pose has a non-finite position at deformable node {node}")
        return positions

    # -- lifetime -----------------------------------------------------------------------
    def _release_objects(self) -> None:
        if self._pose is not None:
            self._pose.release()
            self._pose = None
        for obj in reversed(self._objects):
            obj.release()
        self._objects.clear()

    def release(self) -> None:
        """Free the GL objects and the context (idempotent)."""
        if self._ctx is None:
            return
        with self._ctx:
            self._release_objects()
        self._ctx.release()
        self._ctx = None

    def __enter__(self) -> "Renderer":
        return self

    def __exit__(self, *exc) -> None:
        self.release()


class _Stages:
    """Adds the seconds since the previous mark to ``timings[stage]``, after waiting for
    the GPU; does nothing when ``timings`` is None."""

    def __init__(self, ctx, timings):
        self._ctx = ctx
        self._timings = timings
        if timings is not None:
            ctx.finish()
        self._last = time.perf_counter()

    def mark(self, stage: str) -> None:
        if self._timings is None:
            return
        self._ctx.finish()
        now = time.perf_counter()
        self._timings[stage] = self._timings.get(stage, 0.0) + now - self._last
        self._last = now
