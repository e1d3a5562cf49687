"""Export formats: which one an output is, what it needs, and writing it atomically.

==============  ===========================  =============================================
format          output                       made from
==============  ===========================  =============================================
``gltf``        ``.glb``                     the motion: morph targets and the animation
``rhubarb``     ``.tsv`` ``.json`` ``.xml``  the timeline: Rhubarb cue files
``moho``        ``.dat``                     the timeline: Moho switch data (Preston Blair)
``curves-csv``  ``.csv``                     the motion: weights per frame by pose
``curves-json`` ``.json``                    the same as JSON
``arkit-csv``   ``.csv``                     the motion: ARKit coefficients per frame
``arkit-json``  ``.json``                    the same as JSON
==============  ===========================  =============================================
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

from ..atomic import refuse_input, write_atomically
from ..errors import LipscriptError


def _rhubarb(suffix, timeline, motion, face, fps, sound_file, extras) -> bytes:
    from .cues import timeline_cues
    from .rhubarb import WRITERS

    cues, end = timeline_cues(timeline, "rhubarb")
    return WRITERS[suffix](cues, end, sound_file).encode("utf-8")


def _moho(suffix, timeline, motion, face, fps, sound_file, extras) -> bytes:
    from .cues import timeline_cues
    from .papagayo import write_dat

    cues, end = timeline_cues(timeline, "preston_blair")
    return write_dat(cues, end, Fraction(fps) if fps else timeline.frame_rate).encode()


def _gltf(suffix, timeline, motion, face, fps, sound_file, extras) -> bytes:
    from .gltf import glb_bytes

    return glb_bytes(face, motion, extras=extras)


def _curves(kind: str, table: str):
    """The writer of ``kind`` (``poses`` or ``arkit``) weight curves as ``table`` (``csv``
    or ``json``)."""

    def write(suffix, timeline, motion, face, fps, sound_file, extras) -> bytes:
        from .curves import arkit_curves, curves_csv, curves_json, pose_curves

        names, values = (arkit_curves if kind == "arkit" else pose_curves)(motion, face)
        if table == "csv":
            return curves_csv(motion, names, values).encode()
        return curves_json(motion, names, values, kind).encode()

    return write


@dataclass(frozen=True)
class ExportFormat:
    """One export format of :data:`EXPORT_FORMATS`.

    suffixes : the output suffixes it writes.
    write : ``write(suffix, timeline, motion, face, fps, sound_file, extras) -> bytes``.
    motion : whether it is made from the motion (so the face is solved), not the plan.
    """

    suffixes: tuple
    write: object
    motion: bool = True


#: The one registry of export formats: name -> :class:`ExportFormat`.
EXPORT_FORMATS = {
    "gltf": ExportFormat((".glb",), _gltf),
    "rhubarb": ExportFormat((".tsv", ".json", ".xml"), _rhubarb, motion=False),
    "moho": ExportFormat((".dat",), _moho, motion=False),
    "curves-csv": ExportFormat((".csv",), _curves("poses", "csv")),
    "curves-json": ExportFormat((".json",), _curves("poses", "json")),
    "arkit-csv": ExportFormat((".csv",), _curves("arkit", "csv")),
    "arkit-json": ExportFormat((".json",), _curves("arkit", "json")),
}
#: The format an output suffix means when no format is given (``.json`` is ambiguous).
SUFFIX_DEFAULTS = {".glb": "gltf", ".tsv": "rhubarb", ".xml": "rhubarb", ".dat": "moho",
                   ".csv": "curves-csv"}


def export_format(output, format: str | None = None) -> str:
    """The format of ``output``: ``format`` checked against the output's suffix, else the
    suffix's default. LipscriptError when they disagree or the suffix says nothing."""
    suffix = Path(output).suffix.lower()
    if format is None:
        if suffix in SUFFIX_DEFAULTS:
            return SUFFIX_DEFAULTS[suffix]
        candidates = [name for name, entry in EXPORT_FORMATS.items() if suffix in entry.suffixes]
        if candidates:
            raise LipscriptError(f"{output}: error: a {suffix} output may be "
                                 f"{', '.join(candidates)}: choose one with --format")
        raise LipscriptError(f"{output}: error: cannot tell the export format from the "
                             f"suffix '{suffix}'\n  hint: use .glb, .tsv, .json, .xml, .dat "
                             "or .csv (with --format for .json)")
    if format not in EXPORT_FORMATS:
        raise LipscriptError(f"unknown export format '{format}'; use one of "
                             f"{', '.join(EXPORT_FORMATS)}")
    suffixes = EXPORT_FORMATS[format].suffixes
    if suffix not in suffixes:
        raise LipscriptError(f"{output}: error: --format {format} writes "
                             f"{' or '.join(suffixes)} files, not '{suffix}'")
    return format


def needs_motion(format: str) -> bool:
    """Whether ``format`` is made from the motion (so the face is solved), not the plan."""
    return EXPORT_FORMATS[format].motion


def export_bytes(output, format: str, timeline, motion=None, face=None, fps=None,
                 sound_file: str = "", extras: dict | None = None) -> bytes:
    """The bytes of ``output`` in ``format`` (see the module's table); ``fps`` the frame
    rate of a Moho .dat (default: the timeline's)."""
    return EXPORT_FORMATS[format].write(Path(output).suffix.lower(), timeline, motion, face,
                                        fps, sound_file, extras)


def write_export(output, data: bytes, protect=()) -> Path:
    """Write ``data`` to ``output`` atomically, refusing to overwrite an input."""
    output = Path(output)
    refuse_input(output, protect)
    return write_atomically(output, data)
