"""Source spans and compiler-style diagnostics.

A diagnostic renders as::

    loop.lips:1:8: error: unknown phoneme 'qu'
    l(0.3) qu~(0.2) u p.start p.end
           ^~
      hint: did you mean 'u', 'k' or 'UH'?

The first line is ``FILE:LINE:COL: error: MESSAGE`` (1-based line and column, columns count
characters); then the source line, then a caret line with ``^`` under the first character of
the offending text and ``~`` under the rest; then zero or more ``  hint: ...`` lines. The
source line is shown escaped: a character that is not printable (a control character, a
NUL; tabs are kept) appears as a ``\\x``, ``\\u`` escape, and a line longer than
:data:`EXCERPT_WIDTH` characters is cut to an excerpt around the error (``...`` marks the
cuts), so a binary file never sends raw bytes to the terminal. A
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


#: The widest source excerpt a diagnostic shows, characters.
EXCERPT_WIDTH = 100


def _shown(char: str) -> str:
    """``char`` as a diagnostic shows it: itself when printable (or a tab), else escaped."""
    if char == "\t" or char.isprintable():
        return char
    code = ord(char)
    return f"\\x{code:02x}" if code < 0x100 else f"\\u{code:04x}"


def _escaped(text: str) -> str:
    if text.replace("\t", " ").isprintable():   # the common case, without a loop
        return text
    return "".join(_shown(c) for c in text)


def cut(text: str, most: int = 40) -> str:
    """``text`` for a message that quotes it: at most ``most`` characters, ``...`` marking
    a cut (a 5,000-digit number is not echoed whole)."""
    return text if len(text) <= most else text[:most - 3] + "..."


@dataclass(frozen=True)
class Diagnostic:
    """One error in a source file, with everything needed to print it."""

    filename: str
    message: str
    span: Span | None = None
    source_line: str = ""
    hints: tuple[str, ...] = ()
    #: ``"error"``, or ``"warning"`` for a problem that does not stop the script (a guessed
    #: pronunciation).
    severity: str = "error"

    @property
    def sort_key(self) -> tuple[int, int]:
        if self.span is None:
            return (0, 0)
        return (self.span.line, self.span.column)

    def render(self) -> str:
        """The diagnostic as the command line prints it (no trailing newline)."""
        message = _escaped(self.message)
        if self.span is None:
            lines = [f"{self.filename}: {self.severity}: {message}"]
        else:
            shown, caret = self._excerpt()
            lines = [
                f"{self.filename}:{self.span.line}:{self.span.column}: {self.severity}: "
                f"{message}",
                shown,
                caret,
            ]
        lines.extend(f"  hint: {_escaped(hint)}" for hint in self.hints)
        return "\n".join(lines)

    def _excerpt(self) -> tuple[str, str]:
        """The shown source line (escaped, cut to an excerpt) and its caret line."""
        line = self.source_line
        start = min(self.span.column - 1, len(line))
        if self.span.end_line == self.span.line:
            end = self.span.end_column - 1
        else:
            end = len(line)
        end = max(start, min(end, len(line)))
        # Only a window of the line around the caret is escaped and measured, so that many
        # errors on one very long line cost linear time. Each character shows as at least
        # one, so EXCERPT_WIDTH characters before the caret and twice that after it hold
        # every character the excerpt can show; a cut window is marked by "..." exactly
        # where the whole line would have been cut (a window cut implies an excerpt cut).
        window_start = max(0, start - EXCERPT_WIDTH)
        window_end = min(len(line), start + 2 * EXCERPT_WIDTH)
        cut_before, cut_after = window_start > 0, window_end < len(line)
        start, end = start - window_start, min(end, window_end) - window_start
        window = line[window_start:window_end]
        if window.replace("\t", " ").isprintable():
            # The common case: every character shows as itself.
            shown, offsets = window, range(len(window) + 1)
        else:
            pieces = [_shown(c) for c in window]
            # Where each character starts in the shown window.
            offsets = [0]
            for piece in pieces:
                offsets.append(offsets[-1] + len(piece))
            shown = "".join(pieces)
        first, last = offsets[start], max(offsets[end], offsets[start] + 1)
        prefix = suffix = ""
        if len(shown) > EXCERPT_WIDTH or cut_before or cut_after:
            left = max(0, min(first - EXCERPT_WIDTH // 3, len(shown) - EXCERPT_WIDTH))
            right = left + EXCERPT_WIDTH
            prefix = "..." if left > 0 or cut_before else ""
            suffix = "..." if right < len(shown) or cut_after else ""
            shown = shown[left:right]
            first, last = first - left, min(last - left, EXCERPT_WIDTH)
            last = max(last, first + 1)
            first, last = first + len(prefix), last + len(prefix)
        shown = prefix + shown + suffix
        # Tabs are kept so the caret lines up however the terminal expands them.
        indent = "".join("\t" if c == "\t" else " " for c in shown[:first])
        return shown, indent + "^" + "~" * (last - first - 1)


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

    def warning(self, span: Span | None, message: str, hints: Sequence[str] = ()) -> Diagnostic:
        """A warning at ``span``: rendered like an error, with ``warning:``."""
        line = self.line(span.line) if span is not None else ""
        return Diagnostic(self.filename, message, span, line, tuple(hints), "warning")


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
