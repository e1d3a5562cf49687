"""The cases of alignment without a language model (lipscript.speech.warp_align): espeak-ng
speech of one voice aligned with another voice's reading in five languages, and the English
recordings; how far each word onset lands from the truth. Shared by tests/test_align_warp.py
and benchmarks/align_warp.py.

Truth, for espeak-ng speech: the speaking voice's own events, each written word's onset its
first phone's start, or for a stop-initial word the start of the stop's closure silence in
its sound (:func:`lipscript.speech.warp_align.word_onsets`, by
:mod:`lipscript.speech.closures`). The recording is the speaking voice resampled to 16 kHz,
as a file would be read.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lipscript.audio import read_audio
from lipscript.speech import warp_align
from lipscript.speech.synth import synthesize

ROOT = Path(__file__).resolve().parents[2]
SPEECH = ROOT / "tests" / "data" / "speech"
REFERENCE = ROOT / "benchmarks" / "data" / "librivox-alignments.json"

#: Two sentences a language (of our own), 14 to 20 words each.
TEXTS = {
    "fr": ("Une lune sur le mur. Le petit garçon porte un beau bateau bleu vers la plage, "
           "puis il court dans le jardin.",
           "Mon père boit du café chaque matin avant de partir au bureau en vélo."),
    "de": ("Über grüne Brücken gehen die Kinder jeden Morgen zur Schule, und der Bäcker "
           "backt frisches Brot.",
           "Im Herbst fallen die bunten Blätter von den Bäumen, und der Wind pfeift kalt."),
    "es": ("El perro de mi vecino come pan todas las mañanas, y después corre por el parque "
           "con su pelota.",
           "Mi abuela prepara una paella muy buena cuando toda la familia viene a comer."),
    "it": ("Il gatto bianco dorme sotto il tavolo della cucina, mentre la nonna prepara la "
           "pasta per tutti.",
           "Domani partiamo presto per la montagna, perché il tempo sarà bello e caldo."),
    "ru": ("Мальчик пошёл в парк, где большая собака играла с красным мячом под деревом.",
           "Бабушка печёт пироги с капустой, а дедушка читает газету у окна."),
}
#: (speaking voice variant, its rate) and (reading voice, its rate): the reading is the
#: language's plain voice at espeak-ng's default rate, the speech another voice at another.
PAIRS = ((("+m3", 150), ("", 175)), (("+f2", 200), ("", 175)))
#: The goals (issue 25): word-onset median, ms, and the share within 50 ms, over each
#: language's words; the English recordings' median, ms.
MEDIAN_MS, WITHIN_MS, WITHIN_SHARE, ENGLISH_MEDIAN_MS = 30.0, 50.0, 0.85, 40.0


@dataclass(frozen=True)
class Case:
    """One aligned utterance: its ``name``, the recording's ``seconds``, each word's onset
    ``errors`` (ms, signed: found minus truth) and the seconds the warp took."""

    name: str
    seconds: float
    errors: np.ndarray
    warp_seconds: float


def _timed_warp(samples, rate, speech):
    import time

    started = time.perf_counter()
    alignment = warp_align.warp(samples, rate, speech)
    return alignment, time.perf_counter() - started


def synthetic_case(lang: str, text: str, speaking, reading) -> Case:
    """``text`` spoken by ``lang`` + ``speaking`` = (variant, rate), aligned with its
    reading by ``lang`` + ``reading``."""
    spoken = synthesize(text, lang + speaking[0], speaking[1])
    read = synthesize(text, lang + reading[0], reading[1])
    truth = np.array([onset for _, onset, _ in warp_align.word_onsets(spoken)])
    recording = warp_align.resample(spoken.samples, spoken.sample_rate)
    alignment, took = _timed_warp(recording, warp_align.SAMPLE_RATE, read)
    found = np.array([w.start for w in alignment.words])
    assert len(found) == len(truth), (lang, [w.text for w in alignment.words])
    return Case(f"{lang}{speaking[0]}@{speaking[1]} / {lang}{reading[0]}@{reading[1]}",
                len(recording) / warp_align.SAMPLE_RATE, (found - truth) * 1000, took)


def english_references():
    """(name, samples at 16 kHz, transcript, word onsets s) of the LibriVox utterances
    (their PocketSphinx reference) and praatio's recordings (hand-placed TextGrids)."""
    from lipscript.interchange.located import Problems, read_text
    from lipscript.interchange.textgrid import WORD_TIER_NAMES, read_tiers

    for utterance in json.loads(REFERENCE.read_text())["utterances"]:
        if utterance["id"] not in ("0880", "0890", "0930"):
            continue
        onsets = [w["start"] for w in utterance["words"] if not w["word"].startswith("<")]
        samples = read_audio(SPEECH / f"librivox-{utterance['id']}.flac", 16000).samples
        yield f"librivox-{utterance['id']}", samples, utterance["text"], onsets
    for key in ("bobby", "mary"):
        problems = Problems(read_text(SPEECH / f"praatio-{key}.TextGrid"))
        tiers = read_tiers(problems)
        words = next(t for t in tiers if t.name.lower() in WORD_TIER_NAMES)
        marked = [(i.label.strip().lower(), float(i.start)) for i in words.intervals
                  if i.label.strip()]
        samples = read_audio(SPEECH / f"praatio-{key}.flac", 16000).samples
        yield f"praatio-{key}", samples, " ".join(w for w, _ in marked), [t for _, t in marked]


def english_case(name, samples, text, onsets, voice: str = "en-us") -> Case:
    """A recording aligned with ``voice``'s reading of its transcript."""
    read = synthesize(text, voice, 175)
    alignment, took = _timed_warp(samples, 16000, read)
    found = np.array([w.start for w in alignment.words])
    assert len(found) == len(onsets), (name, [w.text for w in alignment.words])
    return Case(name, len(samples) / 16000, (found - np.array(onsets)) * 1000, took)


def figures(errors) -> tuple[float, float]:
    """(median |error| ms, share within :data:`WITHIN_MS`) of signed errors."""
    absolute = np.abs(np.asarray(errors, dtype=float))
    return float(np.median(absolute)), float(np.mean(absolute <= WITHIN_MS))
