"""Lark front end: script text -> raw items (tokens with positions) and syntax diagnostics.

The grammar (``grammar/lipscript.lark``) is a flat sequence of items, so every syntax error
is local: the parser reports it, skips the offending text and carries on (Lark's LALR
``on_error`` recovery), and one typo never hides the errors after it. What the tokens
*mean* (known phoneme, valid duration...) is checked afterwards by :mod:`.validate`.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from functools import lru_cache

from lark import Lark, Token, Transformer, v_args
from lark.exceptions import UnexpectedCharacters, UnexpectedInput, UnexpectedToken

from ..diagnostics import Diagnostic, Source, Span, cut
from ..resources import grammar_dir

_POSE_SHAPE_HINT = (
    "a pose is a phoneme symbol, then optionally '~', '.start' or '.end', and a "
    "duration in parentheses, e.g. u~(0.2) or p.start(0.05)"
)


@dataclass(frozen=True)
class RawPose:
    """A pose token as parsed: the symbol and its optional modifier tokens."""

    symbol: Token
    transition: Token | None
    state: Token | None
    duration: Token | None


@dataclass(frozen=True)
class RawDirective:
    """A directive line as parsed: the whole ``@name argument`` text."""

    token: Token


@dataclass(frozen=True)
class RawBoundary:
    """A ``|``."""

    token: Token


@dataclass(frozen=True)
class RawWords:
    """A quoted string of words (the token includes the quotes) and its optional
    duration."""

    string: Token
    duration: Token | None


@dataclass(frozen=True)
class RawLabel:
    """A word label, ``"hello":`` (the token includes the quotes and the colon): the poses
    after it, up to the next ``|``, are that word's phones."""

    token: Token


RawItem = RawPose | RawDirective | RawBoundary | RawWords | RawLabel


@lru_cache(maxsize=1)
def _parser() -> Lark:
    return Lark.open(
        str(grammar_dir() / "lipscript.lark"),
        parser="lalr",
        lexer="contextual",
        propagate_positions=True,
        maybe_placeholders=True,
    )


class _ToRawItems(Transformer):
    @v_args(inline=True)
    def pose(self, symbol, transition, state, duration):
        return RawPose(symbol, transition, state, duration)

    @v_args(inline=True)
    def directive(self, token):
        return RawDirective(token)

    @v_args(inline=True)
    def boundary(self, token):
        return RawBoundary(token)

    @v_args(inline=True)
    def words(self, string, duration):
        return RawWords(string, duration)

    @v_args(inline=True)
    def label(self, token):
        return RawLabel(token)

    def start(self, items):
        return list(items)


def parse_items(source: Source) -> tuple[list[RawItem], list[Diagnostic]]:
    """Parse ``source`` into raw items, recovering from (and reporting) syntax errors."""
    diagnostics: list[Diagnostic] = []

    def recover(error: UnexpectedInput) -> bool:
        if isinstance(error, UnexpectedCharacters):
            diagnostics.append(_skip_unexpected_text(source, error))
            return True
        if isinstance(error, UnexpectedToken) and error.token.type != "$END":
            diagnostics.append(_misplaced_token(source, error.token))
            return True
        return False

    tree = _parser().parse(source.text, on_error=recover)
    return _ToRawItems().transform(tree), diagnostics


def _skip_unexpected_text(source: Source, error: UnexpectedCharacters) -> Diagnostic:
    """Report the run of text no token matches (up to whitespace or a comment) and make
    the lexer resume after it."""
    state = error.interactive_parser.lexer_thread.state
    text = source.text
    start = state.line_ctr.char_pos
    end = start
    if text[start] == '"':
        # An unclosed string: skip to the end of the line, not into its words.
        while end < len(text) and text[end] != "\n":
            end += 1
    while end < len(text) and not text[end].isspace() and text[end] != "#":
        end += 1
    end = max(end, start + 1)
    word = text[start:end]
    # Feeding the skipped text keeps Lark's line and column counting right.
    state.line_ctr.feed(word)
    span = Span(error.line, error.column, error.line, error.column + len(word.rstrip("\r")))
    line_rest = source.line(error.line)[error.column - 1:]
    if word.startswith('"'):
        return source.error(
            Span(error.line, error.column, error.line, error.column + 1),
            "unclosed string: no '\"' ends it on this line",
            ('a string of words is written on one line, "hello world"; write several '
             "strings for a long text",),
        )
    if word.startswith("(") and ")" not in line_rest:
        return source.error(
            span, "unclosed '(' in a duration",
            ("a duration is written (0.3) or (300ms), closed on the same line",),
        )
    if word[0].isdigit() or (word[0] in "-+" and word[1:2].isdigit()):
        return source.error(
            span, f"a number outside parentheses: '{cut(word)}'",
            ("a duration goes in parentheses right after its pose, e.g. a(0.3)",),
        )
    what = "character" if len(word) == 1 else "text"
    return source.error(span, f"unexpected {what} '{cut(word)}'", (_POSE_SHAPE_HINT,))


def _misplaced_token(source: Source, token: Token) -> Diagnostic:
    """Report a modifier (``~``, ``.state``, ``(duration)``) that cannot attach to a pose
    where it stands, naming what it follows when the order is the mistake."""
    span = Span.of_token(token)
    before = source.line(token.line)[: token.column - 1].rstrip()
    if token.type in ("TRANSITION", "STATE") and before.endswith(")"):
        message = f"misplaced '{token}' after a duration"
    elif token.type == "TRANSITION" and re.search(r"\.[A-Za-z0-9_]*$", before):
        message = "misplaced '~' after a state"
    else:
        message = f"misplaced '{token}'"
    return source.error(span, message, (_POSE_SHAPE_HINT,))
