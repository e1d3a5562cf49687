"""``lipc``: the lipscript command line. Argument parsing only; the work is in the API.

Exit status: 0 success; 1 an error in the user's input or files (a diagnostic, never a
traceback; ``--debug`` shows one); 2 command-line usage; 130 interrupted.
"""

from __future__ import annotations

import argparse
import sys

from .errors import LipscriptError

#: The camera views (as lipscript.render.camera.VIEWS, which is not imported here so that
#: ``lipc check`` and ``lipc plan`` start without numpy).
_VIEWS = ("front", "side", "both", "three-quarter")


def _add_render_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--fps", type=float, help="sample the timeline at a fixed frame rate")
    parser.add_argument("--size", metavar="WxH", help="frame size in pixels, e.g. 640x480")
    parser.add_argument("--view", choices=_VIEWS, help="camera view")
    parser.add_argument("--background", metavar="COLOR", help="background colour, e.g. #202020")
    parser.add_argument("--face", metavar="PATH", help="a face mesh with its YAML sidecar")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="lipc", description="Compile lipscript phoneme scripts into talking-face video."
    )
    parser.add_argument("--debug", action="store_true", help="show tracebacks for errors")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)

    p = sub.add_parser("check", help="report the errors in scripts")
    p.add_argument("files", nargs="+", metavar="FILE")
    p.set_defaults(handler=_cmd_check)

    p = sub.add_parser("plan", help="print a script's timeline")
    p.add_argument("file", metavar="FILE")
    p.add_argument("--json", action="store_true", help="print the plan as JSON")
    p.add_argument("--fps", type=float, help="sample the timeline at a fixed frame rate")
    p.set_defaults(handler=_cmd_plan)

    # -- rendering, golden frames, environment (issue 5) --------------------------------
    p = sub.add_parser("frame", help="render one instant of a script as a PNG")
    p.add_argument("file", metavar="FILE")
    when = p.add_mutually_exclusive_group(required=True)
    when.add_argument("--at", type=float, metavar="SECONDS", help="time in the timeline")
    when.add_argument("--index", type=int, metavar="N", help="output frame number")
    p.add_argument("-o", "--output", required=True, metavar="OUT.png")
    p.add_argument("--fps", type=float, help="sample the timeline at a fixed frame rate")
    p.add_argument("--size", metavar="WxH", default="640x480", help="pixels (default 640x480)")
    p.add_argument("--view", choices=_VIEWS, default="front", help="camera view")
    p.add_argument("--background", metavar="COLOR", help="background colour, e.g. #202020")
    p.add_argument("--face", metavar="PATH", help="a face mesh with its YAML sidecar")
    p.set_defaults(handler=_cmd_frame)

    p = sub.add_parser("golden", help="compare rendered keyframes with control PNGs")
    p.add_argument("action", choices=("check", "update"))
    p.add_argument("scripts", nargs="+", metavar="SCRIPT")
    p.add_argument("--dir", required=True, metavar="DIR", help="folder of control PNGs")
    p.add_argument("--view", choices=_VIEWS, default="front", help="camera view")
    p.add_argument("--size", metavar="WxH", default="160x120", help="pixels (default 160x120)")
    p.add_argument("--channel-tolerance", type=int, default=16, metavar="N",
                   help="a pixel differs when a channel differs by more than N (default 16)")
    p.add_argument("--share", type=float, default=0.002, metavar="F",
                   help="fail when more than this share of pixels differ (default 0.002)")
    p.set_defaults(handler=_cmd_golden)

    p = sub.add_parser("doctor", help="check OpenGL, ffmpeg and the cache")
    p.set_defaults(handler=_cmd_doctor)

    # -- visemes, animation, compile (issue 6) -------------------------------------------
    p = sub.add_parser("compile", help="compile a script into a video, GIF or PNG folder")
    p.add_argument("file", metavar="FILE")
    p.add_argument("-o", "--output", required=True, metavar="OUT",
                   help="OUT.mp4, OUT.webm, OUT.gif, or a folder for numbered PNGs")
    _add_render_options(p)
    p.add_argument("--quality", type=int, metavar="CRF", help="encoder quality (mp4/webm CRF)")
    p.add_argument("--interp", choices=("linear", "smooth"),
                   help="keyframe interpolation (default: the script's @interp, else linear)")
    p.add_argument("--quiet", action="store_true", help="no progress bar, no summary line")
    p.set_defaults(handler=_cmd_compile)

    p = sub.add_parser("solve", help="solve one viseme on the face and measure the lips")
    p.add_argument("name", metavar="NAME", help="a viseme class or phoneme, e.g. oh, u, p.start")
    p.add_argument("--json", action="store_true", help="print the report as JSON")
    p.add_argument("--method", choices=("min-force", "min-energy"),
                   help="solve with this method instead of the viseme file's")
    p.set_defaults(handler=_cmd_solve)

    p = sub.add_parser("visemes", help="list the viseme classes and the phonemes they serve")
    p.add_argument("--json", action="store_true", help="print the table as JSON")
    p.set_defaults(handler=_cmd_visemes)

    p = sub.add_parser("face", help="write the rest-pose face as a mesh (.obj/.ply/.glb) or a picture (.png)")
    p.add_argument("-o", "--output", required=True, metavar="OUT", help="OUT.obj, OUT.ply, OUT.glb or OUT.png")
    p.add_argument("--face", metavar="PATH", help="a face mesh with its YAML sidecar (default: the built-in face)")
    p.add_argument("--resolution", choices=("coarse", "default", "fine"), default="default",
                   help="mesh resolution of the built-in face")
    p.add_argument("--sidecar", action="store_true",
                   help="write the skin, the tongue and a YAML sidecar that --face reads back")
    p.add_argument("--view", choices=_VIEWS, default="front",
                   help="camera view of a .png")
    p.add_argument("--size", metavar="WxH", help="picture size of a .png, e.g. 640x480")
    p.set_defaults(handler=_cmd_face)

    return parser


