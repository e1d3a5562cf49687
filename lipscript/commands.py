"""What ``lipc`` prints: ``lipc check`` and ``lipc plan`` output, the compile notes and
warnings, and the texts of rates and counts. The command line's layer: the language and
the planner below never print.
"""

from __future__ import annotations

import json
from fractions import Fraction
from typing import Iterable, TextIO

from .errors import ScriptError
from .language import load_script
from .language.durations import decimal_text
from .options import SPEECH_DEFAULT_FPS
from .timeline import Timeline, plan, with_stage_errors

#: A GCD frame period slower than this is worth a note (a script of holds, say).
COARSE_PERIOD = Fraction(1, 10)
#: A GCD frame period this fine or finer is worth a note: the phoneme table's MITalk
#: durations are on a 10 ms grid, so a script of defaults plans at 100 fps.
FINE_PERIOD = Fraction(1, 100)


def load_checked(path, err: TextIO | None = None):
    """Read the script at ``path`` (:func:`lipscript.interchange.read_script`, also
    :func:`lipscript.compiler.read_script`), printing its warnings (guessed pronunciations)
    to ``err``; a :class:`ScriptError` carries every error the loader and the planner find,
    in one run."""
    from .interchange import read_script

    try:
        script = read_script(path)
    except ScriptError as error:
        raise with_stage_errors(error) from None
    warnings = getattr(script, "warnings", ())
    if err is not None and warnings:
        print("\n".join(w.render() for w in warnings), file=err)
    return script


def load_and_plan(path, fps=None, err: TextIO | None = None) -> Timeline:
    """Plan the script at ``path`` (its warnings printed to ``err``); a
    :class:`ScriptError` carries every error the loader and the planner find, in one run."""
    return plan(load_checked(path, err), fps=fps)


def check_files(paths: Iterable[str], out: TextIO, err: TextIO) -> int:
    """Parse and plan every file, printing each one's diagnostics (all of them, in source
    order, warnings too) to ``err`` and ``FILE: ok`` to ``out`` for each clean one.

    Returns the exit status: 1 if any file has an error, else 0.
    """
    status = 0
    for path in paths:
        script = None
        try:
            script = load_checked(path, err)
            plan(script)
        except ScriptError as error:
            status = 1
            print(str(error), file=err)
            count = count_text(len(error.diagnostics), "error")
            warnings = error.warnings or getattr(script, "warnings", ())
            if warnings:
                count += ", " + count_text(len(warnings), "warning")
            print(f"{path}: {count}", file=err)
        else:
            warnings = getattr(script, "warnings", ())
            warned = f" ({count_text(len(warnings), 'warning')})" if warnings else ""
            print(f"{path}: ok{warned}", file=out)
    return status


def plan_command(path: str, as_json: bool, fps, out: TextIO, err: TextIO | None = None) -> int:
    """Print the timeline of the script at ``path`` as a table, or as JSON (and to ``err``
    the keyframes no frame shows); raises :class:`ScriptError` (the command line prints
    it, exit 1) if the script has errors."""
    from .talk import plan_audio

    script = load_checked(path, err)
    timeline = plan(script, fps=fps)
    sound = plan_audio(script)
    warning = unshown_warning(timeline, path)
    if warning and err is not None:
        print(warning, file=err)
    if as_json:
        print(json.dumps({**timeline.to_json(), **sound}, indent=2), file=out)
    else:
        print(format_table(timeline), file=out)
        if sound:
            longer = sound["audio_duration"] - float(timeline.video_duration)
            held = (f"; longer than the script's {float(timeline.video_duration):g} s: the "
                    "final pose is held to its end" if longer > 0 else "")
            print(f"audio {sound['audio']}, {sound['audio_duration']:g} s{held}", file=out)
    return 0


def count_text(count: int, noun: str) -> str:
    """``1 frame``, ``2 frames``, ``0 errors``."""
    return f"{count} {noun}{'' if count == 1 else 's'}"


