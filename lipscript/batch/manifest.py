"""What a batch renders: manifests (folders, globs, scripts, CSV and JSONL files) -> jobs.

A manifest names scripts and where their outputs go. Every mistake in every manifest is
found before anything runs and reported like a compiler's diagnostics, positioned at the
row and cell (``corpus.csv:4:12: error: unknown view 'fornt'``, the row, a caret). A
missing or broken *script* is not a manifest error: it is a job that fails, recorded in
``batch.json``, while the other jobs run.

Sources, each given as a command-line argument:

- a folder: its ``*.lips`` files (not its subfolders; a quoted ``'DIR/**/*.lips'`` glob
  takes those too), outputs named by the script's stem;
- a glob (quoted, so the shell leaves it alone): the files it matches, outputs named by
  their path below the glob's first wildcard folder;
- a ``.lips`` script: one job;
- a ``.csv`` (a header row, then one row per job) or a ``.jsonl`` file (one JSON object per
  line) with the columns of :data:`COLUMNS`. Paths in it are relative to the manifest's
  folder.

A job's input is a ``.lips`` script or another tool's timing that ``lipc compile`` reads
(a Praat TextGrid, Rhubarb cues, ...: :func:`lipscript.compiler.read_script`), named in a
manifest row or matched by a glob.

Each row may list several views (``front,side``): one job per view, the view's name added
to the output's (``loop.front.mp4``, ``loop.side.mp4``).
"""

from __future__ import annotations

import csv
import glob
import io
import json
import os
from dataclasses import dataclass, field, replace
from fractions import Fraction
from pathlib import Path, PurePosixPath

from ..diagnostics import (Source, Span, closest_names, did_you_mean, quote_choices,
                           sorted_diagnostics)
from ..errors import LipscriptError
from ..language.durations import decimal_text
from ..options import (BATCH_FORMATS, DEFAULT_BATCH_FORMAT, INTERPOLATIONS, QUALITY_RANGES,
                       RENDER_QUALITIES, SOLVE_METHODS, VIEWS, check_fps, check_quality, parse_color,
                       parse_size)
from ..reading import UnreadableInput, read_bounded

#: The columns (CSV header names, JSONL keys) of a manifest row.
COLUMNS = ("script", "text", "audio", "output", "format", "view", "size", "fps", "face",
           "interp", "background", "quality", "crf", "method")
SCRIPT_SUFFIX = ".lips"
TABLE_SUFFIXES = {".csv": ","}
JSONL_SUFFIXES = (".jsonl", ".ndjson")
_GLOB_MAGIC = frozenset("*?[")


class OptionError(LipscriptError):
    """A bad option value; ``hints`` are shown under the diagnostic."""

    def __init__(self, message, hints=()):
        self.message = message
        self.hints = tuple(hints)
        super().__init__(" ".join([message, *self.hints]))


class ManifestError(LipscriptError):
    """Manifests with mistakes; ``diagnostics`` holds every one, in order."""

    def __init__(self, diagnostics):
        self.diagnostics = tuple(diagnostics)
        files = list(dict.fromkeys(d.filename for d in self.diagnostics))
        count = len(self.diagnostics)
        summary = f"{', '.join(files)}: {count} error{'' if count == 1 else 's'}"
        super().__init__("\n".join([*(d.render() for d in self.diagnostics), summary]))


@dataclass(frozen=True)
class JobOptions:
    """Rendering options: a job's, or the defaults a manifest's empty cells take. None
    leaves a choice to the script's directives or the compiler's default. ``views``: a
    job has at most one (none: the script's ``@view``, else the default), defaults may
    list several (one job each). ``fps`` an exact Fraction (text or a number given here is
    read by :func:`~lipscript.options.check_fps`, as every frame rate is), ``size``
    (width, height) pixels, ``face`` an absolute mesh path, ``background`` ``#rrggbb``,
    ``quality`` the renderer's preset, ``crf`` the encoder's, ``method`` the visemes'
    solve method (``min-force``, ``min-energy``; None: each file's)."""

    format: str | None = None
    views: tuple = ()
    size: tuple | None = None
    fps: str | None = None
    face: str | None = None
    interp: str | None = None
    background: str | None = None
    quality: str | None = None
    crf: int | None = None
    method: str | None = None

    def __post_init__(self):
        if self.fps is not None and not isinstance(self.fps, Fraction):
            object.__setattr__(self, "fps", check_fps(self.fps))

    @property
    def view(self) -> str | None:
        """A job's view (None: the script's ``@view``, else the default)."""
        return self.views[0] if self.views else None

    def to_json(self) -> dict:
        """A job's options as JSON values (its content hash and ``batch.json`` use them)."""
        return {"format": self.format, "view": self.view,
                "size": None if self.size is None else list(self.size),
                "fps": None if self.fps is None else decimal_text(self.fps),
                "face": self.face, "interp": self.interp, "background": self.background,
                "quality": self.quality, "crf": self.crf, "method": self.method}


