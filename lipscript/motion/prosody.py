"""Prosody in the speech model: lexical stress, reduced vowels, lengthening and rate, and
rounding, as per-phone jaw targets and lip amplitudes (``prosody:`` in
``visemes/coarticulation.yaml``; docs/motion.md "Jaw and lips").

Each phone of the timeline gets

- a **jaw target** θ_s, degrees: its own pose's jaw angle (its library columns' angles,
  blended as its weights are; a class's ``jaw.classes.X.angle`` instead where the file
  gives one), for a vowel scaled by its stress (``stress``) and by how
  long it is against its table duration (``duration``: phrase-final lengthening and a
  slow rate open the jaw more, a fast rate less; Lindblom 1963's undershoot); a reduced
  vowel (``reduced.phonemes`` with stress 0: schwa) turns the jaw at most
  ``reduced.jaw`` degrees; a stressed vowel's jaw dominance grows ``dominance`` times
  faster inside it (the factor on (p / hold)²: its reach outside is its class's), so that
  it holds its jaw against the consonants round it without carrying it into them;
- a **lip amplitude** in [0, 1]: a vowel's weight vector becomes a·(its pose) + (1 − a)·
  (the rest), a its stress's factor (a reduced vowel's ``reduced.lips``) times the
  duration factor where that is below 1, so unstressed vowels are a neutral mid shape
  rather than a weaker copy of the jaw's /a/;
- rounding: the lip dominance of a rounded class (``rounding.classes``) in a stressed
  syllable is multiplied by ``rounding.magnitude``, so that a short stressed /w/ or /u/
  reaches its protrusion against its neighbours (English rounding is a lip gesture of its
  own: Bell-Berti & Harris 1982).

A vowel written with stress 1 (``AH1``) or without a digit gets its full target.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np


@dataclass(frozen=True)
class ProsodyParameters:
    """``prosody:`` of coarticulation.yaml (see the file for the meaning)."""

    stress: dict  # stress digit -> (jaw factor, lip amplitude, jaw dominance factor)
    reduced_phonemes: tuple
    reduced_jaw: float
    reduced_lips: float
    duration_exponent: float
    duration_range: tuple
    rounding_classes: tuple
    rounding_magnitude: float


def read_prosody(section, reader, positive) -> ProsodyParameters:
    """Check and read the ``prosody`` section (``reader``: the file's reader; a bad value
    is an error naming the file and key)."""
    section = reader.mapping(section, "prosody")
    reader.unknown_keys(section, ("stress", "reduced", "duration", "rounding"), "prosody", "key")
    for key in ("stress", "reduced", "duration", "rounding"):
        if key not in section:
            reader.fail(f"prosody.{key}", "missing")

    def share(value, key):
        # At most 1: a vowel's weights stay a convex blend of its pose and the rest.
        number = positive(value, key)
        if number > 1:
            reader.fail(key, f"must be at most 1, got {value!r}")
        return number

    def fields(key, names):
        entry = reader.mapping(section[key], f"prosody.{key}")
        reader.unknown_keys(entry, names, f"prosody.{key}", "key")
        for name in names:
            if name not in entry:
                reader.fail(f"prosody.{key}.{name}", "missing")
        return entry

    stress = fields("stress", ("primary", "secondary", "unstressed"))
    stresses = {}
    for digit, name in ((1, "primary"), (2, "secondary"), (0, "unstressed")):
        pair = reader.mapping(stress[name], f"prosody.stress.{name}")
        reader.unknown_keys(pair, ("jaw", "lips", "dominance"), f"prosody.stress.{name}", "key")
        stresses[digit] = (positive(pair.get("jaw"), f"prosody.stress.{name}.jaw"),
                           share(pair.get("lips"), f"prosody.stress.{name}.lips"),
                           positive(pair.get("dominance"), f"prosody.stress.{name}.dominance"))
    reduced = fields("reduced", ("phonemes", "jaw", "lips"))
    phonemes = reduced["phonemes"]
    if not isinstance(phonemes, list) or not all(isinstance(p, str) for p in phonemes):
        reader.fail("prosody.reduced.phonemes", "expected a list of phoneme symbols")
    duration = fields("duration", ("exponent", "low", "high"))
    low = positive(duration["low"], "prosody.duration.low")
    high = positive(duration["high"], "prosody.duration.high")
    if low > high:
        reader.fail("prosody.duration.low", f"must be at most high ({high:g}), got {low:g}")
    rounding = fields("rounding", ("classes", "magnitude"))
    classes = rounding["classes"]
    if not isinstance(classes, list) or not all(isinstance(c, str) for c in classes):
        reader.fail("prosody.rounding.classes", "expected a list of class names")
    return ProsodyParameters(
        stresses, tuple(p.upper() for p in phonemes),
        positive(reduced["jaw"], "prosody.reduced.jaw"), share(reduced["lips"], "prosody.reduced.lips"),
        positive(duration["exponent"], "prosody.duration.exponent"), (low, high),
        tuple(classes), positive(rounding["magnitude"], "prosody.rounding.magnitude"))


def syllable_stress(keyframes) -> list:
    """Each keyframe's syllable stress: a vowel's own (None without a digit), a consonant's
    the nearest vowel's in its word (the following one on a tie: an onset), None for a
    phone outside words and for a word without a marked vowel."""
    marked = [i for i, k in enumerate(keyframes) if k.stress is not None]
    by_word = {}
    for i in marked:
        by_word.setdefault(keyframes[i].word_index, []).append(i)
    out = []
    for i, k in enumerate(keyframes):
        if k.stress is not None or k.word is None or k.word_index not in by_word:
            out.append(k.stress)
            continue
        nearest = min(by_word[k.word_index], key=lambda v: (abs(v - i), v < i))
        out.append(keyframes[nearest].stress)
    return out


def prosodic_phones(timeline, phones, angles: np.ndarray, parameters, basis, table=None):
    """(lip phones, jaw phones): ``phones`` (:class:`~.speech.Phones`) with the vowels'
    lip amplitudes and the rounded classes' dominances of :mod:`this module <.prosody>`,
    and the jaw channel's phones (weights: (S, 1) jaw targets, degrees; the jaw
    dominances of ``parameters.jaw``). ``angles`` (J0,) the library columns' jaw angles."""
    from ..language.phonemes import load_table

    table = table if table is not None else load_table()
    prosody, keys = parameters.prosody, timeline.keyframes
    weights = np.array(phones.weights, dtype=float)
    target = weights @ angles
    magnitude = np.array(phones.magnitude, dtype=float)
    rest = np.zeros(weights.shape[1])
    if "sil" in basis.names:
        rest[basis.index("sil")] = 1.0
    jaw = [parameters.jaw.dominance(k.viseme, k.state) for k in keys]
    jaw_growth = np.ones(len(keys))
    stress = syllable_stress(keys)
    for i, k in enumerate(keys):
        own = parameters.jaw.angle(k.viseme, k.state)
        if own is not None:
            target[i] = own
        phoneme = table.get(k.phoneme)
        if phoneme is not None and phoneme.vowel and prosody is not None:
            jaw_factor, lips, dominance = prosody.stress.get(k.stress, (1.0, 1.0, 1.0))
            jaw_growth[i] = dominance
            lengthening = _duration_factor(k, phoneme, prosody)
            if k.stress == 0 and k.phoneme.upper() in prosody.reduced_phonemes:
                # Reduced vowels do not open up when lengthened (phrase-final schwa).
                target[i] = min(target[i], prosody.reduced_jaw) * min(lengthening, 1.0)
                lips = prosody.reduced_lips
            else:
                target[i] *= jaw_factor * lengthening
            share = lips * min(lengthening, 1.0)  # lengthening opens the jaw, not the lips
            weights[i] = share * weights[i] + (1.0 - share) * rest
        if (prosody is not None and k.viseme in prosody.rounding_classes
                and stress[i] != 0):
            magnitude[i] *= prosody.rounding_magnitude
    jaw_phones = replace(phones, weights=target[:, None], growth=jaw_growth,
                         magnitude=np.array([d.magnitude for d in jaw]),
                         anticipation=np.array([d.anticipation for d in jaw]),
                         carryover=np.array([d.carryover for d in jaw]))
    return replace(phones, weights=weights, magnitude=magnitude), jaw_phones


def _duration_factor(keyframe, phoneme, prosody) -> float:
    """(duration / table duration)^exponent within the range: > 1 for a lengthened vowel
    (phrase-final, slow), < 1 for a compressed one (fast)."""
    if not keyframe.duration or not phoneme.duration:
        return 1.0
    low, high = prosody.duration_range
    ratio = float(keyframe.duration) / float(phoneme.duration)
    return float(np.clip(ratio ** prosody.duration_exponent, low, high))