# -- language (issue: grammar, diagnostics, planner) -------------------------------------


def _cmd_check(args) -> int:
    from .language.check import check_files

    return check_files(args.files, out=sys.stdout, err=sys.stderr)


def _cmd_plan(args) -> int:
    from .language.check import plan_command

    return plan_command(args.file, as_json=args.json, fps=args.fps, out=sys.stdout)


# -- rendering, golden frames, environment (issue 5) ------------------------------------


def _cmd_frame(args) -> int:
    from .compiler import frame_png
    from .render.renderer import parse_size

    path = frame_png(args.file, args.output, at=args.at, index=args.index, fps=args.fps,
                     view=args.view, size=parse_size(args.size), background=args.background,
                     face=args.face)
    print(path)
    return 0


def _cmd_golden(args) -> int:
    from . import golden
    from .render.renderer import parse_size

    size = parse_size(args.size)
    if args.action == "update":
        for path in golden.update(args.scripts, args.dir, view=args.view, size=size):
            print(f"recorded {path}")
        return 0
    tolerance = golden.Tolerance(channel=args.channel_tolerance, share=args.share)
    results = golden.check(args.scripts, args.dir, tolerance, view=args.view, size=size)
    print(f"golden frames: all {len(results)} match")
    return 0


def _cmd_doctor(args) -> int:
    from .doctor import format_report, run

    checks = run()
    print(format_report(checks))
    return 0 if all(c.ok for c in checks) else 1


# -- visemes, animation, compile (issue 6) ----------------------------------------------


def _cmd_compile(args) -> int:
    from .compiler import compile_file

    result = compile_file(args.file, args.output, fps=args.fps, size=args.size, view=args.view,
                          face=args.face, background=args.background, quality=args.quality,
                          quiet=args.quiet, interpolation=args.interp)
    if not args.quiet:
        width, height = result.size
        print(f"{result.output}: {result.frame_count} frames, {width}x{height}, "
              f"{float(result.frame_rate):g} fps, {result.view} view")
    return 0


def _cmd_solve(args) -> int:
    import json

    from .viseme.report import format_solve_report, solve_report

    report = solve_report(args.name, method=args.method)
    print(json.dumps(report, indent=2) if args.json else format_solve_report(report))
    return 0


def _cmd_visemes(args) -> int:
    import json

    from .viseme.report import format_visemes_table, visemes_table

    table = visemes_table()
    print(json.dumps(table, indent=2) if args.json else format_visemes_table(table))
    return 0


# -- the face (issue 4) ------------------------------------------------------------------


def _cmd_face(args) -> int:
    from pathlib import Path

    from .face import default_face, export_face, load_face

    face = load_face(args.face) if args.face else default_face(args.resolution)
    output = Path(args.output)
    if output.suffix.lower() == ".png":
        from .render.renderer import parse_size
        from .render.still import render_face_png

        written = [render_face_png(face, output, view=args.view, size=parse_size(args.size or "640x480"))]
    else:
        written = export_face(face, output, sidecar=args.sidecar)
    for path in written:
        print(path)
    return 0


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.handler(args) or 0)
    except LipscriptError as error:
        if args.debug:
            raise
        print(str(error), file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("lipc: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
