"""Source spans and compiler-style diagnostics.

A diagnostic renders as::

    loop.lips:1:8: error: unknown phoneme 'qu'
    l(0.3) qu~(0.2) u p.start p.end
           ^~
      hint: did you mean 'u', 'k' or 'UH'?

The first line is ``FILE:LINE:COL: error: MESSAGE`` (1-based line and column, columns count
characters); then the source line, then a caret line with ``^`` under the first character of
the offending text and ``~`` under the rest; then zero or more ``  hint: ...`` lines. A
problem with a whole file (missing, unreadable, empty) has no position and renders as
``FILE: error: MESSAGE`` followed by its hints.
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass
from typing import Iterable, Sequence


@dataclass(frozen=True)
class Span:
    """A range of source text: 1-based ``line``/``column`` of its first character, and
    ``end_line``/``end_column`` just past its last one (Lark's convention)."""

    line: int
    column: int
    end_line: int
    end_column: int

    @classmethod
    def of_token(cls, token) -> "Span":
        """The span of a Lark token (``propagate_positions`` metadata)."""
        return cls(token.line, token.column, token.end_line, token.end_column)

    def __lt__(self, other: "Span") -> bool:
        return (self.line, self.column) < (other.line, other.column)


@dataclass(frozen=True)
class Diagnostic:
    """One error in a source file, with everything needed to print it."""

    filename: str
    message: str
    span: Span | None = None
    source_line: str = ""
    hints: tuple[str, ...] = ()

    @property
    def sort_key(self) -> tuple[int, int]:
        if self.span is None:
            return (0, 0)
        return (self.span.line, self.span.column)

    def render(self) -> str:
        """The diagnostic as the command line prints it (no trailing newline)."""
        if self.span is None:
            lines = [f"{self.filename}: error: {self.message}"]
        else:
            lines = [
                f"{self.filename}:{self.span.line}:{self.span.column}: error: {self.message}",
                self.source_line,
                self._caret_line(),
            ]
        lines.extend(f"  hint: {hint}" for hint in self.hints)
        return "\n".join(lines)

    def _caret_line(self) -> str:
        start = self.span.column - 1
        if self.span.end_line == self.span.line:
            end = self.span.end_column - 1
        else:
            end = len(self.source_line)
        end = min(end, len(self.source_line))
        width = max(1, end - start)
        # Tabs are kept so the caret lines up however the terminal expands them.
        indent = "".join("\t" if c == "\t" else " " for c in self.source_line[:start])
        return indent + "^" + "~" * (width - 1)


class Source:
    """A script's text and name, for making positioned diagnostics."""

    def __init__(self, text: str, filename: str):
        self.text = text
        self.filename = filename
        self.lines = [line.rstrip("\r") for line in text.split("\n")]

    def line(self, number: int) -> str:
        """Source line ``number`` (1-based) without its line break ('' past the end)."""
        if 1 <= number <= len(self.lines):
            return self.lines[number - 1]
        return ""

    def error(self, span: Span | None, message: str, hints: Sequence[str] = ()) -> Diagnostic:
        """A diagnostic at ``span`` (None: about the whole file)."""
        line = self.line(span.line) if span is not None else ""
        return Diagnostic(self.filename, message, span, line, tuple(hints))


def quote_choices(choices: Sequence[str], conjunction: str = "or") -> str:
    """``'a'``, ``'a' or 'b'``, ``'a', 'b' or 'c'``: choices quoted for a message."""
    quoted = [f"'{choice}'" for choice in choices]
    if len(quoted) <= 1:
        return "".join(quoted)
    return ", ".join(quoted[:-1]) + f" {conjunction} " + quoted[-1]


def did_you_mean(candidates: Sequence[str]) -> tuple[str, ...]:
    """A ``did you mean ...?`` hint, or none when there is nothing close."""
    if not candidates:
        return ()
    return (f"did you mean {quote_choices(candidates)}?",)


def closest_names(word, candidates: Iterable, most: int = 3, cutoff: float = 0.6) -> list:
    """The (at most ``most``) ``candidates`` spelled most like ``word``, best first: the one
    general "did you mean" ranking (difflib similarity of at least ``cutoff``). Phoneme
    symbols, one to three letters long, have their own edit-distance ranking
    (:meth:`lipscript.language.phonemes.PhonemeTable.closest`)."""
    return difflib.get_close_matches(str(word), sorted(map(str, candidates)), n=most,
                                     cutoff=cutoff)


def close_matches(word, candidates: Iterable, most: int = 3) -> str:
    """`` (did you mean 'a', 'b'?)`` for the (at most ``most``) candidates closest to
    ``word``, or ``""``: the suggestion the YAML readers (viseme files, face sidecars)
    append to an unknown name."""
    matches = closest_names(word, candidates, most)
    if not matches:
        return ""
    return " (did you mean " + ", ".join(f"'{m}'" for m in matches) + "?)"


def sorted_diagnostics(diagnostics) -> list[Diagnostic]:
    """Diagnostics in source order (stable for ones at the same position)."""
    return sorted(diagnostics, key=lambda d: d.sort_key)