def rate_text(rate: Fraction) -> str:
    """A frame rate for people: ``10 fps``, ``29.97 fps``, ``0.5 fps``, ``1/3 fps``,
    ``33.33 fps (100/3)``. Never rounded to zero."""
    rate = Fraction(rate)
    text = decimal_text(rate)
    if "/" not in text and len(text.partition(".")[2]) <= 3:
        return f"{text} fps"
    if rate < 1:
        return f"{rate.numerator}/{rate.denominator} fps"
    return f"{float(rate):.2f} fps ({rate.numerator}/{rate.denominator})"


def period_text(period: Fraction) -> str:
    """A frame period in seconds: ``1/10 s``, ``2 s``, ``3/40 s``."""
    if period.denominator == 1:
        return f"{period.numerator} s"
    return f"{period.numerator}/{period.denominator} s"


def format_table(timeline: Timeline) -> str:
    """The timeline as an aligned text table, then its frame period, rate and frame count.

    Times and durations are exact decimals in seconds; ``-`` marks what does not apply.
    """
    header = ("#", "keyframe", "state", "viseme", "word", "time", "duration", "span", "inserted")
    rows = [header]
    for index, k in enumerate(timeline.keyframes, 1):
        rows.append((
            str(index), k.token, k.state or "-", k.viseme, k.word or "-",
            decimal_text(k.time),
            "-" if k.duration is None else decimal_text(k.duration),
            "-" if k.span is None else str(k.span),
            "-" if k.inserted is None else str(k.inserted),
        ))
    numeric = {0, 5, 6, 7, 8}
    widths = [max(len(row[c]) for row in rows) for c in range(len(header))]
    lines = [
        "  ".join(cell.rjust(widths[c]) if c in numeric else cell.ljust(widths[c])
                  for c, cell in enumerate(row)).rstrip()
        for row in rows
    ]
    rate = rate_text(timeline.frame_rate)
    if timeline.frame_period is None:
        grid = f"fixed rate {rate}"
    else:
        grid = f"frame period {period_text(timeline.frame_period)} ({rate})"
    hold = f", final hold {decimal_text(timeline.hold)} s" if timeline.hold else ""
    lines.append("")
    lines.append(f"{grid}, {count_text(timeline.frame_count, 'frame')}, duration "
                 f"{decimal_text(timeline.duration)} s{hold}")
    return "\n".join(lines)


def rate_note(timeline: Timeline) -> str | None:
    """Two lines saying which frame rate the planner chose and why, when the exact period
    is unusually coarse (slower than 10 fps) or fine (100 fps and more); else None."""
    period = timeline.frame_period
    if period is None or FINE_PERIOD < period <= COARSE_PERIOD:
        return None
    rate = rate_text(timeline.frame_rate)
    if period > COARSE_PERIOD:
        why = (f"the greatest common divisor of the stage durations is {period_text(period)}, "
               f"so each frame lasts {period_text(period)}")
    else:
        grid = ("quoted words are timed on a 10 ms grid"
                if any(k.word is not None for k in timeline.keyframes)
                else "the phoneme table's default durations are on a 10 ms grid")
        why = (f"the greatest common divisor of the stage durations is {period_text(period)} "
               f"({grid})")
    return (f"lipc: note: {rate}: {why}\n"
            "  hint: write '@fps 25' at the top of the script (or use --fps 25) to sample "
            "at a fixed rate")


def unshown_warning(timeline: Timeline, filename: str) -> str | None:
    """A warning naming the keyframes that no frame shows at a fixed rate, or None."""
    # A quoted word's phone is an interval of the speech model's blend, which the frames
    # around it show; only hand-written poses (or any pose under linear or smooth
    # interpolation, which passes through each) are worth the warning.
    unshown = [k for k in timeline.unshown_keyframes()
               if k.word is None or timeline.interpolation in ("linear", "smooth")]
    if not unshown:
        return None
    named = ", ".join(f"'{k.token}' ({k.line}:{k.column})" for k in unshown)
    return (f"{filename}: warning: at {rate_text(timeline.frame_rate)} no frame shows "
            f"{'this keyframe' if len(unshown) == 1 else 'these keyframes'}: {named}\n"
            "  hint: they fall between frames; use a higher --fps, or none (the script's "
            "exact frame period shows every keyframe)")


