"""Reading other tools' files with positions, so every mistake is a compiler-style diagnostic.

- :class:`Problems` collects diagnostics against one file's text (all of them, one run) and
  raises them together as a :class:`~lipscript.errors.ScriptError`.
- :func:`parse_json` is a small JSON reader that keeps the span of every value
  (:class:`Node`), so an error points at the value with a caret *and* names its JSON path
  (``$.words[3].phones[1].phone``). The standard library's decoder gives no positions.
- :func:`span_of` turns character offsets into lines and columns through a line-start index
  (:class:`LineIndex`, built once per text, bisected per call), so positioning every value
  of a 20,000-interval file costs no more than reading it.

Whatever the file holds, reading it is bounded: at most :data:`~lipscript.reading.MAX_TEXT_BYTES`
of a regular file (:func:`read_text`), JSON nested at most :data:`MAX_JSON_DEPTH` deep, and
numbers of at most :data:`MAX_NUMBER_CHARS` characters with exponents within
± :data:`MAX_EXPONENT` (:func:`exact_number`), so no file of a few bytes can make the
exact arithmetic run for hours (``1e200000000`` is a 200-million-digit integer).
"""

from __future__ import annotations

import json
import re
from bisect import bisect_right
from dataclasses import dataclass
from fractions import Fraction
from functools import lru_cache

from ..diagnostics import Source, Span, sorted_diagnostics
from ..errors import ScriptError
from ..reading import UnreadableInput, read_bounded

#: JSON containers nested deeper than this are refused (a timing file needs four levels;
#: Python's recursion limit would otherwise end the reading in a traceback).
MAX_JSON_DEPTH = 64
#: The longest number text read (characters): far more than any exact time needs, and
#: short enough that ``int()`` (limited to 4,300 digits) and Fraction stay cheap.
MAX_NUMBER_CHARS = 100
#: The largest decimal exponent read (either sign): ``1e100`` is far past any time.
MAX_EXPONENT = 100


#: The most diagnostics one file reports (the rest are counted): a corrupt file can hold
#: an error per character, and ten thousand carets help no one.
MAX_DIAGNOSTICS = 50


class Problems:
    """The diagnostics found in one source file (the first :data:`MAX_DIAGNOSTICS`, and
    how many more there were)."""

    def __init__(self, source: Source):
        self.source = source
        self.diagnostics = []
        self.unshown = 0

    def error(self, span: Span | None, message: str, *hints: str) -> None:
        if len(self.diagnostics) >= MAX_DIAGNOSTICS:
            self.unshown += 1
            return
        self.diagnostics.append(self.source.error(span, message, hints))

    def at_offset(self, offset: int, length: int = 1) -> Span:
        """The span of ``length`` characters from character ``offset`` of the text."""
        return span_of(self.source.text, offset, offset + max(length, 1))

    def raise_if_any(self) -> None:
        if self.diagnostics:
            shown = sorted_diagnostics(self.diagnostics)
            if self.unshown:
                shown.append(self.source.error(None, f"{self.unshown:,} more errors not shown "
                                               f"(the first {MAX_DIAGNOSTICS} are)"))
            raise ScriptError(shown)


def read_text(path) -> Source:
    """A file's text as a :class:`Source` (UTF-8, or UTF-16 with a byte-order mark, as Praat
    writes non-ASCII TextGrids); a missing, unreadable, undecodable or too large file, a
    folder, a device or a FIFO is a ScriptError naming it (read by
    :func:`~lipscript.reading.read_bounded`)."""
    filename = str(path)
    try:
        data = read_bounded(path)
    except UnreadableInput as reason:
        raise ScriptError([Source("", filename).error(None, str(reason))]) from None
    return Source(decode(data, filename), filename)


_BOMS = ((b"\xef\xbb\xbf", "utf-8", "UTF-8"), (b"\xff\xfe", "utf-16-le", "UTF-16"),
         (b"\xfe\xff", "utf-16-be", "UTF-16"))


def decode(data: bytes, filename: str, what: str = "the file") -> str:
    """Text from bytes: a UTF-16 byte-order mark selects UTF-16, else UTF-8 (a UTF-8 BOM is
    allowed and not part of the text). Undecodable bytes are a diagnostic at the first bad
    byte: its offset counts from the file's first byte (a BOM included), its line and
    column are those of the text shown (the BOM is no character of it). ``what`` names the
    file in the message (``the manifest``)."""
    bom, encoding, name = next(((b, e, n) for b, e, n in _BOMS if data.startswith(b)),
                               (b"", "utf-8", "UTF-8"))
    body = data[len(bom):]
    try:
        return body.decode(encoding)
    except UnicodeDecodeError as error:
        good = body[: error.start].decode(encoding, errors="replace")
        line = good.count("\n") + 1
        column = len(good) - (good.rfind("\n") + 1) + 1
        source = Source(body.decode(encoding, errors="backslashreplace"), filename)
        hint = ("this looks like a binary file" if b"\0" in data[:4096] and name == "UTF-8"
                else f"save {what} as UTF-8")
        raise ScriptError([source.error(
            Span(line, column, line, column + 1),
            f"{what} is not {name} text (byte 0x{body[error.start]:02x} at offset "
            f"{len(bom) + error.start})", (hint,))]) from None


