"""Raw items -> a checked :class:`Script`: phonemes, states, durations and directives.

Every problem is collected as a diagnostic (nothing stops at the first), so a script's
errors are all reported in one run.
"""

from __future__ import annotations

import re
from dataclasses import replace
from fractions import Fraction
from pathlib import Path

from ..diagnostics import (Diagnostic, Source, Span, closest_names, cut, did_you_mean,
                           quote_choices)
from ..errors import LipscriptError
from ..options import (BLINKS, BROWS, GAZES, HEADS, INTERPOLATIONS, MAX_FPS, MAX_SIDE, MIN_SIDE, VIEWS, check_fps,
                       parse_rate)
from .ast import Directives, PoseToken, Script, WordBoundary
from .durations import DURATION_HINT, MAX_NUMBER_TEXT, DurationError, parse_duration
from .parser import RawBoundary, RawDirective, RawLabel, RawPose, RawWords
from .phonemes import REST_SYMBOL, STRESS_DIGIT, PhonemeTable, is_ipa_symbol
from .words import PendingWords, Pronouncer, build_lexicon, expand_words, parse_pron, read_string

_DIRECTIVE = re.compile(r"@(?P<name>\S*)(?P<gap>\s*)(?P<argument>.*?)\s*$")
_NUMBER = re.compile(r"^(?:[0-9]+(?:\.[0-9]+)?|\.[0-9]+)$")
_SIZE = re.compile(r"^([0-9]+)[xX]([0-9]+)$")
_INTERP = re.compile(r"^[A-Za-z][A-Za-z0-9_-]*$")

_DIRECTIVE_FORMS = {
    "fps": "@fps N (frames per second, e.g. @fps 30)",
    "default": "@default DURATION (e.g. @default 0.1 or @default 100ms)",
    "view": "@view " + "|".join(VIEWS),
    "size": "@size WxH (pixels, e.g. @size 640x480)",
    "face": "@face PATH (a face mesh, relative to the script)",
    "interp": "@interp " + "|".join(INTERPOLATIONS),
    "rate": "@rate R (the speaking rate of quoted words: a factor, @rate 1.2, or words per "
            "minute, @rate 160wpm)",
    "lexicon": "@lexicon PATH (a pronouncing dictionary in CMU format, relative to the script)",
    "pron": "@pron WORD = PHONEMES (ARPAbet, e.g. @pron lipscript = L IH1 P S K R IH2 P T)",
    "audio": "@audio PATH (the sound of the video: a WAV, FLAC, MP3... relative to the script)",
    "blink": "@blink " + "|".join(BLINKS) + " (whether the eyes blink; default on)",
    "head": "@head " + "|".join(HEADS) + " (whether the head moves with the speech; default natural)",
    "gaze": "@gaze " + "|".join(GAZES) + " (whether the eyes keep to the camera; default camera)",
    "brows": "@brows " + "|".join(BROWS) + " (whether the brows rise on accents; default on)",
    "lang": "@lang CODE (the language of quoted words, read by espeak-ng's rules for it: "
            "@lang fr; default English, the CMU dictionary)",
}
#: Directives that may be given more than once.
_REPEATABLE = ("lexicon", "pron")


