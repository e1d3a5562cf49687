"""The compiler's stages, and the joins that make the commands.

::

    load_script(path) -> Script            lipscript.language (or an importer, or text)
    plan(Script) -> Timeline               lipscript.timeline
    solve(face) -> SolvedLibrary           lipscript.viseme (cached on disk)
    pose(Timeline, SolvedLibrary) -> Motion   lipscript.motion (weight curves)
    render(Motion, renderer) -> frames     any object with .render((N, 3) positions)
    encode(frames, sink)                   lipscript.video sinks (files, memory)

Each stage takes objects, not paths: a :class:`~lipscript.language.ast.Script` may come
from a ``.lips`` file or from anywhere else, and nothing after :func:`plan` reads it. The
renderer and the sink are injectable (:func:`compile_script`'s ``renderer=`` and
``sink=``): tests compile into a :class:`~lipscript.video.MemorySink`, exports reuse the
same path. Options are resolved once, into a :class:`~lipscript.settings.Settings`
(argument, else the script's ``@`` directive, else the default); every function here takes
``settings=`` or builds one from its keyword arguments, and no stage reads a directive
again. Nothing here imports :mod:`lipscript.render` unless it opens the built-in renderer.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

import numpy as np

from .atomic import check_output_folder, is_input, refuse_input
from .errors import LipscriptError
from .interchange import read_script  # a .lips file or another tool's timing
from .language import load_script, script_inputs
from .options import DEFAULT_SIZE, DEFAULT_VIEW  # noqa: F401 (the older home of the defaults)
from .settings import Settings
from .timeline import Timeline, plan

__all__ = ["CompileResult", "ExportResult", "Prepared", "compile_file", "compile_script",
           "encode", "export", "frame_png", "frame_positions", "keyframe_images", "load_script",
           "measure", "measure_frames", "plan", "pose", "prepare", "read_script", "render",
           "resolve_face", "settings_of", "solve"]


@dataclass(frozen=True)
class CompileResult:
    """What a compile wrote: the output path (None for an injected sink), the frames, the
    exact rate and size, and the plan and motion that made them."""

    output: Path | None
    frame_count: int
    frame_rate: Fraction
    size: tuple
    view: str
    from_cache: bool
    timeline: Timeline
    motion: object
    #: The sound muxed in (a path) and its length (s), or None.
    audio: Path | None = None
    audio_duration: float | None = None


@dataclass(frozen=True)
class Prepared:
    """A script through the stages before rendering: its plan, face, solved library and
    motion."""

    script: object
    timeline: Timeline
    face: object
    solved: object
    motion: object


# -- stages ------------------------------------------------------------------------------


def resolve_face(face=None, script=None):
    """The face to animate: a Face object as is, a mesh path (``--face``, else the script's
    ``@face`` relative to the script's folder), else the built-in default face (read from
    the cache folder once built, :mod:`lipscript.face_cache`)."""
    from .face.model import Face

    if isinstance(face, Face):
        return face
    if face is None and script is not None and script.directives.face:
        face = Path(script.filename).parent / script.directives.face
    if face is None:
        from .face_cache import default_face

        return default_face()
    from .face import load_face

    return load_face(face)


def solve(face, library=None, method=None):
    """The viseme library (default: the built-in one) solved on ``face``, from the cache
    when it holds this face and library; ``method`` (``min-force``, ``min-energy``) solves
    every viseme with it instead of its file's."""
    from .viseme import load_library, solve_library

    return solve_library(face, library if library is not None else load_library(), method=method)


def interpolation_of(script, interpolation=None) -> str:
    """The interpolation model: the argument, else the script's ``@interp``, else speech."""
    return Settings.resolve(script, interpolation=interpolation).interpolation


def settings_of(script, settings: Settings | None = None, **overrides) -> Settings:
    """The :class:`Settings` of ``script``: ``settings`` (already resolved) with the
    ``overrides`` that are not None put in, else resolved from the script's directives
    and ``overrides`` (:meth:`Settings.resolve`)."""
    if settings is None:
        return Settings.resolve(script, **overrides)
    return settings.updated(**overrides)