@dataclass(frozen=True)
class Job:
    """One output to render.

    ``script`` is the input's path as the manifest gives it (shown in diagnostics, read by
    the client), or for ``text`` (words to say, one phrase a line) its name in diagnostics
    (``<text corpus.csv:4>``), or for ``audio`` (an absolute path: a recording whose
    transcript ``text`` is, aligned on the worker; without one, None, its words are
    recognised there) the recording's path as given;
    ``output`` the output's path inside OUTDIR (``/``-separated; a folder of
    PNGs when the format is ``png``); ``options`` its :class:`JobOptions` (one view at
    most, the format always set); ``origin`` where the job was asked for
    (``corpus.csv:4``), or None for a folder, glob or script argument.
    """

    script: str
    output: str
    options: JobOptions
    origin: str | None = None
    text: str | None = None
    audio: str | None = None


# -- option values -----------------------------------------------------------------------


def _text(value, name):
    if isinstance(value, bool) or not isinstance(value, (str, int, float)):
        raise LipscriptError(f"{name} must be text, not {json.dumps(value)}")
    return str(value).strip()


def _unknown(what, value, choices):
    return OptionError(f"unknown {what} {value!r}: use {quote_choices(choices)}",
                       did_you_mean(closest_names(value, choices, most=1)))


def check_format(value) -> str:
    text = _text(value, "format").lower().lstrip(".")
    if text not in BATCH_FORMATS:
        raise _unknown("format", str(value), tuple(BATCH_FORMATS))
    return text


def check_views(value) -> tuple:
    """One view or several (``"front,side"``, or a JSON list) as a tuple of view names."""
    items = value if isinstance(value, list) else _text(value, "view").split(",")
    views = []
    for item in items:
        name = _text(item, "view")
        if name not in VIEWS:
            raise _unknown("view", name, VIEWS)
        if name in views:
            raise LipscriptError(f"view {name!r} is listed twice")
        views.append(name)
    if not views:
        raise LipscriptError("no view given")
    return tuple(views)


def check_size_value(value) -> tuple:
    if isinstance(value, list) and len(value) == 2:
        value = f"{value[0]}x{value[1]}"
    text = _text(value, "size")
    if len(text) > 40:  # int() of 4,300 digits fails; no frame is wider than 5 digits
        raise LipscriptError(f"frame size '{text[:37]}...' is not of the form WxH (e.g. "
                             "640x480)")
    return parse_size(text)


def check_fps_value(value) -> Fraction:
    return check_fps(_text(value, "fps"))


def check_interp(value) -> str:
    text = _text(value, "interp")
    if text not in INTERPOLATIONS:
        raise _unknown("interpolation", text, INTERPOLATIONS)
    return text


def check_background(value) -> str:
    text = _text(value, "background")
    parse_color(text)
    return text


def check_render_quality(value) -> str:
    text = _text(value, "quality").lower()
    if text not in RENDER_QUALITIES:
        raise _unknown("quality", text, RENDER_QUALITIES)
    return text


def check_method(value) -> str:
    text = _text(value, "method").lower()
    if text not in SOLVE_METHODS:
        raise _unknown("solve method", text, SOLVE_METHODS)
    return text


def check_crf_value(value) -> int:
    if isinstance(value, float) and value.is_integer():
        value = int(value)
    return check_quality(value)


_CHECKS = {"format": check_format, "view": check_views, "size": check_size_value,
           "fps": check_fps_value, "interp": check_interp, "background": check_background,
           "quality": check_render_quality, "crf": check_crf_value, "method": check_method}
_OPTION_FIELDS = {"view": "views"}


# -- outputs -----------------------------------------------------------------------------


