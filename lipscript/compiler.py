"""The end-to-end compiler: a ``.lips`` script in, a talking-face video out.

parse -> plan (timeline) -> poses (the viseme library solved on the face, cached) ->
animate (eq. 24, or the smooth model) -> render -> encode. Each stage is its own module;
this one only joins them and resolves options (argument, else the script's ``@``
directive, else the default).

Keyframe poses. A keyframe of class X with no state is X's solved shape; ``p.start`` /
``p.end`` are the plosive class's states; a transition keyframe ``X~`` lies between the
previous keyframe's pose (the rest pose if it is the first) and X's shape, at X's
``transition.fraction`` (docs/visemes.md).
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

import numpy as np

from .errors import LipscriptError

DEFAULT_SIZE = (640, 480)
DEFAULT_VIEW = "front"
#: Poses interpolated at once: bounds memory to chunk × N × 3 floats.
FRAME_CHUNK = 32


@dataclass(frozen=True)
class ScriptAnimation:
    """A planned script with its keyframe poses, ready to sample.

    ``keyframe_displacements`` (K, N, 3) cm, one per timeline keyframe; ``rest`` (N, 3) cm.
    """

    script: object
    timeline: object
    face: object
    solved: object
    keyframe_displacements: np.ndarray
    rest: np.ndarray
    animation: object

    def positions(self, times) -> np.ndarray:
        """(F, N, 3) node positions, cm, at times ``times`` (s, Fractions for exactness)."""
        return self.rest + self.animation.at(times)

    def keyframe_positions(self) -> np.ndarray:
        """(K, N, 3) node positions of the keyframes, cm."""
        return self.rest + self.keyframe_displacements


@dataclass(frozen=True)
class CompileResult:
    """What :func:`compile_file` wrote: the output path, frames, exact rate and size."""

    output: Path
    frame_count: int
    frame_rate: Fraction
    size: tuple
    view: str
    from_cache: bool


def load_face(face=None, script=None):
    """The face to animate: a Face object as is, a mesh path (``--face``, else the script's
    ``@face`` relative to the script's folder), else the built-in default face."""
    from . import face as faces

    if isinstance(face, faces.Face):
        return face
    if face is None and script is not None and script.directives.face:
        face = Path(script.filename).parent / script.directives.face
    if face is None:
        return faces.default_face()
    return faces.load_face(face)


def keyframe_displacements(timeline, solved) -> np.ndarray:
    """(K, N, 3) displacement of every keyframe of ``timeline`` (see the module docstring)."""
    library = solved.library
    count = len(timeline.keyframes)
    out = np.zeros((count, solved.face.node_count, 3))
    previous = np.zeros((solved.face.node_count, 3))
    for k, keyframe in enumerate(timeline.keyframes):
        viseme = library.visemes[keyframe.viseme]
        if keyframe.state == "transition":
            target = solved.displacement(viseme.name)
            fraction = viseme.transition_fraction
            out[k] = (1.0 - fraction) * previous + fraction * target
        else:
            out[k] = solved.displacement(viseme.name, keyframe.state)
        previous = out[k]
    return out


def animate_script(script_path, face=None, fps=None, interpolation=None,
                   library=None) -> ScriptAnimation:
    """Parse, plan and pose ``script_path``; the result samples node positions at any time.

    ``interpolation`` overrides the script's ``@interp`` ("linear", the thesis's eq. 24,
    by default; or "smooth").
    """
    from .animate import INTERPOLATIONS, Animation
    from .language import load_script
    from .timeline import plan
    from .viseme import load_library, solve_library

    script = load_script(script_path)
    timeline = plan(script, fps=fps)
    interpolation = interpolation or script.directives.interp or "linear"
    if interpolation not in INTERPOLATIONS:
        raise LipscriptError(f"{script_path}: error: unknown interpolation '{interpolation}'; "
                             f"use one of {', '.join(INTERPOLATIONS)}")
    face = load_face(face, script)
    library = library if library is not None else load_library()
    solved = solve_library(face, library)
    displacements = keyframe_displacements(timeline, solved)
    times = [k.time for k in timeline.keyframes]
    animation = Animation(times, displacements, interpolation)
    return ScriptAnimation(script, timeline, face, solved, displacements,
                           face.rest_positions(), animation)


def _render_options(script, size, view):
    from .render.camera import check_view
    from .render.renderer import check_size, parse_size

    if size is None:
        size = script.directives.size or DEFAULT_SIZE
    elif isinstance(size, str):
        size = parse_size(size)
    view = check_view(view or script.directives.view or DEFAULT_VIEW)
    return check_size(size), view


def compile_file(path, output, fps=None, size=None, view=None, face=None, background=None,
                 quality=None, quiet=False, interpolation=None) -> CompileResult:
    """Compile the script at ``path`` into ``output`` (.mp4, .webm, .gif, or a PNG folder).

    ``fps`` samples at a fixed rate (else ``@fps``, else the exact GCD period); ``size``
    (width, height) or ``"WxH"``; ``view`` front|side|both|three-quarter; ``face`` a Face
    or a mesh path; ``background`` ``#rrggbb``; ``quality`` the encoder's CRF. The output
    is written under a temporary name and renamed; the inputs (the script, a face's mesh
    files) are never overwritten.
    """
    from .render import Renderer
    from .render.progress import progress
    from .render.renderer import DEFAULT_BACKGROUND
    from .video import open_sink

    scripted = animate_script(path, face=face, fps=fps, interpolation=interpolation)
    size, view = _render_options(scripted.script, size, view)
    timeline = scripted.timeline
    times = timeline.frame_times()
    with Renderer(scripted.face, size=size, view=view,
                  background=background or DEFAULT_BACKGROUND) as renderer:
        # Neither the script nor the face's mesh files may be overwritten.
        inputs = [path, *scripted.face.inputs]
        with open_sink(output, timeline.frame_rate, size, quality=quality,
                       protect=inputs) as sink:
            for frame in progress(render_frames(renderer, scripted, times), len(times),
                                  label="compiling", quiet=quiet):
                sink.write(frame)
    return CompileResult(Path(output), len(times), timeline.frame_rate, size, view,
                         scripted.solved.from_cache)


def render_frames(renderer, scripted: ScriptAnimation, times):
    """Rendered frames at ``times``; a pose equal to the previous one (a hold) reuses its
    image instead of drawing it again (rendering is deterministic)."""
    previous, image = None, None
    for start in range(0, len(times), FRAME_CHUNK):
        chunk = scripted.positions(times[start:start + FRAME_CHUNK])
        before = np.concatenate([chunk[:1] if previous is None else previous[None], chunk[:-1]])
        repeats = (chunk == before).all(axis=(1, 2))
        repeats[0] &= previous is not None
        for positions, repeat in zip(chunk, repeats):
            if not repeat:
                image = renderer.render(positions)
            yield image
        previous = chunk[-1]


def frame_positions(script_path, face=None, at=None, index=None, fps=None,
                    interpolation=None) -> np.ndarray:
    """(N, 3) node positions, cm, of the script at ``at`` seconds or output frame ``index``."""
    scripted = animate_script(script_path, face=face, fps=fps, interpolation=interpolation)
    if (at is None) == (index is None):
        raise LipscriptError("give exactly one of a time (--at) or a frame index (--index)")
    timeline = scripted.timeline
    if index is not None:
        if not 0 <= index < timeline.frame_count:
            raise LipscriptError(f"{script_path}: frame index {index} is outside the script's "
                                 f"{timeline.frame_count} frames")
        time = Fraction(index) / timeline.frame_rate
    else:
        time = Fraction(str(at)) if isinstance(at, float) else Fraction(at)
    return scripted.positions([time])[0]


def keyframe_images(script_path, view, size, face=None, background=None) -> list:
    """One (H, W, 3) uint8 image per keyframe of the script: the solved keyframe poses."""
    from .render import Renderer
    from .render.renderer import DEFAULT_BACKGROUND

    scripted = animate_script(script_path, face=face)
    with Renderer(scripted.face, size=tuple(size), view=view,
                  background=background or DEFAULT_BACKGROUND) as renderer:
        return [renderer.render(p) for p in scripted.keyframe_positions()]