def build_script(items, source: Source, table: PhonemeTable, folder: Path | None = None
                 ) -> tuple[Script, list[Diagnostic]]:
    """Check raw items; returns the script and the diagnostics found (empty if valid).

    ``folder`` is the script's folder: an ``@face`` mesh is looked up relative to it and
    must exist (None, for text that is not a file: not checked)."""
    diagnostics: list[Diagnostic] = []
    values: dict[str, object] = {}
    first_given: dict[str, int] = {}
    lexicon_paths: list = []   # (path text, span)
    prons: list = []           # (word, Pronunciation, span)
    tokens = []
    seen_pose = False
    pronouncer = None
    label = None  # (word, span, poses so far) of an open word label
    for item in items:
        if label is not None and not isinstance(item, RawPose):
            if not label[2]:
                diagnostics.append(source.error(
                    label[1], f"the word label '{label[0]}' has no phones",
                    ('write the word\'s poses after it, up to a \'|\': "hi": HH AY1 |',)))
            if not isinstance(item, RawBoundary):
                diagnostics.append(source.error(
                    label[1], f"the word label '{label[0]}' is not closed by a '|'",
                    ('end the labelled word\'s poses with \'|\': "hi": HH AY1 |',)))
            label = None
        if isinstance(item, RawDirective):
            _check_directive(item, source, seen_pose, values, first_given, diagnostics,
                             folder, lexicon_paths, prons)
        elif isinstance(item, RawBoundary):
            tokens.append(WordBoundary(Span.of_token(item.token)))
        elif isinstance(item, RawLabel):
            label = _check_label(item, source, diagnostics)
            seen_pose = True
        elif isinstance(item, RawWords):
            if pronouncer is None:
                lexicon, problems = build_lexicon(prons, lexicon_paths, source, folder)
                diagnostics.extend(problems)
                pronouncer = Pronouncer(lexicon, source, lang=values.get("lang"), table=table)
            tokens.append(_check_words(item, source, pronouncer, diagnostics))
            seen_pose = True
        else:
            pose = _check_pose(item, source, table, seen_pose, diagnostics)
            seen_pose = True
            if pose is not None and label is not None and pose.symbol != REST_SYMBOL:
                pose = replace(pose, word=label[0])
                label[2].append(pose)
            if pose is not None:
                tokens.append(pose)
    if label is not None:
        diagnostics.append(source.error(
            label[1], f"the word label '{label[0]}' is not closed by a '|'",
            ('end the labelled word\'s poses with \'|\': "hi": HH AY1 |',)))
    warnings: list[Diagnostic] = []
    if pronouncer is not None:
        diagnostics.extend(pronouncer.problems)
        warnings = pronouncer.warnings
        tokens, problems = expand_words(tokens, source, table, values.get("rate"))
        diagnostics.extend(problems)
    elif lexicon_paths:
        # A lexicon's own errors are reported whether or not a string uses it.
        _, problems = build_lexicon((), lexicon_paths, source, folder)
        diagnostics.extend(problems)
    values["lexicons"] = tuple(path for path, _ in lexicon_paths)
    values["prons"] = tuple((word, pron.text) for word, pron, _ in prons)
    script = Script(tuple(tokens), Directives(**values), source.filename, source.text,
                    tuple(warnings))
    return script, diagnostics


def _check_label(raw: RawLabel, source: Source, diagnostics: list[Diagnostic]):
    """A word label ``"hello":``: [word, span, poses]; an empty one is an error (and
    labels nothing)."""
    span = Span.of_token(raw.token)
    word = str(raw.token)[1:-2].strip()
    if not word:
        diagnostics.append(source.error(span, "an empty word label",
                                        ('write the word in the quotes: "hello": HH AH0 L OW1 |',)))
    return [word or None, span, []]


def _check_words(raw: RawWords, source: Source, pronouncer: Pronouncer,
                 diagnostics: list[Diagnostic]) -> PendingWords:
    """A string: its pieces read and pronounced (timing comes once the whole script is
    read: phrases run across strings)."""
    token = raw.string
    span = Span.of_token(token)
    duration = None
    if raw.duration is not None:
        try:
            duration = parse_duration(str(raw.duration)[1:-1])
        except DurationError as error:
            diagnostics.append(source.error(Span.of_token(raw.duration), str(error),
                                            (DURATION_HINT,)))
        span = Span(span.line, span.column, raw.duration.end_line, raw.duration.end_column)
    pending = PendingWords(token, duration, span)
    pieces, problems = read_string(token, source)
    diagnostics.extend(problems)
    pending.ok = not problems and (raw.duration is None or duration is not None)
    if not pieces and not problems:
        diagnostics.append(source.error(span, "an empty string: there are no words in it",
                                        ('write words in the quotes, "hello world"',)))
        pending.ok = False
    if duration is not None and any(getattr(p, "duration", None) for p in pieces):
        diagnostics.append(source.error(
            Span.of_token(raw.duration), "a timed string cannot also time its words",
            ("time the whole string, \"hello world\"(0.8), or its words, "
             "\"hello(0.3) world(0.5)\"",)))
        pending.ok = False
    pronouncer.prepare(pieces)
    for piece in pieces:
        if hasattr(piece, "text"):
            spoken = pronouncer.spoken(piece)
            if spoken is None:
                pending.ok = False
                continue
            pending.spoken.append(spoken)
        else:
            pending.spoken.append(piece)
    pending.pieces = pieces
    return pending