def output_path(text: str, what: str = "output") -> str:
    """A relative, ``/``-separated path inside OUTDIR, or LipscriptError."""
    raw = text.replace("\\", "/").strip()
    path = PurePosixPath(raw)
    if not raw or raw in (".", "/"):
        raise LipscriptError(f"{what} is empty")
    if "\0" in raw:
        raise LipscriptError(f"{what} cannot hold a NUL character")
    if path.is_absolute() or os.path.isabs(text):
        raise LipscriptError(f"{what} '{text}' must be relative to the output folder")
    parts = [p for p in path.parts if p != "."]
    if ".." in parts:
        raise LipscriptError(f"{what} '{text}' leaves the output folder ('..')")
    if any(p.startswith(".") for p in parts):
        raise LipscriptError(f"{what} '{text}': names starting with '.' are kept for the "
                             "batch's own files")
    _check_not_record("/".join(parts), what)
    return "/".join(parts)


def _check_not_record(output: str, what: str = "output") -> None:
    """LipscriptError when ``output`` is the batch's own record, ``OUTDIR/batch.json``
    (compared without case: some file systems do so)."""
    from .record import RECORD_NAME

    if output.lower() == RECORD_NAME:
        raise LipscriptError(f"{what} '{output}' is the batch's own record of what it did; "
                             "name the output otherwise")


def _format_of_output(output: str) -> str | None:
    suffix = PurePosixPath(output).suffix.lower()
    for name, known in BATCH_FORMATS.items():
        if known and suffix == known:
            return name
    return None


def _with_format(stem: str, fmt: str) -> str:
    return stem + BATCH_FORMATS[fmt]


def _view_variant(output: str, fmt: str, view: str) -> str:
    """``loop.mp4`` -> ``loop.front.mp4`` (``loop`` -> ``loop.front`` for a PNG folder)."""
    suffix = BATCH_FORMATS[fmt]
    stem = output[: len(output) - len(suffix)] if suffix else output
    return f"{stem}.{view}{suffix}"


# -- one row -> jobs ---------------------------------------------------------------------


@dataclass
class _Row:
    """A manifest row being checked: its cells (column -> raw value), where each cell is,
    and the diagnostics found."""

    source: Source
    line: int
    cells: dict
    columns: dict = field(default_factory=dict)  # column -> (start column, end column)
    problems: list = field(default_factory=list)

    def error(self, message, column=None, hints=()):
        start, end = self.columns.get(column, (1, len(self.source.line(self.line)) + 1))
        span = Span(self.line, start, self.line, max(end, start + 1))
        self.problems.append(self.source.error(span, message, hints))


def _column_problems(row: _Row, names) -> None:
    """Unknown columns (keys) as ``row`` errors."""
    for name in names:
        if name not in COLUMNS:
            row.error(f"unknown column '{name}'", name,
                      did_you_mean(closest_names(name, COLUMNS)) or
                      (f"the columns are {quote_choices(COLUMNS, 'and')}",))


class _Outputs:
    """The output names claimed so far, across every source: two jobs never share one."""

    def __init__(self):
        self._owners = {}

    def claim(self, jobs, row: _Row | None, problems: list) -> list:
        """``jobs`` whose outputs are free (claimed now); a diagnostic for each clash."""
        kept = []
        for job in jobs:
            other = self._owners.get(job.output)
            if other is None:
                self._owners[job.output] = job
                kept.append(job)
                continue
            where = other.origin or other.script
            message = (f"output '{job.output}' is also the output of {where}"
                       + ("" if other.script == job.script or not other.origin
                          else f" ({other.script})"))
            hints = ("give the row an 'output' name",) if row is not None else (
                "give the scripts different names, or list them in a manifest with an "
                "'output' column",)
            if row is not None:
                row.error(message, "output" if "output" in row.columns else None, hints)
            else:
                problems.append(Source("", job.script).error(None, message, hints))
        return kept


