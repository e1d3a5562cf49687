"""Interchange: timing from the tools people use in, animation they can play out.

Imports (each into a :class:`~lipscript.language.ast.Script`, through readable ``.lips``
text — :mod:`.timing`):

=============  ====================================================  ===================
format         what it is                                            module
=============  ====================================================  ===================
``textgrid``   Praat TextGrid (Montreal Forced Aligner, praatio)     :mod:`.textgrid`
``gentle``     Gentle's alignment JSON                               :mod:`.gentle`
``rhubarb``    Rhubarb Lip Sync cues: TSV, JSON or XML               :mod:`.rhubarb`
``azure``      Azure Speech viseme events (JSON)                     :mod:`.events`
``polly``      Amazon Polly speech marks (JSON lines)                :mod:`.events`
``papagayo``   Papagayo-NG project (.pgo)                            :mod:`.papagayo`
``moho``       Moho switch data (.dat)                               :mod:`.papagayo`
=============  ====================================================  ===================

Exports (from a planned timeline or a :class:`~lipscript.motion.Motion`): glTF 2.0 binary
with morph targets and their animation (:mod:`.gltf`), Rhubarb cue files
(:mod:`.rhubarb`), Moho switch data, and per-frame weight curves by class or by ARKit
coefficient (:mod:`.curves`); :mod:`.exports` picks one by name or file suffix.
"""

from __future__ import annotations

import importlib
import re
from dataclasses import dataclass
from pathlib import Path

from ..errors import LipscriptError


@dataclass(frozen=True)
class ImportFormat:
    """One import format of :data:`IMPORT_FORMATS`.

    what : what it is, for ``lipc import --help``.
    reader : ``module.function`` under this package, called as ``function(path, **options)``
        (imported when a file is read, so that ``import lipscript.interchange`` stays light).
    suffixes : the file suffixes (lower case) that name this format alone.
    options : the keyword options the reader takes (``tier``, ``fps``).
    """

    what: str
    reader: str
    suffixes: tuple = ()
    options: tuple = ()


#: The one registry of import formats: name -> :class:`ImportFormat`.
IMPORT_FORMATS = {
    "textgrid": ImportFormat("Praat TextGrid (.TextGrid)", "textgrid.read", (".textgrid",),
                             ("tier",)),
    "gentle": ImportFormat("Gentle alignment JSON (.json)", "gentle.read"),
    "rhubarb": ImportFormat("Rhubarb Lip Sync cues (.tsv, .json, .xml)", "rhubarb.read",
                            (".tsv", ".xml")),
    "azure": ImportFormat("Azure Speech viseme events (.json)", "events.read_azure"),
    "polly": ImportFormat("Amazon Polly speech marks (JSON lines: .json, .jsonl, .marks, .txt)",
                          "events.read_polly", (".jsonl", ".marks")),
    "papagayo": ImportFormat("Papagayo-NG project (.pgo)", "papagayo.read_pgo", (".pgo",)),
    "moho": ImportFormat("Moho switch data (.dat)", "papagayo.read_dat", (".dat",), ("fps",)),
}
#: File suffixes that name their format alone (lower case), from :data:`IMPORT_FORMATS`.
SUFFIX_FORMATS = {suffix: name for name, entry in IMPORT_FORMATS.items()
                  for suffix in entry.suffixes}
#: Suffixes whose content tells the format (``.json`` is Gentle, Rhubarb, Azure or Polly).
SNIFFED_SUFFIXES = (".json",)


def is_import(path) -> bool:
    """Whether ``path`` is read by an importer rather than as a ``.lips`` script: by its
    suffix (``.TextGrid``, ``.json``, ``.tsv``, ``.xml``, ``.pgo``, ``.dat``, ...)."""
    suffix = Path(path).suffix.lower()
    return suffix in SUFFIX_FORMATS or suffix in SNIFFED_SUFFIXES


def detect_format(path) -> str:
    """The import format of ``path``: by suffix, else by content; LipscriptError if neither
    tells."""
    from .located import read_text

    suffix = Path(path).suffix.lower()
    if suffix in SUFFIX_FORMATS:
        return SUFFIX_FORMATS[suffix]
    text = read_text(path).text
    head = text.lstrip()[:4096]
    if '"mouthCues"' in text:
        return "rhubarb"
    if re.search(r'"(?:AudioOffset|audioOffset)"', head):
        return "azure"
    if head.startswith("{") and '"words"' in head:
        return "gentle"
    if head.startswith("{") and re.search(r'"type"\s*:\s*"(?:viseme|word|sentence|ssml)"', head):
        return "polly"
    if head.startswith(("File type", '"ooTextFile"')):
        return "textgrid"
    if head.startswith("MohoSwitch1"):
        return "moho"
    if head.startswith("lipsync version"):
        return "papagayo"
    raise LipscriptError(f"{path}: error: cannot tell the format of this file\n"
                         f"  hint: give it with --from: {', '.join(IMPORT_FORMATS)}")