def pose(timeline: Timeline, solved, interpolation: str | None = None):
    """The :class:`~lipscript.motion.Motion` of ``timeline`` (weight curves sampled at its
    frames) on a solved library, under ``interpolation``, else the script's ``@interp``
    (recorded in the timeline), else the default model."""
    from .motion import pose as pose_motion
    from .options import DEFAULT_INTERPOLATION

    chosen = interpolation or timeline.interpolation or DEFAULT_INTERPOLATION
    return pose_motion(timeline, solved, chosen)


def render(motion, renderer):
    """Frames, (H, W, 3) uint8, of every frame of ``motion``, in order.

    ``renderer`` is anything with ``render(positions)`` for (N, 3) node positions. One that
    also has ``use_basis(basis)`` and ``render_weights(weights)`` (the built-in
    :class:`~lipscript.render.Renderer`) gets the motion's pose columns once — those its
    frames weight, unless it has more distinct frames than :data:`USED_COLUMNS_LOOKAHEAD`
    (:func:`_used_columns`) — and then one weight vector per frame over them, through
    ``render_weights_sequence`` when it has one (frames drawn ahead while the previous
    ones are encoded). A renderer with ``renders_rigid``
    gets each frame's rigid row too (the head's turn). A frame whose weights and rigid row
    equal the previous frame's (a hold of a still head) reuses its image instead of drawing
    it again (rendering is deterministic).
    """
    if motion.frame_count == 0:
        return
    from collections import deque
    from itertools import tee

    repeats = deque()  # how many frames each distinct row shows, known as it is drawn
    runs, used = iter(_runs(motion)), None
    weights_renderer = hasattr(renderer, "render_weights") and hasattr(renderer, "use_basis")
    if weights_renderer:
        runs, used = _used_columns(runs, motion.basis)

    def distinct_rows():
        for row, rigid, repeat in runs:
            repeats.append(repeat)
            yield (row if used is None else row[used]), rigid

    rigid = getattr(renderer, "renders_rigid", False)
    if weights_renderer:
        renderer.use_basis(motion.basis if used is None else _columns_of(motion.basis, used))
        sequence = getattr(renderer, "render_weights_sequence", None)
        pairs, turns = tee(distinct_rows())  # read in step: tee holds one row
        rows = (row for row, _ in pairs)
        turns = (turn for _, turn in turns) if rigid else None
        if sequence:
            images = sequence(rows, rigid=turns) if rigid else sequence(rows)
        elif rigid:
            images = (renderer.render_weights(row, rigid=turn) for row, turn in zip(rows, turns))
        else:
            images = map(renderer.render_weights, rows)
    else:
        images = (renderer.render(motion.basis.positions(row[None])[0], rigid=turn) if rigid
                  else renderer.render(motion.basis.positions(row[None])[0])
                  for row, turn in distinct_rows())
    for image in images:
        for _ in range(repeats.popleft()):
            yield image


#: The most distinct frames :func:`_used_columns` reads ahead (the motion's own chunk):
#: (R, J) floats, 6 MB for the default face's 359 columns.
USED_COLUMNS_LOOKAHEAD = 2048


def _used_columns(runs, basis) -> tuple:
    """(runs, used): the runs of :func:`_runs` (an iterator, read ahead here) and the
    columns of ``basis`` any of them weights, (k,) ascending, when all of them fit in
    :data:`USED_COLUMNS_LOOKAHEAD` (else None: every column). A renderer given only those
    columns, and each row's weights on them, draws the same frames (a frame sums its
    non-zero columns in column order either way), and a short script uploads a few of the
    default face's 359 columns instead of 57 MB of them (0.3-0.5 s of its start-up). A
    basis with a non-finite value is left whole, for the renderer to refuse as before."""
    from itertools import chain, islice

    ahead = list(islice(runs, USED_COLUMNS_LOOKAHEAD + 1))
    rest = chain(ahead, runs)
    if len(ahead) > USED_COLUMNS_LOOKAHEAD or not np.isfinite(basis.columns).all():
        return rest, None
    rows = np.array([row for row, _, _ in ahead]).reshape(len(ahead), basis.column_count)
    return rest, np.flatnonzero((rows != 0).any(axis=0))


