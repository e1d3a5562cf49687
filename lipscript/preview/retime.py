"""One phone's duration written back into its script: the drag of a boundary on the page's
timeline.

Only the token's duration text changes: ``AH0`` becomes ``AH0(0.18)``, ``D(100ms)``
becomes ``D(120ms)`` (the unit it was written in), every other byte of the file — comments,
spacing, line ends — stays as it was. The new text is parsed and planned before it is
written (a duration the planner refuses is reported, and nothing is written), and it is
written atomically (:mod:`lipscript.atomic`): an editor or the watcher never sees half a
file.
"""

from __future__ import annotations

import re
from fractions import Fraction
from pathlib import Path

from ..atomic import write_atomically
from ..errors import LipscriptError

#: Durations written by a drag are on this grid (s): the phoneme table's MITalk durations
#: are on a 10 ms grid, so a retimed script keeps its frame period (the plan's grid is the
#: greatest common divisor of its durations).
GRID = Fraction(1, 100)
#: The shortest duration a drag writes, s.
SHORTEST = Fraction(1, 100)

#: A pose token as the grammar writes it: symbol, transition, state, (duration).
_TOKEN = re.compile(r"(?P<body>[^\s|#\"()]+)(?P<duration>\([^()\n]*\))?")


class RetimeError(LipscriptError):
    """A drag that cannot be written: the file changed, the phone is a quoted word's, or
    the planner refuses the duration."""


def duration_text(seconds: Fraction, written: str | None) -> str:
    """``(0.18)`` for ``seconds``, or ``(180ms)`` when the token's old duration
    ``written`` (with its parentheses, or None) was in milliseconds."""
    if written and written[1:-1].strip().lower().endswith("ms"):
        return f"({int(seconds * 1000)}ms)"
    text = f"{float(seconds):.3f}".rstrip("0").rstrip(".")
    return f"({text})"


def retimed_text(source: str, line: int, column: int, token: str, seconds) -> str:
    """``source`` with the pose token ``token`` at 1-based ``line``, ``column`` given the
    duration ``seconds`` (rounded to :data:`GRID`, at least :data:`SHORTEST`).

    Raises :class:`RetimeError` when the text there is not ``token`` (the file changed
    since the page read it)."""
    lines = source.splitlines(keepends=True)
    if not 1 <= line <= len(lines):
        raise RetimeError(f"line {line} is not in the file (it has {len(lines)}); reload")
    text = lines[line - 1]
    start = column - 1
    match = _TOKEN.match(text, start) if 0 <= start < len(text) else None
    if match is None or match.group(0) != token:
        raise RetimeError(f"line {line}, column {column} no longer holds {token!r}: the file "
                          "changed since the page read it; reload")
    exact = Fraction(seconds).limit_denominator(10**6)
    exact = max(SHORTEST, round(exact / GRID) * GRID)
    new = match.group("body") + duration_text(exact, match.group("duration"))
    lines[line - 1] = text[:start] + new + text[match.end():]
    return "".join(lines)


def retime_file(path, line: int, column: int, token: str, seconds) -> str:
    """Write the duration ``seconds`` of the token ``token`` at ``line``, ``column`` into the
    script at ``path`` (:func:`retimed_text`), after checking that the result parses and
    plans; returns the new text. The file keeps its encoding's bytes: UTF-8 in, UTF-8 out."""
    from ..errors import ScriptError
    from ..language import parse
    from ..timeline import plan

    path = Path(path)
    source = path.read_bytes().decode("utf-8")
    text = retimed_text(source, line, column, token, seconds)
    try:
        plan(parse(text, filename=str(path)))
    except ScriptError as error:
        from .build import diagnostics_text

        raise RetimeError(diagnostics_text(error)) from None
    write_atomically(path, text.encode("utf-8"))
    return text


__all__ = ["GRID", "RetimeError", "SHORTEST", "duration_text", "retime_file", "retimed_text"]