def import_note(imported, output) -> str:
    """What ``lipc import`` says on stderr: how many poses and words it wrote, where, and at
    which frame rate (exact times need a fixed one)."""
    script, timing = imported.script, imported.timing
    rate = script.directives.fps
    words = f", {count_text(len(timing.words), 'word')}" if timing.words else ""
    why = "the source's" if timing.fps is not None and rate == timing.fps else \
        "the source names none" if timing.fps is None and rate == 30 else "as asked"
    return (f"lipc: {output}: {count_text(len(script.poses), 'pose')}{words} from "
            f"{timing.filename} ({timing.format}); @fps {rate_text(rate).removesuffix(' fps')} "
            f"({why}), since exact times would make the frame period absurdly fine")


def format_measure(report: dict, strongest: int = 3) -> str:
    """``lipc measure``'s table: per frame its index, time, opening, width and protrusion
    (cm), the ``strongest`` viseme weights (the lip and tongue columns' corrections are in
    the JSON), then the jaw (degrees), the tongue's tip forward and up (cm), the head's
    pitch, yaw and roll and the eyes' gaze yaw and pitch in the head (deg), the brows' height (cm), whether teeth show, and the phone,
    word and stress under the frame; then the rate and model."""
    return "\n".join(measure_table_lines(report, strongest))


#: ``lipc measure``'s table columns, in order (docs/motion.md "Measuring").
MEASURE_HEADER = ("#", "time", "opening", "width", "protrusion", "weights", "jaw",
                  "tip_fwd", "tip_up", "pitch", "yaw", "roll", "gaze.yaw", "gaze.pitch", "brow",
                  "teeth", "phone", "word", "stress")
#: The numeric columns (their name in the header, their format) other than the index.
_MEASURE_NUMBERS = (("time", ".3f"), ("opening", ".3f"), ("width", ".3f"),
                    ("protrusion", ".3f"), ("jaw", ".2f"), ("tip_fwd", ".3f"), ("tip_up", ".3f"),
                    ("pitch", ".2f"), ("yaw", ".2f"), ("roll", ".2f"), ("gaze.yaw", ".2f"),
                    ("gaze.pitch", ".2f"), ("brow", ".3f"))


def measure_table_lines(report: dict, strongest: int = 3):
    """:func:`format_measure`'s lines, one at a time. ``report["frames"]`` may be an
    iterator (:func:`lipscript.compiler.measure_frames`): it is read once, and what the
    column widths need is kept per frame as a few numbers (arrays) and one short text,
    not the frames."""
    numbers, texts, labels, which = _measure_columns(report["frames"], strongest)
    count = len(texts)
    index_width = max(len(MEASURE_HEADER[0]), len(str(count - 1)) if count else 0)
    widths = [_column_width(h, numbers[h], f) for h, f in _MEASURE_NUMBERS]
    weights_width = max([len("weights")] + [len(t) for t in texts])
    label_widths = [max([len(h)] + [len(label[k]) for label in labels])
                    for k, h in enumerate(("phone", "word", "stress"))]
    cells = ([index_width] + widths[:4], [weights_width], widths[4:], [len("teeth")], label_widths)
    header = MEASURE_HEADER
    yield "  ".join([*(h.rjust(w) for h, w in zip(header[:5], cells[0])), header[5].ljust(weights_width),
                     *(h.rjust(w) for h, w in zip(header[6:16], cells[2] + cells[3])),
                     *(h.ljust(w) for h, w in zip(header[16:], label_widths))]).rstrip()
    # One template for every line: index, the lip figures, weights, jaw and tip, teeth,
    # then the labels (made once per keyframe).
    numeric = ["{:>%d%s}" % (w, f) for w, (_, f) in zip(widths, _MEASURE_NUMBERS)]
    line = "  ".join(["{:>%d}" % index_width, *numeric[:4], "{:<%d}" % weights_width,
                      *numeric[4:], "{:>5}", "{}"]).format
    names = ["  ".join(t.ljust(w) for t, w in zip(label, label_widths)) for label in labels]
    step = 2048  # formatted a slice at a time: the arrays are never all Python floats
    for first in range(0, count, step):
        rows = zip(range(first, min(first + step, count)), texts[first:first + step],
                   *(numbers[h][first:first + step].tolist() for h, _ in _MEASURE_NUMBERS),
                   numbers["teeth"][first:first + step].tolist(), which[first:first + step].tolist())
        for index, text, time, opening, width, protrusion, *trailing, teeth, label in rows:
            yield line(index, time, opening, width, protrusion, text, *trailing,
                       "yes" if teeth else "no", names[label]).rstrip()
    yield ""
    yield (f"{count_text(count, 'frame')} at {rate_text(_exact_rate(report['fps']))}, "
           f"{report['interpolation']} motion; lengths in cm, angles in degrees")