def _columns_of(basis, used: np.ndarray):
    """``basis`` with only its columns ``used`` (k,), in order."""
    from .motion.basis import PoseBasis

    return PoseBasis(basis.rest, basis.columns[used], tuple(basis.names[k] for k in used))


def _runs(motion):
    """(weights (J,), rigid row (5,), count) of each run of equal consecutive frames of
    ``motion`` (weights and rigid row both equal), in order, the frames evaluated a chunk at
    a time (memory independent of the duration)."""
    from .motion.rigid import still

    if hasattr(motion, "frame_chunks"):
        chunks = (np.hstack([w, r]) for _, w, r in motion.frame_chunks())
    else:
        blocks = motion.weight_chunks() if hasattr(motion, "weight_chunks") else [(0, motion.weights)]
        chunks = (np.hstack([w, still(len(w))]) for _, w in blocks)
    width = None
    current, repeat = None, 0
    for block in chunks:
        block = np.asarray(block)
        if not len(block):
            continue
        width = block.shape[1] - 5
        changes = np.ones(len(block), dtype=bool)
        changes[1:] = (block[1:] != block[:-1]).any(axis=1)
        if current is not None:
            changes[0] = bool((block[0] != current).any())
        drawn = np.flatnonzero(changes)
        if not len(drawn):
            repeat += len(block)
            continue
        repeat += int(drawn[0])  # the frames before the first change continue the run
        lengths = np.diff(np.append(drawn, len(block)))
        for index, length in zip(drawn, lengths):
            if current is not None:
                yield current[:width], current[width:], repeat
            current, repeat = block[index].copy(), int(length)
    if current is not None:
        yield current[:width], current[width:], repeat


def encode(frames, sink, total: int | None = None, quiet: bool = True) -> int:
    """Write ``frames`` into ``sink`` and close it (on an error or Ctrl-C it is aborted, so
    nothing partial is left); a progress bar over ``total`` frames unless ``quiet``.
    Returns the number of frames written."""
    from .progress import progress

    with sink:
        for frame in progress(frames, total or 0, label="compiling", quiet=quiet):
            sink.write(frame)
    return sink.frame_count


# -- joins -------------------------------------------------------------------------------


def _script_files(script) -> list:
    """The files ``script`` comes from and reads: its own file (when it is one) and its
    ``@lexicon``, ``@audio`` and ``@face`` files (:func:`lipscript.language.script_inputs`)."""
    own = [script.filename] if script.filename and Path(script.filename).is_file() else []
    return own + script_inputs(script)


def prepare(script, face=None, fps=None, interpolation=None, library=None, method=None,
            solved=None, settings: Settings | None = None) -> Prepared:
    """Plan, solve and pose ``script`` (a Script, or a path to a ``.lips`` file or to
    another tool's timing, :func:`read_script`) under ``settings`` (default: resolved from
    the script and the keyword arguments, :func:`settings_of`); ``method`` overrides the
    visemes' solve method (:func:`solve`). ``solved``: a library already solved on
    ``face`` (a long-lived process such as a batch worker keeps one per face), used instead
    of solving or reading the cache again; ``library`` and ``method`` must then be left
    out."""
    if not hasattr(script, "directives"):
        script = read_script(script)
    settings = settings_of(script, settings, face=face, fps=fps, interpolation=interpolation,
                           method=method)
    timeline = _with_motion_settings(plan(script, fps=settings.fps), settings)
    face = resolve_face(settings.face)
    if solved is None:
        solved = _solve_beside_blinks(face, library, settings.method, timeline)
    else:
        _check_solved(solved, face, library, method)
    return Prepared(script, timeline, face, solved,
                    pose(timeline, solved, settings.interpolation))


