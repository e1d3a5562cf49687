"""Reading other tools' files with positions, so every mistake is a compiler-style diagnostic.

- :class:`Problems` collects diagnostics against one file's text (all of them, one run) and
  raises them together as a :class:`~lipscript.errors.ScriptError`.
- :func:`parse_json` is a small JSON reader that keeps the span of every value
  (:class:`Node`), so an error points at the value with a caret *and* names its JSON path
  (``$.words[3].phones[1].phone``). The standard library's decoder gives no positions.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

from ..diagnostics import Source, Span, sorted_diagnostics
from ..errors import ScriptError


class Problems:
    """The diagnostics found in one source file."""

    def __init__(self, source: Source):
        self.source = source
        self.diagnostics = []

    def error(self, span: Span | None, message: str, *hints: str) -> None:
        self.diagnostics.append(self.source.error(span, message, hints))

    def at_offset(self, offset: int, length: int = 1) -> Span:
        """The span of ``length`` characters from character ``offset`` of the text."""
        return span_of(self.source.text, offset, offset + max(length, 1))

    def raise_if_any(self) -> None:
        if self.diagnostics:
            raise ScriptError(sorted_diagnostics(self.diagnostics))


def read_text(path) -> Source:
    """A file's text as a :class:`Source` (UTF-8, or UTF-16 with a byte-order mark, as Praat
    writes non-ASCII TextGrids); a missing, unreadable or undecodable file is a ScriptError
    naming it."""
    filename = str(path)
    try:
        data = Path(path).read_bytes()
    except IsADirectoryError:
        raise ScriptError([Source("", filename).error(None, "is a directory, not a file")]) \
            from None
    except OSError as error:
        raise ScriptError([Source("", filename).error(
            None, f"cannot read the file: {error.strerror or error}")]) from None
    return Source(decode(data, filename), filename)


def decode(data: bytes, filename: str) -> str:
    """Text from bytes: a UTF-16 byte-order mark selects UTF-16, else UTF-8 (a UTF-8 BOM is
    allowed). Undecodable bytes are a diagnostic at the first bad byte."""
    encoding = "utf-16" if data[:2] in (b"\xff\xfe", b"\xfe\xff") else "utf-8-sig"
    try:
        return data.decode(encoding)
    except UnicodeDecodeError as error:
        good = data[: error.start].decode(encoding, errors="replace")
        line = good.count("\n") + 1
        column = len(good) - (good.rfind("\n") + 1) + 1
        source = Source(data.decode(encoding, errors="backslashreplace"), filename)
        hint = ("this looks like a binary file" if b"\0" in data[:4096] and encoding != "utf-16"
                else "save the file as UTF-8")
        raise ScriptError([source.error(
            Span(line, column, line, column + 1),
            f"the file is not {'UTF-16' if encoding == 'utf-16' else 'UTF-8'} text "
            f"(byte 0x{data[error.start]:02x} at offset {error.start})", (hint,))]) from None


def span_of(text: str, start: int, end: int) -> Span:
    """The :class:`Span` of characters ``start:end`` of ``text`` (1-based lines and columns)."""
    line = text.count("\n", 0, start) + 1
    column = start - (text.rfind("\n", 0, start) + 1) + 1
    end_line = text.count("\n", 0, end) + 1
    end_column = end - (text.rfind("\n", 0, end) + 1) + 1
    return Span(line, column, end_line, end_column)


# -- JSON with positions -----------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class Node:
    """One JSON value with where it is.

    value : the decoded value; objects are ``dict[str, Node]``, arrays ``list[Node]``,
        numbers ``int`` or ``float`` (with ``text``, their exact decimal spelling).
    start, end : character offsets of the value in the text.
    path : its JSON path (``$``, ``$.words[3].start``).
    text : the source text of a number, else None.
    """

    value: object
    start: int
    end: int
    path: str
    text: str | None = None

    def get(self, key: str):
        """The member ``key`` of an object node, or None."""
        return self.value.get(key) if isinstance(self.value, dict) else None

    @property
    def kind(self) -> str:
        return json_kind(self.value)

    def exact(self) -> Fraction:
        """A number's exact value (from its decimal text, never through a binary float)."""
        return Fraction(self.text)


def json_kind(value) -> str:
    """The JSON name of a decoded value's type, for messages."""
    if isinstance(value, bool):
        return "a boolean"
    if value is None:
        return "null"
    if isinstance(value, (int, float)):
        return "a number"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, list):
        return "an array"
    return "an object"


class JsonSyntaxError(Exception):
    def __init__(self, offset: int, message: str):
        super().__init__(message)
        self.offset = offset
        self.message = message


_NUMBER = re.compile(r"-?(?:0|[1-9][0-9]*)(?:\.[0-9]+)?(?:[eE][-+]?[0-9]+)?")
_SPACE = re.compile(r"[ \t\n\r]*")
_LITERALS = {"true": True, "false": False, "null": None}


def parse_json(problems: Problems, text: str | None = None, base: int = 0,
               path: str = "$") -> Node | None:
    """The JSON document ``text`` (default: the whole source) as a :class:`Node` tree; a
    syntax error is recorded in ``problems`` at its position and None returned. ``base``
    is the text's offset in the source (one line of a JSON-lines file)."""
    text = problems.source.text if text is None else text
    try:
        position = _SPACE.match(text, 0).end()
        if position == len(text):
            raise JsonSyntaxError(position, "the file holds no JSON value (it is empty)")
        node, position = _value(text, position, path, base)
        position = _SPACE.match(text, position).end()
        if position != len(text):
            raise JsonSyntaxError(position, "unexpected text after the JSON value")
        return node
    except JsonSyntaxError as error:
        problems.error(problems.at_offset(base + error.offset), f"invalid JSON: {error.message}")
        return None


