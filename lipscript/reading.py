"""Bounded reading of the files a user hands us (scripts, timings, manifests, lexicons, sidecars).

A text input is read whole, so it must be a regular file of a bounded size: ``/dev/zero``,
a FIFO or a 20 GB log named by mistake would otherwise grow the process without end or hang
it. :func:`read_bounded` checks what the path is before it reads, reads at most one byte more
than the limit (a file that grows while read is still caught), and says in words what was
wrong. Each reader turns that reason into its own positioned diagnostic naming the file.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

#: The largest text input read, bytes (64 MiB: a ten-hour script is about 5 MB).
MAX_TEXT_BYTES = 64 * 1024 * 1024


class UnreadableInput(Exception):
    """A path that is not a readable regular file within the limit; ``str()`` is the reason
    in words, without the file's name (the caller's diagnostic names it)."""


def _megabytes(size: int) -> str:
    if size < 1024 * 1024:
        return f"{size:,} bytes"
    return f"{size / (1024 * 1024):,.0f} MiB"


def read_bounded(path, limit: int = MAX_TEXT_BYTES) -> bytes:
    """The bytes of the regular file ``path``, at most ``limit`` of them.

    Raises :class:`UnreadableInput` for a missing or unreadable path, a folder, a device, a
    FIFO or socket (refused before opening, so a FIFO never blocks), or a file larger than
    ``limit`` (refused before reading when its size shows it, and after ``limit + 1`` bytes
    otherwise).
    """
    path = Path(path)
    try:
        info = os.stat(path)
    except OSError as error:
        raise UnreadableInput(f"cannot read the file: {error.strerror or error}") from None
    except ValueError:  # a NUL in the name: no file can have it
        raise UnreadableInput("cannot read the file: its name holds a NUL character") \
            from None
    if stat.S_ISDIR(info.st_mode):
        raise UnreadableInput("is a directory, not a file")
    if not stat.S_ISREG(info.st_mode):
        kind = ("a FIFO" if stat.S_ISFIFO(info.st_mode) else
                "a device" if stat.S_ISCHR(info.st_mode) or stat.S_ISBLK(info.st_mode) else
                "a socket" if stat.S_ISSOCK(info.st_mode) else "not a regular file")
        raise UnreadableInput(f"is {kind}, not a regular file (only files are read)")
    if info.st_size > limit:
        raise UnreadableInput(f"is too large ({_megabytes(info.st_size)}; the limit is "
                              f"{_megabytes(limit)})")
    try:
        # O_NONBLOCK: should the path have been swapped for a FIFO since the stat, the open
        # does not wait for a writer.
        descriptor = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except OSError as error:
        raise UnreadableInput(f"cannot read the file: {error.strerror or error}") from None
    with os.fdopen(descriptor, "rb") as stream:
        if not stat.S_ISREG(os.fstat(stream.fileno()).st_mode):
            raise UnreadableInput("is not a regular file (only files are read)")
        try:
            data = stream.read(limit + 1)
        except OSError as error:
            raise UnreadableInput(f"cannot read the file: {error.strerror or error}") from None
    if len(data) > limit:
        raise UnreadableInput(f"is too large (over {_megabytes(limit)}, the limit)")
    return data


# -- YAML with positions -------------------------------------------------------------------

#: The deepest nesting of mappings and lists a YAML input may have (a sidecar or viseme
#: file needs four; a deeper one is a mistake or an attack on the recursive constructor).
MAX_YAML_DEPTH = 64


class YAMLProblem(Exception):
    """A YAML text that cannot be read: ``message`` in words, ``line``/``column`` 1-based
    (None when unknown)."""

    def __init__(self, message: str, line: int | None = None, column: int | None = None):
        super().__init__(message)
        self.message, self.line, self.column = message, line, column


def _base_loader():
    import yaml

    return getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def marked_loader(base=None):
    """A safe YAML loader class (subclass of ``base``, default libyaml's when built in) that
    leaves dates as their text (no input of ours holds one, and ``2001-02-30`` would be a
    ValueError) and turns a value its constructor cannot build (``!!float x``, a huge
    ``!!int``) into a ``yaml.constructor.ConstructorError`` at the value's position."""
    import yaml

    base = base or _base_loader()

    class _Loader(base):
        def construct_object(self, node, deep=False):
            try:
                return super().construct_object(node, deep=deep)
            except yaml.YAMLError:
                raise
            except (ValueError, TypeError, OverflowError, ArithmeticError) as error:
                value = node.value if isinstance(node.value, str) else node.tag
                raise yaml.constructor.ConstructorError(
                    None, None, f"cannot read the value {str(value)[:40]!r} as {node.tag}: "
                    f"{error}", node.start_mark) from None

    _Loader.add_constructor("tag:yaml.org,2002:timestamp",
                            lambda loader, node: loader.construct_scalar(node))
    return _Loader


def load_yaml(data: bytes, loader=None) -> tuple[object, dict]:
    """(document, positions) of YAML bytes: ``positions`` maps each value's key path
    (``regions.chin.triangles[2]``: mapping keys joined by ``.``, list items ``[i]``; ``""``
    the document) to its 1-based (line, column).

    Raises :class:`YAMLProblem` for bytes that are not UTF-8 (a byte-order mark is
    allowed), YAML syntax errors, values that cannot be built, and nesting deeper than
    :data:`MAX_YAML_DEPTH`. ``loader`` is a loader class from :func:`marked_loader` (its
    own constructor errors pass through when they are not YAML errors).
    """
    import yaml

    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        good = data[:error.start].decode("utf-8-sig", errors="replace")
        raise YAMLProblem(f"the file is not UTF-8 text (byte 0x{data[error.start]:02x} at "
                          f"offset {error.start})", good.count("\n") + 1,
                          len(good) - (good.rfind("\n") + 1) + 1) from None
    if "\0" in text:
        # libyaml stops at a NUL as at the end of the text; say where it is instead.
        at = text.index("\0")
        raise YAMLProblem("the file holds a NUL character: it is not YAML text",
                          text.count("\n", 0, at) + 1, at - (text.rfind("\n", 0, at) + 1) + 1)
    instance = (loader or marked_loader())(text)
    positions: dict = {}
    try:
        try:
            node = instance.get_single_node()
        except RecursionError:
            raise YAMLProblem(f"the YAML is nested more than {MAX_YAML_DEPTH} levels deep") \
                from None
        if node is not None:
            _positions(node, positions)
        # A loader's own constructors may use the positions (the sidecar's mappings do).
        instance.positions = positions
        document = None if node is None else instance.construct_document(node)
    except yaml.reader.ReaderError as error:   # a character YAML does not allow
        at = min(error.position, len(text))
        raise YAMLProblem(f"not valid YAML: {error.reason} (#x{ord(error.character):04x})"
                          if isinstance(error.character, str) else
                          f"not valid YAML: {error.reason}",
                          text.count("\n", 0, at) + 1, at - (text.rfind("\n", 0, at) + 1) + 1) \
            from None
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None) or getattr(error, "context_mark", None)
        problem = getattr(error, "problem", None) or str(error)
        if mark is None:
            raise YAMLProblem(f"not valid YAML: {problem}") from None
        where = (mark.line + 1, mark.column + 1)
        # A value that cannot be built is named by its key, as the readers' errors are.
        key = next((k for k, at in positions.items() if at == where and k), None) \
            if isinstance(error, yaml.constructor.ConstructorError) else None
        raise YAMLProblem((f"{key}: " if key else "") + f"not valid YAML: {problem}", *where) \
            from None
    finally:
        instance.dispose()
    return document, positions