def _with_motion_settings(timeline: Timeline, settings: Settings) -> Timeline:
    """The timeline with the settings' blink, head, gaze and brows, and its recording as
    ``sound`` (the motion reads them there: the head follows the recording's pitch)."""
    from dataclasses import replace

    chosen = {name: getattr(settings, name) for name in ("blink", "head", "gaze", "brows")}
    chosen["sound"] = settings.audio
    if all(getattr(timeline, name) == value for name, value in chosen.items()):
        return timeline
    return replace(timeline, **chosen)


def _solve_beside_blinks(face, library, method, timeline):
    """:func:`solve`, and the face's blink columns (:func:`lipscript.motion.blink.blink_basis`,
    kept for :func:`pose`) and brow column (:func:`lipscript.motion.brows.brow_basis`) at the
    same time on a second thread when the script blinks or raises its brows: on a
    first run they are independent FE solves of seconds each, whose sparse solves and array
    work release the GIL. BLAS is held to one thread throughout, so each result is the one a
    sequential run gives."""
    from .options import DEFAULT_BLINK, DEFAULT_BROWS

    blink = (getattr(timeline, "blink", None) or DEFAULT_BLINK) == "on"
    brows = (getattr(timeline, "brows", None) or DEFAULT_BROWS) == "on"
    if not (blink or brows):
        return solve(face, library, method)
    import threading

    from threadpoolctl import ThreadpoolController

    from .motion.blink import blink_basis
    from .motion.brows import brow_basis
    from .progress import in_context

    failed = []

    def blinks():
        try:
            if blink:
                blink_basis(face)
            if brows:  # the brow raise's column: one more solve of a second
                brow_basis(face)
        except BaseException as error:  # raised on the caller's thread below
            failed.append(error)

    # A daemon thread: an error of the solve (a bad viseme file) or Ctrl-C is reported at
    # once, not after the blinks' seconds.
    thread = threading.Thread(target=in_context(blinks), name="lipscript-blinks", daemon=True)
    with ThreadpoolController().limit(limits=1, user_api="blas"):
        thread.start()
        solved = solve(face, library, method)
        thread.join()
    if failed:
        raise failed[0]
    return solved


def _check_solved(solved, face, library, method) -> None:
    """A caller's ``solved`` library must be of the face being compiled, and cannot be
    combined with a library or method to solve with (it is solved already)."""
    if library is not None or method is not None:
        raise LipscriptError("give either a solved library or a library/method to solve "
                             "with, not both")
    if solved.face is not face:
        raise LipscriptError("the solved library was solved on another face than the one "
                             "being compiled")