@dataclass(frozen=True)
class Imported:
    """An import: the source's :class:`~.timing.Timing`, the ``.lips`` text made of it and
    its parsed Script."""

    format: str
    timing: object
    text: str
    script: object


def read_timing(path, format: str | None = None, tier: str | None = None, fps=None):
    """The :class:`~.timing.Timing` of the file at ``path`` in ``format`` (default: told by
    its suffix or content). ``tier`` picks a TextGrid's phones tier; ``fps`` is the frame
    rate of a Moho .dat (which names none)."""
    format = format or detect_format(path)
    if format not in IMPORT_FORMATS:
        raise LipscriptError(f"unknown import format '{format}'; use one of "
                             f"{', '.join(IMPORT_FORMATS)}")
    entry = IMPORT_FORMATS[format]
    if tier is not None and "tier" not in entry.options:
        raise LipscriptError(f"{path}: error: --tier applies to TextGrids only")
    module, function = entry.reader.split(".")
    reader = getattr(importlib.import_module(f".{module}", __name__), function)
    given = {"tier": tier, "fps": fps}
    return reader(path, **{name: given[name] for name in entry.options})


def import_file(path, format: str | None = None, fps=None, tier: str | None = None,
                output=None) -> Imported:
    """Import the file at ``path`` into a Script (see the module's table of formats).

    ``fps`` sets the script's ``@fps`` (default: the source's rate, else 30; for a Moho
    .dat it is also the rate its frame numbers count at). ``output``: where the ``.lips``
    text will be written (it names itself in its header, and a relative audio path is
    rebased to its folder; audio the source names but that is not there is only a
    comment). A sound file the source names outside its own folder (an absolute path,
    ``../``) is not used either — a comment, and a warning in the Script's ``warnings``:
    a file from elsewhere may not choose what a video plays; ``lipc compile --audio``
    names it. Raises :class:`~lipscript.errors.ScriptError` with every problem of the
    source, positioned.
    """
    from dataclasses import replace

    from .located import audio_outside
    from .timing import imported_script

    chosen = format or detect_format(path)
    timing = read_timing(path, chosen, tier=tier, fps=fps)
    outside = timing.audio is not None and audio_outside(path, timing.audio)
    # A name with a line break or another control character would break the @audio line.
    found = (timing.audio is not None and not outside and timing.audio.isprintable()
             and _is_sound_file(Path(path).parent / timing.audio))
    if timing.audio and output is not None and found:
        timing = replace(timing, audio=rebased_audio(timing.audio, path, output))
    text, script = imported_script(
        timing, fps=fps, audio_found=found,
        output_name=None if output is None else Path(output).name,
        audio_note="outside the source's folder; not used" if outside else None)
    if timing.warnings:
        script = replace(script, warnings=(*timing.warnings, *script.warnings))
    return Imported(chosen, timing, text, script)



def read_script(path):
    """The Script of the file at ``path``: a ``.lips`` script, or another tool's timing
    (a Praat TextGrid, Rhubarb cues, Gentle, Azure or Polly JSON, Papagayo .pgo, Moho .dat;
    told by the suffix) through its importer. (Here rather than in :mod:`lipscript.compiler`,
    whose NumPy ``lipc check`` and ``lipc plan`` do not need.)"""
    if is_import(path):
        return import_file(path).script
    from ..language import load_script

    return load_script(path)

def _is_sound_file(path: Path) -> bool:
    try:
        return path.is_file() and path.stat().st_size > 0
    except (OSError, ValueError):  # ValueError: a NUL in the name
        return False


def rebased_audio(audio: str, source, output) -> str:
    """The source's audio path (relative to the source's folder, or absolute) as the
    output script must write it: relative to the output's folder where that is possible."""
    import os

    located = Path(audio) if Path(audio).is_absolute() else Path(source).parent / audio
    try:
        return Path(os.path.relpath(located, Path(output).parent)).as_posix()
    except ValueError:  # another drive (Windows)
        return str(located)