def _column_width(header: str, values, format: str) -> int:
    """The width of a numeric column: its header's, or its widest value's (a fixed-point
    number is longest at the column's largest or most negative value; NaN is 3 wide)."""
    import numpy as np

    finite = values[np.isfinite(values)]
    lengths = [len(f"{v:{format}}") for v in (finite.min(), finite.max())] if len(finite) else []
    return max([len(header), *lengths, *([3] if len(finite) < len(values) else [])])


def _measure_columns(frames, strongest: int) -> tuple:
    """What :func:`measure_table_lines` writes from: ({column: (F,) array}, the F weights
    texts, the (phone, word, stress) texts of each label, (F,) each frame's label index)."""
    import numpy as np

    keys = ("time", "opening", "width", "protrusion", "jaw", *_TABLE_HEAD)
    blocks = {k: [] for k in (*keys, "tip", "teeth", "label")}
    texts = []
    if hasattr(frames, "chunks"):  # measured a chunk at a time: arrays, not dicts
        for start, times, figures, weights in frames.chunks():
            texts += _strongest_texts(frames.names, weights, strongest)
            for key, values in zip(keys, (times, *(figures[k] for k in keys[1:]))):
                blocks[key].append(np.asarray(values, dtype=float))
            blocks["tip"].append(figures["tongue_tip"])
            blocks["teeth"].append(figures["teeth_visible"])
            blocks["label"].append(figures["keyframe"])
        labels = [*frames.labels, (None, None, None)]  # index -1: no keyframe
    else:
        found = {}
        for frame in frames:
            weights = sorted(((w, n) for n, w in frame["weights"].items()
                              if not n.startswith(("lip.", "tongue.")) and abs(w) >= 5e-4),
                             reverse=True)
            texts.append(" ".join(f"{n}={w:.2f}" for w, n in weights[:strongest]))
            for key in keys:
                blocks[key].append(np.array([frame[key]], dtype=float))
            blocks["tip"].append(np.array([frame["tongue_tip"]], dtype=float))
            blocks["teeth"].append(np.array([frame["teeth_visible"]]))
            label = (frame["phone"], frame["word"], frame["stress"])
            blocks["label"].append(np.array([found.setdefault(label, len(found))]))
        labels = list(found)
    joined = {k: np.concatenate(v) if v else np.zeros((0, 2) if k == "tip" else 0)
              for k, v in blocks.items()}
    numbers = {k: joined[k] for k in keys[:5]}
    numbers.update({header: joined[k] for k, header in _TABLE_HEAD.items()})
    numbers.update(tip_fwd=joined["tip"][:, 0], tip_up=joined["tip"][:, 1],
                   teeth=joined["teeth"].astype(bool))
    shown = [tuple("-" if v is None else str(v) for v in label) for label in labels]
    return numbers, texts, shown, joined["label"].astype(np.int64)


#: The head's measures in ``lipc measure``'s table (all of them are in the JSON): key ->
#: header; angles in degrees, the brow height in cm.
_TABLE_HEAD = {"head_pitch": "pitch", "head_yaw": "yaw", "head_roll": "roll",
               "gaze_yaw": "gaze.yaw", "gaze_pitch": "gaze.pitch", "brow": "brow"}