def compile_script(script, output=None, fps=None, size=None, view=None, face=None,
                   background=None, crf=None, quiet=False, interpolation=None,
                   renderer=None, sink=None, library=None, protect=(),
                   quality=None, audio=None, wav=None, method=None,
                   solved=None, settings: Settings | None = None) -> CompileResult:
    """Compile ``script`` (a Script, or a path) into ``output`` or into an injected ``sink``.

    ``output`` .mp4, .webm, .gif or a PNG folder (written under a temporary name and
    renamed; ``protect`` lists paths that must not be overwritten, the script's file and
    the face's mesh files always among them). ``sink``, instead of ``output``: any
    :class:`~lipscript.video.Sink` (it is closed, or aborted on an error). ``renderer``:
    any object with ``render((N, 3) positions) -> (H, W, 3) uint8`` (not released here);
    by default a :class:`~lipscript.render.Renderer` of ``size``, ``view`` and ``quality``
    (``draft``, ``normal`` — the default — or ``best``: the anti-aliasing,
    :mod:`lipscript.render.quality`). ``fps`` samples at a fixed rate (else ``@fps``, else
    the exact GCD period); ``background`` ``#rrggbb``; ``crf`` the encoder's CRF.
    ``audio``: a sound file for the video (default: the script's ``@audio``; False: none),
    muxed into an .mp4 or .webm; the last frame is held while the sound lasts longer than
    the script (:func:`audio_of`). ``wav``: a path where the sound is also written as WAV
    (beside a GIF or PNG folder, which cannot hold it; they still last as long as it).
    ``method``: solve every viseme with ``min-force`` (thesis eq. 4) or ``min-energy``
    instead of its file's method. ``solved``: the library already solved on ``face``
    (:func:`prepare`). ``settings``: the options already resolved (a
    :class:`~lipscript.settings.Settings`); keyword arguments that are not None override
    its fields.
    """
    if (output is None) == (sink is None):
        raise LipscriptError("give exactly one of an output path or a sink")
    if not hasattr(script, "directives"):
        protect = [*protect, script]
        script = read_script(script)
    if output is not None:
        # Before any work (a cold solve takes a minute): never write over what is read.
        refuse_input(output, [*protect, *_script_files(script)])
        check_output_folder(output)
    settings = settings_of(script, settings, fps=fps, size=size, view=view, face=face,
                           background=background, crf=crf, quiet=quiet or None,
                           interpolation=interpolation, quality=quality, audio=audio,
                           method=method)
    _check_sound_options(script, output, settings.audio, wav, protect,
                         left_out=audio is False or bool(getattr(script.directives, "audio",
                                                                  None)))  # before any work
    driver = worker = None
    if renderer is None:  # the GL driver loads while the script is planned and posed
        from .render.context import load_driver_in_background
        from .render.worker import start_worker

        driver = load_driver_in_background()
        # A second renderer in a child process, for frames drawn on two cores: it starts
        # now, so that its imports and driver load while this process poses the script.
        worker = start_worker(lambda: plan(script, fps=settings.fps).frame_count,
                              settings.size)   # planned only where two processes may pay
    try:  # the child is stopped on any error before the renderer owns it
        prepared = prepare(script, library=library, solved=solved, settings=settings,
                           method=None if solved is None else method)
        size, view = settings.size, settings.view
        if renderer is not None and getattr(renderer, "size", None) is not None:
            size = tuple(renderer.size)
        motion = prepared.motion
        sound = settings.audio
        duration = None
        if sound is not None:
            from .audio import audio_duration

            duration = audio_duration(sound)
        if sink is None:
            sink = _output_sink(output, script, prepared, settings, size, protect, wav,
                                duration, _encoder_pixel_format(renderer, driver))
        elif duration is not None and getattr(sink, "hold_until", None) is None:
            sink.hold_until = duration
    except BaseException:
        if worker is not None:
            worker.stop()
        raise
    if renderer is None:
        driver.join()
        owned = None
        try:
            owned = _own_renderer(prepared.face, settings, size, view, worker)
            if getattr(sink, "pixel_format", "rgb24") != "rgb24":
                owned.use_pixel_format(sink.pixel_format)
        except BaseException:
            if owned is not None:
                owned.release()
            sink.abort()
            raise
        with owned:
            count = encode(render(motion, owned), sink, motion.frame_count, settings.quiet)
    else:
        count = encode(render(motion, renderer), sink, motion.frame_count, settings.quiet)
    if wav is not None and sound is not None and Path(wav).resolve() != sound.resolve():
        from .interchange.audio import convert_to_wav

        convert_to_wav(sound, wav, protect=[*protect, script.filename, output or sound])
    return CompileResult(None if output is None else Path(output), count,
                         prepared.timeline.frame_rate, size, view, prepared.solved.from_cache,
                         prepared.timeline, motion, sound, duration)


def _output_sink(output, script, prepared, settings: Settings, size, protect, wav,
                 duration, pixel_format):
    """The sink that writes a compile's ``output`` (:func:`lipscript.video.open_sink`):
    ``size`` (width, height) frames at the timeline's rate, the settings' sound muxed in
    (unless it goes only to ``wav`` beside a container that cannot hold it) and held for
    ``duration`` s, never over the script, the face's files, the sound or ``protect``."""
    from .audio import container_codec
    from .video import open_sink

    sound = settings.audio
    inputs = [*protect, *prepared.face.inputs]
    if Path(script.filename).is_file():
        inputs.append(script.filename)
    if sound is not None:
        inputs.append(sound)
    muxed = sound if wav is None or container_codec(Path(output).suffix) else None
    return open_sink(output, prepared.timeline.frame_rate, size, quality=settings.crf,
                     protect=inputs, audio=muxed, audio_duration=duration,
                     pixel_format=pixel_format)


