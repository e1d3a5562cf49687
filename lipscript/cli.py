"""``lipc``: the lipscript command line. Argument parsing only; the work is in the API.

Exit status: 0 success; 1 an error in the user's input or files (a diagnostic, never a
traceback; ``--debug`` shows one); 2 command-line usage (a bad option value included);
130 interrupted (Ctrl-C); 128 + the signal's number when terminated (SIGTERM 143, SIGHUP
129), after the same clean-up as Ctrl-C (no temporary output is left); 141 when the reader
of the output went away (``lipc visemes --json | head -1``).
"""

from __future__ import annotations

import _thread
import argparse
import os
import signal
import sys
import threading

from . import options
from .errors import LipscriptError

_COMPILE_EXAMPLES = """\
examples:
  lipc compile samples/loop.lips -o loop.mp4
  lipc compile samples/hello.lips -o hello.gif --size 320x240 --view both
  lipc compile word.lips -o frames/ --fps 25          (a folder of numbered PNGs)
  lipc compile word.lips -o word.webm --crf 40 --interp smooth
  lipc compile word.lips -o word.mp4 --quality best    (smoothest edges, slower)
  lipc compile word.lips -o word.mp4 --audio word.wav  (with sound: AAC; .webm: Opus)
"""


# -- option values: argparse type= functions on the single-source validators ------------


def _option_type(check, name, parsed=True):
    """An argparse ``type=`` on one of :mod:`lipscript.options`' validators: the value it
    returns (``parsed``; so that nothing parses the text again), else the text it checked
    (a value written into a script as text: ``--rate``)."""
    def convert(text):
        try:
            value = check(text)
        except LipscriptError as error:
            raise argparse.ArgumentTypeError(str(error)) from None
        return value if parsed else text

    convert.__name__ = name
    return convert


_fps_type = _option_type(options.check_fps, "fps")
_quality_type = _option_type(options.check_crf, "crf")
_size_type = _option_type(options.parse_size, "size")
_wpm_type = _option_type(options.parse_wpm, "rate")
_rate_type = _option_type(options.parse_rate, "rate", parsed=False)
_color_type = _option_type(options.parse_color, "colour", parsed=False)

_FILE_HELP = "a .lips script"


def _add_render_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--fps", type=_fps_type,
                        help=f"sample the timeline at a fixed frame rate (above 0, at most "
                             f"{options.MAX_FPS})")
    parser.add_argument("--size", metavar="WxH", type=_size_type,
                        help="frame size in pixels, e.g. 640x480")
    parser.add_argument("--view", choices=options.VIEWS, help="camera view")
    parser.add_argument("--background", metavar="COLOR", type=_color_type,
                        help="background colour, e.g. #202020")
    parser.add_argument("--face", metavar="PATH", help="a face mesh with its YAML sidecar")


def _add_interp_option(parser: argparse.ArgumentParser, face: bool = False) -> None:
    """``--interp`` (the motion model) of the commands that sample a script's motion, and
    after it ``--face`` when ``face`` (those without :func:`_add_render_options`)."""
    parser.add_argument("--interp", choices=options.INTERPOLATIONS,
                        help="the motion model (default: the script's @interp, else "
                             f"{options.DEFAULT_INTERPOLATION})")
    _add_head_options(parser)
    if face:
        parser.add_argument("--face", metavar="PATH", help="a face mesh with its YAML sidecar")


def _add_head_options(parser: argparse.ArgumentParser) -> None:
    """``--head``, ``--gaze``, ``--brows``: the rigid channels and the brows (over the
    script's ``@head``, ``@gaze``, ``@brows``)."""
    parser.add_argument("--head", choices=options.HEADS,
                        help="head motion with the speech: natural (sway, nods, tilts) or "
                             f"still (default: the script's @head, else {options.DEFAULT_HEAD})")
    parser.add_argument("--gaze", choices=options.GAZES,
                        help="the eyes: camera (keep to the lens as the head turns) or still "
                             f"(default: the script's @gaze, else {options.DEFAULT_GAZE})")
    parser.add_argument("--brows", choices=options.BROWS,
                        help="brow raises on accents: on or off (default: the script's "
                             f"@brows, else {options.DEFAULT_BROWS})")


def _add_quality_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--quality", choices=options.RENDER_QUALITIES,
                        help="anti-aliasing: draft (none, fastest), normal (an edge filter; "
                             "the default) or best (16 samples a pixel, slowest)")


def build_parser() -> argparse.ArgumentParser:
    from . import __version__

    parser = argparse.ArgumentParser(
        prog="lipc", description="Compile lipscript phoneme scripts into talking-face video."
    )
    parser.add_argument("--version", action="version", version=f"lipc {__version__}")
    parser.add_argument("--debug", action="store_true", help="show tracebacks for errors")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)

    # One small function per subcommand, in the order `lipc --help` lists them.
    for add in (_add_compile_command, _add_speech_commands, _add_check_command,
                _add_plan_command, _add_text_command, _add_lexicon_command,
                _add_measure_command, _add_import_command, _add_export_command,
                _add_frame_command, _add_golden_command, _add_doctor_command,
                _add_solve_command, _add_visemes_command, _add_face_command,
                _add_batch_command, _add_preview_command):
        add(sub)
    return parser


