"""The prosody goals of docs/motion.md measured on sentences: stress, the consonants' jaw,
rounding (used by ``tests/test_motion_prosody.py`` and ``benchmarks/motion.py``).

Openings, widths and protrusions are :class:`~.measures.LipProbe`'s (cm); the jaw angle of
a frame is :class:`lipscript.face.jaw.JawReading`'s, as ``lipc measure`` reads it (degrees).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..face.jaw import JawReading
from .evaluation import dense_times
from .measures import LipProbe
from .prosody import syllable_stress

#: Sentences at a conversational rate (165 wpm, inside 150-180): the issue's (23) and ours.
ISSUE_SENTENCES = {
    "table": "Put it on the table, then go back to the station.",
    "peter piper": "Peter Piper picked a peck of pickled peppers.",
    "will": "We stood on the scree. Will you move it to the shore?",
}
OWN_SENTENCES = {
    "sister": "His sister sees a judge's ship and chooses the measure.",
    "cat": "A cat sat on the mat and watched the dog.",
    "rounding": "Would you go to the zoo with Owen?",
    "nation": "The nation's ocean station is under attack.",
}
SENTENCES = {**ISSUE_SENTENCES, **OWN_SENTENCES}
#: Words per minute of the sentences.
RATE_WPM = 165
#: A vowel's peak opening is taken over this middle share of its interval.
PEAK_MIDDLE = 0.6

#: Reduced vowels (schwa-like when unstressed).
SCHWA_PHONEMES = ("AH", "AX", "ER", "IH")
#: Open vowels whose stressed peak must stay open.
OPEN_PHONEMES = ("AA", "AE")
SIBILANTS = ("s", "z", "sh", "zh", "ch", "JH")
ALVEOLARS = ("t", "d", "n")
#: Rounded phones: w and the rounded vowels.
ROUNDED = {"w": "ww", "UW": "ou", "OW": "oh"}


def sentence_script(text: str, fps: int = 30, rate: int = RATE_WPM) -> str:
    """A script of one quoted sentence between two pauses at ``rate`` wpm."""
    return f'@fps {fps}\n@rate {rate}wpm\n_(0.3) "{text}" _(0.3)\n'


@dataclass(frozen=True)
class PhonePeak:
    """One phone: its keyframe index, phoneme, stress (of its syllable for consonants),
    interval (s) and measured figures."""

    index: int
    phoneme: str
    stress: int | None
    start: float
    end: float
    values: dict


class ProsodyEvaluation:
    """The prosody figures of one prepared script (:class:`lipscript.compiler.Prepared`)."""

    def __init__(self, prepared):
        self.prepared = prepared
        self.motion = prepared.motion
        self.face = prepared.face
        self.probe = LipProbe(prepared.face, self.motion.basis)
        self._jaw = JawReading(prepared.face, self.motion.basis)
        self.keyframes = prepared.timeline.keyframes
        self.stress = syllable_stress(self.keyframes)
        self.frame_seconds = np.array([float(t) for t in self.motion.times])

    def _phones(self, phonemes):
        for i, k in enumerate(self.keyframes):
            if k.phoneme in phonemes and k.state in (None, "start"):
                start = float(k.time)
                yield i, k, start, start + float(k.duration or 0)

    def jaw_angles(self, weights) -> np.ndarray:
        """(F,) the jaw angle, degrees, of frames of weights."""
        return self._jaw(weights)

    def vowel_peaks(self, middle: float = PEAK_MIDDLE) -> list:
        """Per vowel with a stress digit: its largest opening, cm, over the ``middle``
        share of its interval about its centre (1 ms samples), where its own gesture
        peaks: at its edges the opening is still its neighbours' (a schwa after /o/
        starts where the /o/ leaves the jaw)."""
        out = []
        for i, k in enumerate(self.keyframes):
            if k.stress is None or not k.duration:
                continue
            start, end = float(k.time), float(k.time + k.duration)
            margin = 0.5 * (1.0 - middle) * (end - start)
            opening = self.probe.shapes(self.motion.weights_at(
                list(dense_times(start + margin, end - margin))))
            out.append(PhonePeak(i, k.phoneme, k.stress, start, end,
                                 {"opening": float(opening["opening"].max())}))
        return out

    def consonants(self, phonemes) -> list:
        """Per consonant of ``phonemes``: the opening (cm) and jaw angle (degrees) at the
        middle of its interval (a plosive's closure and release together)."""
        out = []
        for i, k, start, end in self._phones(phonemes):
            middle = 0.5 * (start + end)
            weights = self.motion.weights_at([middle])
            out.append(PhonePeak(i, k.phoneme, self.stress[i], start, end, {
                "opening": float(self.probe.shapes(weights)["opening"][0]),
                "jaw": float(self.jaw_angles(weights)[0])}))
        return out

    def rounding(self, isolated: dict) -> list:
        """Per rounded phone (w, UW, OW) in a stressed syllable (1, 2 or unmarked): the
        output frame (30 fps grid of the motion) in its interval — the nearest frame when
        none falls inside — that best reaches its class's isolated shape, as shares of the
        isolated protrusion and width (``isolated``: class -> {protrusion, width})."""
        out = []
        for i, k, start, end in self._phones(tuple(ROUNDED)):
            if self.stress[i] == 0:
                continue
            inside = np.flatnonzero((self.frame_seconds >= start) & (self.frame_seconds < end))
            if not len(inside):
                inside = np.array([int(np.argmin(np.abs(self.frame_seconds - 0.5 * (start + end))))])
            shapes = self.probe.shapes(self.motion.frame_weights(int(inside[0]), int(inside[-1]) + 1))
            target = isolated[ROUNDED[k.phoneme]]
            protrusion = shapes["protrusion"] / target["protrusion"]
            width = shapes["width"] / target["width"]
            # The frame that is best on the worse of the two goals.
            score = np.minimum(protrusion / 0.75, 1.25 / width)
            best = int(np.argmax(score))
            out.append(PhonePeak(i, k.phoneme, self.stress[i], start, end, {
                "protrusion_share": float(protrusion[best]), "width_share": float(width[best]),
                "protrusion": float(shapes["protrusion"][best]),
                "width": float(shapes["width"][best])}))
        return out


def isolated_shapes(face, basis) -> dict:
    """class -> {opening, width, protrusion} of each rounded class's own pose, cm, over the
    library's ``basis`` (:func:`lipscript.motion.basis.library_basis`)."""
    probe = LipProbe(face, basis)
    out = {}
    for name in set(ROUNDED.values()):
        shapes = probe.shapes(basis.one_hot(name))
        out[name] = {key: float(value[0]) for key, value in shapes.items()}
    return out


def summary(evaluation: ProsodyEvaluation, isolated: dict) -> dict:
    """The goals' figures of one sentence: medians of stressed and unstressed vowel peaks and
    their ratio, the largest schwa peak, the smallest stressed open-vowel peak, the share of
    sibilants within 0.6 cm and 3°, the largest t/d/n opening, the worst rounding shares."""
    peaks = evaluation.vowel_peaks()
    primary = [p.values["opening"] for p in peaks if p.stress == 1]
    unstressed = [p.values["opening"] for p in peaks if p.stress == 0]
    schwa = [p.values["opening"] for p in peaks if p.stress == 0 and p.phoneme in SCHWA_PHONEMES]
    open_ = [p.values["opening"] for p in peaks if p.stress == 1 and p.phoneme in OPEN_PHONEMES]
    sibilants = evaluation.consonants(SIBILANTS)
    alveolars = evaluation.consonants(ALVEOLARS)
    rounded = evaluation.rounding(isolated)
    nan = float("nan")
    return {
        "primary_median": float(np.median(primary)) if primary else nan,
        "unstressed_median": float(np.median(unstressed)) if unstressed else nan,
        "stress_ratio": (float(np.median(unstressed) / np.median(primary))
                         if primary and unstressed else nan),
        "schwa_max": max(schwa, default=nan),
        "open_min": min(open_, default=nan),
        "sibilant_share": (float(np.mean([s.values["opening"] <= 0.6 and s.values["jaw"] <= 3.0
                                          for s in sibilants])) if sibilants else nan),
        "sibilant_max": max((s.values["opening"] for s in sibilants), default=nan),
        "sibilant_jaw_max": max((s.values["jaw"] for s in sibilants), default=nan),
        "alveolar_max": max((s.values["opening"] for s in alveolars), default=nan),
        "rounding_protrusion_min": min((r.values["protrusion_share"] for r in rounded), default=nan),
        "rounding_width_max": max((r.values["width_share"] for r in rounded), default=nan),
    }