# -- pose tokens ---------------------------------------------------------------------------


def _check_pose(raw: RawPose, source: Source, table: PhonemeTable, has_previous: bool,
                diagnostics: list[Diagnostic]) -> PoseToken | None:
    symbol = str(raw.symbol)
    symbol_span = Span.of_token(raw.symbol)
    ok = True
    phoneme = table.get(symbol)
    if phoneme is None:
        ok = False
        hints = list(did_you_mean(table.closest(symbol)))
        stressed = STRESS_DIGIT.match(symbol)
        if stressed and stressed.group(1) in table:
            hints.insert(0, "stress digits 0, 1, 2 may follow vowels only")
        what = "phoneme"
        if is_ipa_symbol(symbol):
            what = "IPA phone"
            problem = table.ipa_problem(symbol)
            hints = ([problem] if problem else []) + hints
        diagnostics.append(source.error(symbol_span, f"unknown {what} '{cut(symbol)}'", hints))

    state = None
    if raw.state is not None:
        state_span = Span.of_token(raw.state)
        state = str(raw.state)[1:]
        plosives = quote_choices(table.plosives(), "and")
        if state not in ("start", "end"):
            ok = False
            diagnostics.append(source.error(
                state_span, f"unknown state '.{state}'",
                (f"the states are .start and .end, and only the plosives {plosives} have them",),
            ))
        elif raw.transition is not None:
            ok = False
            diagnostics.append(source.error(
                state_span, f"a transition keyframe cannot have a state: '{symbol}~.{state}'",
                (f"write '{symbol}~' for a pose on the way to '{symbol}', or "
                 f"'{symbol}.{state}' for the state itself",),
            ))
        elif phoneme is not None and not phoneme.plosive:
            ok = False
            diagnostics.append(source.error(
                state_span, f"'.{state}' on '{symbol}', which is not a plosive",
                (f"only the plosives {plosives} have .start and .end states",),
            ))

    duration = None
    if raw.duration is not None:
        try:
            duration = parse_duration(str(raw.duration)[1:-1])
        except DurationError as error:
            ok = False
            diagnostics.append(source.error(Span.of_token(raw.duration), str(error),
                                            (DURATION_HINT,)))

    text = "".join(str(part) for part in (raw.symbol, raw.transition, raw.state, raw.duration)
                   if part is not None)
    last = next(p for p in (raw.duration, raw.state, raw.transition, raw.symbol)
                if p is not None)
    span = Span(raw.symbol.line, raw.symbol.column, last.end_line, last.end_column)
    if raw.transition is not None and not has_previous:
        ok = False
        diagnostics.append(source.error(
            span, f"transition '{text}' has no keyframe before it",
            (f"a transition pose lies between the previous keyframe and '{symbol}'; "
             "put a pose before it",),
        ))
    if not ok:
        return None
    if state is None and not raw.transition and phoneme.pose_state is not None:
        state = phoneme.pose_state   # /β/: PP's release pose, the lips nearly closed
    return PoseToken(text, symbol, phoneme, raw.transition is not None, state, duration, span)


# -- directives ----------------------------------------------------------------------------


