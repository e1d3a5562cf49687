"""Rhubarb Lip Sync's mouth cues: read and written in its three formats.

Rhubarb (``rhubarb -f tsv|json|xml``, rhubarb/src/exporters/) writes times in seconds with
two decimals (it animates at 100 cues per second) and the shapes A-F, G, H, X:

- TSV: one ``START<tab>SHAPE`` line per cue, then a last line with the end time and ``X``;
- JSON: ``{"metadata": {"soundFile": ..., "duration": ...}, "mouthCues": [{"start": ...,
  "end": ..., "value": "X"}, ...]}``, Rhubarb's own layout and spacing;
- XML: ``<rhubarbResult><metadata><soundFile/><duration/></metadata><mouthCues><mouthCue
  start=".." end="..">X</mouthCue>...``, indented by two spaces as Boost writes it.

Shapes map to lipscript's poses through ``visemes/maps/rhubarb.yaml``. The writers use two
decimals as Rhubarb does when every time is a whole centisecond, else three (a reader of
Rhubarb's files parses a number either way), so a round trip keeps times within 0.5 ms.
"""

from __future__ import annotations

import xml.parsers.expat
from fractions import Fraction
from xml.sax.saxutils import escape, quoteattr

from ..diagnostics import Span
from .cues import cue_time_text
from .located import (NumberError, Problems, audio_warnings, exact_number, open_json,
                      read_text, shown, span_of)
from .maps import load_shape_map
from .timing import Segment, Timing, checked_events

FORMAT = "Rhubarb Lip Sync cues"
SHAPE_SET = "rhubarb"


def _token(problems: Problems, label: str, span: Span):
    shapes = load_shape_map(SHAPE_SET)
    token = shapes.token(label)
    if token is None:
        problems.error(span, f"unknown mouth shape '{label}'{shapes.suggestions(label)}",
                       "Rhubarb's shapes are " + " ".join(shapes.labels))
    return token


def _finish(problems, path, segments, audio=None, what="TSV", warnings=()) -> Timing:
    segments = checked_events(problems, segments, "cue", "mouth cues", "Rhubarb's TSV ends "
                              "with a line of the end time and X, e.g. 0.35<tab>X")
    return Timing(str(path), f"{FORMAT} ({what})", tuple(segments), audio=audio,
                  warnings=tuple(warnings))


def read_tsv(path) -> Timing:
    source = read_text(path)
    problems = Problems(source)
    segments = []
    for number, line in enumerate(source.lines, 1):
        if not line.strip():
            continue
        fields = line.split("\t")
        if len(fields) != 2:
            problems.error(Span(number, 1, number, len(line) + 1),
                           f"expected a time and a shape separated by a tab, found "
                           f"{len(fields)} field{'s' if len(fields) != 1 else ''}",
                           "a Rhubarb TSV line is START<tab>SHAPE, e.g. 0.05\tD")
            continue
        time_text, label = fields[0].strip(), fields[1].strip()
        time = _seconds(problems, time_text, Span(number, 1, number, len(fields[0]) + 1))
        label_column = len(fields[0]) + 2
        token = _token(problems, label, Span(number, label_column, number,
                                              label_column + max(len(fields[1]), 1)))
        if time is not None:
            segments.append(Segment(time, None, token, label,
                                    Span(number, 1, number, len(line) + 1)))
    return _finish(problems, path, segments, what="TSV")


def _seconds(problems, text, span) -> Fraction | None:
    try:
        value = exact_number(text)
    except NumberError as error:
        problems.error(span, f"expected a time in seconds, found '{shown(text)}'"
                       + ("" if str(error) == "not a decimal number" else f": {error}"))
        return None
    if value < 0:
        problems.error(span, f"a time cannot be negative, found {text}")
        return None
    return value


def read_json(path) -> Timing:
    problems, json, root = open_json(path)
    source = problems.source
    root = json.object(root)
    problems.raise_if_any()
    audio, warnings = None, ()
    metadata = json.object(json.member(root, "metadata", required=False))
    if metadata is not None:
        sound = json.member(metadata, "soundFile", required=False)
        audio = json.string(sound) or None
        if audio:
            warnings = audio_warnings(source, span_of(source.text, sound.start, sound.end),
                                      audio, sound.path)
    segments = []
    for cue in json.array(json.member(root, "mouthCues")) or []:
        if json.object(cue) is None:
            continue
        start = json.number(json.member(cue, "start"), minimum=0)
        end = json.number(json.member(cue, "end"), minimum=0)
        value = json.member(cue, "value")
        label = json.string(value)
        if label is None:
            continue
        token = _token(problems, label, span_of(source.text, value.start, value.end))
        if start is not None and end is not None:
            segments.append(Segment(start, end, token, label,
                                    span_of(source.text, cue.start, cue.end)))
    return _finish(problems, path, segments, audio, "JSON", warnings)


