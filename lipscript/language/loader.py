"""Script text, bytes or files -> a checked :class:`Script`, or a :class:`ScriptError`."""

from __future__ import annotations

import os
from pathlib import Path

from ..diagnostics import Source, Span, sorted_diagnostics
from ..errors import ScriptError
from ..reading import UnreadableInput, read_bounded
from .ast import Script
from .parser import parse_items
from .phonemes import PhonemeTable, load_table
from .validate import build_script

_EMPTY_HINT = "write phoneme symbols separated by spaces, e.g. 'l u~ u p'"


def parse(text: str, filename: str = "<string>", table: PhonemeTable | None = None,
          folder=None) -> Script:
    """Parse and check script ``text``; ``filename`` names it in diagnostics; ``folder``
    (the script's folder, if it is a file) is where an ``@face`` mesh must exist.

    Raises :class:`ScriptError` with all the script's diagnostics, in source order.
    """
    source = Source(text, filename)
    if not text.strip():
        raise ScriptError([source.error(None, "empty script: there are no poses", (_EMPTY_HINT,))])
    table = table if table is not None else load_table()
    items, diagnostics = parse_items(source)
    script, problems = build_script(items, source, table,
                                    None if folder is None else Path(folder))
    diagnostics.extend(problems)
    if not diagnostics and not script.poses:
        diagnostics.append(source.error(None, "the script has no poses, only comments or "
                                        "directives", (_EMPTY_HINT,)))
    if diagnostics:
        raise ScriptError(sorted_diagnostics(diagnostics), script)
    return script


def parse_bytes(data: bytes, filename: str = "<bytes>", table: PhonemeTable | None = None,
                folder=None) -> Script:
    """Decode UTF-8 (a byte-order mark is allowed) and :func:`parse`; bytes that are not
    UTF-8 are a diagnostic at the first bad byte."""
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        raise ScriptError([_not_utf8(data, error, filename)]) from None
    return parse(text, filename, table, folder)


def load_script(path: str | os.PathLike, table: PhonemeTable | None = None) -> Script:
    """Read and parse a ``.lips`` file. A missing, unreadable, non-UTF-8 or empty file is a
    :class:`ScriptError` naming it, and so is a path that is no regular file (a folder, a
    device such as ``/dev/zero``, a FIFO: refused before it is read) or a file over
    :data:`lipscript.reading.MAX_TEXT_BYTES`; so is an ``@face`` mesh missing from the
    script's folder."""
    filename = str(path)
    try:
        data = read_bounded(path)
    except UnreadableInput as error:
        reason = str(error)
        if reason == "is a directory, not a file":
            reason = "is a directory, not a script"
        raise ScriptError([Source("", filename).error(None, reason)]) from None
    return parse_bytes(data, filename, table, Path(path).parent)


def _not_utf8(data: bytes, error: UnicodeDecodeError, filename: str):
    good = data[: error.start].decode("utf-8-sig")
    line = good.count("\n") + 1
    line_start = good.rfind("\n") + 1
    column = len(good) - line_start + 1
    # The bad bytes are shown as \xNN escapes, never sent to the terminal as they are.
    source = Source(data.decode("utf-8-sig", errors="backslashreplace"), filename)
    span = Span(line, column, line, column + 4)
    if b"\0" in data[:4096]:
        hint = "this looks like a binary file, not a .lips script"
    else:
        hint = "save the script as UTF-8"
    return source.error(span, f"the file is not UTF-8 text (byte 0x{data[error.start]:02x} "
                        f"at offset {error.start})", (hint,))


def script_inputs(script: Script) -> list[Path]:
    """The files a script reads besides itself: its ``@lexicon`` files, ``@audio`` and
    ``@face`` mesh with the mesh's YAML sidecar, relative to the script's folder (the
    working directory for a script that is no file). What a command must never write over
    (:func:`lipscript.atomic.refuse_input`), with the script's own file."""
    folder = Path(script.filename).parent if script.filename and \
        not script.filename.startswith("<") else Path(".")
    directives = script.directives
    paths = [folder / p for p in directives.lexicons]
    if directives.audio:
        paths.append(folder / directives.audio)
    if directives.face:
        mesh = folder / directives.face
        paths += [mesh, mesh.with_suffix(".yaml")]
    return paths

