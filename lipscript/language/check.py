"""The ``lipc check`` and ``lipc plan`` commands: check scripts, print timelines."""

from __future__ import annotations

import json
from typing import Iterable, TextIO

from ..errors import ScriptError
from ..timeline import Timeline, plan
from .durations import decimal_text
from .loader import load_script


def check_files(paths: Iterable[str], out: TextIO, err: TextIO) -> int:
    """Parse and plan every file, printing each one's diagnostics (all of them, in source
    order) to ``err`` and ``FILE: ok`` to ``out`` for each clean one.

    Returns the exit status: 1 if any file has an error, else 0.
    """
    status = 0
    for path in paths:
        try:
            plan(load_script(path))
        except ScriptError as error:
            status = 1
            print(str(error), file=err)
            count = len(error.diagnostics)
            print(f"{path}: {count} error{'s' if count != 1 else ''}", file=err)
        else:
            print(f"{path}: ok", file=out)
    return status


def plan_command(path: str, as_json: bool, fps, out: TextIO) -> int:
    """Print the timeline of the script at ``path`` as a table, or as JSON; raises
    :class:`ScriptError` (the command line prints it, exit 1) if the script has errors."""
    timeline = plan(load_script(path), fps=fps)
    if as_json:
        print(json.dumps(timeline.to_json(), indent=2), file=out)
    else:
        print(format_table(timeline), file=out)
    return 0


def format_table(timeline: Timeline) -> str:
    """The timeline as an aligned text table, then its frame period, rate and frame count.

    Times and durations are exact decimals in seconds; ``-`` marks what does not apply.
    """
    header = ("#", "keyframe", "state", "viseme", "word", "time", "duration", "span", "inserted")
    rows = [header]
    for index, k in enumerate(timeline.keyframes, 1):
        rows.append((
            str(index), k.token, k.state or "-", k.viseme, str(k.word),
            decimal_text(k.time),
            "-" if k.duration is None else decimal_text(k.duration),
            "-" if k.span is None else str(k.span),
            "-" if k.inserted is None else str(k.inserted),
        ))
    numeric = {0, 4, 5, 6, 7, 8}
    widths = [max(len(row[c]) for row in rows) for c in range(len(header))]
    lines = [
        "  ".join(cell.rjust(widths[c]) if c in numeric else cell.ljust(widths[c])
                  for c, cell in enumerate(row)).rstrip()
        for row in rows
    ]
    rate = timeline.frame_rate
    rate_text = decimal_text(rate) if rate.denominator == 1 else f"{timeline.fps:.3f}"
    if timeline.frame_period is None:
        grid = f"fixed rate {rate_text} fps (frame period: none)"
    else:
        period = timeline.frame_period
        grid = f"frame period {period.numerator}/{period.denominator} s ({rate_text} fps)"
    hold = f", final hold {decimal_text(timeline.hold)} s" if timeline.hold else ""
    lines.append("")
    lines.append(f"{grid}, {timeline.frame_count} frames, duration "
                 f"{decimal_text(timeline.duration)} s{hold}")
    return "\n".join(lines)
