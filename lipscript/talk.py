"""Talking from text and to recordings: ``lipc say``, ``lipc align`` and ``lipc sync``.

- :func:`say_script`: text -> espeak-ng speech (:mod:`lipscript.speech.synth`) -> a script
  whose phones are the synthesiser's, at the times it spoke them, with ``@audio`` naming
  the speech's WAV;
- :func:`align_script`: a recording and its transcript -> PocketSphinx's forced alignment
  (:mod:`lipscript.speech.align`) -> a script of the transcript's phones at the times the
  recording has them, with ``@audio`` naming the recording.

Both go through the importers' data model (:class:`lipscript.interchange.timing.Timing`) to
readable ``.lips`` text, so the result is an ordinary script: diagnostics, ``lipc plan``,
goldens and every output apply, and the compiler muxes the sound (``@audio``). Pauses
shorter than a frame are merged into the phone before them (no keyframe would show them),
and a phone that repeats the one before it in the same word is one phone.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

from .errors import LipscriptError, ScriptError
from .options import SPEECH_DEFAULT_FPS, SPEECH_REST, check_fps

#: The frame rate of a generated script unless one is asked for (the common video rate).
DEFAULT_FPS = Fraction(SPEECH_DEFAULT_FPS)


@dataclass(frozen=True)
class Talk:
    """A generated script: its ``.lips`` ``text``, the parsed ``script``, and the timing
    ``source`` (a :class:`~lipscript.speech.synth.Speech` or an
    :class:`~lipscript.speech.align.Alignment`)."""

    text: str
    script: object
    source: object
    #: Diagnostics that are not errors, rendered (a transcript word's guessed
    #: pronunciation).
    warnings: tuple = ()
    #: The sound the script's times are on (its ``@audio``), where the command chose it:
    #: ``lipc sync``'s recording after a lead-in of silence (:func:`align_script`).
    sound: Path | None = None


# -- the transcript ----------------------------------------------------------------------


def transcript_words(text: str, filename: str = "<text>", warnings: list | None = None,
                     spans: list | None = None) -> tuple[tuple[str, tuple], ...]:
    """The words of a transcript as spoken: ((word as written, (ARPAbet phones...)), ...),
    read and pronounced as a script's quoted words are (numbers and abbreviations spelled
    out, the CMU dictionary, then the letter-to-sound guess). Each line of ``text`` is read
    as one string, so a :class:`ScriptError` names the line (``filename``:LINE:COL, the
    column counted from the quote). ``warnings``, a list, receives the rendered warnings
    (guessed pronunciations); ``spans``, a list, each word's
    :class:`~lipscript.diagnostics.Span` in ``text`` (the words a number is spelled out
    as share its span)."""
    from .diagnostics import Span
    from .language import parse
    from .language.ast import WordBoundary

    lines = [line.replace('"', "'") for line in text.splitlines()]
    if not any(line.strip() for line in lines):
        raise LipscriptError(f"{filename}: error: the transcript has no words\n"
                             "  hint: give the words spoken in the recording, --text \"...\" "
                             "or --text-file FILE")
    source = "\n".join(f'"{line}"' if line.strip() else "" for line in lines) + "\n"
    script = parse(source, filename=filename)
    if warnings is not None:
        warnings.extend(w.render() for w in script.warnings)
    words, phones, written = [], [], None
    for token in script.tokens:
        if isinstance(token, WordBoundary):
            if phones:
                words.append((written, tuple(phones)))
                if spans is not None:  # the column counted from the line, not the quote
                    span = token.span
                    spans.append(Span(span.line, span.column - 1, span.end_line,
                                      span.end_column - 1))
            phones = []
        elif token.symbol != "_" and token.state != "end":
            phones.append(token.symbol)
            written = token.word
    return tuple(words)


def transcript_variants(words) -> tuple[tuple[tuple[str, ...], ...], ...]:
    """For each of ``words`` (:func:`transcript_words`), the dictionary's other
    pronunciations of it (ARPAbet with stress, as its phones are written): the weak forms
    the aligner may find instead ("to" T UW1 as T IH0 or T AH0, "the" DH AH0 as DH IY0,
    "a" AH0 as EY1). Only where the word was given the dictionary's first pronunciation:
    a pinned, guessed or spelled-out word keeps its own."""
    from .speech.lexicon import cmudict

    dictionary = cmudict()
    found = []
    for written, phones in words:
        key = (written or "").strip(".,;:!?\"'()").lower()
        variants = [tuple(str(p) for p in v) for v in dictionary.variants(key)] if key else []
        found.append(tuple(variants[1:]) if variants and variants[0] == tuple(phones)
                     else ())
    return tuple(found)


# -- timing -> script --------------------------------------------------------------------


def _segments(phones, fps: Fraction):
    """Timing segments of (start s, end s, token, label, word index or None) phones: pauses
    shorter than a frame merged into the phone before them (or the one after, at the
    start), the first phone starting at 0 when the speech starts within a frame."""
    from .interchange.timing import Segment

    frame = 1 / Fraction(fps)
    kept = []
    for start, end, token, label, word in phones:
        start, end = Fraction(start), Fraction(end)
        if end <= start:
            continue
        pause = token == "_"
        if pause and end - start < frame and kept:
            kept[-1][1] = end
            continue
        if kept and kept[-1][2] == "_" and kept[-1][1] - kept[-1][0] < frame:
            # A short pause first: the phone after it takes its time.
            start = kept.pop()[0]
        kept.append([start, end, token, label, word])
    if kept and kept[0][0] < frame:
        kept[0][0] = Fraction(0)
    return tuple(Segment(start, end, token, label, None, word)
                 for start, end, token, label, word in kept)


def _millis(seconds: float) -> Fraction:
    """A time in seconds as an exact fraction on the millisecond grid (the synthesiser's
    events and the aligner's 10 ms frames both lie on it)."""
    return Fraction(round(seconds * 1000), 1000)


def _talk(timing, fps, output_name, source, by: str, asked: bool = True) -> Talk:
    from .interchange.timing import lips_text
    from .language import parse

    text = lips_text(timing, fps=fps, output_name=output_name, labels=True)
    # lips_text's first line names the importer; these scripts were made by another command,
    # and their frame rate is the one asked for or the default of generated scripts.
    _, _, rest = text.partition("\n")
    text = f"# {output_name or 'Script'}: {timing.format}, by {by}.\n" + rest
    if not asked:
        text = text.replace("(given on the command line)", "(the default; --fps sets another)",
                            1)
    return Talk(text, parse(text, filename=timing.filename), source)


def _audio_reference(audio: Path, script_path) -> str:
    """The ``@audio`` path as the script at ``script_path`` must write it: relative to its
    folder where possible."""
    if script_path is None:
        return str(Path(audio).resolve())
    try:
        return Path(os.path.relpath(Path(audio).resolve(),
                                    Path(script_path).resolve().parent)).as_posix()
    except ValueError:  # another drive
        return str(Path(audio).resolve())


# -- say ---------------------------------------------------------------------------------


#: The rest before the first sound and after the last of a ``lipc say`` video, s: longer
#: than any phone's reach (anticipation at most 0.26 s, carry-over 0.12 s, the closure's
#: ramps 0.08 s and 0.05 s; visemes/coarticulation.yaml), so that the first and last frames
#: are the rest pose and the lips leave it and come back to it over the phones' own ramps.
LEAD_IN = SPEECH_REST
LEAD_OUT = SPEECH_REST
#: The closure of a stop that starts the speech (its silence runs into the lead-in): the
#: lips close this long before the burst, s.
INITIAL_CLOSURE = 0.08
#: The closure's ramp brings the lips within 0.3 mm of closed about this long before its
#: stage starts, s: a closure that starts this little after the frame showing its
#: silence's midpoint is still seen closed there, and is not moved earlier.
FRAME_SLACK = 0.008
#: The shortest stage a moved boundary leaves a phone, s.
SHORTEST_STAGE = 0.01


def speak(text: str, voice=None, rate=None):
    """espeak-ng's :class:`~lipscript.speech.synth.Speech` of ``text`` (the same samples
    every time: :func:`lipscript.speech.synth.synthesize`), from rest to rest: with
    :data:`LEAD_IN` s of silence before it and :data:`LEAD_OUT` s after it
    (:func:`at_rest`)."""
    from .speech.synth import DEFAULT_VOICE, DEFAULT_WPM, synthesize

    return at_rest(synthesize(text, voice or DEFAULT_VOICE, rate or DEFAULT_WPM))


def at_rest(speech, lead_in: float = LEAD_IN, lead_out: float = LEAD_OUT):
    """``speech`` with ``lead_in`` s of silence (a pause) before its first sound and
    ``lead_out`` s after its end: samples padded, every time shifted. The sound and the
    phones move together, so the video made of it stays in sync with its sound."""
    from dataclasses import replace

    import numpy as np

    from .speech.synth import SpokenPhone, SpokenWord

    rate = speech.sample_rate
    before, after = int(round(lead_in * rate)), int(round(lead_out * rate))
    shift = before / rate
    samples = np.concatenate([np.zeros(before, speech.samples.dtype), speech.samples,
                              np.zeros(after, speech.samples.dtype)])
    phones = [SpokenPhone(p.phone, p.ipa, p.start + shift, p.end + shift, p.word)
              for p in speech.phones]
    first = phones[0].start if phones else shift
    phones.insert(0, SpokenPhone(None, "", 0.0, first, None))
    end = len(samples) / rate
    if phones[-1].phone is None:
        last = phones.pop()
        phones.append(SpokenPhone(None, last.ipa, last.start, end, None))
    else:
        phones.append(SpokenPhone(None, "", phones[-1].end, end, None))
    words = tuple(SpokenWord(w.text, w.start + shift, w.end + shift) for w in speech.words)
    return replace(speech, samples=samples, phones=tuple(p for p in phones if p.end > p.start),
                   words=words)


def _closures_on_the_sound(speech, fps) -> list:
    """The phones of ``speech`` as (start s, end s, token, label, word) with each stop's
    closure on its silence and each /m/'s end at its murmur's
    (:mod:`lipscript.speech.closures`):

    - /p/ and /b/: ``P.start`` from the silence's onset to the burst, ``P.end`` from the
      burst to the next phone; the phone before ends at the onset. Where the frame that
      shows the silence's midpoint (``fps``) comes before the onset (by more than
      :data:`FRAME_SLACK`), the closure starts at that frame, so the video shows it
      closed. A stop after a pause closes :data:`INITIAL_CLOSURE` before its burst.
    - /t d k g/: the phone starts at its silence's onset (the tongue's closure), the phone
      before ends there.
    - /m/ before a sound the lips open for: ``M.start`` until the murmur's end, where the
      next phone starts, so the lips open as the murmur ends (one closed stage: the
      release pose of a plosive has no place in a nasal); before a pause, ``M.start``
      over the whole phone.
    """
    import math

    from .speech.closures import BILABIAL_STOPS, band_level, closures, murmurs

    level = band_level(speech.samples, speech.sample_rate)
    rows = [[p.start, p.end, "_" if p.phone is None else p.phone.text, p.ipa or "pause",
             p.word, None] for p in speech.phones]   # the last: the stage of a split stop
    frame = 1.0 / float(fps)
    for found in closures(speech, level=level):
        index = found.phone
        row, before = rows[index], rows[index - 1] if index else None
        onset = found.onset
        if onset is None:
            onset = found.burst - INITIAL_CLOSURE
        floor = (max(before[0], before[5] or 0.0) if before is not None else 0.0) \
            + SHORTEST_STAGE  # after the phone before's start, or its burst
        bilabial = found.symbol in BILABIAL_STOPS
        if bilabial:
            shown = math.floor(0.5 * (onset + found.burst) / frame + 1e-9) * frame
            onset = min(onset, shown + FRAME_SLACK)
        onset = max(onset, floor)
        if before is None or onset >= found.burst - 0.5 * SHORTEST_STAGE:
            continue
        before[1] = row[0] = onset
        if bilabial and row[1] - found.burst >= SHORTEST_STAGE:
            row[5] = found.burst
        elif bilabial:
            row[2] += ".start"
    for found in murmurs(speech, level=level):
        row, after = rows[found.phone], rows[found.phone + 1]
        end = min(max(found.end, row[0] + SHORTEST_STAGE), after[1] - SHORTEST_STAGE)
        row[1] = after[0] = end
        row[2] += ".start"
    for row, after in zip(rows, rows[1:]):
        if row[2] == "M" and after[2] == "_":   # closed into the pause: no release pose
            row[2] += ".start"
    phones = []
    for start, end, token, label, word, burst in rows:
        if burst is None:
            phones.append((_millis(start), _millis(end), token, label, word))
        else:
            phones.append((_millis(start), _millis(burst), token + ".start", label, word))
            phones.append((_millis(burst), _millis(end), token + ".end", label, word))
    return phones


def say_script(speech, audio_path, fps=None, script_path=None, on_the_sound: bool = True
               ) -> Talk:
    """The script of synthesised ``speech`` whose WAV is (or will be) at ``audio_path``;
    ``script_path``: where the script will be written (its ``@audio`` is relative to it).
    Each stop's closure is put on its silence in the sound and each /m/ ends with its
    murmur (:func:`_closures_on_the_sound`); ``on_the_sound=False`` keeps the
    synthesiser's phoneme events as they are (``benchmarks/sync.py``'s baseline)."""
    from .interchange.timing import Timing, Word

    asked = fps is not None
    fps = check_fps(fps) if fps is not None else DEFAULT_FPS
    phones = (_closures_on_the_sound(speech, fps) if on_the_sound else
              [(_millis(p.start), _millis(p.end), "_" if p.phone is None else p.phone.text,
                p.ipa or "pause", p.word) for p in speech.phones])
    words = tuple(Word(w.text, _millis(w.start), _millis(w.end)) for w in speech.words)
    timing = Timing(
        filename=str(script_path) if script_path else "<say>",
        format=f"espeak-ng speech (voice {speech.voice}, {speech.rate} words per minute)",
        segments=_segments(phones, fps), words=words, fps=fps,
        audio=_audio_reference(audio_path, script_path),
        details=(f"Text: {_shown(' '.join(speech.text.split()))}",
                 "Phones and times are the synthesiser's own (its phoneme events); each "
                 "stop's closure and each m's end are on the sound (its 1-8 kHz silences)."))
    return _talk(timing, fps, Path(script_path).name if script_path else None, speech,
                 "lipc say", asked)


def _shown(text: str, most: int = 80) -> str:
    return text if len(text) <= most else text[:most - 3] + "..."


# -- align -------------------------------------------------------------------------------


@dataclass(frozen=True)
class TranscriptText:
    """A transcript as given, for messages that point into it: its ``text``, its ``name``
    (a file or ``<text>``) and each word's :class:`~lipscript.diagnostics.Span`
    (:func:`transcript_words`'s ``spans``)."""

    text: str
    name: str
    spans: tuple


def aligned(samples, words, name: str, check_words: bool = True,
            transcript: TranscriptText | None = None, energies=None, warnings=None):
    """PocketSphinx's :class:`~lipscript.speech.align.Alignment` of ``words`` (from
    :func:`transcript_words`) in ``samples`` ((n,) float32 or int16 at 16 kHz) from the
    recording ``name``, checked: a transcript that does not match is an
    :class:`~lipscript.speech.align.AlignmentError` that names the time in the recording
    (``name``:SECONDS) and, given the ``transcript``, the word's line and column in it
    (``check_words=False`` leaves out the check of its words and pauses against a free
    decoding as any phones, and never refuses: a transcript with no path through a
    recording aligned whole has the words the recording says aligned and the rest spread
    over what is left, a warning naming them (:func:`~lipscript.speech.align.spread_rest`;
    in a long recording's chunks it is still an error); ``energies``: see
    :meth:`~lipscript.speech.align.Aligner.align`). Each word may
    be any of its dictionary pronunciations (:func:`transcript_variants`); the alignment
    returned is as the script shows it (:func:`~lipscript.speech.align.shown`: no pause
    under 150 ms, a stop's closure its own). ``warnings``, a list, receives the places
    where the evidence is weak (:class:`~lipscript.speech.align.Unmatched`: the check's
    warnings, :meth:`~lipscript.speech.align.Aligner.check`)."""
    from .speech.align import (AlignmentError, Mismatch, Unmatched, aligner, on_the_sound,
                               shown, spread_rest)

    engine = aligner()
    duration = len(samples) / 16000
    try:
        extra = {} if energies is None else {"energies": energies}   # any aligner
        alignment = engine.align(samples, words, variants=transcript_variants(words), **extra)
    except Mismatch as mismatch:
        if check_words or mismatch.partial is None:
            raise AlignmentError(_mismatch_message(name, words, mismatch, duration,
                                                   transcript)) from None
        # --no-word-check never refuses: the words the recording does not say are spread
        # over the rest of it, and the warning says from where.
        if warnings is not None:
            warnings.append(Unmatched(tuple(range(mismatch.aligned, len(words))),
                                      mismatch.at, duration))
        return shown(spread_rest(mismatch.partial, words))
    except AlignmentError as error:
        raise AlignmentError(f"{name}: {error}") from None
    placed = on_the_sound(alignment, samples)
    if check_words:
        found, weak = engine.check(samples, alignment, placed)
        if found:
            raise AlignmentError(_unmatched_message(name, words, found[0], len(found),
                                                    transcript))
        if warnings is not None:
            warnings.extend(weak)
    return placed


def _at(name, seconds: float) -> str:
    """A place in a recording as messages name it: ``FILE:SECONDS``."""
    return f"{name}:{seconds:.2f}s"


def _transcript_note(transcript, index: int, words, message: str) -> str:
    """The transcript's line with a caret under word ``index`` (the last word when it is
    past the end), as a note after the error; '' without the transcript's text."""
    from .diagnostics import Diagnostic

    if transcript is None or not transcript.spans:
        return ""
    index = min(index, len(transcript.spans) - 1)
    span = transcript.spans[index]
    lines = transcript.text.split("\n")
    line = lines[span.line - 1].rstrip("\r") if span.line <= len(lines) else ""
    return "\n" + Diagnostic(transcript.name, message, span, line, (), "note").render()


def _unmatched_message(name, words, found, count: int, transcript) -> str:
    others = (f" (and {count - 1} more place{'s' if count > 2 else ''}"
              f"{'' if found.whole else ' after it'})" if count > 1 else "")
    if found.words:
        said = " ".join(words[k][0] for k in found.words)
        first, last = found.words[0], found.words[-1]
        ordinal = f"word {first + 1}" if first == last else f"words {first + 1}-{last + 1}"
        if found.whole:
            where = (f"it fits the recording poorly throughout (is it this recording's?); "
                     f"worst from {found.start:.2f} s to {found.end:.2f} s, at '{said}' "
                     f"({ordinal} of the transcript)")
        else:
            instead = f"; it sounds more like '{found.heard}'" if found.heard else ""
            where = (f"from {found.start:.2f} s to {found.end:.2f} s it does not seem to say "
                     f"'{said}' ({ordinal} of the transcript{instead})")
        hint = ("check that the transcript is this recording's; if it is (a voice or a "
                "recording the speech model fits poorly), align anyway with --no-word-check"
                if found.whole else "correct the transcript there; if it is right (a clipped "
                "or unusual pronunciation), align anyway with --no-word-check")
        return (f"{_at(name, found.start)}: error: the transcript does not match the "
                f"recording{others}: {where}"
                + _transcript_note(transcript, first, words, f"'{said}' in the transcript")
                + f"\n  hint: {hint}")
    before = found.before
    between = (f"after '{words[before - 1][0]}'" if before > 0 else "before the first word")
    if 0 < before < len(words):
        between += f" and before '{words[before][0]}'"
    return (f"{_at(name, found.start)}: error: the transcript does not match the "
            f"recording{others}: there is speech from {found.start:.2f} s to "
            f"{found.end:.2f} s, {between}, that the transcript lacks"
            + (f" (it sounds like '{found.heard}')" if found.heard else "")
            + _transcript_note(transcript, before, words,
                               "the words spoken there belong "
                               + ("after this one" if before >= len(words) else
                                  "before this one"))
            + "\n  hint: add the words spoken there to the transcript; if it is right "
            "(a cough, a noise), align anyway with --no-word-check")


def _weak_message(name, words, found, transcript) -> str:
    """The warning for a place where the evidence is weak (:func:`aligned`'s
    ``warnings``): what the transcript says there and the time, so a word left out or
    said otherwise can be found."""
    if found.words:
        said = " ".join(words[k][0] for k in found.words)
        first, last = found.words[0], found.words[-1]
        ordinal = f"word {first + 1}" if first == last else f"words {first + 1}-{last + 1}"
        instead = f"; it sounds more like '{found.heard}'" if found.heard else ""
        text = (f"the recording may not say '{said}' ({ordinal} of the transcript{instead}) "
                f"from {found.start:.2f} s to {found.end:.2f} s: it fits poorly there")
        note = _transcript_note(transcript, first, words, f"'{said}' in the transcript")
    else:
        before = found.before
        between = (f"after '{words[before - 1][0]}'" if before > 0 else
                   "before the first word")
        if 0 < before < len(words):
            between += f" and before '{words[before][0]}'"
        heard = f" (it sounds like '{found.heard}')" if found.heard else ""
        text = (f"there may be speech from {found.start:.2f} s to {found.end:.2f} s, "
                f"{between}, that the transcript lacks{heard}")
        note = _transcript_note(transcript, before, words, "the words spoken there belong "
                                + ("after this one" if before >= len(words) else
                                   "before this one"))
    return (f"{_at(name, found.start)}: warning: {text}" + note
            + "\n  hint: if the transcript is wrong there, correct it; if it is right, the "
            "mouth may still be off the voice there: look at the video")


def _weak_comments(text: str, words, weak) -> str:
    """The script ``text`` with a comment before the line of each word where the evidence
    is weak (the word after speech the transcript may lack), saying what and when."""
    lines = text.split("\n")
    word_lines = [k for k, line in enumerate(lines) if line.startswith('"')]
    notes: dict = {}
    for found in weak:
        index = found.words[0] if found.words else found.before
        if found.words:
            said = " ".join(words[k][0] for k in found.words)
            note = (f"# weak evidence: the recording may not say '{said}' here "
                    f"({found.start:.2f}-{found.end:.2f} s)")
        else:
            note = (f"# weak evidence: speech the transcript may lack at "
                    f"{found.start:.2f}-{found.end:.2f} s, before this word")
        if word_lines:
            notes.setdefault(word_lines[min(index, len(word_lines) - 1)], []).append(note)
    return "\n".join(part for k, line in enumerate(lines)
                     for part in notes.get(k, []) + [line])


def align_script(audio_path, transcript: str | None, transcript_name: str = "<text>",
                 fps=None, script_path=None, check_words: bool = True, rest_sound=None,
                 hint: bool = False) -> Talk:
    """The script of the recording at ``audio_path`` aligned with ``transcript`` (the words
    spoken in it); ``script_path``: where the script will be written. A transcript that does
    not match the recording is an :class:`~lipscript.speech.align.AlignmentError` that says
    where the alignment broke down. Without a ``transcript`` (None) the words are
    recognised (:mod:`lipscript.speech.recognize`) and aligned; with ``hint`` the
    transcript is a hint: where the recording does not match it, the recognised words
    there, each such stretch a warning (:func:`hinted_words`).

    The script ends at rest: a pause of :data:`LEAD_OUT` s after the last word (past the
    recording's end where need be: the video's sound is padded with silence). It starts at
    rest where the recording has :data:`LEAD_IN` s before its first word; where it has less
    and ``rest_sound`` (a WAV path) is given, the recording with the missing silence put
    before it is written there, the script's times are shifted by as much and its
    ``@audio`` names that file (``lipc sync``)."""
    from .audio import read_pcm16
    from .interchange.timing import Timing, Word
    from .speech.align import FRAME_RATE, SAMPLE_RATE, aligner

    engine = aligner()
    samples, energies = read_pcm16(audio_path, rate=SAMPLE_RATE,  # streamed: 2 bytes a
                                   energy_frame=SAMPLE_RATE // FRAME_RATE)  # sample
    weak: list = []
    if transcript is None or hint:
        words, alignment, notes, warnings, details = _recognised(
            samples, energies, str(audio_path), transcript, transcript_name)
    else:
        warnings, spans = [], []
        words = transcript_words(transcript, transcript_name, warnings, spans)
        given = TranscriptText(transcript, transcript_name, tuple(spans))
        alignment = aligned(samples, words, str(audio_path), check_words, given, energies,
                            weak)
        warnings += [_weak_message(str(audio_path), words, found, given) for found in weak]
        notes = {}
        details = (f"transcript: {_shown(' '.join(transcript.split()))}",)
    asked = fps is not None
    fps = check_fps(fps) if fps is not None else DEFAULT_FPS
    first = min((w.start for w in alignment.words), default=0.0)
    shift = _millis(max(0.0, LEAD_IN - first)) if rest_sound is not None else Fraction(0)
    sound = audio_path
    if shift:
        sound = _padded_recording(audio_path, rest_sound, shift)
    phones = []
    variants = transcript_variants(words)
    for word, (written, spoken) in zip(alignment.words, words):
        # The pronunciation the recording has: a weak form where the aligner heard one.
        spoken = ((spoken,) + variants[word.index])[word.variant]
        for phone, symbol in zip(word.phones, spoken):
            phones.append((_millis(phone.start) + shift, _millis(phone.end) + shift, symbol,
                           phone.symbol, word.index))
    for pause in alignment.pauses:
        phones.append((_millis(pause.start) + shift, _millis(pause.end) + shift, "_", "pause",
                       None))
    phones.sort(key=lambda p: (p[0], p[1]))
    if shift:
        phones.insert(0, (Fraction(0), phones[0][0], "_", "pause", None))
    spoken_end = max((p[1] for p in phones if p[2] != "_"), default=Fraction(0))
    end = max(_millis(len(samples) / SAMPLE_RATE) + shift, spoken_end + _millis(LEAD_OUT))
    if phones and phones[-1][1] < end:
        phones.append((phones[-1][1], end, "_", "pause", None))
    recognised = transcript is None or hint
    timing = Timing(
        filename=str(script_path) if script_path else str(audio_path),
        format=(f"PocketSphinx {engine.version} recognition and forced alignment"
                if recognised else f"PocketSphinx {engine.version} forced alignment"),
        segments=_segments(phones, fps),
        words=tuple(Word(written, _millis(w.start) + shift, _millis(w.end) + shift)
                    for w, (written, _) in zip(alignment.words, words)),
        fps=fps, audio=_audio_reference(sound, script_path),
        details=(f"Recording: {Path(audio_path).name}, {len(samples) / SAMPLE_RATE:.2f} s; "
                 + details[0],) + details[1:]
        + ((f"Sound: the recording after {float(shift):.3f} s of silence (a lead-in at "
            "rest); times are on it.",) if shift else ()))
    talk = _talk(timing, fps, Path(script_path).name if script_path else None, alignment,
                 "lipc align", asked)
    text = talk.text
    if weak:  # a comment before each word where the evidence is weak
        text = _weak_comments(text, words, weak)
    if notes:
        text = _with_word_notes(text, notes)
    script = talk.script
    if text != talk.text:
        from .language import parse

        script = parse(text, filename=timing.filename)
    return Talk(text, script, talk.source, tuple(warnings), Path(sound))


# -- without a transcript, or with one as a hint -----------------------------------------


def heard_words(recognition) -> list[tuple[str, tuple]]:
    """The recognised words as a transcript's: ((word, (ARPAbet phones...)), ...), each
    word's phones the pronunciation the recogniser heard, with the CMU dictionary's stress
    where one of its pronunciations has those phones."""
    from .speech.lexicon import cmudict

    dictionary = cmudict()
    words = []
    for word in recognition.words:
        phones = tuple(word.phones)
        for variant in dictionary.variants(word.text):
            if tuple(p.symbol for p in variant) == phones:
                phones = tuple(p.text for p in variant)
                break
        words.append((word.text, phones))
    return words


def _recognised(samples, energies, name: str, transcript, transcript_name):
    """(words, alignment, {word index: comment}, warnings, header details) of a recording
    whose words are recognised: all of them (``transcript`` None), or those of the stretches
    where it does not match ``transcript`` (a hint: :func:`hinted_words`)."""
    from .speech.align import AlignmentError, aligner, shown
    from .speech.recognize import NBEST, recognizer

    try:
        recognition = recognizer().recognize(samples)
    except AlignmentError as error:
        raise AlignmentError(f"{name}: {error}") from None
    confidence = [w.confidence for w in recognition.words]
    if transcript is None:
        words, warnings = heard_words(recognition), []
        notes = {k: f"heard, confidence {c:.2f}" for k, c in enumerate(confidence)}
        said = f"no transcript: the words were recognised: {_shown(recognition.text)}"
    else:
        words, notes, warnings = hinted_words(samples, recognition, transcript,
                                              transcript_name, name)
        said = (f"transcript (a hint; {len(warnings)} stretch"
                f"{'es' if len(warnings) != 1 else ''} recognised instead): "
                f"{_shown(' '.join(transcript.split()))}")
    if not words:
        raise AlignmentError(f"{name}: error: no words were recognised in the recording\n"
                             "  hint: give the words spoken in it, --text \"...\" or "
                             "--text-file FILE")
    alignment = shown(aligner().align(samples, words, energies))
    details = (said, "Words marked 'heard' are PocketSphinx's en-us language model's guess "
               f"(confidence: the share of its {NBEST} best hypotheses that keep the word); "
               "correct them in the quoted labels and align again with --text-file THIS.lips.")
    return words, alignment, notes, warnings, details


#: The transcript check's thresholds for a hint (:func:`~lipscript.speech.align.mismatches`'
#: keywords), keener than for a transcript: a true word taken for a wrong one costs only
#: the recognised words in its place (mostly near-homophones: the lips alike), a wrong word
#: kept costs its wrong visemes. Measured (benchmarks/recognize.py, one content word
#: replaced in each of 15 recordings): the wrong words fall -52 to -125 per frame below the
#: words around them, the worst true words -43 to -56; named 14 of the 15 (9 with the
#: transcript's thresholds).
HINT_THRESHOLDS = {"word": -50, "pair": -40, "evidence": (-200, -250)}
HINT_NEIGHBOUR = -45


def hinted_words(samples, recognition, transcript: str, transcript_name: str, name: str):
    """(words, {word index: comment}, warnings) of a recording whose ``transcript`` is a
    hint: its words where the recording matches it, the ``recognition``'s words in each
    stretch where it does not. The stretches are the aligner's own verdict on the
    transcript (:meth:`~lipscript.speech.align.Aligner.unmatched`: words it does not seem
    to say, speech it lacks; where no path through the transcript exists at all, everything
    from where it stops following it, :class:`~lipscript.speech.align.Mismatch`); each is
    a warning naming its time, what the transcript said and what was heard."""
    from .speech.align import Mismatch, aligner, mismatches

    words = list(transcript_words(transcript, transcript_name))
    heard = heard_words(recognition)
    engine = aligner()
    try:
        alignment = engine.align(samples, words)
        fit = engine.fit(samples, alignment)
        found = (mismatches(fit, alignment, **HINT_THRESHOLDS)
                 or engine.unmatched(samples, alignment))
    except Mismatch as mismatch:
        stretches = [(tuple(range(mismatch.aligned, len(words))), mismatch.at,
                      recognition.duration, mismatch.aligned)]
    else:
        # A transcript fitting poorly throughout (another recording's) is no hint at all.
        stretches = ([(tuple(range(len(words))), 0.0, recognition.duration, 0)]
                     if any(r.whole for r in found) else
                     [_with_neighbour(r, alignment, fit) for r in found])
    merged, notes, warnings, taken = [], {}, [], 0
    for said, start, end, before in sorted(stretches, key=lambda s: s[1]):
        first = said[0] if said else before
        if first < taken:
            continue   # within a stretch already replaced
        merged += words[taken:first]
        inside = [k for k, w in enumerate(recognition.words)
                  if start - 1e-6 <= 0.5 * (w.start + w.end) <= end + 1e-6]
        for k in inside:
            notes[len(merged)] = (f"heard, confidence {recognition.words[k].confidence:.2f} "
                                  "(not the transcript's words)")
            merged.append(heard[k])
        taken = said[-1] + 1 if said else before
        warnings.append(_hint_warning(name, start, end, [w for w, _ in words],
                                      said, before, [heard[k][0] for k in inside]))
    merged += words[taken:]
    return merged, notes, warnings


def _with_neighbour(found, alignment, fit) -> tuple:
    """(words, start, end, before) of an unmatched place (:class:`~lipscript.speech.align.
    Unmatched`); speech the transcript lacks takes in a word beside it whose fit
    (:class:`~lipscript.speech.align.Fit`) falls :data:`HINT_NEIGHBOUR` below the median
    around it: a wrong word, the forced path squeezed into part of the stretch, the rest
    taken as a pause ("elephant" for "disposed": the pause -123, the word -58; true words
    beside true pauses measured down to -39)."""
    if found.words:
        return found.words, found.start, found.end, found.before
    below = fit.words - fit.local
    for k in (found.before, found.before - 1):
        if 0 <= k < len(alignment.words) and below[k] < HINT_NEIGHBOUR:
            word = alignment.words[k]
            return ((k,), min(found.start, word.start), max(found.end, word.end),
                    found.before)
    return (), found.start, found.end, found.before


def _hint_warning(name, start, end, written, said, before, heard) -> str:
    """The warning for a stretch of a hint the recording does not match."""
    if said:
        ordinal = (f"word {said[0] + 1}" if len(said) == 1
                   else f"words {said[0] + 1}-{said[-1] + 1}")
        what = f"the transcript says '{' '.join(written[k] for k in said)}' ({ordinal})"
    else:
        where = (f"after '{written[before - 1]}'" if before > 0 else "before its first word")
        what = f"the transcript has nothing ({where})"
    got = f"'{' '.join(heard)}'" if heard else "nothing recognisable"
    return (f"{_at(name, start)}: warning: from {start:.2f} s to {end:.2f} s the recording "
            f"does not match the transcript: {what}, the recording seems to say {got}; "
            "the script has what was heard")


def _with_word_notes(text: str, notes: dict) -> str:
    """``text`` (a script whose word lines are ``"word": ... |``, one per word, in order)
    with ``# note`` after the lines of the words ``notes`` names ({word index: note})."""
    lines, index = text.split("\n"), 0
    for k, line in enumerate(lines):
        if line.startswith('"') and line.endswith("|"):
            if index in notes:
                lines[k] = f"{line}  # {notes[index]}"
            index += 1
    return "\n".join(lines)


def script_transcript(text: str) -> str:
    """The words of a ``.lips`` script as a transcript: its quoted word labels in order
    (``"word": ...``), one a line, so that the recognised words of ``lipc align``, corrected
    in place, can be aligned again."""
    import re

    return "\n".join(re.findall(r'^\s*"([^"\n]*)"\s*:', text, re.MULTILINE))


def is_english(lang) -> bool:
    """Whether ``lang`` (``--lang``; None: not given) is English, which PocketSphinx's
    model aligns."""
    return lang is None or str(lang).split("+")[0].split("-")[0].lower() == "en"


def _tiled(phones, end: Fraction) -> list:
    """(start, end, token, label, word) phones as one tiling of [0, ``end``]: sorted, a
    pause cut where a word's phone starts inside it (a stop-initial word starts at its
    closure, which may lie in the pause before it), a phone overlapping the one before it
    started where that one ends, and the gaps, the start and the end filled with pauses."""
    tiled: list = []
    for start, stop, token, label, word in sorted(phones, key=lambda p: (p[0], p[1])):
        clock = tiled[-1][1] if tiled else Fraction(0)
        if start < clock and tiled[-1][2] == "_" and token != "_":
            tiled[-1][1] = max(start, tiled[-1][0])
            if tiled[-1][1] <= tiled[-1][0]:
                tiled.pop()
            clock = tiled[-1][1] if tiled else Fraction(0)
        start = max(start, clock)
        if stop <= start:
            continue
        if start > clock:
            tiled.append([clock, start, "_", "pause", None])
        tiled.append([start, stop, token, label, word])
    clock = tiled[-1][1] if tiled else Fraction(0)
    if clock < end:
        tiled.append([clock, end, "_", "pause", None])
    return [tuple(p) for p in tiled]


def warp_script(audio_path, transcript: str, lang: str, fps=None, script_path=None,
                rest_sound=None) -> Talk:
    """The script of the recording at ``audio_path`` aligned with ``transcript`` in
    language ``lang`` without a language model: espeak-ng's reading of it warped onto the
    recording (:mod:`lipscript.speech.warp_align`); each phone is espeak-ng's, named in the
    script as ``lipc say`` names it (the IPA inventory; its IPA as the label). A
    :class:`~lipscript.speech.warp_align.WarpError` names the recording. The script ends
    at rest :data:`LEAD_OUT` s after the last word, and with ``rest_sound`` starts at rest
    on a padded copy of the recording, as :func:`align_script`'s."""
    from .audio import read_pcm16
    from .interchange.timing import Timing, Word
    from .speech.warp_align import SAMPLE_RATE, WarpError, align

    if not " ".join(transcript.split()):
        raise LipscriptError("error: the transcript has no words\n  hint: give the words "
                             "spoken in the recording, --text \"...\" or --text-file FILE")
    samples = read_pcm16(audio_path, rate=SAMPLE_RATE)
    try:
        alignment = align(samples, SAMPLE_RATE, transcript, lang)
    except WarpError as error:
        raise WarpError(f"{audio_path}: {error}") from None
    asked = fps is not None
    fps = check_fps(fps) if fps is not None else DEFAULT_FPS
    first = min((w.start for w in alignment.words), default=0.0)
    shift = _millis(max(0.0, LEAD_IN - first)) if rest_sound is not None else Fraction(0)
    sound = _padded_recording(audio_path, rest_sound, shift) if shift else Path(audio_path)
    phones = [(_millis(a) + shift, _millis(b) + shift, "_", "pause", None)
              for a, b in alignment.pauses]
    for word in alignment.words:
        for phone in word.phones:
            phones.append((_millis(phone.start) + shift, _millis(phone.end) + shift,
                           phone.phone.text, phone.ipa, word.index))
    phones = _tiled(phones, max(_millis(alignment.duration) + shift,
                                max((p[1] for p in phones if p[2] != "_"),
                                    default=Fraction(0)) + _millis(LEAD_OUT)))
    timing = Timing(
        filename=str(script_path) if script_path else str(audio_path),
        format=f"espeak-ng ({alignment.voice}) synthesis warped onto the recording",
        segments=_segments(phones, fps),
        words=tuple(Word(w.text, _millis(w.start) + shift, _millis(w.end) + shift)
                    for w in alignment.words),
        fps=fps, audio=_audio_reference(sound, script_path),
        details=(f"Recording: {Path(audio_path).name}, {alignment.duration:.2f} s; "
                 f"language: {lang}; transcript: {_shown(' '.join(transcript.split()))}",)
        + ((f"Sound: the recording after {float(shift):.3f} s of silence (a lead-in at "
            "rest); times are on it.",) if shift else ()))
    talk = _talk(timing, fps, Path(script_path).name if script_path else None, alignment,
                 "lipc align", asked)
    return Talk(talk.text, talk.script, talk.source, (), Path(sound))


def _padded_recording(audio_path, target, shift: Fraction) -> Path:
    """Write the recording at ``audio_path`` with ``shift`` s of silence before it to
    ``target`` (a WAV at the recording's own rate, mono); the recording is never written
    over."""
    import numpy as np

    from .audio import Audio, read_audio, write_wav

    recording = read_audio(audio_path)
    silence = np.zeros(int(round(float(shift) * recording.rate)), dtype=np.float32)
    padded = Audio(np.concatenate([silence, recording.samples.astype(np.float32)]),
                   recording.rate)
    return write_wav(target, padded, protect=[audio_path])


def _mismatch_message(audio_path, words, mismatch, duration: float,
                      transcript=None) -> str:
    aligned = mismatch.aligned
    if aligned == 0:
        where = (f"not even its first word, '{words[0][0]}', matches the start of the "
                 "recording")
    else:
        # The words a forced path placed are only the ones that fit the recording
        # (:meth:`~lipscript.speech.align.Aligner._matching_prefix`): the first that does
        # not is named, with where it would start.
        where = (f"it says the first {aligned} word{'s' if aligned != 1 else ''} (up to "
                 f"'{words[aligned - 1][0]}'), then something else from word "
                 f"{aligned + 1}, '{words[aligned][0]}', at {mismatch.at:.2f} s, on")
    return (f"{_at(audio_path, mismatch.at)}: error: the transcript does not match the "
            f"recording: {where}"
            + _transcript_note(transcript, aligned, words, "where the recording stops "
                               "following the transcript")
            + f"\n  hint: the transcript must be the words spoken in the recording "
            f"({duration:.2f} s), in order; check for missing, extra or misspelt words there")


# -- commands ----------------------------------------------------------------------------


def write_script(talk: Talk, path) -> Path:
    from .atomic import write_atomically

    return write_atomically(path, talk.text.encode("utf-8"))


def check_script_target(path, inputs=()) -> None:
    """A ``.lips`` output must not be an input."""
    if path is None:
        return
    from .atomic import refuse_input   # the one input-protection rule (hard links too)

    refuse_input(path, inputs)


def check_sound_output(output, wav) -> None:
    """Before any work: an output that cannot hold sound (a GIF, a PNG folder) needs
    ``--wav`` to write the sound beside it."""
    from .audio import container_codec

    text = os.fspath(output)
    suffix = "" if text.endswith(("/", os.sep)) else Path(text).suffix
    if wav is None and container_codec(suffix) is None and suffix.lower() in (".gif", ""):
        kind = "a GIF" if suffix else "a folder of PNGs"
        name = Path(text).with_suffix(".wav").name if suffix else "sound.wav"
        raise LipscriptError(f"{output}: error: {kind} cannot hold sound\n"
                             f"  hint: write an .mp4 or .webm, or give --wav {name} to write "
                             "the sound beside it")


def read_transcript(text, text_file) -> tuple[str | None, str]:
    """(transcript, name for messages) from ``--text`` or ``--text-file``; (None,
    '<recognised>') when neither is given (the words are then recognised). A ``.lips``
    file's transcript is its quoted word labels (:func:`script_transcript`): a script
    ``lipc align`` wrote, its words corrected."""
    if text is not None and text_file is not None:
        raise LipscriptError("error: give the transcript once: --text or --text-file")
    if text is not None:
        return text, "<text>"
    if text_file is None:
        return None, "<recognised>"
    path = Path(text_file)
    try:
        data = path.read_bytes()
    except OSError as error:
        raise LipscriptError(f"{path}: error: cannot read the transcript: "
                             f"{error.strerror or error}") from None
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        raise LipscriptError(f"{path}: error: the transcript is not UTF-8 text (byte "
                             f"{error.start})") from None
    if path.suffix.lower() == ".lips":
        text = script_transcript(text)
    return text, str(path)


def sound_length_warning(result, filename: str) -> str | None:
    """A warning when the compile held the final pose for a sound longer than the script."""
    if result.audio_duration is None:
        return None
    held = result.frame_count - result.timeline.frame_count
    if held <= 0:
        return None
    script_seconds = float(result.timeline.video_duration)
    return (f"{filename}: warning: the sound ({Path(result.audio).name}, "
            f"{result.audio_duration:.2f} s) lasts longer than the script "
            f"({script_seconds:.2f} s): the final pose is held to its end ({held} more "
            f"frame{'s' if held != 1 else ''})")


def plan_audio(script) -> dict:
    """``{"audio": path as written, "audio_duration": s}`` for a script with ``@audio``
    (``lipc plan --json``), else {}."""
    written = getattr(script.directives, "audio", None)
    if not written:
        return {}
    from .audio import audio_duration

    path = Path(script.filename).parent / written
    return {"audio": written, "audio_duration": round(audio_duration(path), 6)}


__all__ = ["Talk", "TranscriptText", "align_script", "check_script_target", "plan_audio", "read_transcript",
           "say_script", "sound_length_warning", "speak", "transcript_words", "write_script",
           "is_english", "warp_script",
           "ScriptError"]
