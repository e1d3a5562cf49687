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

from pathlib import Path

from ..atomic import refuse_input, write_atomically
from ..errors import LipscriptError

#: Format -> the output suffixes it writes.
EXPORT_FORMATS = {
    "gltf": (".glb",),
    "rhubarb": (".tsv", ".json", ".xml"),
    "moho": (".dat",),
    "curves-csv": (".csv",),
    "curves-json": (".json",),
    "arkit-csv": (".csv",),
    "arkit-json": (".json",),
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
        candidates = [name for name, suffixes in EXPORT_FORMATS.items() if suffix in suffixes]
        if candidates:
            raise LipscriptError(f"{output}: error: a {suffix} output may be "
                                 f"{', '.join(candidates)}: choose one with --format")
        raise LipscriptError(f"{output}: error: cannot tell the export format from the "
                             f"suffix '{suffix}'\n  hint: use .glb, .tsv, .json, .xml, .dat "
                             "or .csv (with --format for .json)")
    if format not in EXPORT_FORMATS:
        raise LipscriptError(f"unknown export format '{format}'; use one of "
                             f"{', '.join(EXPORT_FORMATS)}")
    if suffix not in EXPORT_FORMATS[format]:
        raise LipscriptError(f"{output}: error: --format {format} writes "
                             f"{' or '.join(EXPORT_FORMATS[format])} files, not '{suffix}'")
    return format


def needs_motion(format: str) -> bool:
    """Whether ``format`` is made from the motion (so the face is solved), not the plan."""
    return format not in ("rhubarb", "moho")


def export_bytes(output, format: str, timeline, motion=None, face=None, fps=None,
                 sound_file: str = "", extras: dict | None = None) -> bytes:
    """The bytes of ``output`` in ``format`` (see the module's table); ``fps`` the frame
    rate of a Moho .dat (default: the timeline's)."""
    suffix = Path(output).suffix.lower()
    if format == "rhubarb":
        from .cues import timeline_cues
        from .rhubarb import WRITERS

        cues, end = timeline_cues(timeline, "rhubarb")
        return WRITERS[suffix](cues, end, sound_file).encode("utf-8")
    if format == "moho":
        from fractions import Fraction

        from .cues import timeline_cues
        from .papagayo import write_dat

        cues, end = timeline_cues(timeline, "preston_blair")
        return write_dat(cues, end, Fraction(fps) if fps else timeline.frame_rate).encode()
    if format == "gltf":
        from .gltf import glb_bytes

        return glb_bytes(face, motion, extras=extras)
    from .curves import arkit_curves, curves_csv, curves_json, pose_curves

    names, values = (arkit_curves if format.startswith("arkit") else pose_curves)(motion)
    if format.endswith("csv"):
        return curves_csv(motion, names, values).encode()
    return curves_json(motion, names, values, "arkit" if format.startswith("arkit")
                       else "poses").encode()


def write_export(output, data: bytes, protect=()) -> Path:
    """Write ``data`` to ``output`` atomically, refusing to overwrite an input."""
    output = Path(output)
    refuse_input(output, protect)
    return write_atomically(output, data)