class LineIndex:
    """Where each line of ``text`` starts, for offsets -> (line, column) by bisection.

    starts : list of int, the character offset of each line's first character (``[0, ...]``,
        one more than the number of newlines).
    """

    def __init__(self, text: str):
        self.text = text
        self.starts = [0, *(match.end() for match in re.finditer("\n", text))]

    def position(self, offset: int) -> tuple:
        """(line, column), both 1-based, of character ``offset``."""
        line = bisect_right(self.starts, offset)
        return line, offset - self.starts[line - 1] + 1

    def span(self, start: int, end: int) -> Span:
        return Span(*self.position(start), *self.position(end))


_last_index: LineIndex | None = None


def line_index(text: str) -> LineIndex:
    """The :class:`LineIndex` of ``text``: the last one made, when it is of this very text
    (an importer positions many values of one text in a row), else a new one."""
    global _last_index
    if _last_index is None or _last_index.text is not text:
        _last_index = LineIndex(text)
    return _last_index


def span_of(text: str, start: int, end: int) -> Span:
    """The :class:`Span` of characters ``start:end`` of ``text`` (1-based lines and columns)."""
    return line_index(text).span(start, end)


class NumberError(ValueError):
    """A number text that is no number, or out of the bounds read; ``str()`` says which."""


_DECIMAL = re.compile(r"[-+]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE](?P<exponent>[-+]?[0-9]+))?")


@lru_cache(maxsize=1 << 16)
def exact_number(text: str) -> Fraction:
    """The exact value of the decimal ``text`` (``0.05``, ``-1``, ``2.5e-3``); NumberError
    when it is not one, is longer than :data:`MAX_NUMBER_CHARS` or has an exponent beyond
    ± :data:`MAX_EXPONENT` (checked before any arithmetic: Fraction would build the
    exponent's power of ten digit by digit). Cached: a timing file spells most times twice
    (an interval's end is the next one's start, a word's times are its phones')."""
    if len(text) > MAX_NUMBER_CHARS:
        raise NumberError(f"a number of {len(text):,} characters (at most "
                          f"{MAX_NUMBER_CHARS} are read)")
    match = _DECIMAL.fullmatch(text)
    if match is None:
        raise NumberError("not a decimal number")
    exponent = match.group("exponent")
    if exponent is not None and abs(int(exponent)) > MAX_EXPONENT:
        raise NumberError(f"the exponent {exponent} is out of range (at most "
                          f"±{MAX_EXPONENT})")
    return Fraction(text)


def audio_outside(source, audio: str) -> bool:
    """Whether the sound file ``audio`` that the file ``source`` names (relative to its
    folder, or absolute) lies outside that folder and its subfolders, symbolic links
    followed: an imported file may not pick any sound on the machine for the video."""
    import os

    try:
        folder = os.path.realpath(os.path.dirname(os.path.abspath(source)))
        located = os.path.realpath(os.path.join(folder, audio))
    except (ValueError, OSError):  # a NUL in the name: no file at all (it is "not found")
        return False
    return os.path.commonpath([folder, located]) != folder


def audio_warnings(source: Source, span: Span | None, audio: str | None, what: str) -> tuple:
    """The warning (a 1-tuple, or ``()``) for a sound file ``audio`` named at ``span`` of
    ``source`` (``what``: where, e.g. ``$.metadata.soundFile``) that lies outside the file's
    folder (:func:`audio_outside`): it is not used."""
    if not audio or not audio_outside(source.filename, audio):
        return ()
    return (source.warning(span, f"{what}: the sound file '{shown(audio, 300)}' is outside "
                           "this file's folder; it is not used",
                           ("give the sound on the command line to use it: --audio FILE",)),)


def shown(text: str, most: int = 40) -> str:
    """``text`` for a message: cut to ``most`` characters (with ``...``) when longer."""
    return text if len(text) <= most else text[: most - 3] + "..."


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
    """A problem at character ``offset`` of the JSON text; ``syntax``: whether it is a
    syntax error (``invalid JSON: ...``) rather than a value beyond the bounds read."""

    def __init__(self, offset: int, message: str, syntax: bool = True, length: int = 1):
        super().__init__(message)
        self.offset = offset
        self.message = message
        self.syntax = syntax
        self.length = length


