"""``lipc``: the lipscript command line. Argument parsing only; the work is in the API.

Exit status: 0 success; 1 an error in the user's input or files (a diagnostic, never a
traceback; ``--debug`` shows one); 2 command-line usage; 130 interrupted.
"""

from __future__ import annotations

import argparse
import sys

from .errors import LipscriptError


def _add_render_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--fps", type=float, help="sample the timeline at a fixed frame rate")
    parser.add_argument("--size", metavar="WxH", help="frame size in pixels, e.g. 640x480")
    parser.add_argument(
        "--view", choices=("front", "side", "both", "three-quarter"), help="camera view"
    )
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

    return parser


# -- language (issue: grammar, diagnostics, planner) -------------------------------------


def _cmd_check(args) -> int:
    from .language.check import check_files

    return check_files(args.files, out=sys.stdout, err=sys.stderr)


def _cmd_plan(args) -> int:
    from .language.check import plan_command

    return plan_command(args.file, as_json=args.json, fps=args.fps, out=sys.stdout)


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