def _add_compile_command(sub) -> None:
    p = sub.add_parser("compile", help="compile a script into a video, GIF or PNG folder",
                       description="Compile a script into a video, a GIF or a folder of PNGs.",
                       epilog=_COMPILE_EXAMPLES,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("file", metavar="FILE", help=_FILE_HELP)
    p.add_argument("-o", "--output", required=True, metavar="OUT",
                   help="OUT.mp4, OUT.webm, OUT.gif, or a folder for numbered PNGs")
    _add_render_options(p)
    _add_quality_option(p)
    p.add_argument("--crf", type=_quality_type, metavar="CRF",
                   help="encoder quality, the CRF: 0 (best) to 51 for .mp4 (default 17), "
                        "0 to 63 for .webm (default 32)")
    p.add_argument("--interp", choices=options.INTERPOLATIONS,
                   help="keyframe interpolation (default: the script's @interp, else "
                        f"{options.DEFAULT_INTERPOLATION})")
    _add_head_options(p)
    p.add_argument("--quiet", action="store_true",
                   help="no progress bar, no notes, no summary line")
    _add_method_option(p)
    _add_sound_options(p)
    p.set_defaults(handler=_cmd_compile)


def _add_quiet_option(p) -> None:
    p.add_argument("--quiet", action="store_true",
                   help="no progress messages (a first run's solves) on stderr")


def _add_check_command(sub) -> None:
    p = sub.add_parser("check", help="report the errors in scripts")
    p.add_argument("files", nargs="+", metavar="FILE", help="one or more .lips scripts")
    p.set_defaults(handler=_cmd_check)


def _add_plan_command(sub) -> None:
    p = sub.add_parser("plan", help="print a script's timeline")
    p.add_argument("file", metavar="FILE", help=_FILE_HELP)
    p.add_argument("--json", action="store_true", help="print the plan as JSON")
    p.add_argument("--fps", type=_fps_type, help="sample the timeline at a fixed frame rate")
    p.set_defaults(handler=_cmd_plan)


def _add_text_command(sub) -> None:
    p = sub.add_parser("text", help="write an editable script of words' phonemes and timing",
                       description="Pronounce and time the words of TEXT (the CMU dictionary, "
                                   "then a letter-to-sound guess; Klatt's duration rules) and "
                                   "write them as an editable script: one line per phrase, "
                                   "each word's phonemes with durations, the words as a "
                                   "comment.",
                       epilog='example:\n  lipc text "Hello, world." -o hello.lips --rate 1.2',
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("text", metavar="TEXT",
                   help="the words (several lines are fine); - reads them from standard input")
    p.add_argument("-o", "--output", metavar="OUT.lips",
                   help="the script to write (default: standard output)")
    p.add_argument("--rate", type=_rate_type, metavar="R",
                   help="speaking rate: a factor (1.2 = 20%% faster) or words per minute "
                        "(160wpm)")
    p.add_argument("--lexicon", action="append", default=[], metavar="FILE",
                   help="a pronouncing dictionary in CMU format that overrides the "
                        "built-in one (may repeat)")
    p.add_argument("--lang", metavar="CODE", type=_lang_type,
                   help="the words' language: espeak-ng's phones and durations for it (fr, de, "
                        "cmn...; default English, the CMU dictionary)")
    p.set_defaults(handler=_cmd_text)


def _add_lexicon_command(sub) -> None:
    p = sub.add_parser("lexicon", help="print words' pronunciations and where they came from")
    p.add_argument("words", nargs="+", metavar="WORD")
    p.add_argument("--lexicon", action="append", default=[], metavar="FILE",
                   help="a pronouncing dictionary in CMU format, before the built-in one")
    p.add_argument("--script", metavar="FILE.lips",
                   help="use the script's @pron and @lexicon entries first")
    p.add_argument("--json", action="store_true",
                   help='print [{"word", "variant", "phonemes", "source", "origin"}]')
    p.add_argument("--lang", metavar="CODE", type=_lang_type,
                   help="the words' language: espeak-ng's letter to sound for it (fr, de, "
                        "cmn...; default English, the CMU dictionary)")
    p.set_defaults(handler=_cmd_lexicon)


def _add_measure_command(sub) -> None:
    p = sub.add_parser("measure", help="measure the lips, jaw, tongue and teeth in every "
                                       "frame of a script",
                       description="Every frame of a script as compiled: its time, the lip "
                                   "opening, width and protrusion (cm, as lipc solve measures "
                                   "them), the motion's weights, the jaw (degrees), the "
                                   "tongue's tip from the upper incisal edge (cm forward, up), "
                                   "whether teeth show, and the phone, word and stress under "
                                   "the frame.")
    p.add_argument("file", metavar="FILE", help=_FILE_HELP)
    p.add_argument("--fps", type=_fps_type,
                   help=f"sample at a fixed frame rate (up to {options.MAX_FPS}, for dense "
                        "measurement)")
    _add_interp_option(p, face=True)
    p.add_argument("--json", action="store_true",
                   help='print {"fps", "interpolation", "frames": [{"index", "time", '
                        '"opening", "width", "protrusion", "weights", "jaw", "tongue_tip", '
                        '"teeth_visible", "phone", "word", "stress"}]}')
    _add_quiet_option(p)
    p.set_defaults(handler=_cmd_measure)


def _add_import_command(sub) -> None:
    from .interchange import IMPORT_FORMATS

    p = sub.add_parser("import", help="turn another tool's timing into a .lips script",
                       description="Turn a Praat TextGrid, Gentle JSON, Rhubarb cues, Azure "
                                   "viseme events, Polly speech marks, a Papagayo .pgo or Moho "
                                   ".dat into a readable .lips script (lipc compile also reads "
                                   "these files directly).",
                       epilog="formats:\n" + "\n".join(f"  {name:<9} {entry.what}"
                                                      for name, entry in IMPORT_FORMATS.items()),
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("file", metavar="FILE", help="the timing file")
    p.add_argument("-o", "--output", metavar="OUT.lips",
                   help="where to write the script (default: print it)")
    p.add_argument("--from", dest="source_format", choices=tuple(IMPORT_FORMATS),
                   metavar="FORMAT", help="the file's format (default: told by its suffix "
                   "or content): " + ", ".join(IMPORT_FORMATS))
    p.add_argument("--fps", type=_fps_type,
                   help="the script's @fps (default: the source's, else 30); for a Moho .dat "
                        "also the rate its frame numbers count at (default 24)")
    p.add_argument("--tier", metavar="NAME", help="a TextGrid's phones tier (default: the "
                   "tier named phones)")
    p.set_defaults(handler=_cmd_import)


def _add_export_command(sub) -> None:
    from .interchange.exports import EXPORT_FORMATS

    p = sub.add_parser("export", help="export a script as glTF animation, Rhubarb cues or "
                                      "weight curves",
                       description="Export a script (or any file lipc import reads) as a glTF "
                                   "binary with morph targets and their animation, Rhubarb "
                                   "cues, Moho switch data, or per-frame weight curves.",
                       epilog="formats (by the output's suffix; .json needs --format):\n"
                              + "\n".join(f"  {name:<12} {' '.join(entry.suffixes)}"
                                          for name, entry in EXPORT_FORMATS.items()),
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("file", metavar="FILE", help=_FILE_HELP + " or a timing file")
    p.add_argument("-o", "--output", required=True, metavar="OUT",
                   help="OUT.glb, cues.tsv|.json|.xml, cues.dat, curves.csv|.json")
    p.add_argument("--format", dest="export_format", choices=tuple(EXPORT_FORMATS),
                   help="the output's format (default: told by its suffix)")
    p.add_argument("--fps", type=_fps_type,
                   help="sample the timeline at a fixed frame rate (the animation's keys, "
                        "the curves' rows, a .dat's frame numbers)")
    _add_interp_option(p, face=True)
    p.add_argument("--audio", metavar="FILE",
                   help="audio to write beside a .glb as OUT.wav (named in the file)")
    _add_quiet_option(p)
    p.set_defaults(handler=_cmd_export)


def _add_frame_command(sub) -> None:
    p = sub.add_parser("frame", help="render one instant of a script as a PNG",
                       description="Render one instant of a script (--at seconds, or output\n"
                                   "frame --index N) as a PNG, drawn as lipc compile draws that\n"
                                   "frame: the script's @size, @view, @fps and @interp apply\n"
                                   "unless an option overrides them.",
                       epilog="example:\n  lipc frame samples/hello.lips --at 0.5 -o hello.png "
                              "--view both",
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("file", metavar="FILE", help=_FILE_HELP)
    when = p.add_mutually_exclusive_group(required=True)
    when.add_argument("--at", type=float, metavar="SECONDS", help="time in the timeline")
    when.add_argument("--index", type=int, metavar="N", help="output frame number")
    p.add_argument("-o", "--output", required=True, metavar="OUT.png")
    _add_render_options(p)
    _add_interp_option(p)
    _add_quality_option(p)
    _add_method_option(p)
    _add_quiet_option(p)
    p.set_defaults(handler=_cmd_frame)


def _add_golden_command(sub) -> None:
    p = sub.add_parser("golden", help="compare rendered keyframes with control PNGs",
                       description="Render every keyframe of each script (its own pose, at\n"
                                   "--size and --view) and compare it with the control PNG of\n"
                                   "that name in --dir (check: exit 1 when any differs), or\n"
                                   "record the control PNGs (update).",
                       epilog="example:\n  lipc golden check samples/*.lips --dir tests/golden",
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("action", choices=("check", "update"))
    p.add_argument("scripts", nargs="+", metavar="SCRIPT", help="one or more .lips scripts")
    p.add_argument("--dir", required=True, metavar="DIR", help="folder of control PNGs")
    p.add_argument("--view", choices=options.VIEWS,
                   help=f"camera view (default {options.DEFAULT_VIEW})")
    p.add_argument("--size", metavar="WxH", type=_size_type,
                   help="pixels (default 160x120)")
    p.add_argument("--channel-tolerance", type=int, metavar="N",
                   help="a pixel differs when a channel differs by more than N (default 16)")
    p.add_argument("--share", type=float, metavar="F",
                   help="fail when more than this share of pixels differ (default 0.002)")
    _add_quiet_option(p)
    p.set_defaults(handler=_cmd_golden)


def _add_doctor_command(sub) -> None:
    p = sub.add_parser("doctor", help="check OpenGL, ffmpeg and the cache")
    p.set_defaults(handler=_cmd_doctor)


def _add_solve_command(sub) -> None:
    p = sub.add_parser("solve", help="solve one viseme on the face and measure the lips")
    p.add_argument("name", metavar="NAME", help="a viseme class or phoneme, e.g. oh, u, p.start")
    p.add_argument("--json", action="store_true", help="print the report as JSON")
    p.add_argument("--method", choices=options.SOLVE_METHODS,
                   help="solve with this method instead of the viseme file's")
    _add_quiet_option(p)
    p.set_defaults(handler=_cmd_solve)


def _add_visemes_command(sub) -> None:
    p = sub.add_parser("visemes", help="list the viseme classes and the phonemes they serve")
    p.add_argument("--json", action="store_true", help="print the table as JSON")
    _add_quiet_option(p)
    p.set_defaults(handler=_cmd_visemes)


def _add_face_command(sub) -> None:
    p = sub.add_parser("face", help="write the rest-pose face as a mesh (.obj/.ply/.glb) or a picture (.png)")
    p.add_argument("-o", "--output", required=True, metavar="OUT", help="OUT.obj, OUT.ply, OUT.glb or OUT.png")
    p.add_argument("--face", metavar="PATH", help="a face mesh with its YAML sidecar (default: the built-in face)")
    p.add_argument("--resolution", choices=("coarse", "default", "fine"), default="default",
                   help="mesh resolution of the built-in face")
    p.add_argument("--sidecar", action="store_true",
                   help="write the skin, the tongue and a YAML sidecar that --face reads back")
    p.add_argument("--view", choices=options.VIEWS,
                   help=f"camera view of a .png (default {options.DEFAULT_VIEW})")
    p.add_argument("--size", metavar="WxH", type=_size_type,
                   help="picture size of a .png, e.g. 640x480")
    _add_quiet_option(p)
    p.set_defaults(handler=_cmd_face)


def _add_batch_command(sub) -> None:
    p = sub.add_parser("batch", help="render many scripts on a Dask cluster (local by default)",
                       description=_BATCH_DESCRIPTION, epilog=_BATCH_EXAMPLES,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("sources", nargs="+", metavar="MANIFEST",
                   help="a folder of .lips scripts, a quoted glob, scripts or timing files "
                        "(.TextGrid, ...), or a .csv or .jsonl manifest (its columns below)")
    p.add_argument("-o", "--output", required=True, metavar="OUTDIR", dest="outdir",
                   help="the folder the outputs and batch.json go to (made if missing)")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--jobs", type=_batch_jobs_type, metavar="N",
                       help="local worker processes (default: one per core)")
    where.add_argument("--scheduler", metavar="ADDRESS",
                       help="a Dask scheduler, e.g. tcp://HOST:8786; its workers must have "
                            "lipscript installed")
    p.add_argument("--retries", type=_batch_retries_type, metavar="K",
                   help=f"runs again of a job whose worker died or raised an unexpected "
                        f"error (default {options.DEFAULT_BATCH_RETRIES})")
    p.add_argument("--format", choices=tuple(options.BATCH_FORMATS),
                   help=f"output format of rows that name none (default "
                        f"{options.DEFAULT_BATCH_FORMAT}; png: a folder of numbered PNGs)")
    p.add_argument("--view", type=_views_type, metavar="VIEW[,VIEW...]",
                   help=f"camera view(s) of rows that name none: {', '.join(options.VIEWS)}; "
                        "several give one output each (NAME.VIEW.mp4)")
    p.add_argument("--size", metavar="WxH", type=_size_type,
                   help="frame size of rows that name none, e.g. 320x240")
    p.add_argument("--fps", type=_fps_type, help="fixed frame rate of rows that name none")
    p.add_argument("--face", metavar="PATH", help="face mesh of rows that name none")
    p.add_argument("--interp", choices=options.INTERPOLATIONS,
                   help="motion model of rows that name none")
    p.add_argument("--background", metavar="COLOR", type=_color_type,
                   help="background colour of rows that name none, e.g. #202020")
    _add_quality_option(p)
    p.add_argument("--crf", type=_quality_type, metavar="CRF",
                   help="encoder CRF of mp4 and webm rows that name none")
    p.add_argument("--method", choices=options.SOLVE_METHODS,
                   help="solve method of rows that name none (default: each viseme file's)")
    p.add_argument("--force", action="store_true",
                   help="render every job, even those whose output is up to date")
    p.add_argument("--quiet", action="store_true", help="no progress bar, no summary line")
    p.set_defaults(handler=_cmd_batch)


def _check_combinations(parser: argparse.ArgumentParser, args) -> None:
    """Usage errors that depend on two arguments (argparse's message, exit 2)."""
    if args.command == "batch":
        _check_batch_crf(_subparser(parser, args), args)
        return
    if getattr(args, "crf", None) is not None:
        suffix = os.path.splitext(str(args.output).rstrip("/" + os.sep))[1].lower()
        if str(args.output).endswith(("/", os.sep)):
            suffix = ""
        if suffix in options.QUALITY_RANGES:
            try:
                options.check_quality(args.crf, suffix)
            except LipscriptError as error:
                _subparser(parser, args).error(f"argument --crf: {error}")
        else:
            _subparser(parser, args).error(
                "argument --crf: applies only to .mp4 and .webm outputs")


def _subparser(parser, args):
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return action.choices.get(args.command, parser)
    return parser


# -- language (issue: grammar, diagnostics, planner) -------------------------------------


def _script(args, quiet: bool = False):
    """The Script of ``args.file``, its warnings (guessed pronunciations) printed to
    stderr unless ``quiet``."""
    from .commands import load_checked

    return load_checked(args.file, None if quiet else sys.stderr)


def _reporting(args):
    """The progress hook of a command that may take seconds (a first run builds and solves
    the face; a render): its stages said on stderr (stdout stays the command's output),
    nothing with ``--quiet``."""
    from .progress import StderrReporter, reporting

    return reporting(None if getattr(args, "quiet", False) else StderrReporter())


def _cmd_check(args) -> int:
    from .commands import check_files

    return check_files(args.files, out=sys.stdout, err=sys.stderr)


def _lang_type(text: str) -> str:
    """``--lang CODE``: a language code as espeak-ng names its voices."""
    import re

    if not re.fullmatch(r"[A-Za-z]{2,3}(?:-[A-Za-z0-9]+)*", text):
        raise argparse.ArgumentTypeError(f"'{text}' is not a language code (fr, de, pt-br, "
                                         "cmn, ...)")
    return text.lower()


def _cmd_text(args) -> int:
    from .commands import text_command

    return text_command(args.text, args.output, args.rate, args.lexicon, out=sys.stdout,
                        err=sys.stderr, lang=args.lang)


def _cmd_lexicon(args) -> int:
    from .commands import lexicon_command

    return lexicon_command(args.words, args.lexicon, args.script, args.json, out=sys.stdout,
                           err=sys.stderr, lang=args.lang)


def _cmd_plan(args) -> int:
    from .commands import plan_command

    return plan_command(args.file, as_json=args.json, fps=args.fps, out=sys.stdout,
                        err=sys.stderr)


# -- rendering, golden frames, environment (issue 5) ------------------------------------


def _cmd_measure(args) -> int:
    from .commands import measure_table_lines, write_measure_json
    from .compiler import measure_frames

    # Streamed: the frames are measured and written a chunk at a time.
    script = _script(args)
    with _reporting(args):
        report = measure_frames(script, settings=_settings(args, script))
        if args.json:
            write_measure_json(report, sys.stdout)
        else:
            for line in measure_table_lines(report):
                print(line)
    return 0


def _add_method_option(p) -> None:
    p.add_argument("--method", choices=options.SOLVE_METHODS,
                   help="solve every viseme with this method instead of its file's "
                        "(min-force: the thesis's eq. 4; the library uses min-energy)")


def _cmd_frame(args) -> int:
    from .compiler import frame_png

    script = _script(args)
    with _reporting(args):
        path = frame_png(script, args.output, at=args.at, index=args.index,
                         settings=_settings(args, script))
    print(path)
    return 0


def _given(**values) -> dict:
    """The keyword arguments whose value the command line gave (not None)."""
    return {name: value for name, value in values.items() if value is not None}


def _cmd_golden(args) -> int:
    from . import golden

    chosen = _given(view=args.view, size=args.size)
    if args.action == "update":
        with _reporting(args):
            for path in golden.update(args.scripts, args.dir, **chosen):
                print(f"recorded {path}")
        return 0
    tolerance = golden.Tolerance(**_given(channel=args.channel_tolerance, share=args.share))
    with _reporting(args):
        results = golden.check(args.scripts, args.dir, tolerance, **chosen)
    print(f"golden frames: all {len(results)} match")
    return 0


def _cmd_doctor(args) -> int:
    from .doctor import format_report, run

    checks = run()
    print(format_report(checks))
    return 0 if all(c.ok for c in checks) else 1


# -- visemes, animation, compile (issue 6) ----------------------------------------------


def _cmd_import(args) -> int:
    from .atomic import refuse_input, write_atomically
    from .commands import import_note
    from .interchange import import_file

    refuse_input(args.output, [args.file])   # before any work
    imported = import_file(args.file, args.source_format, fps=args.fps, tier=args.tier,
                           output=args.output)
    for warning in imported.script.warnings:  # a sound file outside the source's folder
        print(warning.render(), file=sys.stderr)
    if args.output is None:
        sys.stdout.write(imported.text)
        return 0
    write_atomically(args.output, imported.text.encode("utf-8"))
    print(import_note(imported, args.output), file=sys.stderr)
    return 0


def _cmd_export(args) -> int:
    from .compiler import export

    script = _script(args, quiet=True)
    with _reporting(args):
        result = export(script, args.output, format=args.export_format,
                        settings=_settings(args, script), protect=[args.file])
    for path in result.written:
        print(path)
    return 0


def _cmd_compile(args) -> int:
    from .commands import rate_note, unshown_warning
    from .compiler import compile_script
    from .talk import sound_length_warning

    script = _script(args, quiet=args.quiet)
    # A first run builds and solves the face for seconds: its stages say so on stderr.
    with _reporting(args):
        result = compile_script(script, args.output, settings=_settings(args, script),
                                protect=[args.file], wav=args.wav)
    if not args.quiet:
        for note in (rate_note(result.timeline), unshown_warning(result.timeline, args.file),
                     sound_length_warning(result, args.file)):
            if note:
                print(note, file=sys.stderr)
        _print_compiled(result, args.wav)
    return 0


def _print_compiled(result, wav=None) -> None:
    from .commands import count_text, rate_text

    width, height = result.size
    sound = ""
    if result.audio is not None:
        sound = (f", sound beside it in {wav}" if wav and not str(result.output).lower()
                 .endswith((".mp4", ".webm")) else f", sound {result.audio_duration:.2f} s")
    print(f"{result.output}: {count_text(result.frame_count, 'frame')}, {width}x{height}, "
          f"{rate_text(result.frame_rate)}, {result.view} view{sound}")


def _audio_choice(args):
    """compile_script's ``audio``: --no-audio (False), --audio FILE, else the script's."""
    if getattr(args, "no_audio", False):
        return False
    return getattr(args, "audio", None)


def _settings(args, script, audio=None):
    """The :class:`~lipscript.settings.Settings` of a command: its options (those it has and
    the user gave) over the script's directives over the defaults, resolved once here.
    ``audio``: the sound a command made itself (lipc say, sync), else --audio/--no-audio."""
    from .settings import Settings

    def option(name):
        return getattr(args, name, None)

    return Settings.resolve(
        script, fps=option("fps"), size=option("size"), view=option("view"),
        face=option("face"), background=option("background"), crf=option("crf"),
        quality=option("quality"), interpolation=option("interp"), method=option("method"),
        head=option("head"), gaze=option("gaze"), brows=option("brows"),
        quiet=option("quiet") or None, audio=audio if audio is not None else _audio_choice(args))


def _add_sound_options(parser: argparse.ArgumentParser, audio: bool = True) -> None:
    if audio:
        sound = parser.add_mutually_exclusive_group()
        sound.add_argument("--audio", metavar="FILE",
                           help="the video's sound (WAV, FLAC, MP3...; default: the script's "
                                "@audio), as AAC in .mp4 and Opus in .webm; a longer sound "
                                "holds the final pose to its end")
        sound.add_argument("--no-audio", action="store_true",
                           help="leave out the script's @audio")
    parser.add_argument("--wav", metavar="FILE.wav",
                        help="also write the sound as WAV (beside a .gif or PNG folder, "
                             "which cannot hold it)")


def _add_speech_commands(sub) -> None:
    p = sub.add_parser("say", help="speak text with espeak-ng and make the talking video",
                       description="Speak TEXT with espeak-ng (the speech extra) and compile "
                                   "the video of the face saying it, with the voice as its "
                                   "sound: the phones and their times are the synthesiser's.",
                       epilog='examples:\n  lipc say "Hello, world." -o hello.mp4\n'
                              '  lipc say "Good morning" -o morning.webm --voice en-gb '
                              '--rate 150 --lips morning.lips',
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("text", metavar="TEXT", help="the words to speak")
    p.add_argument("-o", "--output", required=True, metavar="OUT",
                   help="OUT.mp4, OUT.webm, OUT.gif (with --wav) or a PNG folder (with --wav)")
    p.add_argument("--voice", metavar="NAME",
                   help=f"an espeak-ng voice (default {options.SPEECH_DEFAULT_VOICE}; a "
                        "variant after '+': en-us+f3)")
    p.add_argument("--lang", metavar="CODE", type=_lang_type,
                   help="the language to speak: its espeak-ng voice, where --voice names "
                        "none (fr, de, cmn...)")
    p.add_argument("--rate", type=_wpm_type, metavar="WPM",
                   help=f"words per minute, {options.SPEECH_MIN_WPM} to "
                        f"{options.SPEECH_MAX_WPM} (default {options.SPEECH_DEFAULT_WPM})")
    p.add_argument("--lips", metavar="OUT.lips",
                   help="also write the script (its @audio names the WAV: --wav, else "
                        "OUT.wav beside it)")
    _add_video_options(p)
    _add_sound_options(p, audio=False)
    p.set_defaults(handler=_cmd_say)

    p = sub.add_parser("align", help="align a recording (and its transcript) into a script",
                       description="Force-align a recording with its transcript "
                                   "(PocketSphinx, the speech extra) and write the script of "
                                   "the transcript's phones at the recording's times, its "
                                   "@audio naming the recording. Without a transcript the "
                                   "words are recognised first; with --hint the transcript "
                                   "is used where the recording matches it.",
                       epilog='examples:\n  lipc align speech.wav --text "Hello, world." '
                              '-o speech.lips\n  lipc align speech.wav -o speech.lips   '
                              '(the words recognised)\n  lipc align speech.wav --text-file '
                              'draft.txt --hint -o speech.lips',
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("audio", metavar="AUDIO", help="the recording (any file ffmpeg reads)")
    _add_transcript_options(p)
    p.add_argument("-o", "--output", required=True, metavar="OUT.lips",
                   help="the script to write")
    p.add_argument("--fps", type=_fps_type,
                   help=f"the script's @fps (default {options.SPEECH_DEFAULT_FPS})")
    _add_language_options(p)
    p.set_defaults(handler=_cmd_align)

    p = sub.add_parser("sync", help="align a recording (and its transcript) and make the video",
                       description="lipc align, then lipc compile: the video of the face "
                                   "saying the recording, with the recording as its sound.",
                       epilog='example:\n  lipc sync speech.wav --text "Hello, world." '
                              '-o speech.mp4',
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("audio", metavar="AUDIO", help="the recording (any file ffmpeg reads)")
    _add_transcript_options(p)
    p.add_argument("-o", "--output", required=True, metavar="OUT",
                   help="OUT.mp4, OUT.webm, OUT.gif (with --wav) or a PNG folder (with --wav)")
    p.add_argument("--lips", metavar="OUT.lips",
                   help="also write the script (and OUT-rest.wav beside it, the recording "
                        "after a lead-in of silence, where it speaks within 0.3 s of its start)")
    _add_language_options(p)
    _add_video_options(p)
    _add_sound_options(p, audio=False)
    p.set_defaults(handler=_cmd_sync)


def _add_language_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--lang", metavar="CODE",
                        help="the recording's language, an espeak-ng voice (fr, de, pt-br, "
                             "cmn; default en): a language other than English is aligned "
                             "without a language model, espeak-ng's reading warped onto it")
    parser.add_argument("--aligner", choices=("auto", "sphinx", "warp"), default="auto",
                        help="auto (default): PocketSphinx for English, else the warp; "
                             "warp: espeak-ng's reading warped onto the recording in any "
                             "language (a cross-check of English)")


def _add_transcript_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--text", metavar="TEXT",
                        help="the words spoken in the recording (without it or --text-file, "
                             "they are recognised)")
    parser.add_argument("--text-file", metavar="FILE",
                        help="a UTF-8 file of the words spoken in the recording (or a .lips "
                             "script: its quoted words)")
    parser.add_argument("--hint", action="store_true",
                        help="the transcript is a hint: where the recording does not match "
                             "it, the recognised words, with a warning for each such stretch "
                             "(without --hint a mismatch is an error)")
    parser.add_argument("--no-word-check", action="store_true",
                        help="align even where the transcript's words or pauses fit the "
                             "recording far worse than free phones do (the recording does not "
                             "seem to say them)")


def _add_video_options(parser: argparse.ArgumentParser) -> None:
    _add_render_options(parser)
    _add_quality_option(parser)
    parser.add_argument("--crf", type=_quality_type, metavar="CRF",
                        help="encoder quality, the CRF (as for lipc compile)")
    parser.add_argument("--interp", choices=options.INTERPOLATIONS,
                        help=f"the motion model (default {options.DEFAULT_INTERPOLATION})")
    _add_head_options(parser)
    parser.add_argument("--quiet", action="store_true",
                        help="no progress bar, no summary line")


def _compile_talk(args, talk, sound) -> int:
    from .compiler import compile_script

    with _reporting(args):
        result = compile_script(talk.script, args.output,
                                settings=_settings(args, talk.script, audio=sound),
                                wav=args.wav, protect=[p for p in (sound, args.lips,
                                                       getattr(args, "text_file", None)) if p])
    if not args.quiet:
        _print_compiled(result, args.wav)
    return 0


def _cmd_say(args) -> int:
    import tempfile
    from pathlib import Path

    from .audio import Audio, write_wav
    from .talk import check_script_target, check_sound_output, say_script, speak, write_script

    check_script_target(args.lips, [args.output, args.wav])
    check_sound_output(args.output, args.wav)
    speech = speak(args.text, args.voice or args.lang, args.rate)
    sound = Audio(speech.samples.astype("float32") / 32768.0, speech.sample_rate)
    wav = args.wav or (str(Path(args.lips).with_suffix(".wav")) if args.lips else None)
    with tempfile.TemporaryDirectory(prefix="lipc-say-") as folder:
        path = Path(wav) if wav else Path(folder) / "speech.wav"
        if wav:
            write_wav(path, sound, protect=[args.output])
        else:
            write_wav(path, sound)
        talk = say_script(speech, path, fps=args.fps, script_path=args.lips)
        if args.lips:
            write_script(talk, args.lips)
        return _compile_talk(args, talk, path)


def _warp_method(args) -> bool:
    """Whether ``lipc align`` (and ``sync``) warps espeak-ng's reading onto the recording
    (``--aligner``, ``--lang``) rather than aligning with PocketSphinx's English model."""
    from .talk import is_english

    lang = getattr(args, "lang", None)
    method = getattr(args, "aligner", "auto")
    if method == "sphinx" and not is_english(lang):
        raise LipscriptError(f"error: PocketSphinx has a model for English only, not "
                             f"'{lang}'\n  hint: align it with --aligner warp (or leave "
                             "--aligner out)")
    return method == "warp" or (method == "auto" and not is_english(lang))


def _aligned_talk(args, transcript, name: str, script_path, rest_sound=None):
    """``lipc align``'s and ``lipc sync``'s script of the recording: PocketSphinx's forced
    alignment (of the transcript, of the recognised words without one, or of the
    transcript as a hint), or espeak-ng's reading of the transcript warped onto it
    (:func:`_warp_method`: the warp needs the transcript and takes no hint)."""
    from .talk import align_script, warp_script

    if _warp_method(args):
        lang = "en-us" if args.lang in (None, "en") else args.lang
        if transcript is None:
            raise LipscriptError(f"error: without a transcript the words are recognised with "
                                 f"PocketSphinx's English model, which cannot hear '{lang}'\n"
                                 "  hint: give the words spoken, --text \"...\" or "
                                 "--text-file FILE")
        if args.hint:
            raise LipscriptError("error: --hint needs PocketSphinx's English model to hear "
                                 "what the transcript lacks; the warp aligns the transcript "
                                 "as it is\n  hint: leave --hint out")
        return warp_script(args.audio, transcript, lang, fps=args.fps,
                           script_path=script_path, rest_sound=rest_sound)
    return align_script(args.audio, transcript, name, fps=args.fps, script_path=script_path,
                        check_words=not args.no_word_check, rest_sound=rest_sound,
                        hint=args.hint)


def _check_hint(args, transcript) -> None:
    """--hint needs a transcript to take as the hint."""
    if args.hint and transcript is None:
        raise LipscriptError("error: --hint needs the transcript to take as a hint\n"
                             "  hint: give --text \"...\" or --text-file FILE, or leave "
                             "--hint out to recognise the words")


def _cmd_align(args) -> int:
    from .talk import check_script_target, read_transcript, write_script

    check_script_target(args.output, [args.audio, args.text_file])
    transcript, name = read_transcript(args.text, args.text_file)
    _check_hint(args, transcript)
    with _reporting(args):  # no stage of its own yet: a stage added below it is heard
        talk = _aligned_talk(args, transcript, name, args.output)
    for warning in talk.warnings:
        print(warning, file=sys.stderr)
    path = write_script(talk, args.output)
    words = len(talk.source.words)
    print(f"{path}: {words} word{'s' if words != 1 else ''}, "
          f"{len(talk.script.poses)} poses, {talk.source.duration:.2f} s of "
          f"{args.audio}", file=sys.stderr)
    return 0


def _cmd_sync(args) -> int:
    from .talk import check_script_target, check_sound_output, read_transcript, write_script

    check_script_target(args.lips, [args.audio, args.text_file, args.output])
    check_sound_output(args.output, args.wav)
    transcript, name = read_transcript(args.text, args.text_file)
    _check_hint(args, transcript)
    import tempfile
    from pathlib import Path

    with tempfile.TemporaryDirectory(prefix="lipc-sync-") as folder:
        # A recording that starts speaking at once gets a lead-in at rest: its padded copy
        # beside the script (OUT-rest.wav), else in the scratch folder.
        rest = (Path(args.lips).with_name(Path(args.lips).stem + "-rest.wav") if args.lips
                else Path(folder) / "sound.wav")
        talk = _aligned_talk(args, transcript, name, args.lips, rest_sound=rest)
        if not args.quiet:
            for warning in talk.warnings:
                print(warning, file=sys.stderr)
        if args.lips:
            write_script(talk, args.lips)
        return _compile_talk(args, talk, talk.sound or args.audio)


def _cmd_solve(args) -> int:
    import json

    from .viseme.report import format_solve_report, solve_report

    with _reporting(args):
        report = solve_report(args.name, method=args.method)
    print(json.dumps(report, indent=2) if args.json else format_solve_report(report))
    return 0


def _cmd_visemes(args) -> int:
    import json

    from .viseme.report import format_visemes_table, visemes_table

    with _reporting(args):
        table = visemes_table()
    print(json.dumps(table, indent=2) if args.json else format_visemes_table(table))
    return 0


# -- batch rendering (issue 15) ----------------------------------------------------------

_BATCH_DESCRIPTION = """\
Render many scripts at once on Dask: a local cluster of worker processes by default, or the
workers of a running Dask scheduler (--scheduler; lipscript must be installed on every
worker, and the face meshes readable there; the scripts are sent, the outputs come back).
Each worker keeps one GL context and one solved viseme library per face. A rerun skips the
jobs whose inputs are unchanged (content hashes in OUTDIR/batch.json) and tries the failed
ones again. Exit 1 when any job failed."""

_BATCH_EXAMPLES = """\
examples:
  lipc batch corpus/ -o renders/                      (every corpus/*.lips, one core each)
  lipc batch 'corpus/**/*.lips' -o renders/ --view front,side --size 320x240
  lipc batch corpus.csv -o renders/ --jobs 2 --format webm
  lipc batch corpus.jsonl -o renders/ --scheduler tcp://scheduler-host:8786

a manifest's columns (a CSV header row; JSONL keys), all optional but script or text:
  script, text, audio, output, format, view, size, fps, face, interp, background, quality,
  crf, method (paths relative to the manifest's folder; text: the words to say, the row needs an
  output; audio: a recording of the text, aligned on the worker and the video's sound;
  the command's options fill empty cells)

corpus.csv:
  script,text,output,view,size,fps,format
  hello.lips,,hello-front.mp4,front,640x480,25,
  hello.lips,,hello-both,"front,side",320x240,,png
  ,"Nice to meet you.",nice.mp4,three-quarter,,,
"""


def _bounded_int(name, low, high):
    def convert(text):
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} {text!r} is not a whole number") from None
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(f"{name} {value} must be from {low} to {high}")
        return value

    convert.__name__ = name
    return convert


_batch_jobs_type = _bounded_int("jobs", 1, options.MAX_BATCH_JOBS)
_batch_retries_type = _bounded_int("retries", 0, options.MAX_BATCH_RETRIES)


def _views_type(text):
    from .batch.manifest import check_views

    try:
        return check_views(text)
    except LipscriptError as error:
        raise argparse.ArgumentTypeError(str(error)) from None


def _check_batch_crf(parser, args) -> None:
    if args.crf is None or args.format is None:
        return
    suffix = options.BATCH_FORMATS[args.format]
    if suffix not in options.QUALITY_RANGES:
        parser.error(f"argument --crf: applies only to mp4 and webm outputs, not "
                     f"--format {args.format}")
    try:
        options.check_quality(args.crf, suffix)
    except LipscriptError as error:
        parser.error(f"argument --crf: {error}")


def _cmd_batch(args) -> int:
    from .batch.command import batch_command
    from .batch.manifest import JobOptions

    defaults = JobOptions(format=args.format, views=args.view or (), size=args.size,
                          fps=args.fps, face=args.face,
                          interp=args.interp, background=args.background,
                          quality=args.quality, crf=args.crf, method=args.method)
    with _reporting(args):  # a local run's own solves (the workers report to nobody)
        return batch_command(args.sources, args.outdir, options=defaults,
                             scheduler=args.scheduler, workers=args.jobs,
                             retries=args.retries, force=args.force, quiet=args.quiet)


# -- the face (issue 4) ------------------------------------------------------------------


def _cmd_face(args) -> int:
    from pathlib import Path

    from .face import default_face, export_face, load_face

    with _reporting(args):
        face = load_face(args.face) if args.face else default_face(args.resolution)
    output = Path(args.output)
    if output.suffix.lower() == ".png":
        from .render.still import render_face_png
        from .settings import Settings

        chosen = Settings.resolve(None, view=args.view, size=args.size)
        written = [render_face_png(face, output, view=chosen.view, size=chosen.size)]
    else:
        written = export_face(face, output, sidecar=args.sidecar)
    for path in written:
        print(path)
    return 0


class Terminated(BaseException):
    """Raised in the main thread by SIGTERM or SIGHUP, so that every ``with`` block (the
    output sinks above all) cleans up as it does for Ctrl-C."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum


_TERMINATING = tuple(getattr(signal, name) for name in ("SIGTERM", "SIGHUP")
                     if hasattr(signal, name))


def _terminate(signum, frame):
    from .atomic import interrupt

    interrupt(Terminated(signum))


def _keyboard_interrupt(signum, frame):
    from .atomic import interrupt

    interrupt(KeyboardInterrupt())


def _redeliver(unraisable) -> None:
    """``sys.unraisablehook`` while ``lipc`` runs: a signal's exception raised where Python
    can only ignore it (a fork handler inside ``subprocess.Popen``, a finaliser) is sent
    again, so that it lands where it stops the command; anything else is reported as usual."""
    value = unraisable.exc_value
    if isinstance(value, (Terminated, KeyboardInterrupt)):
        signum = value.signum if isinstance(value, Terminated) else signal.SIGINT
        # Later and from another thread: raised here, it would be ignored again.
        threading.Timer(0.05, _thread.interrupt_main, (signum,)).start()
    else:
        sys.__unraisablehook__(unraisable)


def _install_signal_handlers() -> dict:
    """Route SIGTERM and SIGHUP to :class:`Terminated` and Ctrl-C to KeyboardInterrupt,
    both through :func:`lipscript.atomic.interrupt` (which holds them back while ffmpeg
    starts); returns the previous handlers."""
    if threading.current_thread() is not threading.main_thread():
        return {}
    previous = {}
    handlers = {signum: _terminate for signum in _TERMINATING}
    if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
        handlers[signal.SIGINT] = _keyboard_interrupt
    for signum, handler in handlers.items():
        try:
            previous[signum] = signal.signal(signum, handler)
        except (OSError, ValueError):
            pass
    previous["unraisablehook"] = sys.unraisablehook
    sys.unraisablehook = _redeliver
    return previous


def _quiet_stdout() -> None:
    """After a broken pipe: point stdout at /dev/null so that the interpreter's final flush
    does not fail again (the standard recipe in Python's signal documentation)."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError, AttributeError):
        pass


def _abort_open_outputs() -> None:
    """Remove the temporary output of a sink the interruption caught outside its ``with``
    block (the ``with`` blocks have cleaned up the rest as the exception passed)."""
    video = sys.modules.get("lipscript.video")
    if video is not None:
        video.abort_open_sinks()


def _take_cache_warnings() -> list:
    cache = sys.modules.get("lipscript.viseme.cache")  # not loaded: no cache was used
    return cache.take_notes() if cache is not None else []


def _print_cache_warnings(args) -> None:
    """The cache's warnings of this run (a refused entry, a folder it cannot write), one
    line each, unless ``--quiet``."""
    notes = _take_cache_warnings()
    if notes and not getattr(args, "quiet", False):
        print("\n".join(f"lipc: warning: {note}" for note in notes), file=sys.stderr)


def _add_preview_command(sub) -> None:
    p = sub.add_parser("preview", help="edit a script and see, hear and retime it in the browser",
                       description="Serve a page that draws the script's face, plays its audio "
                                   "and shows its timeline, updated whenever the file changes "
                                   "(docs/preview.md). Ctrl-C stops it.")
    p.add_argument("file", metavar="FILE", help="the .lips script to preview")
    p.add_argument("--port", type=int, default=0, metavar="N",
                   help="the port to listen on (default: a free one)")
    p.add_argument("--host", default="127.0.0.1", metavar="H",
                   help="the address to listen on (default 127.0.0.1, this machine only)")
    p.add_argument("--no-browser", action="store_true", help="print the URL, open no browser")
    p.set_defaults(handler=_cmd_preview)


def _cmd_preview(args) -> int:
    from .preview.server import serve

    with _reporting(args):  # a first run's solves say so on stderr
        return serve(args.file, host=args.host, port=args.port,
                     open_browser=not args.no_browser)


def main(argv=None) -> int:
    parser = build_parser()
    previous = _install_signal_handlers()
    debug, args = False, None
    try:
        args = parser.parse_args(argv)
        debug = args.debug
        _check_combinations(parser, args)
        _take_cache_warnings()  # another run's in this process (a test, a caller of main)
        status = int(args.handler(args) or 0)
        sys.stdout.flush()
        _print_cache_warnings(args)
        return status
    except LipscriptError as error:
        if debug:
            raise
        from .errors import ScriptError

        if isinstance(error, ScriptError):
            from .timeline import with_stage_errors

            error = with_stage_errors(error)
        print(str(error), file=sys.stderr)
        _print_cache_warnings(args)
        return 1
    except BrokenPipeError:
        _quiet_stdout()
        return 128 + 13  # as a shell reports a process ended by SIGPIPE
    except KeyboardInterrupt:
        _abort_open_outputs()
        print("lipc: interrupted", file=sys.stderr)
        return 130
    except Terminated as stop:
        _abort_open_outputs()
        print("lipc: terminated", file=sys.stderr)
        return 128 + stop.signum
    finally:
        hook = previous.pop("unraisablehook", None)
        if hook is not None:
            sys.unraisablehook = hook
        for signum, handler in previous.items():
            signal.signal(signum, handler)


if __name__ == "__main__":
    sys.exit(main())