def _value(text: str, position: int, path: str, base: int):
    if position >= len(text):
        raise JsonSyntaxError(position, "the file ends where a value should be (truncated?)")
    char = text[position]
    if char == "{":
        return _object(text, position, path, base)
    if char == "[":
        return _array(text, position, path, base)
    if char == '"':
        value, end = _string(text, position)
        return Node(value, base + position, base + end, path), end
    number = _NUMBER.match(text, position)
    if number:
        literal = number.group()
        value = float(literal) if any(c in literal for c in ".eE") else int(literal)
        return Node(value, base + position, base + number.end(), path, literal), number.end()
    for word, value in _LITERALS.items():
        if text.startswith(word, position):
            end = position + len(word)
            return Node(value, base + position, base + end, path), end
    raise JsonSyntaxError(position, f"expected a value, found {text[position]!r}")


def _string(text: str, position: int):
    try:
        return json.decoder.scanstring(text, position + 1)
    except json.JSONDecodeError as error:
        if error.msg.startswith("Unterminated string"):
            raise JsonSyntaxError(position, "a string is not closed (truncated?)") from None
        raise JsonSyntaxError(error.pos, error.msg.lower()) from None


def _object(text: str, position: int, path: str, base: int):
    start = position
    members = {}
    position = _SPACE.match(text, position + 1).end()
    if text.startswith("}", position):
        return Node(members, base + start, base + position + 1, path), position + 1
    while True:
        if position >= len(text):
            raise JsonSyntaxError(position, "the file ends inside an object (truncated?)")
        if text[position] != '"':
            raise JsonSyntaxError(position, "expected a member name in double quotes")
        key, position = _string(text, position)
        position = _SPACE.match(text, position).end()
        if not text.startswith(":", position):
            raise JsonSyntaxError(position, f"expected ':' after the member name {key!r}")
        position = _SPACE.match(text, position + 1).end()
        member_path = f"{path}.{key}" if re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", key) \
            else f"{path}[{json.dumps(key)}]"
        members[key], position = _value(text, position, member_path, base)
        position = _SPACE.match(text, position).end()
        if text.startswith(",", position):
            position = _SPACE.match(text, position + 1).end()
            continue
        if text.startswith("}", position):
            return Node(members, base + start, base + position + 1, path), position + 1
        if position >= len(text):
            raise JsonSyntaxError(position, "the file ends inside an object (truncated?)")
        raise JsonSyntaxError(position, "expected ',' or '}' in an object")


def _array(text: str, position: int, path: str, base: int):
    start = position
    items = []
    position = _SPACE.match(text, position + 1).end()
    if text.startswith("]", position):
        return Node(items, base + start, base + position + 1, path), position + 1
    while True:
        item, position = _value(text, position, f"{path}[{len(items)}]", base)
        items.append(item)
        position = _SPACE.match(text, position).end()
        if text.startswith(",", position):
            position = _SPACE.match(text, position + 1).end()
            continue
        if text.startswith("]", position):
            return Node(items, base + start, base + position + 1, path), position + 1
        if position >= len(text):
            raise JsonSyntaxError(position, "the file ends inside an array (truncated?)")
        raise JsonSyntaxError(position, "expected ',' or ']' in an array")


def open_json(path):
    """(problems, reader, root Node) of the JSON file at ``path``; a syntax error raises."""
    problems = Problems(read_text(path))
    root = parse_json(problems)
    problems.raise_if_any()
    return problems, JsonReader(problems), root


class JsonReader:
    """Typed access to a :class:`Node` tree that records a positioned error (naming the
    JSON path) for every missing member or wrong type, and returns None for it."""

    def __init__(self, problems: Problems):
        self.problems = problems

    def fail(self, node: Node, message: str, *hints: str) -> None:
        span = span_of(self.problems.source.text, node.start, node.end)
        self.problems.error(span, f"{node.path}: {message}", *hints)

    def member(self, node: Node, *names: str, required: bool = True) -> Node | None:
        """The first of ``names`` that ``node`` (an object) has; an error if none is."""
        for name in names:
            found = node.get(name)
            if found is not None:
                return found
        if required:
            spelled = " or ".join(f"'{n}'" for n in names)
            self.fail(node, f"missing member {spelled}")
        return None

    def number(self, node: Node | None, minimum=None) -> Fraction | None:
        """A number node's exact value (at least ``minimum``), or None after an error."""
        if node is None:
            return None
        if isinstance(node.value, bool) or not isinstance(node.value, (int, float)):
            self.fail(node, f"expected a number, found {node.kind}")
            return None
        value = node.exact()
        if minimum is not None and value < minimum:
            self.fail(node, f"must be at least {minimum}, found {node.text}")
            return None
        return value

    def integer(self, node: Node | None) -> int | None:
        value = self.number(node)
        if value is None:
            return None
        if value.denominator != 1:
            self.fail(node, f"expected a whole number, found {node.text}")
            return None
        return int(value)

    def string(self, node: Node | None) -> str | None:
        if node is None:
            return None
        if not isinstance(node.value, str):
            self.fail(node, f"expected a string, found {node.kind}")
            return None
        return node.value

    def array(self, node: Node | None) -> list | None:
        if node is None:
            return None
        if not isinstance(node.value, list):
            self.fail(node, f"expected an array, found {node.kind}")
            return None
        return node.value

    def object(self, node: Node | None) -> Node | None:
        if node is None:
            return None
        if not isinstance(node.value, dict):
            self.fail(node, f"expected an object, found {node.kind}")
            return None
        return node