_NUMBER = re.compile(r"-?(?:0|[1-9][0-9]*)(?:\.[0-9]+)?(?:[eE][-+]?[0-9]+)?")
_SPACE = re.compile(r"[ \t\n\r]*")
_SURROGATE = re.compile("[\ud800-\udfff]")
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
        node, position = _value(text, position, path, base, 1)
        position = _SPACE.match(text, position).end()
        if position != len(text):
            raise JsonSyntaxError(position, "unexpected text after the JSON value")
        return node
    except JsonSyntaxError as error:
        problems.error(problems.at_offset(base + error.offset, error.length),
                       f"invalid JSON: {error.message}" if error.syntax else error.message)
        return None


def _value(text: str, position: int, path: str, base: int, depth: int):
    if position >= len(text):
        raise JsonSyntaxError(position, "the file ends where a value should be (truncated?)")
    char = text[position]
    if char in "{[":
        if depth > MAX_JSON_DEPTH:
            raise JsonSyntaxError(position, f"the JSON is nested more than {MAX_JSON_DEPTH} "
                                  "levels deep (the limit read)", False)
        return (_object if char == "{" else _array)(text, position, path, base, depth)
    if char == '"':
        value, end = _string(text, position)
        return Node(value, base + position, base + end, path), end
    number = _NUMBER.match(text, position)
    if number:
        literal = number.group()
        try:
            exact_number(literal)
        except NumberError as error:
            raise JsonSyntaxError(position, f"{path}: {error}", False,
                                  len(literal)) from None
        value = float(literal) if any(c in literal for c in ".eE") else int(literal)
        return Node(value, base + position, base + number.end(), path, literal), number.end()
    for word, value in _LITERALS.items():
        if text.startswith(word, position):
            end = position + len(word)
            return Node(value, base + position, base + end, path), end
    raise JsonSyntaxError(position, f"expected a value, found {text[position]!r}")


def _string(text: str, position: int):
    try:
        value, end = json.decoder.scanstring(text, position + 1)
    except json.JSONDecodeError as error:
        if error.msg.startswith("Unterminated string"):
            raise JsonSyntaxError(position, "a string is not closed (truncated?)") from None
        raise JsonSyntaxError(error.pos, error.msg.lower()) from None
    # scanstring joins a \ud83d\ude00 pair into one character; a surrogate left is a lone
    # escape, no character at all (it could not even be written out again as UTF-8).
    lone = _SURROGATE.search(value)
    if lone is not None:
        escape = f"\\u{ord(lone.group()):04x}"
        where = text.find(escape, position, end)
        where = text.lower().find(escape, position, end) if where < 0 else where
        raise JsonSyntaxError(where if where >= 0 else position,
                              f"a lone surrogate escape {escape} (half of a character pair) "
                              "in a string")
    return value, end


def _object(text: str, position: int, path: str, base: int, depth: int):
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
        members[key], position = _value(text, position, member_path, base, depth + 1)
        position, closed = _after_item(text, position, "}", "an object")
        if closed:
            return Node(members, base + start, base + position, path), position


def _array(text: str, position: int, path: str, base: int, depth: int):
    start = position
    items = []
    position = _SPACE.match(text, position + 1).end()
    if text.startswith("]", position):
        return Node(items, base + start, base + position + 1, path), position + 1
    while True:
        item, position = _value(text, position, f"{path}[{len(items)}]", base, depth + 1)
        items.append(item)
        position, closed = _after_item(text, position, "]", "an array")
        if closed:
            return Node(items, base + start, base + position, path), position


def _after_item(text: str, position: int, closer: str, what: str) -> tuple:
    """After a member of an object or an item of an array (``what``, ended by ``closer``):
    (the next one's position, False) after a ',', (the position past ``closer``, True) at
    the end; anything else is a JsonSyntaxError."""
    position = _SPACE.match(text, position).end()
    if text.startswith(",", position):
        return _SPACE.match(text, position + 1).end(), False
    if text.startswith(closer, position):
        return position + 1, True
    if position >= len(text):
        raise JsonSyntaxError(position, f"the file ends inside {what} (truncated?)")
    raise JsonSyntaxError(position, f"expected ',' or '{closer}' in {what}")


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
        node = self._of_type(node, str, "a string")
        return None if node is None else node.value

    def array(self, node: Node | None) -> list | None:
        node = self._of_type(node, list, "an array")
        return None if node is None else node.value

    def object(self, node: Node | None) -> Node | None:
        return self._of_type(node, dict, "an object")

    def _of_type(self, node: Node | None, kind: type, what: str) -> Node | None:
        """``node`` if its value is a ``kind``; else an error (``expected <what>, found
        ...``) and None, as for a missing ``node``."""
        if node is None:
            return None
        if not isinstance(node.value, kind):
            self.fail(node, f"expected {what}, found {node.kind}")
            return None
        return node