def _encoder_pixel_format(renderer, driver) -> str | None:
    """``yuv420p`` when the built-in renderer draws on a GPU: it converts an encoder's
    frames to YUV 4:2:0 itself (:meth:`~lipscript.render.Renderer.use_pixel_format`), and
    ffmpeg then reads half the bytes and converts nothing (3 of its 8 ms a 640x480 frame).
    On a CPU rasteriser (llvmpipe) the conversion's passes cost the renderer more than
    that (5 ms), so ffmpeg converts there, as for a caller's renderer (None: RGB)."""
    if renderer is not None or driver is None:
        return None
    from .render.context import is_software

    driver.join()
    return None if is_software(driver.renderer) else "yuv420p"


def _own_renderer(face, settings: Settings, size, view, worker):
    """The built-in renderer of a compile: a :class:`~lipscript.render.Renderer`, or with
    a ``worker`` (:func:`lipscript.render.worker.start_worker`) one here and one in that
    child process (:class:`~lipscript.render.worker.TwoProcessRenderer`, the same frames
    drawn on two cores); the worker is stopped if the renderer cannot be made."""
    from .render import Renderer

    options = dict(size=size, view=view, background=settings.background,
                   quality=settings.quality)
    if worker is None:
        return Renderer(face, **options)
    from .render.worker import TwoProcessRenderer

    try:
        return TwoProcessRenderer(face, settings.face, worker, **options)
    except BaseException:
        worker.stop()
        raise


def _check_sound_options(script, output, sound, wav, protect, left_out=False) -> None:
    """Every contradiction between the sound (``sound``, the resolved settings' file or
    None; ``left_out``: none asked for) and the outputs, before anything is solved or
    rendered: the sound file missing or empty, a GIF or PNG folder given sound to hold,
    ``wav`` with no sound to write or naming one of the inputs or the output."""
    from .audio import check_audio_file, container_codec

    if sound is not None:
        check_audio_file(sound)
        if output is not None and (wav is None or container_codec(Path(output).suffix)):
            from .video import check_sound_container

            check_sound_container(output, sound)
    if wav is None:
        return
    if sound is None:
        reason = ("--no-audio leaves the sound out" if left_out
                  else "the script has no @audio and no --audio is given")
        raise LipscriptError(f"{wav}: error: there is no sound to write ({reason})")
    if Path(wav).resolve() == sound.resolve():
        return  # the sound is already there
    taken = [*protect, getattr(script, "filename", None), output]
    # The one test of "would this write over that" (a second name or a hard link too).
    if any(item is not None and is_input(wav, item) for item in taken):
        raise LipscriptError(f"{wav}: error: this is one of the inputs or the output; write "
                             "the sound to another name")


def audio_of(script, audio=None) -> Path | None:
    """The sound file of a compile: ``audio`` (a path; False for none), else the script's
    ``@audio`` relative to the script's folder, else None (:class:`Settings`)."""
    return Settings.resolve(script, audio=audio).audio


def compile_file(path, output, fps=None, size=None, view=None, face=None, background=None,
                 crf=None, quiet=False, interpolation=None, quality=None,
                 audio=None, settings: Settings | None = None) -> CompileResult:
    """Compile the script file at ``path`` into ``output`` (.mp4, .webm, .gif, or a PNG
    folder); see :func:`compile_script`. The script and the face's mesh files are never
    overwritten."""
    return compile_script(read_script(path), output, fps=fps, size=size, view=view, face=face,
                          background=background, crf=crf, quiet=quiet,
                          interpolation=interpolation, protect=[path], quality=quality,
                          audio=audio, settings=settings)


@dataclass(frozen=True)
class ExportResult:
    """What an export wrote: the files (the output, and the audio beside a .glb), its
    format, and the plan (and motion, for the formats made from it)."""

    written: tuple
    format: str
    timeline: Timeline
    motion: object