def _check_directive(raw: RawDirective, source: Source, seen_pose: bool, values: dict,
                     first_given: dict, diagnostics: list[Diagnostic],
                     folder: Path | None = None, lexicon_paths: list | None = None,
                     prons: list | None = None) -> None:
    token = raw.token
    match = _DIRECTIVE.match(str(token))
    name, argument = match.group("name"), match.group("argument")
    name_span = Span(token.line, token.column, token.line, token.column + 1 + len(name))
    argument_column = token.column + match.start("argument")
    argument_span = Span(token.line, argument_column, token.line,
                         argument_column + len(argument))
    if name not in _DIRECTIVE_FORMS:
        if not name:
            message = "missing directive name after '@'"
            hints = ()
        else:
            message = f"unknown directive '@{name}'"
            hints = did_you_mean(
                ["@" + n for n in _close_directive_names(name)]
            )
        hints = (*hints, "directives are " + ", ".join("@" + n for n in _DIRECTIVE_FORMS))
        diagnostics.append(source.error(name_span, message, hints))
        return
    if seen_pose:
        diagnostics.append(source.error(
            name_span, f"directive '@{name}' after the first pose",
            ("directives go at the top of the script, before any pose",),
        ))
    if name in first_given and name not in _REPEATABLE:
        diagnostics.append(source.error(
            name_span, f"repeated directive '@{name}'",
            (f"'@{name}' was first given on line {first_given[name]}",),
        ))
        return
    first_given.setdefault(name, token.line)
    form_hint = f"write {_DIRECTIVE_FORMS[name]}"
    if not argument:
        diagnostics.append(source.error(name_span, f"'@{name}' needs a value", (form_hint,)))
        return
    if name == "lexicon":
        if lexicon_paths is not None:
            lexicon_paths.append((argument, argument_span))
        return
    if name == "pron":
        entry, problems = parse_pron(argument, token.line, argument_column, source)
        diagnostics.extend(problems)
        if entry is not None and prons is not None:
            word, pronunciation = entry
            earlier = next((s for w, _, s in prons if w == word), None)
            if earlier is not None:
                diagnostics.append(source.error(
                    argument_span, f"repeated '@pron {word}'",
                    (f"'{word}' was given its pronunciation on line {earlier.line}",)))
            else:
                prons.append((word, pronunciation, argument_span))
        return
    try:
        values[name] = _DIRECTIVE_VALUES[name](argument)
    except ValueError as error:
        diagnostics.append(source.error(argument_span, str(error), (form_hint,)))
        return
    if name == "face" and folder is not None:
        problem = _missing_face(argument, folder)
        if problem is not None:
            diagnostics.append(source.error(argument_span, *problem))
    if name == "audio" and folder is not None:
        problem = _missing_audio(argument, folder)
        if problem is not None:
            diagnostics.append(source.error(argument_span, *problem))


def _close_directive_names(name: str) -> list[str]:
    return closest_names(name.lower(), _DIRECTIVE_FORMS, most=2, cutoff=0.5)


def _cut(argument: str) -> str:
    """A directive's argument for a message: cut to its first 12 characters when longer
    than a number may be (a 5,000-digit number is not echoed)."""
    return argument if len(argument) <= MAX_NUMBER_TEXT else argument[:12] + "..."


def _fps_value(argument: str) -> Fraction:
    # The one frame-rate reader and bound (options.check_fps); a script writes decimals.
    try:
        if len(argument) > MAX_NUMBER_TEXT or not _NUMBER.match(argument):
            raise LipscriptError(argument)
        return check_fps(argument)
    except LipscriptError:
        raise ValueError(f"invalid frame rate '{_cut(argument)}': a number above 0 and up to "
                         f"{MAX_FPS} is needed") from None


def _default_value(argument: str) -> Fraction:
    try:
        return parse_duration(argument)
    except DurationError as error:
        raise ValueError(f"{error} in '@default'") from None


def _view_value(argument: str) -> str:
    if argument not in VIEWS:
        raise ValueError(f"unknown view '{argument}': the views are {quote_choices(VIEWS)}")
    return argument


def _size_value(argument: str) -> tuple[int, int]:
    match = _SIZE.match(argument) if len(argument) <= MAX_NUMBER_TEXT else None
    if not match or not all(MIN_SIDE <= int(g) <= MAX_SIDE for g in match.groups()):
        raise ValueError(f"invalid size '{_cut(argument)}': WIDTHxHEIGHT in pixels, each from "
                         f"{MIN_SIDE} to {MAX_SIDE}, is needed")
    return int(match.group(1)), int(match.group(2))


