"""Gentle's forced-alignment JSON (lowerquality/gentle, ``/transcriptions?async=false`` or
``align.py``'s output).

::

    {"transcript": "Hello world",
     "words": [{"word": "Hello", "alignedWord": "hello", "case": "success",
                "start": 0.25, "end": 0.55, "startOffset": 0, "endOffset": 5,
                "phones": [{"phone": "hh_B", "duration": 0.06}, ...]}, ...]}

A word's phones are ARPAbet in lower case with their position in the word (``_B`` begin,
``_I`` inside, ``_E`` end, ``_S`` a one-phone word) and a duration; they follow each other
from the word's start. A word Gentle did not find in the audio (``case``
``not-found-in-audio``) has no times and is left out (the script's header lists it). A word
outside Gentle's dictionary is aligned as the phone ``oov``: it is shown as the neutral
schwa AX over its time (also listed).
"""

from __future__ import annotations

import re

from ..diagnostics import did_you_mean
from ..language import load_table
from .maps import arpabet_token, is_arpabet
from .located import open_json, span_of
from .timing import Segment, Timing, Word, check_order, known

FORMAT = "Gentle alignment JSON"
_POSITION = re.compile(r"^(?P<phone>.+?)(?:_(?P<position>[BIES]))?$")
#: What an out-of-dictionary word is shown as (a choice: a neutral, half-open mouth).
OOV_TOKEN = "AX"


def read(path) -> Timing:
    problems, json, root = open_json(path)
    source = problems.source
    root = json.object(root)
    problems.raise_if_any()
    table = load_table()
    words_node = json.member(root, "words")
    segments, words, missing, unknown = [], [], [], []
    for word_node in json.array(words_node) or []:
        if json.object(word_node) is None:
            continue
        text = json.string(json.member(word_node, "word")) or ""
        case = json.string(json.member(word_node, "case", required=False))
        if case is not None and case != "success":
            missing.append(text)
            continue
        start = json.number(json.member(word_node, "start"), minimum=0)
        end = json.number(json.member(word_node, "end"), minimum=0)
        phones = json.array(json.member(word_node, "phones"))
        if start is None or end is None or phones is None:
            continue
        index = len(words)
        words.append(Word(text, start, end))
        clock = start
        for phone_node in phones:
            if json.object(phone_node) is None:
                continue
            label_node = json.member(phone_node, "phone")
            label = json.string(label_node)
            duration = json.number(json.member(phone_node, "duration"))
            if label is None or duration is None:
                continue
            span = span_of(source.text, label_node.start, label_node.end)
            if duration <= 0:
                json.fail(phone_node.get("duration"), f"a phone's duration must be positive, "
                          f"found {phone_node.get('duration').text}")
                continue
            phone = _POSITION.match(label).group("phone")
            if phone.lower() == "oov":
                token = OOV_TOKEN
                if text not in unknown:
                    unknown.append(text)
            elif phone.lower() == "sil":
                token = "_"
            elif is_arpabet(phone):
                token = arpabet_token(phone, table)
            else:
                json.fail(label_node, f"unknown phone '{label}' (Gentle's phones are ARPAbet, "
                          "e.g. 'hh_B')",
                          *did_you_mean([s.lower() for s in table.closest(phone) if is_arpabet(s)]))
                token = None
            segments.append(Segment(clock, clock + duration, token, label, span, index))
            clock += duration
    check_order(problems, segments, "phone")
    segments = known(segments)
    if not segments and not problems.diagnostics:
        problems.error(None, "no aligned words: the file has no phones to import")
    problems.raise_if_any()
    details = []
    if missing:
        details.append("not found in the audio, left out: " + ", ".join(repr(w) for w in missing))
    if unknown:
        details.append(f"not in Gentle's dictionary, shown as {OOV_TOKEN}: "
                       + ", ".join(repr(w) for w in unknown))
    return Timing(str(path), FORMAT, tuple(segments), tuple(words), details=tuple(details))