def export(script, output, format=None, fps=None, interpolation=None, face=None,
           audio=None, protect=(), settings: Settings | None = None) -> ExportResult:
    """Export ``script`` (a Script or a path, :func:`read_script`) to ``output`` as
    ``format`` (default: told by the suffix; :mod:`lipscript.interchange.exports`): a glTF
    binary with morph targets and their animation, Rhubarb or Moho cues (from the plan
    alone: nothing is solved), or weight curves. ``audio`` (default: the script's
    ``@audio``, where the language has it) is written beside a ``.glb`` as ``OUT.wav`` and
    named in its ``asset.extras``. Inputs (the script, ``protect``) are never overwritten.
    ``settings``: the options already resolved (keyword arguments override them)."""
    from .interchange.exports import export_bytes, export_format, needs_motion, write_export

    chosen = export_format(output, format)
    if not hasattr(script, "directives"):
        protect = [*protect, script]
        script = read_script(script)
    elif Path(script.filename).is_file():
        protect = [*protect, script.filename]
    protect = [*protect, *_script_files(script)]
    refuse_input(output, protect)
    check_output_folder(output)
    settings = settings_of(script, settings, fps=fps, interpolation=interpolation, face=face,
                           audio=audio)
    audio = settings.audio
    if audio is not None and chosen == "gltf":
        _check_export_audio(audio, output)
    motion = prepared_face = None
    if needs_motion(chosen):
        prepared = prepare(script, settings=settings)
        timeline, motion, prepared_face = prepared.timeline, prepared.motion, prepared.face
        protect = [*protect, *prepared_face.inputs]
    else:
        timeline = plan(script, fps=settings.fps)
    written = []
    extras = {}
    if chosen == "gltf":
        extras = {"units": "metres",
                  "fps": float(timeline.frame_rate), "frame_count": timeline.frame_count,
                  "interpolation": motion.interpolation}
        if audio:
            from .interchange.audio import convert_to_wav

            wav = Path(output).with_suffix(".wav")
            written.append(convert_to_wav(audio, wav, protect=[*protect, output]))
            extras["audio"] = wav.name
    data = export_bytes(output, chosen, timeline, motion, prepared_face,
                        sound_file=str(Path(audio).resolve()) if audio else "", extras=extras)
    written.insert(0, write_export(output, data, protect))
    return ExportResult(tuple(written), chosen, timeline, motion)


def _check_export_audio(audio: Path, output) -> None:
    """A .glb's sound must exist, and must not be the ``OUT.wav`` it is copied to."""
    if not audio.is_file():
        raise LipscriptError(f"{audio}: error: the audio file does not exist")
    wav = Path(output).with_suffix(".wav")
    if wav.resolve() == audio.resolve():
        raise LipscriptError(
            f"{output}: error: a .glb's sound is written beside it as {wav}, which is the "
            f"audio file itself; export to another name (e.g. {wav.stem}-face.glb)")


def frame_time(timeline: Timeline, at=None, index=None, name="script") -> Fraction:
    """The exact time of one instant: ``at`` seconds, or output frame ``index``, checked
    against the plan."""
    if (at is None) == (index is None):
        raise LipscriptError("give exactly one of --at SECONDS or --index N")
    if index is not None:
        if not 0 <= index < timeline.frame_count:
            raise LipscriptError(f"{name}: error: frame index {index} is outside the script's "
                                 f"{timeline.frame_count} frames (0 to "
                                 f"{timeline.frame_count - 1})")
        return Fraction(index) / timeline.frame_rate
    if not 0 <= at <= timeline.duration:
        raise LipscriptError(f"{name}: error: time {at:g} s is outside the script's timeline "
                             f"(0 to {float(timeline.duration):g} s)")
    return Fraction(str(at)) if isinstance(at, float) else Fraction(at)


