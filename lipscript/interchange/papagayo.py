"""Papagayo-NG projects (``.pgo``) and Moho switch data (``.dat``): Preston Blair shapes by
frame number.

``.pgo`` (Papagayo's LipsyncDoc.save): ``lipsync version 1``, the sound file, the frame
rate, the length in frames, the number of voices; per voice (indented by tabs) its name,
its text (``|`` for line breaks), its phrases; per phrase its text, start and end frame and
its words; per word ``TEXT START END COUNT`` and its phonemes, ``FRAME SHAPE`` each. Frames
count from 0 at time 0; a word's end frame is its last. A phoneme holds until the next one
in its word, or the word's end; between words the mouth rests.

``.dat`` (Moho's switch data, also Rhubarb's and Papagayo's Moho export): ``MohoSwitch1``,
then ``FRAME SHAPE`` lines; frames count from 1 (frame 1 is time 0), each shape holds until
the next line. It names no frame rate: :data:`DAT_DEFAULT_FPS` (Moho's and Rhubarb's
default), unless given.

Shapes are Preston Blair's (``visemes/maps/preston_blair.yaml``); a ``.dat`` may hold
Rhubarb's letters instead (Rhubarb's default dat export), and a ``.pgo`` made with
Papagayo-NG's CMU_39 set holds ARPAbet.
"""

from __future__ import annotations

import re
from fractions import Fraction
from math import floor

from ..diagnostics import Span
from ..language import load_table
from ..options import MAX_FPS
from .located import Problems, audio_warnings, read_text, shown
from .maps import arpabet_token, is_arpabet, load_shape_map
from .timing import Segment, Timing, Word, check_order, checked_events, known

PGO_FORMAT = "Papagayo-NG project"
DAT_FORMAT = "Moho switch data"
DAT_DEFAULT_FPS = Fraction(24)
#: A frame number or count: ASCII digits (``int`` would also take ``٣`` and ``1_000``),
#: at most 15 of them (frame 10^15 is far past any time an import holds, and ``int`` of
#: 4,300 digits or more fails).
_WHOLE = re.compile(r"[-+]?[0-9]{1,15}")


class _Lines:
    """A .pgo's lines, read in order with positioned errors."""

    def __init__(self, problems: Problems):
        self.problems = problems
        self.lines = problems.source.lines
        if self.lines and self.lines[-1] == "":
            self.lines = self.lines[:-1]
        self.number = 0
        self.failed = False

    def span(self, number=None) -> Span:
        number = number or self.number
        line = self.lines[number - 1] if 0 < number <= len(self.lines) else ""
        indent = len(line) - len(line.lstrip("\t "))
        return Span(number, indent + 1, number, max(len(line), indent + 1) + 1)

    def next(self, what: str) -> str | None:
        if self.failed:
            return None
        if self.number >= len(self.lines):
            self.failed = True
            last = len(self.lines)
            self.problems.error(self.span(last) if last else None,
                                f"the file ends where {what} should be (truncated?)")
            return None
        self.number += 1
        return self.lines[self.number - 1].strip()

    def integers(self, what: str, count: int, text=None):
        text = self.next(what) if text is None else text
        if text is None:
            return None
        fields = text.split()
        if len(fields) != count or not all(_WHOLE.fullmatch(f) for f in fields):
            self.failed = True
            self.problems.error(self.span(), f"expected {what}, found '{shown(text)}'",
                                *(("numbers have at most 15 digits",)
                                  if any(len(f) > 15 for f in fields) else ()))
            return None
        return [int(f) for f in fields]


def _shape_token(problems, label, span, sets):
    for name in sets:
        token = load_shape_map(name).token(label)
        if token is not None:
            return token
    if is_arpabet(label):
        return arpabet_token(label, load_table())
    shapes = load_shape_map(sets[0])
    problems.error(span, f"unknown mouth shape '{label}'{shapes.suggestions(label)}",
                   "Preston Blair's shapes are " + " ".join(shapes.labels))
    return None


def read_pgo(path) -> Timing:
    source = read_text(path)
    problems = Problems(source)
    lines = _Lines(problems)
    header = lines.next("the header 'lipsync version 1'")
    if header is not None and not header.startswith("lipsync version"):
        problems.error(lines.span(), f"not a Papagayo file: it starts with '{header}'",
                       "a .pgo file starts with 'lipsync version 1'")
        problems.raise_if_any()
    audio = lines.next("the sound file")
    fps_values = lines.integers("the frame rate", 1)
    lines.integers("the length in frames", 1)
    voice_count = lines.integers("the number of voices", 1)
    problems.raise_if_any()
    fps = Fraction(fps_values[0])
    if not 0 < fps <= MAX_FPS:
        problems.error(lines.span(lines.number - 2), f"the frame rate must be above 0 and at "
                       f"most {MAX_FPS}, found {fps}")
        problems.raise_if_any()
    voices = []
    for _ in range(voice_count[0]):
        voice = _read_voice(lines, fps)
        if voice is None:
            break
        voices.append(voice)
    problems.raise_if_any()
    spoken = [v for v in voices if v[1]]
    if not spoken:
        problems.error(None, "no voice has any phonemes")
        problems.raise_if_any()
    name, words, segments = spoken[0]
    check_order(problems, segments, "phoneme")
    segments = known(segments)
    problems.raise_if_any()
    details = [f"voice '{name}'"]
    if len(voices) > 1:
        details[0] += " (the first with phonemes; other voices: " + ", ".join(
            f"'{v[0]}'" for v in voices if v[0] != name) + ", not imported)"
    warnings = audio_warnings(source, lines.span(2), audio, "the sound file") if audio else ()
    return Timing(str(path), PGO_FORMAT, tuple(segments), tuple(words), fps=fps,
                  audio=audio or None, details=tuple(details), warnings=warnings)