def _positions(root, positions: dict) -> None:
    """Fill ``positions`` (key path -> (line, column)) from a composed YAML node tree,
    without recursion; :class:`YAMLProblem` past :data:`MAX_YAML_DEPTH`."""
    import yaml

    stack = [(root, "", 0)]
    seen = set()   # an alias's node is walked once (nested aliases would be exponential)
    while stack:
        node, path, depth = stack.pop()
        if id(node) in seen:
            continue
        seen.add(id(node))
        if depth > MAX_YAML_DEPTH:
            raise YAMLProblem(f"the YAML is nested more than {MAX_YAML_DEPTH} levels deep",
                              node.start_mark.line + 1, node.start_mark.column + 1)
        positions.setdefault(path, (node.start_mark.line + 1, node.start_mark.column + 1))
        if isinstance(node, yaml.MappingNode):
            for key, value in node.value:
                name = key.value if isinstance(key, yaml.ScalarNode) else "?"
                stack.append((value, f"{path}.{name}" if path else str(name), depth + 1))
        elif isinstance(node, yaml.SequenceNode):
            for index, value in enumerate(node.value):
                stack.append((value, f"{path}[{index}]", depth + 1))


def position_of(positions: dict, key: str) -> tuple[int, int] | None:
    """The position of ``key`` (a key path) in ``positions``, or of the nearest enclosing
    value that has one (``a.b[3]`` falls back to ``a.b``, then ``a``); None if none."""
    while True:
        if key in positions:
            return positions[key]
        cut = max(key.rfind("."), key.rfind("["))
        if cut <= 0:
            return positions.get("")
        key = key[:cut]
