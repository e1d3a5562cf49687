"""``OUTDIR/batch.json``: what each job of a batch did, and what a rerun may skip.

::

    {"format": 1, "lipscript": "0.1.0", "started": "...", "finished": "...",
     "summary": {"jobs": 3, "done": 1, "unchanged": 1, "failed": 1, "cancelled": 0,
                 "frames": 120, "seconds": 4.2},
     "jobs": [{"output": "loop.mp4", "input": "corpus/loop.lips", "origin": "corpus.csv:2",
               "status": "done", "error": null, "frames": 8, "fps": "10",
               "size": [320, 240], "view": "front", "seconds": 0.41,
               "worker": "tcp://127.0.0.1:40211", "hash": "<sha256>", "bytes": 10324,
               "input_files": {}, "options": {...}}, ...]}

``status`` is ``done`` (rendered in this run), ``unchanged`` (its output, from an earlier
run, is up to date: same content hash, same input files, the file still there with its
size), ``failed`` (``error`` says why), or ``cancelled`` (the run was interrupted first).
Entries of outputs that this run does not name are kept as they were. The file is
rewritten atomically while the batch runs, so an interrupted or killed run still records
every job that finished.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from .. import __version__
from ..atomic import write_atomically
from ..diagnostics import Source, Span
from ..errors import LipscriptError
from .digest import file_digest

RECORD_NAME = "batch.json"
RECORD_FORMAT = 1
STATUSES = ("done", "unchanged", "failed", "cancelled")


def load_record(path: Path) -> dict:
    """Output name -> entry of the record at ``path`` ({} when there is none). A record
    that is not valid JSON, or not of this layout, is an error naming the file and the
    position: it is never silently replaced."""
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        return {}
    except (OSError, UnicodeDecodeError) as error:
        raise LipscriptError(f"{path}: error: cannot read the batch record: "
                             f"{getattr(error, 'strerror', None) or error}") from None
    hint = f"  hint: remove {path} to render every job again"
    try:
        data = json.loads(text)
    except json.JSONDecodeError as error:
        source = Source(text, str(path))
        diagnostic = source.error(Span(error.lineno, error.colno, error.lineno, error.colno + 1),
                                  f"the batch record is not valid JSON: {error.msg}")
        raise LipscriptError(f"{diagnostic.render()}\n{hint}") from None
    jobs = data.get("jobs") if isinstance(data, dict) else None
    if not isinstance(jobs, list) or not all(
            isinstance(j, dict) and isinstance(j.get("output"), str) for j in jobs):
        raise LipscriptError(f"{path}: error: not a lipc batch record (a 'jobs' list of "
                             f"entries with an 'output' each)\n{hint}")
    if data.get("format") != RECORD_FORMAT:
        raise LipscriptError(f"{path}: error: batch record format {data.get('format')!r}; "
                             f"this lipscript reads format {RECORD_FORMAT}\n{hint}")
    return {entry["output"]: entry for entry in jobs}


def output_size(path: Path) -> int | None:
    """Bytes of a file output, or of all the frames of a PNG folder; None when missing."""
    try:
        if path.is_dir():
            return sum(p.stat().st_size for p in path.iterdir() if p.is_file())
        return path.stat().st_size
    except OSError:
        return None


def is_current(entry: dict | None, job_hash: str, outdir: Path, digests=None) -> bool:
    """Whether a recorded entry still describes its output: it was rendered (``done`` or
    ``unchanged``) from the same content hash, its input files (the face's meshes, the
    ``@audio`` sound) hash as they did, and the output is there with the size it had.
    ``digests`` (path -> SHA-256) keeps the files' digests between calls, so a face shared
    by many jobs is read once."""
    digests = {} if digests is None else digests
    if not entry or entry.get("status") not in ("done", "unchanged"):
        return False
    if entry.get("hash") != job_hash:
        return False
    files = entry.get("input_files") or {}
    if not isinstance(files, dict):
        return False
    for path, digest in files.items():
        if path not in digests:
            try:
                digests[path] = file_digest(path)
            except OSError:
                digests[path] = None
        if digests[path] != digest:
            return False
    size = output_size(outdir / entry["output"])
    return size is not None and size == entry.get("bytes")


@dataclass
class Record:
    """The record being written: earlier entries, this run's entries, and the summary."""

    path: Path
    earlier: dict
    started: str

    def save(self, entries: list, finished: str | None = None) -> None:
        """Write the record atomically: this run's ``entries`` in manifest order, then the
        earlier entries of outputs this run does not name."""
        names = {entry["output"] for entry in entries}
        kept = [entry for name, entry in self.earlier.items() if name not in names]
        counts = {status: sum(1 for e in entries if e["status"] == status) for status in STATUSES}
        summary = {"jobs": len(entries), **counts,
                   "frames": sum(e.get("frames") or 0 for e in entries if e["status"] == "done"),
                   "seconds": round(sum(e.get("seconds") or 0 for e in entries
                                        if e["status"] == "done"), 3)}
        data = {"format": RECORD_FORMAT, "lipscript": __version__, "started": self.started,
                "finished": finished, "summary": summary, "jobs": entries + kept}
        text = json.dumps(data, indent=1, ensure_ascii=False) + "\n"
        write_atomically(self.path, text.encode("utf-8"))

