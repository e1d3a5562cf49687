"""A script as editable text: what ``lipc text`` writes for quoted words.

Every phone is written with its duration (ARPAbet with stress digits, bilabials as their
``.start``/``.end`` states), words are separated by ``|``, one line per phrase (a line
ends after each pause), and each line ends with a comment showing its words as written.
Planned, the text gives the same keyframes and times as the quoted words did.
"""

from __future__ import annotations

from .ast import PoseToken, Script, WordBoundary
from .durations import decimal_text
from .phonemes import REST_SYMBOL


def token_text(token: PoseToken) -> str:
    """``OW1(0.27)``, ``M.start(0.07)``, ``_(0.4)``: a pose as it is written."""
    symbol = token.symbol if token.state is None else f"{token.symbol}.{token.state}"
    duration = "" if token.duration is None else f"({decimal_text(token.duration)})"
    return symbol + duration


def phrase_lines(script: Script) -> list[str]:
    """One line per phrase: the phrase's poses, ``|`` after each word, then a comment
    with the phrase's text as written (taken from the source by the words' spans)."""
    lines: list[list[str]] = [[]]
    spans: list[list] = [[]]
    for token in script.tokens:
        if isinstance(token, WordBoundary):
            if lines[-1] and lines[-1][-1] != "|":
                lines[-1].append("|")
            continue
        lines[-1].append(token_text(token))
        spans[-1].append(token.span)
        if token.phoneme.symbol == REST_SYMBOL:
            lines.append([])
            spans.append([])
    written = []
    source = script.source.split("\n")
    for words, phrase_spans in zip(lines, spans):
        if not words:
            continue
        while words and words[-1] == "|":
            words.pop()
        comment = _phrase_text(source, phrase_spans)
        body = " ".join(words)
        written.append(f"{body:<60} # {comment}" if comment else body)
    return written


def _phrase_text(source: list[str], spans) -> str:
    if not spans:
        return ""
    first, last = spans[0], spans[-1]
    if first.line != last.line:
        return " ".join(source[first.line - 1:last.line]).strip()
    return source[first.line - 1][first.column - 1:last.end_column - 1].strip()