def _row_jobs(row: _Row, folder: str, defaults: JobOptions, origin: str,
              outputs: _Outputs) -> list:
    """The jobs of one checked row (none when it has problems; they go to ``row.problems``)."""
    values = {}
    for name, check in _CHECKS.items():
        raw = row.cells.get(name)
        if raw is None or (isinstance(raw, str) and not raw.strip()):
            continue
        try:
            values[name] = check(raw)
        except OptionError as error:
            row.error(error.message, name, error.hints)
        except LipscriptError as error:
            row.error(str(error), name)
    script = _text_cell(row, "script", "a path")
    text = _text_cell(row, "text", "text")
    audio = _text_cell(row, "audio", "a path")
    if script is None and text is None and audio is None and not row.problems:
        row.error("the row names no input (a 'script' or a 'text' cell)", "script")
    elif script is not None and text is not None:
        row.error("the row names a script and a text: give one of them", "text")
    elif script is not None and audio is not None:
        row.error("a script names its sound itself (@audio); 'audio' goes with a 'text' "
                  "(the words spoken in it)", "audio")
    face = row.cells.get("face")
    if face is not None and not isinstance(face, str):
        row.error(f"face must be a path, not {json.dumps(face)}", "face")
        face = None
    elif face is not None and "\0" in face:
        row.error("face must be a path, and a path cannot hold a NUL character", "face")
        face = None
    output = row.cells.get("output")
    if output is not None and not isinstance(output, str):
        row.error(f"output must be a path, not {json.dumps(output)}", "output")
        output = None
    elif output is not None and output.strip():
        try:
            output = output_path(output)
        except LipscriptError as error:
            row.error(str(error), "output")
            output = None
    else:
        output = None
    fmt = values.get("format")
    if output is not None:
        implied = _format_of_output(output)
        if implied and fmt and implied != fmt:
            row.error(f"output '{output}' is a .{implied} file but the row's format is '{fmt}'",
                      "output")
        fmt = fmt or implied
    fmt = fmt or defaults.format or DEFAULT_BATCH_FORMAT
    crf = values.get("crf", defaults.crf if fmt in ("mp4", "webm") else None)
    if crf is not None:
        suffix = BATCH_FORMATS[fmt]
        if suffix not in QUALITY_RANGES:
            row.error(f"a CRF applies only to mp4 and webm outputs, not {fmt}",
                      "crf" if "crf" in values else None)
        else:
            try:
                check_quality(crf, suffix)
            except LipscriptError as error:
                row.error(str(error), "crf" if "crf" in values else None)
    named_output = row.cells.get("output")
    if isinstance(named_output, str):
        named_output = named_output.strip()
    if text is not None and audio is None and not named_output:
        row.error("a 'text' row needs an 'output' name", "text")
    if row.problems or (script is None and text is None and audio is None):
        return []
    recording = None if audio is None else os.path.normpath(os.path.join(folder, audio))
    if recording is not None:
        script_path = recording
    elif text is not None:
        script_path = f"<text {origin}>"
    else:
        script_path = os.path.normpath(os.path.join(folder, script))
    if output is None:
        named = script if script is not None else audio
        output = _with_format(PurePosixPath(named.replace("\\", "/")).stem, fmt)
    elif _format_of_output(output) is None and fmt != "png":
        output = _with_format(output, fmt)
    face_path = defaults.face
    if face is not None and face.strip():
        face_path = os.path.abspath(os.path.join(folder, face.strip()))
    options = JobOptions(format=fmt, views=values.get("view", defaults.views),
                         size=values.get("size", defaults.size),
                         fps=values.get("fps", defaults.fps), face=face_path,
                         interp=values.get("interp", defaults.interp),
                         background=values.get("background", defaults.background),
                         quality=values.get("quality", defaults.quality), crf=crf,
                         method=values.get("method", defaults.method))
    jobs = _jobs(script_path, output, options, origin, text,
                 None if recording is None else os.path.abspath(recording))
    for job in jobs:
        try:
            _check_not_record(job.output)
        except LipscriptError as error:
            row.error(str(error), "output" if "output" in row.columns else
                      "script" if script is not None else "audio")
            return []
    return outputs.claim(jobs, row, row.problems)


def _text_cell(row: _Row, name: str, kind: str) -> str | None:
    """A row's non-empty text cell ``name``, stripped; None (with an error if it is not
    text) otherwise."""
    value = row.cells.get(name)
    if value is None:
        return None
    if not isinstance(value, str):
        row.error(f"{name} must be {kind}, not {json.dumps(value)}", name)
        return None
    if kind == "a path" and "\0" in value:  # no file has one: os.stat would raise
        row.error(f"{name} must be a path, and a path cannot hold a NUL character", name)
        return None
    return value.strip() or None