def _strongest_texts(names, weights, strongest: int) -> list:
    """Per row of (n, J) ``weights``: the ``strongest`` viseme weights (not the lip and
    tongue columns, |w| >= 5e-4) as ``name=w``, largest first (equal weights: the later
    name first), as :func:`measure_table_lines` writes them from a frame's dict."""
    import numpy as np

    columns = np.array([j for j, n in enumerate(names) if not n.startswith(("lip.", "tongue."))],
                       dtype=np.int64)
    if not len(columns) or not len(weights):
        return [""] * len(weights)
    chosen = np.asarray(weights)[:, columns]
    rank = np.argsort(np.argsort(np.array([names[j] for j in columns], dtype=object)))
    keep = np.abs(chosen) >= 5e-4
    order = np.lexsort((np.broadcast_to(-rank, chosen.shape), np.where(keep, -chosen, np.inf)))
    order = order[:, :strongest]
    rows = np.arange(len(chosen))[:, None]
    kept, values = keep[rows, order].tolist(), chosen[rows, order].tolist()
    labels = [names[j] for j in columns]
    return [" ".join(f"{labels[j]}={w:.2f}" for j, w, k in zip(js, ws, ks) if k)
            for js, ws, ks in zip(order.tolist(), values, kept)]


def write_measure_json(report: dict, out: TextIO) -> None:
    """Write ``report`` to ``out`` exactly as ``json.dumps(report, indent=2)`` would, the
    frames (``report["frames"]``, a list or an iterator) one at a time: an hours-long
    script's measurement is never one string in memory."""
    head = {k: v for k, v in report.items() if k != "frames"}
    text = json.dumps({**head, "frames": []}, indent=2)
    opening, _, closing = text.rpartition('"frames": []')
    out.write(opening + '"frames": [')
    first = True
    frames = report["frames"]
    for text in (_chunked_json(frames) if hasattr(frames, "chunks") else map(_frame_json, frames)):
        out.write(("\n" if first else ",\n") + text)
        first = False
    out.write(("" if first else "\n  ]") + ("]" if first else "") + closing + "\n")


def _chunked_json(frames):
    """:func:`_frame_json` of every frame of a chunked measurement, written from its
    arrays (the names' text made once)."""
    import numpy as np

    from .motion.measures import HEAD_MEASURES

    prefixes = [f"        {json.dumps(n)}: " for n in frames.names]
    labels = [_labels_json(label) for label in frames.labels] + [_labels_json((None,) * 3)]
    for start, times, figures, weights in frames.chunks():
        numbers = [times, figures["opening"], figures["width"], figures["protrusion"],
                   figures["jaw"], figures["tongue_tip"], *(figures[k] for k in HEAD_MEASURES)]
        if not all(np.isfinite(a).all() for a in [*numbers, weights]):
            for frame in frames.frame_dicts(start, times, figures, weights):
                yield _frame_json(frame)  # NaN or infinity: as the json module writes them
            continue
        time, opening, width, protrusion, jaw, tip, *heads = (a.tolist() for a in numbers)
        teeth, which = figures["teeth_visible"].tolist(), figures["keyframe"].tolist()
        for i, row in enumerate(weights.tolist()):
            head = (f'    {{\n      "index": {start + i},\n      "time": {time[i]!r},\n'
                    f'      "opening": {opening[i]!r},\n      "width": {width[i]!r},\n'
                    f'      "protrusion": {protrusion[i]!r},\n'
                    + "".join(f'      "{k}": {c[i]!r},\n' for k, c in zip(HEAD_MEASURES, heads))
                    + '      "weights": ')
            body = ("{\n" + ",\n".join([p + repr(w) for p, w in zip(prefixes, row)]) + "\n      }"
                    if row else "{}")
            forward, up = tip[i]
            tail = (f',\n      "jaw": {jaw[i]!r},\n      "tongue_tip": [\n        {forward!r},\n'
                    f'        {up!r}\n      ],\n      "teeth_visible": {json.dumps(teeth[i])},\n')
            yield head + body + tail + labels[which[i]] + "\n    }"


def _labels_json(label) -> str:
    """The ``phone``, ``word`` and ``stress`` members of a frame as :func:`_frame_json`
    writes them."""
    phone, word, stress = label
    return (f'      "phone": {json.dumps(phone)},\n      "word": {json.dumps(word)},\n'
            f'      "stress": {json.dumps(stress)}')