def _face_value(argument: str) -> str:
    return argument


def _missing_face(argument: str, folder: Path):
    """(message, hints) when the ``@face`` mesh is not a file, else None."""
    path = folder / argument
    if path.is_file():
        return None
    if path.is_dir():
        return (f"face mesh '{argument}' is a folder, not a mesh file",
                ("@face names a mesh file (.obj, .ply or .glb) with its YAML sidecar",))
    return (f"face mesh '{argument}' not found",
            (f"@face is relative to the script's folder: there is no file {path}",))


def _missing_audio(argument: str, folder: Path):
    """(message, hints) when the ``@audio`` file is not a non-empty file or its WAV header
    declares what no sound has (0 channels, a rate of 0 Hz: read in-process, 64 KiB at
    most), else None (its sound is decoded when the video is made)."""
    path = folder / argument
    if path.is_file() and path.stat().st_size > 0:
        from ..audio import wav_header_problem

        try:
            problem = wav_header_problem(path)
        except OSError:  # unreadable: said by the reader that decodes it
            return None
        if problem is None or problem.startswith("not a WAV file"):  # ffmpeg may read it
            return None
        return (f"audio file '{argument}': {problem}",
                ("@audio names a sound file: WAV, FLAC, MP3, Ogg, M4A or a video with sound",))
    if path.is_file():
        return (f"audio file '{argument}' is empty (0 bytes)",
                ("@audio names a sound file: WAV, FLAC, MP3, Ogg, M4A or a video with sound",))
    if path.is_dir():
        return (f"audio file '{argument}' is a folder, not a sound file",
                ("@audio names a sound file: WAV, FLAC, MP3, Ogg, M4A or a video with sound",))
    return (f"audio file '{argument}' not found",
            (f"@audio is relative to the script's folder: there is no file {path}",))


def _interp_value(argument: str) -> str:
    if not _INTERP.match(argument):
        raise ValueError(f"invalid interpolation name '{argument}'")
    if argument not in INTERPOLATIONS:
        raise ValueError(f"unknown interpolation '{argument}': the interpolations are "
                         f"{quote_choices(INTERPOLATIONS)}")
    return argument


def _blink_value(argument: str) -> str:
    if argument not in BLINKS:
        raise ValueError(f"unknown blink setting '{argument}': it is {quote_choices(BLINKS)}")
    return argument


def _choice_value(what: str, choices: tuple):
    """The check of a directive whose argument is one of ``choices``."""

    def check(argument: str) -> str:
        if argument not in choices:
            raise ValueError(f"unknown {what} setting '{argument}': it is {quote_choices(choices)}")
        return argument

    return check


def _rate_value(argument: str):
    if len(argument) > MAX_NUMBER_TEXT:
        raise ValueError(f"invalid rate '{argument[:12]}...': too long a number "
                         f"({len(argument):,} characters; at most {MAX_NUMBER_TEXT})")
    try:
        return parse_rate(argument)
    except LipscriptError as error:
        raise ValueError(str(error)) from None


def _lang_value(text: str) -> str:
    """``@lang CODE``: a language code as espeak-ng names its voices (``fr``, ``pt-br``,
    ``cmn``); whether espeak-ng has it is checked where a word needs it."""
    code = text.strip()
    if not re.fullmatch(r"[A-Za-z]{2,3}(?:-[A-Za-z0-9]+)*", code):
        raise ValueError(f"'{_cut(code)}' is not a language code (fr, de, pt-br, cmn, ...)")
    return code.lower()


_DIRECTIVE_VALUES = {
    "lang": _lang_value,
    "rate": _rate_value,
    "fps": _fps_value,
    "default": _default_value,
    "view": _view_value,
    "size": _size_value,
    "face": _face_value,
    "audio": str,
    "interp": _interp_value,
    "blink": _blink_value,
    "head": _choice_value("head", HEADS),
    "gaze": _choice_value("gaze", GAZES),
    "brows": _choice_value("brows", BROWS),
}