def frame_positions(script, face=None, at=None, index=None, fps=None,
                    interpolation=None, settings: Settings | None = None) -> np.ndarray:
    """(N, 3) node positions, cm, of ``script`` (a Script or a path) at ``at`` seconds or
    output frame ``index``."""
    prepared = prepare(script, face=face, fps=fps, interpolation=interpolation,
                       settings=settings)
    time = frame_time(prepared.timeline, at, index, prepared.script.filename)
    return prepared.motion.positions_at([time])[0]


def frame_png(script, path, at=None, index=None, fps=None, view=None, size=None,
              background=None, face=None, interpolation=None, quality=None, method=None,
              settings: Settings | None = None) -> Path:
    """Render one instant of ``script`` (a Script, or a path to a ``.lips`` file or another
    tool's timing, :func:`read_script`; ``at`` seconds, or output frame ``index``) as a PNG
    at ``path``, drawn from the motion's weights as a compiled frame is (:func:`prepare`),
    with the settings a compile of it has (``@size``, ``@view``, ...: :class:`Settings`;
    keyword arguments override them); ``method`` overrides the visemes' solve method."""
    from .images import check_png_path

    check_png_path(path)
    if not hasattr(script, "directives"):
        script = read_script(script)
    settings = settings_of(script, settings, fps=fps, view=view, size=size,
                           background=background, face=face, interpolation=interpolation,
                           quality=quality, method=method)
    # The instant is checked before the (slower) solve, so a wrong --at fails at once.
    time = frame_time(plan(script, fps=settings.fps), at, index, script.filename)
    prepared = prepare(script, settings=settings)
    motion = prepared.motion
    from .render.still import render_weights_png

    return render_weights_png(prepared.face, motion.basis, motion.weights_at([time])[0], path,
                              view=settings.view, size=settings.size,
                              background=settings.background, quality=settings.quality,
                              rigid=motion.rigid_at([time])[0])


def keyframe_images(script, view=None, size=None, face=None, background=None, quality=None,
                    settings: Settings | None = None) -> list:
    """One (H, W, 3) uint8 image per keyframe of ``script`` (a Script or a path): the
    keyframes' own poses, drawn from their weights as compiled frames are."""
    from .render import Renderer

    if not hasattr(script, "directives"):
        script = read_script(script)
    settings = settings_of(script, settings, view=view, size=size, face=face,
                           background=background, quality=quality)
    prepared = prepare(script, settings=settings)
    motion = prepared.motion
    with Renderer(prepared.face, size=settings.size, view=settings.view,
                  background=settings.background, quality=settings.quality) as renderer:
        renderer.use_basis(motion.basis)
        return [renderer.render_weights(w) for w in motion.keyframe_weights]


def measure(script, fps=None, face=None, interpolation=None,
            settings: Settings | None = None) -> dict:
    """Every output frame of ``script`` (a Script or a path) as compiled: its index, time
    (s), lip ``opening``, ``width`` and ``protrusion`` (cm, :mod:`lipscript.measure`),
    ``weights`` (column name -> weight), ``jaw`` (degrees), ``tongue_tip`` ([forward, up]
    cm from the upper incisal edge), ``teeth_visible`` and the ``phone``, ``word`` and
    ``stress`` under the frame (:class:`lipscript.motion.measures.MeasuredFrames`). ``fps``
    samples at a fixed rate (up to 1000, for dense measurement). Returns ``{"fps": ..., "interpolation": ..., "frames": [...]}``
    (``lipc measure --json``)."""
    report = measure_frames(script, fps=fps, face=face, interpolation=interpolation,
                            settings=settings)
    return {**report, "frames": list(report["frames"])}


def measure_frames(script, fps=None, face=None, interpolation=None,
                   settings: Settings | None = None) -> dict:
    """:func:`measure` with ``"frames"`` an iterator: the frames are evaluated and measured
    a chunk at a time as it is read (an hours-long script in bounded memory)."""
    from .motion.measures import MeasuredFrames

    prepared = prepare(script, face=face, fps=fps, interpolation=interpolation,
                       settings=settings)
    motion = prepared.motion
    return {"fps": float(motion.frame_rate), "interpolation": motion.interpolation,
            "frames": MeasuredFrames(prepared.face, motion, prepared.timeline)}
