"""Text-to-speech viseme events: Microsoft Azure Speech and Amazon Polly.

**Azure** (Speech SDK ``VisemeReceived``): a JSON array of events, each
``{"AudioOffset": TICKS, "VisemeId": 0-21}`` (``audioOffset`` / ``visemeId`` as the
JavaScript SDK spells them are read too; a wrapper object ``{"visemes": [...]}`` also).
The offset counts 100 ns ticks from the start of the audio; an event holds until the next.
IDs map through ``visemes/maps/azure.yaml``.

**Polly** speech marks (``SpeechMarkTypes=["viseme", "word"]``): JSON lines, one object per
line, ``{"time": MS, "type": "viseme", "value": "p"}`` and ``{"time": MS, "type": "word",
"start": B, "end": E, "value": "Mary"}``; ``sentence`` and ``ssml`` marks are skipped.
Viseme letters map through ``visemes/maps/polly.yaml``; a word lasts from its time to the
next word's.
"""

from __future__ import annotations

from bisect import bisect_right
from fractions import Fraction

from .located import JsonReader, Problems, open_json, parse_json, read_text, span_of
from .maps import load_shape_map
from .timing import Segment, Timing, Word, checked_events

AZURE_FORMAT = "Azure Speech viseme events"
POLLY_FORMAT = "Amazon Polly speech marks"
#: 100 ns ticks per second (Azure's AudioOffset unit).
TICKS_PER_SECOND = 10_000_000


def read_azure(path) -> Timing:
    problems, json, root = open_json(path)
    source = problems.source
    if isinstance(root.value, dict):
        root = json.member(root, "visemes", "Visemes", "events")
    shapes = load_shape_map("azure")
    segments = []
    for event in json.array(root) or []:
        if json.object(event) is None:
            continue
        offset = json.integer(json.member(event, "AudioOffset", "audioOffset"))
        id_node = json.member(event, "VisemeId", "visemeId")
        viseme = json.integer(id_node)
        if offset is not None and offset < 0:
            json.fail(event.get("AudioOffset") or event.get("audioOffset"),
                      f"an audio offset cannot be negative, found {offset}")
            continue
        if viseme is None or offset is None:
            continue
        token = shapes.token(str(viseme))
        if token is None:
            json.fail(id_node, f"unknown viseme ID {viseme}", "Azure's viseme IDs are 0 to 21")
        segments.append(Segment(Fraction(offset, TICKS_PER_SECOND), None, token, str(viseme),
                                span_of(source.text, event.start, event.end)))
    segments = checked_events(problems, segments, "event", "viseme events", "an event holds "
                              "until the next one: end the events with a silence (VisemeId 0) "
                              "at the audio's end", lasting_what="viseme event")
    return Timing(str(path), AZURE_FORMAT, tuple(segments),
                  details=("offsets in 100 ns ticks, exact",))


def read_polly(path) -> Timing:
    source = read_text(path)
    problems = Problems(source)
    json = JsonReader(problems)
    shapes = load_shape_map("polly")
    segments, words = [], []
    offset = 0
    for number, line in enumerate(source.text.split("\n"), 1):
        begin = offset
        offset += len(line) + 1
        if not line.strip():
            continue
        mark = json.object(parse_json(problems, line.rstrip("\r"), base=begin,
                                      path="$"))
        if mark is None:
            continue
        kind = json.string(json.member(mark, "type"))
        time = json.number(json.member(mark, "time"), minimum=0)
        value_node = json.member(mark, "value")
        value = json.string(value_node)
        if kind is None or time is None or value is None:
            continue
        seconds = time / 1000
        if kind == "word":
            words.append(Word(value, seconds))
        elif kind == "viseme":
            token = shapes.token(value)
            if token is None:
                json.fail(value_node, f"unknown viseme '{value}'{shapes.suggestions(value)}",
                          "Polly's viseme letters are " + " ".join(shapes.labels)
                          + " (case matters)")
            segments.append(Segment(seconds, None, token, value,
                                    span_of(source.text, mark.start, mark.end)))
        elif kind not in ("sentence", "ssml"):
            json.fail(mark.get("type"), f"unknown mark type '{kind}'",
                      "Polly's mark types are viseme, word, sentence and ssml")
    segments = checked_events(problems, segments, "viseme mark", "viseme marks", "a mark holds "
                              'until the next one: end the marks with a silence ("value": '
                              '"sil") at the audio\'s end',
                              ["ask Polly for SpeechMarkTypes viseme (and word)"])
    words = [Word(w.text, w.start, words[k + 1].start if k + 1 < len(words) else None)
             for k, w in enumerate(words)]
    starts = [w.start for w in words]
    if not all(a <= b for a, b in zip(starts, starts[1:])):
        starts = None
    segments = [_in_word(s, words, starts) for s in segments]
    return Timing(str(path), POLLY_FORMAT, tuple(segments), tuple(words),
                  details=("times in milliseconds, exact",))


def _in_word(segment: Segment, words, starts) -> Segment:
    """``segment`` in the word whose time holds its start (a word lasts until the next
    one's start); ``starts``: the words' start times in order (Polly writes them so), for
    bisection, or None: the words are searched one by one."""
    if segment.token == "_":
        return segment
    if starts is not None:
        found = bisect_right(starts, segment.start) - 1
        candidates = [found] if found >= 0 else []
    else:
        candidates = range(len(words))
    for index in candidates:
        if _holds(words[index], segment.start):
            return Segment(segment.start, segment.end, segment.token, segment.label,
                           segment.span, index)
    return segment


def _holds(word: Word, time) -> bool:
    return word.start <= time and (word.end is None or time < word.end)