def _frame_json(frame: dict) -> str:
    """One frame as ``json.dumps`` with ``indent=2`` writes it at depth 2 (4 spaces)."""
    parts = []
    for key, value in frame.items():
        if isinstance(value, dict):
            if value:
                inner = ",\n".join(f"        {json.dumps(k)}: {_number_json(v)}"
                                   for k, v in value.items())
                text = "{\n" + inner + "\n      }"
            else:
                text = "{}"
        elif isinstance(value, list):
            inner = ",\n".join(f"        {_number_json(v)}" for v in value)
            text = "[\n" + inner + "\n      ]" if value else "[]"
        else:
            text = _number_json(value)
        parts.append(f"      {json.dumps(key)}: {text}")
    return "    {\n" + ",\n".join(parts) + "\n    }"


def _number_json(value) -> str:
    # float.__repr__ is what the json module writes for a finite float; anything else
    # (an int, a string, NaN) goes through the module itself.
    if type(value) is float and value - value == 0:
        return float.__repr__(value)
    return json.dumps(value)


def _exact_rate(fps: float) -> Fraction:
    return Fraction(fps).limit_denominator(1000)


# -- words: lipc text, lipc lexicon --------------------------------------------------------


def text_script(text: str, rate=None, lexicons=(), lang=None) -> tuple[str, object]:
    """The editable script of ``text`` (``lipc text``): (its text, the parsed words'
    Script). ``rate`` is ``@rate``'s value as text; ``lexicons`` user lexicon paths;
    ``lang`` the words' language (``@lang``: espeak-ng's phones and durations for it).
    Raises :class:`ScriptError` (filename ``<text>``) for words it cannot pronounce."""
    from pathlib import Path

    from .language import parse
    from .language.writer import phrase_lines

    lines = [f"@rate {rate}"] if rate is not None else []
    lines += [f"@lexicon {Path(p).resolve()}" for p in lexicons]
    lines += [f"@lang {lang}"] if lang is not None else []
    if text == "-":
        import sys

        text = sys.stdin.read()
    body = [line.replace('"', "") for line in text.splitlines() if line.strip()]
    if not body:
        from .diagnostics import Source

        raise ScriptError([Source("", "<text>").error(None, "no text: there are no words",
                                                     ('give the words, e.g. lipc text '
                                                      '"Hello, world." -o hello.lips',))])
    header_lines = len(lines)
    lines += [f'"{line}"' for line in body]
    try:
        script = parse("\n".join(lines) + "\n", filename="<text>")
    except ScriptError as error:
        raise ScriptError([_in_text(d, body, header_lines) for d in error.diagnostics], None,
                          [_in_text(w, body, header_lines) for w in error.warnings]) from None
    from dataclasses import replace

    script = replace(script, warnings=tuple(_in_text(w, body, header_lines)
                                            for w in script.warnings))
    shown = " ".join(body)
    header = [f"# {shown}" if len(shown) <= 90 else f"# {shown[:87]}...",
              *(_text_header(rate) if lang is None else _foreign_header(rate, lang)),
              # A fixed rate, as lipc say, align and import write: the exact period of
              # phones on a 10 ms grid would be 100 fps.
              f"@fps {SPEECH_DEFAULT_FPS}"]
    # From rest: the words' own timing starts with the first phone (and ends with a pause).
    from .options import SPEECH_REST

    lead_in = f"_({SPEECH_REST:g}) # at rest before the first word"
    return "\n".join(header + [lead_in] + phrase_lines(script)) + "\n", script


def _text_header(rate) -> list[str]:
    return ["# Written by lipc text: ARPAbet phonemes with their durations (s) from the "
            "duration model",
            f"# (Klatt's rules{'' if rate is None else f', @rate {rate}'}, on a 10 ms grid); "
            "`|` ends a word. Edit freely."]


def _foreign_header(rate, lang) -> list[str]:
    return [f"# Written by lipc text --lang {lang}: espeak-ng's phones (ARPAbet, else IPA "
            "between slashes) with its",
            f"# own durations (s{'' if rate is None else f', @rate {rate}'}, on a 10 ms grid); "
            "`|` ends a word. Edit freely."]