def _jobs(script: str, output: str, options: JobOptions, origin: str | None,
          text: str | None = None, audio: str | None = None) -> list:
    views = options.views or (None,)
    jobs = []
    for view in views:
        name = output if len(views) == 1 else _view_variant(output, options.format, view)
        jobs.append(Job(script, name, replace(options, views=() if view is None else (view,)),
                        origin, text, audio))
    return jobs


def _resolved(defaults: JobOptions) -> JobOptions:
    fmt = defaults.format or DEFAULT_BATCH_FORMAT
    crf = defaults.crf if BATCH_FORMATS[fmt] in QUALITY_RANGES else None
    return replace(defaults, format=fmt, crf=crf)


# -- the sources -------------------------------------------------------------------------


def _field_columns(line: str, delimiter: str) -> list:
    """(start, end) 1-based columns of each field of a delimited ``line`` (quotes kept
    together, as the csv module reads them)."""
    spans = []
    position = 0
    while True:
        start = position
        if position < len(line) and line[position] == '"':
            position += 1
            while position < len(line):
                if line[position] == '"':
                    if position + 1 < len(line) and line[position + 1] == '"':
                        position += 2
                        continue
                    position += 1
                    break
                position += 1
        while position < len(line) and line[position] != delimiter:
            position += 1
        spans.append((start + 1, position + 1))
        if position >= len(line):
            return spans
        position += 1


def _unreadable(reason) -> str:
    """A :class:`~lipscript.reading.UnreadableInput` reason as said of a manifest."""
    text = str(reason)
    if text.startswith("cannot read the file"):
        return text.replace("the file", "the manifest", 1)
    return f"the manifest {text}"


def _read_text(path: Path, shown: str) -> str:
    """The manifest's text: a regular file of at most 64 MiB (a folder, /dev/zero or a FIFO
    is refused, :func:`~lipscript.reading.read_bounded`), UTF-8 (a BOM allowed); an
    undecodable byte is an error at its line and column."""
    from ..errors import ScriptError
    from ..interchange.located import decode

    try:
        data = read_bounded(path)
    except UnreadableInput as reason:
        raise ManifestError([Source("", shown).error(None, _unreadable(reason))]) from None
    if data.startswith((b"\xff\xfe", b"\xfe\xff")):
        raise ManifestError([Source("", shown).error(
            None, "the manifest is UTF-16 text (it starts with a UTF-16 byte-order mark)",
            ("save it as UTF-8",))])
    try:
        return decode(data, shown, "the manifest")
    except ScriptError as error:
        raise ManifestError(error.diagnostics) from None


def read_table(path: Path, shown: str, defaults: JobOptions, outputs: _Outputs) -> tuple:
    """Jobs and diagnostics of a CSV manifest: a header row naming the columns,
    then one row per job; blank rows are skipped."""
    delimiter = TABLE_SUFFIXES[path.suffix.lower()]
    text = _read_text(path, shown)
    source = Source(text, shown)
    folder = os.path.dirname(shown)
    reader = csv.reader(io.StringIO(text, newline=""), delimiter=delimiter)
    jobs, problems = [], []
    header = None
    line = 1
    try:
        for record in reader:
            start, line = line, reader.line_num + 1
            if not any(cell.strip() for cell in record):
                continue
            spans = _field_columns(source.line(start), delimiter)
            if header is None:
                header = [cell.strip().lower() for cell in record]
                named = _Row(source, start, {}, dict(zip(header, spans)))
                seen = set()
                for index, name in enumerate(header):
                    if name in seen:
                        named.columns[name] = spans[index] if index < len(spans) else (1, 2)
                        named.error(f"column '{name}' appears twice", name)
                    seen.add(name)
                _column_problems(named, [name for name in header if name])
                problems.extend(named.problems)
                if "script" not in header and "text" not in header:
                    problems.append(source.error(
                        Span(start, 1, start, len(source.line(start)) + 1),
                        "the header names no 'script' or 'text' column",
                        (f"the first row names the columns: {quote_choices(COLUMNS, 'and')}",)))
                    return [], problems
                continue
            row = _Row(source, start, {})
            if len(record) > len(header):
                column = spans[len(header)] if len(header) < len(spans) else (1, 2)
                row.problems.append(source.error(
                    Span(start, column[0], start, len(source.line(start)) + 1),
                    f"the row has {len(record)} cells but the header names {len(header)} "
                    "columns"))
            for index, name in enumerate(header):
                if index < len(record) and name in COLUMNS:
                    row.cells[name] = record[index]
                    if index < len(spans):
                        row.columns[name] = spans[index]
            jobs.extend(_row_jobs(row, folder, defaults, f"{shown}:{start}", outputs))
            problems.extend(sorted_diagnostics(row.problems))
    except csv.Error as error:
        problems.append(source.error(Span(line, 1, line, len(source.line(line)) + 1),
                                     f"not valid CSV: {error}"))
    if header is None:
        problems.append(source.error(None, "the manifest is empty", (
            "the first row names the columns, e.g. script,output,view",)))
    return jobs, problems


