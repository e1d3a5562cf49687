"""The headless face renderer: poses in, RGB frames out.

The renderer draws whatever face it is given (meshes, per-vertex colours, render-only
parts) and knows nothing of phonemes. One GL context, one program and one set of buffers
serve a whole sequence; per frame only the posed vertex positions and their recomputed
normals are uploaded.
"""

from __future__ import annotations

from pathlib import Path
from typing import Iterable, Iterator

import moderngl
import numpy as np

from ..errors import RenderError
from ..options import check_size, parse_color, parse_size  # noqa: F401 (parse_size re-exported)
from .camera import cameras, check_view, framing_points
from .context import create_context, gl_info
from .materials import static_attributes
from .scene import build_scene

SHADER_DIR = Path(__file__).resolve().parent / "shaders"

DEFAULT_BACKGROUND = "#2b2d33"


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
    samples : int
        Multisampling (0 or 1 for none), capped at what the driver offers.

    Use as a context manager, or call :meth:`release`, to free the GL objects.
    """

    def __init__(self, face, size=(640, 480), view="front", background=DEFAULT_BACKGROUND,
                 samples=4):
        self.size = check_size(size)
        self.view = check_view(view)
        self.background = parse_color(background)
        if samples not in (0, 1, 2, 4, 8, 16):
            raise RenderError(f"multisampling {samples!r} must be 0 (none), 2, 4, 8 or 16")
        self._scene = build_scene(face)
        self._cameras = cameras(self.view, self.size, framing_points(self._all_rest_vertices()))
        self._ctx = create_context()
        try:
            self._setup(int(samples))
        except moderngl.Error as error:
            renderer = self._ctx.info.get("GL_RENDERER", "this OpenGL driver")
            self._ctx.release()
            raise RenderError(f"cannot set up rendering on {renderer}: "
                              f"{str(error).strip().splitlines()[0]}") from error
        except BaseException:
            self._ctx.release()
            raise

    # -- setup --------------------------------------------------------------------------
    def _all_rest_vertices(self) -> np.ndarray:
        return self._scene.vertex_positions(self._scene.rest_positions)

    def _setup(self, samples: int) -> None:
        ctx = self._ctx
        scene = self._scene
        self.samples = max(0, min(samples, int(ctx.max_samples))) if samples > 1 else 0
        self._program = ctx.program(
            vertex_shader=(SHADER_DIR / "face.vert").read_text(),
            fragment_shader=(SHADER_DIR / "face.frag").read_text(),
        )
        static = static_attributes(scene)
        self._interleaved = np.zeros((scene.vertex_count, 6), dtype=np.float32)
        self._dynamic = ctx.buffer(reserve=self._interleaved.nbytes, dynamic=True)
        self._static = ctx.buffer(np.ascontiguousarray(static, dtype=np.float32).tobytes())
        self._indices = ctx.buffer(np.ascontiguousarray(scene.triangles).tobytes())
        self._vao = ctx.vertex_array(
            self._program,
            [(self._dynamic, "3f 3f", "in_position", "in_normal"),
             (self._static, "3f 4f", "in_color", "in_material")],
            index_buffer=self._indices,
            index_element_size=4,
        )
        self._framebuffers = []
        self._target = self._make_framebuffer(self.samples)
        self._resolved = self._make_framebuffer(0) if self.samples else self._target

    def _make_framebuffer(self, samples: int) -> moderngl.Framebuffer:
        ctx = self._ctx
        color = ctx.renderbuffer(self.size, components=4, samples=samples)
        depth = ctx.depth_renderbuffer(self.size, samples=samples)
        framebuffer = ctx.framebuffer(color_attachments=[color], depth_attachment=depth)
        self._framebuffers.append((framebuffer, color, depth))
        return framebuffer

    # -- information --------------------------------------------------------------------
    @property
    def node_count(self) -> int:
        """N, the deformable nodes a pose must give."""
        return self._scene.node_count

    @property
    def gl_info(self) -> dict:
        """``GL_VENDOR``, ``GL_RENDERER``, ``GL_VERSION`` of the context in use."""
        return gl_info(self._ctx)

    # -- drawing ------------------------------------------------------------------------
    def render(self, positions) -> np.ndarray:
        """One frame, (H, W, 3) uint8, of the (N, 3) pose ``positions`` (cm)."""
        positions = self._check_pose(positions)
        scene = self._scene
        vertices = scene.vertex_positions(positions)
        self._interleaved[:, :3] = vertices
        self._interleaved[:, 3:] = scene.vertex_normals(vertices)
        self._dynamic.write(self._interleaved)

        ctx = self._ctx
        target = self._target
        target.use()
        target.viewport = (0, 0, *self.size)
        target.clear(*self.background, 1.0)
        ctx.enable(moderngl.DEPTH_TEST)
        ctx.disable(moderngl.CULL_FACE)
        for camera in self._cameras:
            target.viewport = camera.viewport
            # numpy is row-major, GL column-major: the transpose's bytes are GL's layout.
            self._program["u_view"].write(camera.view_matrix.T.astype(np.float32).tobytes())
            self._program["u_projection"].write(
                camera.projection_matrix.T.astype(np.float32).tobytes())
            self._vao.render(moderngl.TRIANGLES)
        if self._resolved is not target:
            ctx.copy_framebuffer(self._resolved, target)
        data = self._resolved.read(viewport=(0, 0, *self.size), components=3, alignment=1)
        width, height = self.size
        # GL's rows run bottom to top.
        return np.frombuffer(data, dtype=np.uint8).reshape(height, width, 3)[::-1].copy()

    def render_sequence(self, frames: Iterable) -> Iterator[np.ndarray]:
        """Frames for an (F, N, 3) array (or any iterable of (N, 3) poses), one at a time."""
        for positions in frames:
            yield self.render(positions)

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
    def release(self) -> None:
        """Free the GL objects and the context (idempotent)."""
        if self._ctx is None:
            return
        for obj in (self._vao, self._indices, self._static, self._dynamic, self._program):
            obj.release()
        for framebuffer, color, depth in self._framebuffers:
            framebuffer.release()
            color.release()
            depth.release()
        self._ctx.release()
        self._ctx = None

    def __enter__(self) -> "Renderer":
        return self

    def __exit__(self, *exc) -> None:
        self.release()
