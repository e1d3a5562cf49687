"""Head motion and brow raises that go with the speech (``@head``, ``@gaze``, ``@brows``).

Talkers move their heads with the prosody of what they say, and listeners understand them
better for it (Munhall et al. 2004); nods and brow raises mark pitch accents and phrase
ends (Graf et al. 2002, "Visual prosody"). This module reads the script's prosody from its
plan — words, their stressed vowels (the CMU stress digit of a phoneme: ``AY1``) and the
pauses between phrases — and makes, deterministically (no randomness: the same script gives
the same rows):

- **idle sway**: a sum of slow sines (0.05-0.31 Hz) on every axis, a fraction of a degree;
  in silence this is all the head does;
- **phrase posture**: each phrase turns and tilts the head a little (yaw and roll targets
  that alternate from phrase to phrase), lifting it slightly as the phrase starts; the
  changes fall on the pauses between phrases, eased over :data:`POSTURE_EASE_S`;
- **nods**: a downward nod on the stressed vowel of every accented word, larger on a
  phrase's last accent (:data:`FINAL_NOD_DEG`);
- **brow raises** (a weight curve for the FE-solved ``brows.raise`` column,
  :mod:`.brows`): on each phrase's first accent and on long-voweled accents, at least
  :data:`BROW_GAP_S` apart.

The head's components are smooth functions of time (Gaussian bumps and Gaussian-eased
steps, widths ≥ 0.13 s): its curves have no energy above 4 Hz. The brow raises ramp on C²
smootherstep edges (0.15 s), exactly 0 outside their spans. Any instant is evaluated on its
own (a chunk of frames costs its length times the events near it).

Rows are the :data:`~.rigid.CHANNELS` (head pitch, yaw, roll; gaze yaw, pitch), degrees.
With ``@gaze camera`` the eyes look where the gaze model (:func:`gaze_angles`,
``lipscript.motion.gaze``: fixations on the camera, saccades away and back) says, in the
world: they counter-rotate against the head's turn (:func:`counter_rotated`, the
vestibulo-ocular reflex), so a gaze on the camera stays on it as the head moves.
``@gaze still`` keeps them straight ahead in the head (zeros).

Where the script has a recording (``@audio``: an aligned recording, or the voice of
``lipc say``), its pitch and level are read too (:mod:`lipscript.speech.pitch`): each
accent's **prominence** is the F0 peak over its stressed vowel in semitones above its
phrase's median F0, plus a quarter of its level's rise (dB) above the phrase's median
level. The nod then peaks with the pitch peak and scales with the prominence, and the brows
rise on the prominent accents (:data:`BROW_PROMINENCE`) instead of by the vowel-length rule;
an accent the voice does not mark (prominence below :data:`ACCENT_PROMINENCE`) nods only
slightly. Without a recording, only stress digits and words are read.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .curves import float_seconds

#: A rest at least this long between words ends a phrase, s (punctuation pauses are 0.2 s
#: or more; a word-internal rest is shorter).
PHRASE_PAUSE_S = 0.15
#: Idle sway per axis (pitch, yaw, roll): (frequency Hz, amplitude deg, phase rad) triples.
#: RMS about 0.45°, 0.55° and 0.35°: a still-seated talker's slow drift.
SWAY = (
    ((0.07, 0.35, 0.3), (0.13, 0.4, 2.1), (0.29, 0.2, 4.0)),
    ((0.05, 0.45, 1.2), (0.11, 0.5, 5.0), (0.23, 0.2, 0.7)),
    ((0.09, 0.3, 3.3), (0.17, 0.3, 1.0), (0.31, 0.15, 2.6)),
)
#: Per phrase, cycled: the head's yaw and roll targets, deg, and its lift (negative pitch).
PHRASE_YAW_DEG = (1.6, -1.2, 0.6, -1.8, 1.0)
PHRASE_ROLL_DEG = (-1.4, 1.0, -0.6, 1.5, -1.0)
PHRASE_LIFT_DEG = 0.9
#: The Gaussian that eases the posture's steps, s (its spectrum at 4 Hz: e^-28).
POSTURE_EASE_S = 0.3
#: Nods: the peak after the stressed vowel's onset, s, the Gaussian's width, s, and the
#: size on a phrase's last accent and on the others, deg (down).
NOD_DELAY_S = 0.08
NOD_WIDTH_S = 0.13
FINAL_NOD_DEG = 2.4
ACCENT_NOD_DEG = 1.0
#: Brow raises: the weight on a phrase's first accent and on other (long-voweled) accents,
#: the shortest stressed vowel that earns the latter, s, the least gap between raises, s,
#: when a raise starts before the vowel and how long it holds after it, s, and how long
#: its rise and its fall take, s.
BROW_FIRST = 0.75
BROW_OTHER = 0.55
BROW_LONG_VOWEL_S = 0.12
BROW_GAP_S = 0.9
BROW_LEAD_S = 0.1
BROW_HOLD_S = 0.35
BROW_RAMP_S = 0.15
#: With a recording: an accent's prominence (semitones + dB / 4 above its phrase) that
#: marks it as pitch-accented, the nod's gain per unit of prominence (from half the size
#: at 0 to 1.6 times at 5.5), the prominence that raises the brows, how far round the
#: vowel its pitch peak is looked for, s, and the nod's lag after the peak, s.
ACCENT_PROMINENCE = 1.0
NOD_GAIN_PER_PROMINENCE = 0.2
NOD_GAIN_RANGE = (0.5, 1.6)
BROW_PROMINENCE = 2.0
PEAK_REACH_S = 0.06
PEAK_NOD_DELAY_S = 0.03
#: Bumps farther than this many widths from an instant are left out of it (e^-32).
_REACH = 8.0

#: Words that do not carry a pitch accent in ordinary speech (function words), lower case.
FUNCTION_WORDS = frozenset(
    "a an the to of and or but nor in on at by for with from into onto as so if than that "
    "this these those is am are was were be been being do does did has have had will would "
    "shall should can could may might must i you he she it we they me him her us them my "
    "your his its our their mine yours there here then".split())


@dataclass(frozen=True)
class Accent:
    """One accented word: its stressed vowel's onset ``time`` and ``duration``, s, the
    ``word`` (None for a script written in phonemes), its ``phrase`` index, and whether it
    is its phrase's first and last accent. With a recording, ``prominence`` (semitones
    plus a quarter of the dB above its phrase; None without one or where the vowel is not
    voiced) and ``peak``, the time of its pitch peak, s."""

    time: float
    duration: float
    word: str | None
    phrase: int
    first: bool
    last: bool
    prominence: float | None = None
    peak: float | None = None

    @property
    def pitch_accented(self) -> bool | None:
        """Whether the voice marks it (None: no recording, or not voiced)."""
        return None if self.prominence is None else self.prominence >= ACCENT_PROMINENCE


@dataclass(frozen=True)
class Prosody:
    """What the head and brows follow: the ``accents`` in order and the ``phrases`` as
    (start, end) times, s (each from its first to its last spoken keyframe's end)."""

    accents: tuple
    phrases: tuple


def _primary_stress(keyframe) -> bool:
    """Whether the keyframe is a primary-stressed vowel: the planner's ``stress`` where it
    has one (1 primary), else the CMU digit its token was written with."""
    stress = getattr(keyframe, "stress", None)
    if isinstance(stress, (int, np.integer)) and not isinstance(stress, bool):
        return int(stress) == 1
    token = str(keyframe.token).split("(")[0].split(".")[0]
    return token[-1:] == "1"


def _is_rest(keyframe) -> bool:
    return keyframe.phoneme == "_"


def prosody(timeline, contour=None) -> Prosody:
    """The accents and phrases of ``timeline``'s keyframes (:class:`Prosody`); with
    ``contour`` (a :class:`lipscript.speech.pitch.VoiceContour` of the script's recording)
    each accent's prominence and pitch peak (:func:`with_prominence`)."""
    keys = timeline.keyframes
    phrases, words = [], []  # words: (phrase, word text, [(time, duration, stressed)])
    phrase, start, end, current = -1, None, None, None
    # A stage lasts until the next keyframe (the last: to the end of the hold).
    ends = [float(k.time) for k in keys[1:]] + [float(timeline.duration)]
    for key, stage_end in zip(keys, ends):
        time = float(key.time)
        duration = max(stage_end - time, 0.0)
        if _is_rest(key):
            if duration >= PHRASE_PAUSE_S and start is not None:
                phrases.append((start, end))
                start = None
            current = None
            continue
        if start is None:
            phrase, start = phrase + 1, time
        end = time + duration
        if current is None or current[1] != key.word_index:
            current = [phrase, key.word_index, key.word, []]
            words.append(current)
        current[3].append((time, duration, _primary_stress(key)))
    if start is not None:
        phrases.append((start, end))
    accents = []
    for phrase, _, word, phones in words:
        stressed = [(t, d) for t, d, s in phones if s]
        text = word.lower().strip(".,;:!?'\"") if word else None
        if not stressed or (text in FUNCTION_WORDS):
            continue
        accents.append((stressed[0][0], stressed[0][1], word, phrase))
    marked = []
    for k, (time, duration, word, phrase) in enumerate(accents):
        first = k == 0 or accents[k - 1][3] != phrase
        last = k + 1 == len(accents) or accents[k + 1][3] != phrase
        marked.append(Accent(time, duration, word, phrase, first, last))
    found = Prosody(tuple(marked), tuple(phrases))
    return found if contour is None else with_prominence(found, contour)


def with_prominence(found: Prosody, contour) -> Prosody:
    """``found`` with each accent's ``prominence`` and ``peak`` read from ``contour``: the
    highest F0 within :data:`PEAK_REACH_S` of its stressed vowel, in semitones above the
    median F0 of its phrase's voiced frames, plus a quarter of the level's rise there (dB)
    above the phrase's median level."""
    from dataclasses import replace

    baselines = []
    for start, end in found.phrases:
        frames = contour.window(start, end)
        f0, level = contour.f0[frames], contour.level[frames]
        voiced = ~np.isnan(f0)
        baselines.append((np.median(f0[voiced]), np.median(level[voiced]))
                         if voiced.sum() >= 3 else None)
    marked = []
    for accent in found.accents:
        frames = contour.window(accent.time - PEAK_REACH_S,
                                accent.time + accent.duration + PEAK_REACH_S)
        f0, level = contour.f0[frames], contour.level[frames]
        base = baselines[accent.phrase] if accent.phrase < len(baselines) else None
        if base is None or np.isnan(f0).all():
            marked.append(accent)
            continue
        top = int(np.nanargmax(f0))
        semitones = 12.0 * np.log2(f0[top] / base[0])
        rise = float(np.max(level[~np.isnan(f0)])) - base[1]
        marked.append(replace(accent, prominence=float(semitones + rise / 4.0),
                              peak=float(contour.times[frames][top])))
    return Prosody(tuple(marked), found.phrases)


def _gaussian_bumps(t: np.ndarray, centres: np.ndarray, sizes: np.ndarray,
                    width: float) -> np.ndarray:
    """(F,) Σ_k sizes[k] · exp(−(t − centres[k])² / 2 width²) at ``t`` (F,) s, from the
    bumps within :data:`_REACH` widths of each instant only (``centres`` sorted)."""
    out = np.zeros(len(t))
    if not len(centres):
        return out
    low = np.searchsorted(centres, t - _REACH * width)
    high = np.searchsorted(centres, t + _REACH * width)
    for offset in range(int((high - low).max(initial=0))):
        k = low + offset
        valid = k < high
        k = np.minimum(k, len(centres) - 1)
        out += np.where(valid, sizes[k] * np.exp(-0.5 * ((t - centres[k]) / width) ** 2), 0.0)
    return out


def _eased_boxes(t: np.ndarray, starts: np.ndarray, ends: np.ndarray, values: np.ndarray,
                 ease: float) -> np.ndarray:
    """(F, C) Σ_k values[k] · box_k(t): each box 1 over [starts[k], ends[k]] and 0 outside,
    its edges eased by a Gaussian of width ``ease`` s (the box convolved with it: an erf
    step); ``values`` (k, C)."""
    from scipy.special import erf

    out = np.zeros((len(t), values.shape[1] if values.ndim == 2 else 1))
    if not len(starts):
        return out
    scale = np.sqrt(2.0) * ease
    # Only the boxes whose eased edges reach these instants (a chunk of a long script).
    reach = _REACH * ease
    near = (ends > t.min(initial=np.inf) - reach) & (starts < t.max(initial=-np.inf) + reach)
    for start, end, value in zip(starts[near], ends[near], values[near]):
        box = 0.5 * (erf((t - start) / scale) - erf((t - end) / scale))
        out += box[:, None] * value[None, :]
    return out


def nods(accents) -> tuple:
    """(k,) the nods' peak times, s, and (k,) their sizes, deg (down), of ``accents``: after
    the stressed vowel's onset, or with a recording just after the pitch peak, scaled by
    the prominence (:data:`NOD_GAIN_PER_PROMINENCE`); sorted by time."""
    times, sizes = [], []
    for accent in accents:
        size = FINAL_NOD_DEG if accent.last else ACCENT_NOD_DEG
        if accent.prominence is None:
            times.append(accent.time + NOD_DELAY_S)
        else:
            times.append(accent.peak + PEAK_NOD_DELAY_S)
            low, high = NOD_GAIN_RANGE
            size *= float(np.clip(low + NOD_GAIN_PER_PROMINENCE * accent.prominence, low, high))
        sizes.append(size)
    order = np.argsort(times, kind="stable")
    return np.asarray(times, dtype=float)[order], np.asarray(sizes, dtype=float)[order]


def sway(t: np.ndarray) -> np.ndarray:
    """(F, 3) the idle sway's (pitch, yaw, roll), deg, at ``t`` (F,) s."""
    return np.column_stack([sum(a * np.sin(2 * np.pi * f * t + p) for f, a, p in axis)
                            for axis in SWAY])


class HeadMotion:
    """The rigid rows of a timeline: ``at(times)`` -> (F, 5) degrees (:data:`.rigid.CHANNELS`).

    head : ``natural`` (sway, posture and nods from :func:`prosody`) or ``still`` (zeros).
    gaze : ``camera`` (the eyes counter-rotate against the head and follow the gaze model)
        or ``still`` (zeros: straight ahead in the head).
    pivot : (3,) cm, the face's head pivot (kept for the exports; the angles do not use it).
    """

    def __init__(self, timeline, head: str = "natural", gaze: str = "camera", pivot=None,
                 contour=None):
        self.head, self.gaze = head, gaze
        #: (3,) cm, the point the head turns about (:func:`.rigid.head_pivot`), for exports.
        self.pivot = None if pivot is None else np.asarray(pivot, dtype=float)
        self.duration = float(timeline.duration)
        self.prosody = prosody(timeline, contour)
        accents = self.prosody.accents
        self._nod_times, self._nod_sizes = nods(accents)
        phrases = np.array(self.prosody.phrases, dtype=float).reshape(-1, 2)
        count = len(phrases)
        self._phrases = phrases
        self._posture = np.column_stack([
            np.full(count, -PHRASE_LIFT_DEG),
            np.resize(np.asarray(PHRASE_YAW_DEG, dtype=float), count),
            np.resize(np.asarray(PHRASE_ROLL_DEG, dtype=float), count)]).reshape(count, 3)

    def head_angles(self, t: np.ndarray) -> np.ndarray:
        """(F, 3) head (pitch, yaw, roll), deg, at ``t`` (F,) float s."""
        if self.head == "still":
            return np.zeros((len(t), 3))
        angles = sway(t) + _eased_boxes(t, self._phrases[:, 0], self._phrases[:, 1],
                                        self._posture, POSTURE_EASE_S)
        angles[:, 0] += _gaussian_bumps(t, self._nod_times, self._nod_sizes, NOD_WIDTH_S)
        return angles

    def eye_angles(self, t) -> np.ndarray:
        """(F, 2) the eyes' (yaw, pitch) in the head, deg, at ``t`` (F,) s: the rows' gaze
        channels (what the upper lids follow, :class:`~.blink.LidFollow`)."""
        return self.at(t)[:, 3:]

    def at(self, times) -> np.ndarray:
        """(F, 5) rigid rows, deg, at ``times`` (s; Fractions or floats)."""
        t = float_seconds(times)
        head = self.head_angles(t)
        gaze = np.zeros((len(t), 2))
        if self.gaze == "camera":
            # The gaze model's direction is in the world (relative to looking into the
            # lens); the eyes turn in the head, so they take the head's turn back.
            gaze = counter_rotated(head, gaze_angles(t, self.duration))
        return np.column_stack([head, gaze])


def gaze_direction(gaze: np.ndarray) -> np.ndarray:
    """(F, 3) unit directions R_y(yaw) R_x(pitch) (0, 0, 1) of gaze angles (F, 2) deg
    (yaw, pitch; :mod:`.rigid`'s conventions: positive pitch looks down, toward −y)."""
    yaw, pitch = np.radians(np.asarray(gaze, dtype=float).reshape(-1, 2)).T
    return np.column_stack([np.sin(yaw) * np.cos(pitch), -np.sin(pitch), np.cos(yaw) * np.cos(pitch)])


def gaze_of_direction(direction: np.ndarray) -> np.ndarray:
    """(F, 2) deg (yaw, pitch) of unit directions (F, 3): :func:`gaze_direction`'s inverse."""
    d = np.asarray(direction, dtype=float).reshape(-1, 3)
    angles = np.column_stack([np.arctan2(d[:, 0], d[:, 2]), np.arcsin(np.clip(-d[:, 1], -1.0, 1.0))])
    return np.degrees(angles) + 0.0  # no negative zeros


def counter_rotated(head: np.ndarray, world_gaze: np.ndarray) -> np.ndarray:
    """(F, 2) deg, the eyes' (yaw, pitch) in the head that look along ``world_gaze``
    (F, 2) deg (the gaze relative to the camera's axis, +z) with the head turned by
    ``head`` (F, 3) deg (pitch, yaw, roll): R_headᵀ applied to the world direction, exact
    for any turn (the roll too; a difference of angles is only near it for small ones)."""
    from .rigid import head_rotation

    head = np.asarray(head, dtype=float).reshape(-1, 3)
    rows = np.column_stack([head, np.zeros((len(head), 2))])
    turned = np.einsum("fji,fj->fi", head_rotation(rows).reshape(-1, 3, 3), gaze_direction(world_gaze))
    return gaze_of_direction(turned)


def gaze_angles(times: np.ndarray, duration: float) -> np.ndarray:
    """(F, 2) the gaze model's (yaw, pitch), deg, relative to looking into the camera:
    :func:`lipscript.motion.gaze.gaze_angles` where it exists, else zeros."""
    try:
        from .gaze import gaze_angles as model
    except ImportError:
        return np.zeros((len(times), 2))
    return np.asarray(model(np.asarray(times, dtype=float), duration), dtype=float).reshape(-1, 2)


class BrowCurve:
    """The ``brows.raise`` column's weight, in [0, 1]: ``at(times)`` -> (F,).

    A raise rises over :data:`BROW_RAMP_S` from :data:`BROW_LEAD_S` before its stressed
    vowel, holds until :data:`BROW_HOLD_S` after it (or its phrase's end, if sooner) and
    falls over :data:`BROW_RAMP_S`: smootherstep ramps (C²), so outside its span the weight
    is exactly 0 and a pause away from any accent holds the rest pose exactly."""

    def __init__(self, prosody_: Prosody):
        chosen, last = [], -np.inf
        for accent in prosody_.accents:
            if not _raises_brows(accent):
                continue
            if accent.time - last < BROW_GAP_S:
                continue
            chosen.append((accent, BROW_FIRST if accent.first else BROW_OTHER))
            last = accent.time
        self.raises = tuple((a.time, w) for a, w in chosen)
        phrase_end = {k: end for k, (_, end) in enumerate(prosody_.phrases)}
        starts = np.array([a.time - BROW_LEAD_S for a, _ in chosen]).reshape(-1)
        ends = np.array([min(a.time + BROW_HOLD_S, phrase_end.get(a.phrase, np.inf))
                         for a, _ in chosen]).reshape(-1)
        self._starts, self._ends = starts, np.maximum(ends, starts + BROW_RAMP_S)
        self._sizes = np.array([w for _, w in chosen]).reshape(-1)

    def at(self, t: np.ndarray) -> np.ndarray:
        """(F,) the weight at ``t`` (F,) float s: 1 − Π(1 − w_k raise_k), so overlapping
        raises never pass 1."""
        t = np.asarray(t, dtype=float)
        keep = np.ones(len(t))
        if not len(t):
            return keep - 1.0
        span = (self._ends + BROW_RAMP_S > t.min()) & (self._starts < t.max())
        for start, end, size in zip(self._starts[span], self._ends[span], self._sizes[span]):
            shape = _smootherstep((t - start) / BROW_RAMP_S) * (1.0 - _smootherstep((t - end) / BROW_RAMP_S))
            keep *= 1.0 - size * shape
        return 1.0 - keep


def _raises_brows(accent: Accent) -> bool:
    """Whether an accent earns a brow raise: with a recording, a prominent one
    (:data:`BROW_PROMINENCE`); without, a phrase's first or a long-voweled one."""
    if accent.prominence is not None:
        return accent.prominence >= BROW_PROMINENCE
    return accent.first or accent.duration >= BROW_LONG_VOWEL_S


def _smootherstep(x: np.ndarray) -> np.ndarray:
    """(F,) 0 below 0, 1 above 1, 6x⁵ − 15x⁴ + 10x³ between (C²)."""
    x = np.clip(x, 0.0, 1.0)
    return x * x * x * (x * (6.0 * x - 15.0) + 10.0)


class BrowingCurves:
    """A motion model's curves with the ``brows.raise`` weight appended: ``at(times)``."""

    def __init__(self, curves, timeline, contour=None):
        self.curves = curves
        self.brows = BrowCurve(prosody(timeline, contour))

    def at(self, times) -> np.ndarray:
        base = self.curves.at(times)
        return np.hstack([base, self.brows.at(float_seconds(times))[:, None]])

    def __getattr__(self, name):
        return getattr(self.curves, name)