def _key_columns(line: str, keys) -> dict:
    """Where each of ``keys`` is written in a JSON ``line`` (first occurrence), 1-based."""
    found = {}
    for key in keys:
        quoted = json.dumps(key)
        index = line.find(quoted)
        if index >= 0:
            found[key] = (index + 1, index + 1 + len(quoted))
    return found


def read_jsonl(path: Path, shown: str, defaults: JobOptions, outputs: _Outputs) -> tuple:
    """Jobs and diagnostics of a JSON Lines manifest: one object per line, keys as the CSV
    columns (``size`` may be ``[w, h]``, ``view`` a list); blank lines are skipped. Each
    line is read by the positioned JSON reader the importers use
    (:func:`lipscript.interchange.located.parse_json`): nesting, numbers and escapes are
    bounded, every mistake is at its line and column."""
    from ..interchange.located import Problems, parse_json

    text = _read_text(path, shown)
    source = Source(text, shown)
    folder = os.path.dirname(shown)
    jobs, problems = [], []
    rows = 0
    offset = 0
    for number, raw in enumerate(text.split("\n"), start=1):
        begin, offset = offset, offset + len(raw) + 1
        line = raw.rstrip("\r")
        if not line.strip():
            continue
        rows += 1
        parsed = Problems(source)
        node = parse_json(parsed, line, base=begin)
        if node is None:
            problems.extend(parsed.diagnostics)
            continue
        value = _plain(node)
        if not isinstance(value, dict):
            problems.append(source.error(Span(number, 1, number, len(line) + 1),
                                         "each line must be a JSON object, e.g. "
                                         '{"script": "word.lips", "view": "front"}'))
            continue
        cells = {str(k).lower(): v for k, v in value.items() if v is not None}
        row = _Row(source, number, {k: v for k, v in cells.items() if k in COLUMNS},
                   {str(k).lower(): v for k, v in _key_columns(line, value.keys()).items()})
        _column_problems(row, cells)
        jobs.extend(_row_jobs(row, folder, defaults, f"{shown}:{number}", outputs))
        problems.extend(sorted_diagnostics(row.problems))
    if rows == 0:
        problems.append(source.error(None, "the manifest is empty",
                                     ('write one JSON object per line, e.g. '
                                      '{"script": "word.lips"}',)))
    return jobs, problems


def _plain(node):
    """The plain JSON value (dict, list, str, int, float, bool, None) of a positioned
    :class:`~lipscript.interchange.located.Node` tree (at most 64 deep: bounded)."""
    if isinstance(node.value, dict):
        return {key: _plain(member) for key, member in node.value.items()}
    if isinstance(node.value, list):
        return [_plain(item) for item in node.value]
    return node.value


def _script_jobs(paths, base: Path, shown_base: str, defaults: JobOptions,
                 outputs: _Outputs) -> tuple:
    defaults = _resolved(defaults)
    jobs, problems = [], []
    for path in paths:
        relative = PurePosixPath(path.relative_to(base).as_posix())
        stem = str(relative.with_suffix("")) if relative.suffix else str(relative)
        shown = os.path.normpath(os.path.join(shown_base, str(relative)))
        made = _jobs(shown, _with_format(stem, defaults.format), defaults, None)
        refused = []
        for job in made:
            try:
                _check_not_record(job.output)
            except LipscriptError as error:
                refused.append(Source("", shown).error(None, str(error), (
                    "rename the script, or list it in a manifest with an 'output' column",)))
        if refused:
            problems.extend(refused)
            continue
        jobs.extend(outputs.claim(made, None, problems))
    return jobs, problems