def _in_text(diagnostic, body: list[str], header_lines: int):
    """A diagnostic about the script ``lipc text`` made, moved onto the text as given
    (its line, without the quotes added around it)."""
    from dataclasses import replace

    from .diagnostics import Span

    span = diagnostic.span
    if span is None or span.line <= header_lines or diagnostic.filename != "<text>":
        return diagnostic
    line = span.line - header_lines
    moved = Span(line, max(1, span.column - 1), line - span.line + span.end_line,
                 max(1, span.end_column - 1))
    return replace(diagnostic, span=moved, source_line=body[line - 1])


def text_command(text: str, output, rate, lexicons, out: TextIO, err: TextIO,
                 lang=None) -> int:
    """``lipc text``: write the script of ``text`` to ``output`` (atomically), or to
    ``out`` when ``output`` is None or ``-``; ``lang`` the words' language."""
    from .atomic import refuse_input, write_atomically

    refuse_input(output, lexicons)   # before any work: never write over a --lexicon
    written, script = text_script(text, rate, lexicons, lang)
    if script.warnings:
        print("\n".join(w.render() for w in script.warnings), file=err)
    if output is None or str(output) == "-":
        out.write(written)
        return 0
    path = write_atomically(output, written.encode("utf-8"))
    words = sum(1 for t in script.tokens if type(t).__name__ == "WordBoundary")
    keyframes = len(plan(script).keyframes) + 1  # and the lead-in at rest
    print(f"{path}: {count_text(words, 'word')}, {count_text(keyframes, 'keyframe')}",
          file=err)
    return 0


def _pron_phones(text: str):
    """A script's ``@pron`` phones as written back (ARPAbet, IPA between slashes)."""
    from .speech.arpabet import Phone, parse_phones

    return tuple(Phone(t) if t.startswith("/") else parse_phones([t])[0] for t in text.split())


def lexicon_command(words, lexicons, script_path, as_json: bool, out: TextIO,
                    err: TextIO, lang=None) -> int:
    """``lipc lexicon``: every pronunciation of each word and where it came from (the
    script's ``@pron`` and ``@lexicon`` when ``script_path`` is given, then
    ``lexicons``, then the dictionary, then a guess; with ``lang`` not English, the
    ``@pron`` entries then espeak-ng's letter to sound for it). Exit 1 if a word has
    none."""
    from pathlib import Path

    from .errors import LipscriptError
    from .speech.explain import UnknownWord, explain
    from .speech.lexicon import Lexicon, LexiconError, Pronunciation, UserLexicon

    prons, loaded = {}, []
    try:
        if script_path is not None:
            script = load_checked(script_path)
            folder = Path(script_path).parent
            loaded += [UserLexicon.load(folder / p) for p in script.directives.lexicons]
            prons = {w: Pronunciation(_pron_phones(text), "@pron",
                                      f"{script_path}") for w, text in script.directives.prons}
            lang = lang or script.directives.lang
        loaded += [UserLexicon.load(p) for p in lexicons]
    except LexiconError as error:
        raise LipscriptError(str(error)) from None
    lexicon = Lexicon(prons, tuple(loaded))
    entries, status = [], 0
    for word in words:
        stem, variant = word, None
        if word.endswith(")") and "(" in word and word[:-1].rpartition("(")[2].isdigit():
            stem, _, digits = word[:-1].rpartition("(")
            variant = int(digits)
        try:
            found = explain(stem, lexicon, lang=lang)
        except UnknownWord as error:
            status = 1
            print(f"lipc lexicon: {error}", file=err)
            continue
        if variant is not None:
            chosen = [e for e in found if e.variant == variant]
            if not chosen:
                status = 1
                print(f"lipc lexicon: '{stem}' has {count_text(len(found), 'pronunciation')}: "
                      f"({variant}) is not one of them", file=err)
            found = chosen
        entries.extend(found)
    if as_json:
        print(json.dumps([e.to_json() for e in entries], indent=2), file=out)
        return status
    rows = []
    for e in entries:
        name = e.word if e.variant == 1 else f"{e.word}({e.variant})"
        where = e.source if e.origin is None else f"{e.source} ({e.origin})"
        rows.append((name, e.phonemes, where))
    if rows:
        widths = [max(len(r[c]) for r in rows) for c in range(2)]
        for name, phonemes, where in rows:
            print(f"{name:<{widths[0]}}  {phonemes:<{widths[1]}}  {where}", file=out)
    return status