def _read_voice(lines: _Lines, fps: Fraction):
    problems = lines.problems
    name = lines.next("a voice's name")
    lines.next(f"voice '{name}''s text")
    phrase_count = lines.integers(f"voice '{name}''s number of phrases", 1)
    if phrase_count is None:
        return None
    words, segments = [], []
    for _ in range(phrase_count[0]):
        lines.next("a phrase's text")
        lines.integers("the phrase's start frame", 1)
        lines.integers("the phrase's end frame", 1)
        word_count = lines.integers("the phrase's number of words", 1)
        if word_count is None:
            return None
        for _ in range(word_count[0]):
            text = lines.next("a word: TEXT START END PHONEMES")
            if text is None:
                return None
            fields = text.rsplit(None, 3)
            numbers = lines.integers("a word: TEXT START END PHONEMES", 3,
                                     " ".join(fields[1:]) if len(fields) == 4 else "")
            if numbers is None:
                return None
            start, last, count = numbers
            word_span = lines.span()
            if last < start:
                problems.error(word_span, f"word '{fields[0]}' ends (frame {last}) before it "
                               f"starts (frame {start})")
            index = len(words)
            word_end = Fraction(last + 1) / fps
            words.append(Word(fields[0], Fraction(start) / fps, word_end))
            phonemes = []
            for _ in range(count):
                line = lines.next(f"a phoneme of '{fields[0]}': FRAME SHAPE")
                if line is None:
                    return None
                parts = line.split()
                frame = lines.integers(f"a phoneme of '{fields[0]}': FRAME SHAPE", 1,
                                       parts[0] if len(parts) == 2 else line + " ?")
                if frame is None:
                    return None
                span = lines.span()
                if not start <= frame[0] <= last:
                    problems.error(span, f"phoneme at frame {frame[0]} lies outside its word "
                                   f"'{fields[0]}' (frames {start} to {last})")
                token = _shape_token(problems, parts[1], span, ("preston_blair",))
                phonemes.append((Fraction(frame[0]) / fps, token, parts[1], span))
            for k, (time, token, label, span) in enumerate(phonemes):
                end = phonemes[k + 1][0] if k + 1 < len(phonemes) else word_end
                if end > time:
                    segments.append(Segment(time, end, token, label, span, index))
    return name, words, segments


def read_dat(path, fps=None) -> Timing:
    source = read_text(path)
    problems = Problems(source)
    rate = Fraction(fps) if fps is not None else DAT_DEFAULT_FPS
    lines = source.lines
    first = next((n for n, line in enumerate(lines, 1) if line.strip()), None)
    if first is None or lines[first - 1].strip() != "MohoSwitch1":
        found = "nothing" if first is None else f"'{lines[first - 1].strip()}'"
        problems.error(None if first is None else Span(first, 1, first, len(lines[first - 1]) + 1),
                       f"not Moho switch data: the first line is {found}",
                       "a .dat file starts with the line MohoSwitch1")
        problems.raise_if_any()
    segments = []
    for number, line in enumerate(lines[first:], first + 1):
        if not line.strip():
            continue
        parts = line.split()
        span = Span(number, 1, number, len(line) + 1)
        if len(parts) != 2 or not re.fullmatch(r"[0-9]{1,15}", parts[0]) or int(parts[0]) < 1:
            problems.error(span, f"expected FRAME SHAPE (a frame number from 1 and a shape), "
                           f"found '{shown(line.strip())}'")
            continue
        token = _shape_token(problems, parts[1], span, ("preston_blair", "rhubarb"))
        segments.append(Segment(Fraction(int(parts[0]) - 1) / rate, None, token, parts[1], span))
    segments = checked_events(problems, segments, "switch", "switch lines", "a shape holds "
                              "until the next line: end with the rest shape at the last frame, "
                              "e.g. 25 rest")
    why = "given" if fps is not None else "Moho's default; .dat files name none"
    return Timing(str(path), DAT_FORMAT, tuple(segments), fps=rate,
                  details=(f"frame numbers at {rate} fps ({why})",))


def write_dat(cues: list, end: Fraction, fps: Fraction) -> str:
    """Moho switch data of ``cues`` at ``fps``: frame = 1 + ⌊fps · t⌋ (Rhubarb's rule), a cue
    that lands on the previous one's frame is dropped, then the rest shape at the end."""
    rest = load_shape_map("preston_blair").label_of("sil")
    lines, last = ["MohoSwitch1"], 0
    for cue in cues:
        frame = 1 + floor(fps * cue.start)
        if frame == last:
            continue
        lines.append(f"{frame} {cue.label}")
        last = frame
    frame = 1 + floor(fps * end)
    lines.append(f"{frame + 1 if frame == last else frame} {rest}")
    return "\n".join(lines) + "\n"