def _is_timing(path) -> bool:
    """Whether ``path`` is another tool's timing that lipscript imports (by its suffix)."""
    from ..interchange import is_import

    return is_import(path)


def _glob_base(pattern: str) -> str:
    """The folder part of ``pattern`` before its first wildcard component."""
    parts = Path(pattern).parts
    fixed = []
    for part in parts[:-1]:
        if _GLOB_MAGIC & set(part):
            break
        fixed.append(part)
    return os.path.join(*fixed) if fixed else "."


def read_source(argument: str, defaults: JobOptions, outputs: _Outputs) -> tuple:
    """Jobs and diagnostics of one command-line source (folder, glob, script, manifest)."""
    path = Path(argument)
    whole = Source("", argument)
    if path.is_dir():
        scripts = sorted(p for p in path.glob(f"*{SCRIPT_SUFFIX}") if p.is_file())
        if not scripts:
            return [], [whole.error(None, f"the folder has no {SCRIPT_SUFFIX} scripts",
                                    (f"a quoted glob such as '{path / '**' / '*.lips'}' takes "
                                     "its subfolders' scripts",))]
        return _script_jobs(scripts, path, argument, defaults, outputs)
    if path.exists() and not path.is_file():
        # A FIFO, a device (/dev/zero), a socket: refused unread, the reason in words.
        try:
            read_bounded(path)
        except UnreadableInput as reason:
            return [], [whole.error(None, _unreadable(reason))]
    if path.is_file():
        suffix = path.suffix.lower()
        if suffix in TABLE_SUFFIXES:
            return read_table(path, argument, defaults, outputs)
        if suffix in JSONL_SUFFIXES:
            return read_jsonl(path, argument, defaults, outputs)
        if suffix == SCRIPT_SUFFIX or _is_timing(path):
            return _script_jobs([path], path.parent, os.path.dirname(argument), defaults,
                                outputs)
        return [], [whole.error(None, f"unknown manifest type '{path.suffix}'",
                                ("give a folder, a quoted glob, .lips scripts or timing files, "
                                 "or a .csv or .jsonl manifest",))]
    if _GLOB_MAGIC & set(argument):
        matches = sorted(Path(p) for p in glob.glob(argument, recursive=True))
        files = [p for p in matches if p.is_file()]
        if not files:
            return [], [whole.error(None, "the pattern matches no files")]
        base = _glob_base(argument)
        return _script_jobs(files, Path(base), base, defaults, outputs)
    if path.suffix.lower() == SCRIPT_SUFFIX:
        # A missing script is a job that fails (recorded in batch.json), as in a manifest.
        return _script_jobs([path], path.parent, os.path.dirname(argument), defaults, outputs)
    return [], [whole.error(None, "no such file or folder")]


def read_manifests(arguments, defaults: JobOptions = JobOptions()) -> list:
    """Every job of the ``arguments`` (folders, globs, scripts, manifests), in order.

    Raises :class:`ManifestError` with every problem of every source (bad rows, unknown
    columns, bad option values, two jobs with one output) before anything runs.
    """
    jobs, problems = [], []
    outputs = _Outputs()
    for argument in arguments:
        found, trouble = read_source(str(argument), defaults, outputs)
        jobs.extend(found)
        problems.extend(trouble)
    if problems:
        raise ManifestError(_capped(problems))
    return jobs


#: The most diagnostics shown for one manifest (the rest are counted): a corrupt file can
#: hold thousands, each with its line.
MAX_DIAGNOSTICS = 50


def _capped(problems) -> list:
    """``problems`` with at most :data:`MAX_DIAGNOSTICS` of each file's, and for a file
    with more, a last one saying how many more there were."""
    kept, counts = [], {}
    for problem in problems:
        counts[problem.filename] = counts.get(problem.filename, 0) + 1
        if counts[problem.filename] <= MAX_DIAGNOSTICS:
            kept.append(problem)
    for filename, count in counts.items():
        if count > MAX_DIAGNOSTICS:
            kept.append(Source("", filename).error(
                None, f"{count - MAX_DIAGNOSTICS:,} more errors not shown (the first "
                      f"{MAX_DIAGNOSTICS} are)"))
    return kept