def read_xml(path) -> Timing:
    source = read_text(path)
    problems = Problems(source)
    parser = xml.parsers.expat.ParserCreate()
    segments, stack, audio, warnings = [], [], [], []

    def here(length=1):
        line, column = parser.CurrentLineNumber, parser.CurrentColumnNumber + 1
        return Span(line, column, line, column + length)

    def start_element(name, attributes):
        stack.append([name, attributes, here(len(name) + 1), []])

    def characters(text):
        if stack:
            stack[-1][3].append(text)

    def end_element(name):
        name, attributes, span, text = stack.pop()
        text = "".join(text).strip()
        if name == "soundFile" and text and not audio:
            audio.append(text)
            warnings.extend(audio_warnings(source, span, text, "<soundFile>"))
        if name != "mouthCue":
            return
        times = []
        for key in ("start", "end"):
            if key not in attributes:
                problems.error(span, f"<mouthCue> has no '{key}' attribute")
                times.append(None)
            else:
                times.append(_seconds(problems, attributes[key].strip(), span))
        token = _token(problems, text, span)
        if None not in times:
            segments.append(Segment(times[0], times[1], token, text, span))

    parser.StartElementHandler = start_element
    parser.EndElementHandler = end_element
    parser.CharacterDataHandler = characters
    try:
        parser.Parse(source.text, True)
    except xml.parsers.expat.ExpatError as error:
        message = xml.parsers.expat.ErrorString(error.code)
        problems.error(Span(error.lineno, error.offset + 1, error.lineno, error.offset + 2),
                       f"invalid XML: {message}")
        problems.raise_if_any()
    return _finish(problems, path, segments, audio[0] if audio else None, "XML", warnings)


def read(path) -> Timing:
    """A Rhubarb cue file in any of its formats (told by its first character)."""
    text = read_text(path).text.lstrip()
    if text.startswith("<"):
        return read_xml(path)
    if text.startswith("{"):
        return read_json(path)
    return read_tsv(path)


# -- writing ------------------------------------------------------------------------------


def write_tsv(cues: list, end: Fraction, sound_file: str = "") -> str:
    """Rhubarb's TSV: each cue's start and shape, then the end time and X."""
    places = _places(cues, end)
    lines = [f"{cue_time_text(c.start, places)}\t{c.label}" for c in cues]
    lines.append(f"{cue_time_text(end, places)}\t{load_shape_map(SHAPE_SET).label_of('sil')}")
    return "\n".join(lines) + "\n"


def write_json(cues: list, end: Fraction, sound_file: str = "") -> str:
    """Rhubarb's JSON, laid out as its exporter writes it."""
    import json

    places = _places(cues, end)
    lines = ["{", '  "metadata": {', f'    "soundFile": {json.dumps(sound_file)},',
             f'    "duration": {cue_time_text(end, places)}', "  },", '  "mouthCues": [']
    lines.append(",\n".join(
        f'    {{ "start": {cue_time_text(c.start, places)}, "end": {cue_time_text(c.end, places)}, '
        f'"value": "{c.label}" }}' for c in cues))
    lines += ["  ]", "}"]
    return "\n".join(lines) + "\n"


def write_xml(cues: list, end: Fraction, sound_file: str = "") -> str:
    """Rhubarb's XML, laid out as Boost's property-tree writer lays it out."""
    places = _places(cues, end)
    lines = ['<?xml version="1.0" encoding="utf-8"?>', "<rhubarbResult>", "  <metadata>",
             f"    <soundFile>{escape(sound_file)}</soundFile>",
             f"    <duration>{cue_time_text(end, places)}</duration>", "  </metadata>",
             "  <mouthCues>"]
    lines += [f"    <mouthCue start={quoteattr(cue_time_text(c.start, places))} "
              f"end={quoteattr(cue_time_text(c.end, places))}>{c.label}</mouthCue>" for c in cues]
    lines += ["  </mouthCues>", "</rhubarbResult>"]
    return "\n".join(lines) + "\n"


def _places(cues, end) -> int:
    """2 decimals (Rhubarb's) when every time is a whole centisecond, else 3."""
    times = [end, *(c.start for c in cues), *(c.end for c in cues)]
    return 2 if all((Fraction(t) * 100).denominator == 1 for t in times) else 3


WRITERS = {".tsv": write_tsv, ".json": write_json, ".xml": write_xml}
