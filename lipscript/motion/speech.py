"""``@interp speech``: coarticulated weight curves with articulatory constraints.

Each timeline keyframe is a phone over its interval [start, end) (a plosive's ``.start`` is
its closure, ``.end`` its release; the last keyframe's interval is its hold, or the instant
itself without one). Every phone exerts a dominance over time (Cohen & Massaro 1993, with a
plateau that grows inside the phone and smooth bumps of finite reach outside it; the
formulas and every number are in ``visemes/coarticulation.yaml``), and a frame's library
weights are the dominance-weighted mean of the phones' weight vectors. On top of the blend:

- labiodental contact: over an f/v interval the lower inner lip goes where the class's own
  pose puts it, under the upper incisors (ramped in and out);
- bilabial closure: over a closure interval each upper/lower inner-lip pair meets at its
  rest gap, about the midpoint of where the blend puts it (ramped in and out);
- no crossing: no pair's gap falls below ``min_gap``;
- tongue–teeth contact: no tongue node lies inside a tooth (:mod:`.tongue_contact`).

Each lip correction moves a few inner-lip coordinates; the rest of the face follows by the
FE model's response (the lip columns of :mod:`.constraints`, appended to the library
basis); the tongue's contact loads act on the tongue's FE model (the tongue columns, after
the lip columns). So the result is still pose = rest + Σ w_j D_j over fixed columns.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import VisemeError
from .basis import PoseBasis, pose_name
from .constraints import LipCoordinates, lip_basis
from .curves import float_seconds
from .jaw_channel import JawSplit, jaw_weights
from .prosody import prosodic_phones
from .tongue_contact import TongueContact
from .tongue_targets import RAMPS as TARGET_RAMPS, TongueTargets

PARAMETERS_FILE = "coarticulation.yaml"
#: Width, cm, of the rounded corner of the no-crossing correction, so that it starts and
#: stops without a velocity jump: the lips may cross by at most this much (0.05 mm).
CROSSING_SMOOTHING = 0.005
#: The share of an m's release stage (``m.end``) its lips stay closed over: they open
#: nearer the murmur's end than 40 ms before it, and no faster than lips open. 0.5 with the
#: jaw channel's wider stressed vowels opened "mama papa" at 35.8 cm/s (the goal is 30);
#: 0.2 at 28.9 (0: 26.7). `lipc say` writes an m as one closed stage ending at its
#: murmur's measured end, so this acts in timed scripts only.
M_CLOSED_RELEASE = 0.2
#: Frames evaluated at once (bounds memory to chunk × (columns + phones within reach)).
TIME_CHUNK = 4096


@dataclass(frozen=True)
class Dominance:
    """One class's (or class.state's) dominance: magnitude, and reaches in s."""

    magnitude: float
    anticipation: float
    carryover: float


@dataclass(frozen=True)
class SpeechParameters:
    """The contents of ``coarticulation.yaml`` (see that file for the meaning)."""

    defaults: Dominance
    hold: float
    classes: dict
    closure_poses: tuple
    closure_ramps: tuple
    contact_poses: tuple
    contact_ramps: tuple
    min_gap: float
    path: Path
    #: The jaw channel's dominances (``jaw:``); None: one weighting for jaw and lips.
    jaw: "JawDominances | None" = None
    #: Stress, reduction, lengthening and rounding (``prosody:``, :mod:`.prosody`).
    prosody: object = None

    def dominance(self, viseme: str, state: str | None) -> Dominance:
        """The dominance of a phone of class ``viseme`` in ``state``: the ``class.state``
        entry, else the class's, else the defaults."""
        return _lookup(self.classes, self.defaults, viseme, state)


@dataclass(frozen=True)
class JawDominances:
    """The jaw channel's dominances (``jaw:`` in coarticulation.yaml): per class, as the
    lips' are, with their own magnitudes and reaches."""

    defaults: Dominance
    classes: dict
    #: class (or class.state) -> the jaw angle, degrees, its phones aim at instead of
    #: their pose's own.
    angles: dict

    def dominance(self, viseme: str, state: str | None) -> Dominance:
        return _lookup(self.classes, self.defaults, viseme, state)

    def angle(self, viseme: str, state: str | None) -> float | None:
        """The class's jaw target, degrees, where the file gives one (else None)."""
        return _lookup(self.angles, None, viseme, state)


def _lookup(classes: dict, defaults: Dominance, viseme: str, state) -> Dominance:
    """The ``class.state`` entry, else the class's, else the defaults."""
    for key in (pose_name(viseme, state), viseme):
        if key in classes:
            return classes[key]
    return defaults


def load_parameters(path=None) -> SpeechParameters:
    """Read and check the speech model's parameters (default: the built-in library's)."""
    from ..resources import visemes_dir
    from ..viseme.format import read_yaml_file

    path = Path(path) if path is not None else visemes_dir() / PARAMETERS_FILE
    document, _, reader = read_yaml_file(path, "speech model file")
    document = reader.mapping(document, "")
    reader.unknown_keys(document, ("defaults", "hold", "classes", "constraints", "jaw",
                                   "prosody"), "", "key")
    for key in ("defaults", "hold", "classes", "constraints"):
        if key not in document:
            reader.fail(key, "missing")

    def positive(value, key):
        number = reader.number(value, key)
        if number is None or number <= 0:
            reader.fail(key, f"must be a positive number, got {value!r}")
        return number

    def dominance(entry, key, base=None):
        entry = reader.mapping(entry, key)
        fields = ("magnitude", "anticipation", "carryover")
        reader.unknown_keys(entry, fields, key, "key")
        values = {}
        for field in fields:
            if field in entry:
                values[field] = positive(entry[field], f"{key}.{field}")
            elif base is None:
                reader.fail(f"{key}.{field}", "missing")
            else:
                values[field] = getattr(base, field)
        return Dominance(**values)

    defaults = dominance(document["defaults"], "defaults")
    classes = {str(name): dominance(entry, f"classes.{name}", defaults)
               for name, entry in reader.mapping(document["classes"], "classes").items()}
    constraints = reader.mapping(document["constraints"], "constraints")
    reader.unknown_keys(constraints, ("closure", "contact", "crossing"), "constraints", "key")

    def constraint(name):
        key = f"constraints.{name}"
        entry = reader.mapping(constraints.get(name, {}), key)
        reader.unknown_keys(entry, ("classes", "ramp_in", "ramp_out"), key, "key")
        names = entry.get("classes", [])
        if not isinstance(names, list) or not all(isinstance(n, str) for n in names):
            reader.fail(f"{key}.classes", "expected a list of class names")
        ramps = tuple(positive(entry.get(r, 0.03), f"{key}.{r}") for r in ("ramp_in", "ramp_out"))
        return tuple(names), ramps

    closure, closure_ramps = constraint("closure")
    contact, contact_ramps = constraint("contact")
    crossing = reader.mapping(constraints.get("crossing", {}), "constraints.crossing")
    reader.unknown_keys(crossing, ("min_gap",), "constraints.crossing", "key")
    min_gap = reader.number(crossing.get("min_gap", 0.0), "constraints.crossing.min_gap")
    jaw = None
    if "jaw" in document:
        section = reader.mapping(document["jaw"], "jaw")
        reader.unknown_keys(section, ("defaults", "classes"), "jaw", "key")
        jaw_defaults = dominance(section.get("defaults", {}), "jaw.defaults", defaults)
        jaw_classes, angles = {}, {}
        for name, entry in reader.mapping(section.get("classes", {}), "jaw.classes").items():
            key = f"jaw.classes.{name}"
            entry = dict(reader.mapping(entry, key))
            if "angle" in entry:
                angles[str(name)] = reader.number(entry.pop("angle"), f"{key}.angle")
                if angles[str(name)] is None or not 0 <= angles[str(name)] <= 30:
                    reader.fail(f"{key}.angle", "must be a number of degrees from 0 to 30")
            jaw_classes[str(name)] = dominance(entry, key, jaw_defaults)
        jaw = JawDominances(jaw_defaults, jaw_classes, angles)
    prosody = None
    if "prosody" in document:
        from .prosody import read_prosody

        prosody = read_prosody(document["prosody"], reader, positive)
    return SpeechParameters(defaults, positive(document["hold"], "hold"), classes, closure,
                            closure_ramps, contact, contact_ramps, float(min_gap or 0.0), path,
                            jaw, prosody)


def check_classes(parameters: SpeechParameters, basis: PoseBasis) -> None:
    """Every class the parameters name must be a column of the library."""
    known = set(basis.names)
    named = [(f"classes.{n}", n) for n in parameters.classes]
    named += [("constraints.closure.classes", n) for n in parameters.closure_poses]
    named += [("constraints.contact.classes", n) for n in parameters.contact_poses]
    if parameters.jaw is not None:
        named += [(f"jaw.classes.{n}", n) for n in parameters.jaw.classes]
    if parameters.prosody is not None:
        named += [("prosody.rounding.classes", n) for n in parameters.prosody.rounding_classes]
    for key, name in named:
        if name not in known:
            from ..diagnostics import close_matches

            raise VisemeError(f"{parameters.path}: {key}: no viseme class or state '{name}' in "
                              f"the library{close_matches(name, sorted(known))}")


@dataclass(frozen=True)
class Phones:
    """The timeline's keyframes as phones: (S,) arrays of interval starts and ends (s),
    dominance magnitudes and reaches, (S, J) weight vectors, and which phones carry the
    closure and contact constraints."""

    start: np.ndarray
    end: np.ndarray
    magnitude: np.ndarray
    anticipation: np.ndarray
    carryover: np.ndarray
    weights: np.ndarray
    closure: np.ndarray
    contact: np.ndarray
    contact_columns: np.ndarray
    #: (S,) how much faster each phone's dominance grows inside it (the factor on
    #: (p / hold)²: a stressed vowel holds its jaw against its consonants); None: 1.
    growth: np.ndarray | None = None


def phones_of(timeline, keyframe_weights: np.ndarray, parameters: SpeechParameters,
              basis: PoseBasis) -> Phones:
    """The phones of ``timeline``, with their parameters, from its keyframes."""
    keys = timeline.keyframes
    start = np.array([float(k.time) for k in keys])
    end = np.array([float(k.time + (k.duration or 0)) for k in keys])
    dominances = [parameters.dominance(k.viseme, k.state) for k in keys]
    names = [pose_name(k.viseme, k.state) for k in keys]
    closure = np.array([n in parameters.closure_poses or
                        (k.viseme in parameters.closure_poses and k.state in (None, "start"))
                        for n, k in zip(names, keys)], dtype=bool)
    contact = np.array([k.viseme in parameters.contact_poses or n in parameters.contact_poses
                        for n, k in zip(names, keys)], dtype=bool)
    columns = np.array([basis.index(pose_name(k.viseme, None if k.state == "transition"
                                              else k.state)) if c else -1
                        for k, c in zip(keys, contact)], dtype=np.int64)
    return Phones(start, end,
                  np.array([d.magnitude for d in dominances]),
                  np.array([d.anticipation for d in dominances]),
                  np.array([d.carryover for d in dominances]),
                  np.asarray(keyframe_weights, dtype=float), closure, contact, columns)


def smooth_excess(x: np.ndarray, width: float) -> np.ndarray:
    """A C¹ max(x, 0) that is exactly 0 for x ≤ 0: x² / (4 width) up to 2 width, then
    x − width. So ``gap + smooth_excess(min_gap − gap)`` never falls more than ``width``
    below min_gap, and a pose that keeps min_gap is left untouched."""
    return np.where(x >= 2 * width, x - width, np.where(x <= 0, 0.0, x * x / (4 * width)))


def _bump(distance: np.ndarray, reach: np.ndarray) -> np.ndarray:
    """(1 − (d / reach)²)² for 0 ≤ d < reach, else 0: 1 with zero slope at d = 0."""
    u = np.clip(distance / reach, 0.0, 1.0)
    return (1.0 - u * u) ** 2


def dominances(times: np.ndarray, phones: Phones, hold: float) -> np.ndarray:
    """(F, S) dominance of every phone at ``times`` (s, floats)."""
    t = times[:, None]
    start, end = phones.start[None, :], phones.end[None, :]
    length = np.maximum(end - start, 1e-12)
    inside = (t >= start) & (t < end)
    depth = np.where(inside, (t - start) * (end - t) / length, 0.0)
    before = _bump(start - t, phones.anticipation[None, :])
    after = _bump(t - end, phones.carryover[None, :])
    outside = np.where(t < start, before, after)
    growth = 1.0 if phones.growth is None else phones.growth[None, :]
    return phones.magnitude[None, :] * np.where(inside, 1.0 + growth * (depth / hold) ** 2,
                                                outside)


#: Slack, s, added to every window's reach, so that a phone or interval left out of a
#: window is certainly out of reach (its contribution exactly 0) despite rounding.
WINDOW_SLACK = 1e-6


def nearest_sorted(centres: np.ndarray, times: np.ndarray) -> np.ndarray:
    """(F,) for each time the index of the nearest of ``centres`` (non-decreasing), the
    first of equals as ``argmin`` picks it: by ``searchsorted``, never an F × S table."""
    count = len(centres)
    right = np.clip(np.searchsorted(centres, times, side="left"), 0, count - 1)
    left = np.clip(right - 1, 0, count - 1)
    take_left = np.abs(times - centres[left]) <= np.abs(times - centres[right])
    chosen = np.where(take_left & (left < right), left, right)
    # The first of a run of equal centres.
    return np.searchsorted(centres, centres[chosen], side="left")


class Window:
    """For each of F times, the contiguous run of items (phones or intervals, ordered by
    start) that can reach it: those with ``start − before < t`` and ``end + after > t``,
    found by ``searchsorted`` (``end`` is made non-decreasing by a running maximum).

    ``index`` (F, W) item numbers (clipped), ``valid`` (F, W) which are in the run; W is
    the widest run among the F times (a few items: a phone's reach is a fraction of a
    second), so the cost is F × W, linear in the duration.
    """

    def __init__(self, times: np.ndarray, start: np.ndarray, end: np.ndarray,
                 before: float, after: float):
        latest_end = np.maximum.accumulate(end) if len(end) else end
        low = np.searchsorted(latest_end, times - after - WINDOW_SLACK, side="left")
        high = np.searchsorted(start, times + before + WINDOW_SLACK, side="right")
        width = int(max((high - low).max(initial=0), 0))
        slots = np.arange(width)
        self.index = np.minimum(low[:, None] + slots[None, :], max(len(start) - 1, 0))
        self.valid = slots[None, :] < (high - low)[:, None]


def windowed_dominances(times: np.ndarray, phones: Phones, hold: float) -> tuple:
    """(window, (F, W) dominance): :func:`dominances` of only the phones within reach of
    each time (:class:`Window`); the others' dominance there is exactly 0."""
    window = Window(times, phones.start, phones.end, float(phones.anticipation.max()),
                    float(phones.carryover.max()))
    index = window.index
    t = times[:, None]
    start, end = phones.start[index], phones.end[index]
    length = np.maximum(end - start, 1e-12)
    inside = (t >= start) & (t < end)
    depth = np.where(inside, (t - start) * (end - t) / length, 0.0)
    before = _bump(start - t, phones.anticipation[index])
    after = _bump(t - end, phones.carryover[index])
    outside = np.where(t < start, before, after)
    growth = 1.0 if phones.growth is None else phones.growth[index]
    value = phones.magnitude[index] * np.where(inside, 1.0 + growth * (depth / hold) ** 2,
                                               outside)
    return window, np.where(window.valid, value, 0.0)


def covering_frames(start: np.ndarray, end: np.ndarray, frame_rate) -> tuple:
    """The intervals [start, end] (s), each widened where needed so that it holds at least
    one frame time k / ``frame_rate``: an interval shorter than the frame period may fall
    between two frames, and a closure no frame shows is a closure nobody sees. The
    interval grows toward the nearer frame."""
    rate = float(frame_rate)
    start, end = start.copy(), end.copy()
    for i, (a, b) in enumerate(zip(start, end)):
        first = np.ceil(a * rate - 1e-9) / rate
        if first <= b + 1e-12:
            continue
        earlier = np.floor(a * rate + 1e-9) / rate
        if a - earlier <= first - b:
            start[i] = earlier
        else:
            end[i] = first
    return start, end


def activation(times: np.ndarray, start: np.ndarray, end: np.ndarray, ramps) -> np.ndarray:
    """(F,) 1 inside any of the intervals [start, end], ramping smoothly (smoothstep) to 0
    over ``ramps`` = (before, after) s outside them. Overlapping ramps combine as
    1 − Π(1 − s_i), which stays C¹ where a maximum would have a corner."""
    if len(start) == 0:
        return np.zeros(len(times))
    ramp_in, ramp_out = ramps
    t = times[:, None]
    lead = np.clip(1.0 - (start[None, :] - t) / ramp_in, 0.0, 1.0)
    lag = np.clip(1.0 - (t - end[None, :]) / ramp_out, 0.0, 1.0)
    level = np.where(t < start[None, :], lead, np.where(t > end[None, :], lag, 1.0))
    return 1.0 - np.prod(1.0 - level * level * (3.0 - 2.0 * level), axis=1)


def windowed_activation(times: np.ndarray, start: np.ndarray, end: np.ndarray,
                        ramps) -> np.ndarray:
    """:func:`activation` over only the intervals within reach of each time
    (:class:`Window`; ``start`` non-decreasing): the others' factors are exactly 1. The
    factors multiply in interval order, one slot at a time, so a time's value does not
    depend on which other times are evaluated with it."""
    if len(start) == 0:
        return np.zeros(len(times))
    ramp_in, ramp_out = ramps
    window = Window(times, start, end, ramp_in, ramp_out)
    t = times
    remaining = np.ones(len(times))
    for slot in range(window.index.shape[1]):
        a, b = start[window.index[:, slot]], end[window.index[:, slot]]
        lead = np.clip(1.0 - (a - t) / ramp_in, 0.0, 1.0)
        lag = np.clip(1.0 - (t - b) / ramp_out, 0.0, 1.0)
        level = np.where(t < a, lead, np.where(t > b, lag, 1.0))
        level = np.where(window.valid[:, slot], level, 0.0)
        remaining = remaining * (1.0 - level * level * (3.0 - 2.0 * level))
    return 1.0 - remaining


def _by_start(start: np.ndarray, end: np.ndarray) -> tuple:
    """The intervals ordered by start (stable)."""
    order = np.argsort(start, kind="stable")
    return start[order], end[order]


#: The labiodental contact's depth (z) correction fades over this width, cm, about the
#: upper incisors' lateral end.
INCISOR_FADE = 0.6


def incisor_share(face, pairs: np.ndarray) -> np.ndarray:
    """(P,) in [0, 1]: how much of the labiodental contact's depth each lower inner-lip
    node takes: 1 in front of the upper incisors, 0 beyond them (over
    :data:`INCISOR_FADE` about their lateral end, by the node's rest x).

    Only the lip in front of the incisors touches them. Beside them the lips wrap back
    round the arch, so the contact pose's depth for a node there holds at its own x only:
    put on a node that the blend carries toward the midline (a rounded vowel before /f/),
    it would pull the lip back into the canines.
    """
    from ..face.teeth import UPPER_TEETH

    reach = UPPER_TEETH[0].width + UPPER_TEETH[1].width
    x = np.abs(np.asarray(face.skin.vertices)[pairs[:, 1], 0])
    t = np.clip((reach + 0.5 * INCISOR_FADE - x) / INCISOR_FADE, 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


class SpeechCurves:
    """Weights of the speech model at any times over ``basis`` (the library's columns
    followed by the lip columns and the tongue columns).

    Parameters
    ----------
    timeline : the planned timeline (its keyframes are the phones; its frame rate decides
        how far a constraint interval shorter than a frame period is widened).
    keyframe_weights : (K, J0) the keyframes' library weights.
    library_basis : the library's J0 columns.
    face : the face (for the lip and tongue columns, the lip gaps and the teeth).
    parameters : :class:`SpeechParameters`.
    """

    def __init__(self, timeline, keyframe_weights, library_basis: PoseBasis, face,
                 parameters: SpeechParameters):
        check_classes(parameters, library_basis)
        self.parameters = parameters
        self.phones = phones_of(timeline, keyframe_weights, parameters, library_basis)
        self.library_columns = library_basis.column_count
        # The jaw channel: lips-only columns and the jaw's two, the jaw's angle blended
        # apart from the lips' weights (.jaw_channel, .prosody). Without it (a parameters
        # file with no `jaw:`, or a face without a jaw) one weighting moves both.
        self.split = self.jaw_phones = None
        frames_basis = library_basis
        if parameters.jaw is not None and getattr(face, "jaw", None) is not None:
            self.split = JawSplit(face, library_basis)
            self.phones, self.jaw_phones = prosodic_phones(
                timeline, self.phones, self.split.angles, parameters, library_basis)
            frames_basis = self.split.basis
        self._own = self.own_weights(np.eye(self.library_columns))
        pairs, names, columns = lip_basis(face)
        # The tongue's targets (th, l: .tongue_targets) and its contact with the teeth,
        # which sees them.
        self.targets = TongueTargets(face, library_basis, frames_basis)
        self.target_intervals = [
            _by_start(*covering_frames(self.phones.start[m], self.phones.end[m],
                                       timeline.frame_rate))
            for m in self.targets.phone_masks(k.viseme for k in timeline.keyframes)]
        self.tongue = TongueContact(face, library_basis, frames_basis, self.targets)
        self.basis = frames_basis.extended(
            names + self.targets.names + self.tongue.names,
            np.concatenate([columns, self.targets.columns, self.tongue.columns]))
        self.lips = LipCoordinates(pairs, frames_basis)
        self.incisor_share = incisor_share(face, pairs)
        # An m has no burst: its closure holds into its release stage (M_CLOSED_RELEASE).
        keys, closure_end = timeline.keyframes, self.phones.end.copy()
        for i in [i for i in range(len(keys) - 1) if keys[i].phoneme == "m"
                  and (keys[i].state, keys[i + 1].state) == ("start", "end")]:
            closure_end[i] += M_CLOSED_RELEASE * (self.phones.end[i + 1] - closure_end[i])
        self.closure_intervals = covering_frames(self.phones.start[self.phones.closure],
                                                 closure_end[self.phones.closure],
                                                 timeline.frame_rate)
        self.contact_intervals = covering_frames(self.phones.start[self.phones.contact],
                                                 self.phones.end[self.phones.contact],
                                                 timeline.frame_rate)
        # Ordered by start for the windows (widening may swap two neighbours' starts).
        self.closure_intervals = _by_start(*self.closure_intervals)
        self.contact_intervals = _by_start(*self.contact_intervals)
        self._centres = 0.5 * (self.phones.start + self.phones.end)
        self._contact_phones = np.flatnonzero(self.phones.contact)

    def own_weights(self, library_weights: np.ndarray) -> np.ndarray:
        """(K, J1) poses given as (K, J0) library weights over the library and jaw columns
        (J1 = J0, or J0 + 2 with the jaw channel): the same poses."""
        if self.split is None:
            return np.asarray(library_weights, dtype=float)
        return self.split.own_weights(library_weights)

    def keyframe_weights(self, library_weights: np.ndarray) -> np.ndarray:
        """(K, J) the keyframes' own poses over :attr:`basis` (no correction)."""
        own = self.own_weights(library_weights)
        return np.hstack([own, np.zeros((len(own), self.basis.column_count - own.shape[1]))])

    def phone_target(self, index: int) -> np.ndarray:
        """(J1,) the pose phone ``index`` aims at, over the library and jaw columns: its
        weights, and with the jaw channel its own jaw target (prosody included)."""
        lips = self.phones.weights[index]
        if self.jaw_phones is None:
            return lips
        return np.concatenate([lips, jaw_weights(self.jaw_phones.weights[index])[0]])

    def at(self, times) -> np.ndarray:
        """(F, J) weights at ``times`` (s; Fractions are evaluated at their float value)."""
        seconds = float_seconds(times)
        out = np.zeros((len(seconds), self.basis.column_count))
        for first in range(0, len(seconds), TIME_CHUNK):
            chunk = seconds[first:first + TIME_CHUNK]
            out[first:first + len(chunk)] = self._weights(chunk)
        return out

    def _blend(self, seconds: np.ndarray, phones: Phones) -> np.ndarray:
        """(F, J) the dominance-weighted mean of ``phones``' weight vectors at ``seconds``."""
        # Each time blends only the phones within its reach (a few), slot by slot in phone
        # order: linear in the duration, and a time's weights do not depend on the others
        # evaluated with it.
        window, dominance = windowed_dominances(seconds, phones, self.parameters.hold)
        total = np.zeros(len(seconds))
        blend = np.zeros((len(seconds), phones.weights.shape[1]))
        for slot in range(dominance.shape[1]):
            total += dominance[:, slot]
            blend += dominance[:, slot, None] * phones.weights[window.index[:, slot]]
        # Where no phone reaches (cannot happen inside the timeline), hold the nearest one.
        empty = total <= 0
        if empty.any():
            blend[empty] = phones.weights[nearest_sorted(self._centres, seconds[empty])]
            total[empty] = 1.0
        return blend / total[:, None]

    def _weights(self, seconds: np.ndarray) -> np.ndarray:
        phones, parameters = self.phones, self.parameters
        library = self._blend(seconds, phones)
        if self.jaw_phones is not None:
            # The jaw's angle, blended with its own dominances (.prosody).
            library = np.hstack([library, jaw_weights(self._blend(seconds, self.jaw_phones)[:, 0])])

        lips = self.lips.of(library)  # (F, P) each: upper_y, lower_y, lower_z, cm
        count = len(seconds)
        upper_y = np.zeros((count, lips["upper_y"].shape[1]))
        lower_y = np.zeros_like(upper_y)
        lower_z = np.zeros_like(upper_y)
        if phones.contact.any():
            # The lower lip goes where the nearest contact phone's own pose puts it (under
            # the upper incisors); the rest of the face keeps the blend.
            contact = windowed_activation(seconds, *self.contact_intervals,
                                          parameters.contact_ramps)
            which = self._contact_phones
            nearest = which[nearest_sorted(self._centres[which], seconds)]
            target = self.lips.of(self._own[phones.contact_columns[nearest]])
            lower_y += contact[:, None] * (target["lower_y"] - lips["lower_y"])
            lower_z += (contact[:, None] * self.incisor_share[None, :]) * (target["lower_z"] - lips["lower_z"])
        gap = lips["upper_y"] - (lips["lower_y"] + lower_y)
        if phones.closure.any():
            # The lips meet at the rest gap, each pair about the midpoint of where the blend
            # puts it.
            closure = windowed_activation(seconds, *self.closure_intervals,
                                          parameters.closure_ramps)
            closing = closure[:, None] * (self.lips.rest_gap[None, :] - gap)
            upper_y += 0.5 * closing
            lower_y -= 0.5 * closing
            gap = gap + closing
        # No crossing: a pair closer than min_gap is parted about its midpoint.
        parting = smooth_excess(parameters.min_gap - gap, CROSSING_SMOOTHING)
        upper_y += 0.5 * parting
        lower_y -= 0.5 * parting
        y = np.empty((count, 2 * upper_y.shape[1]))
        y[:, 0::2], y[:, 1::2] = upper_y, lower_y
        # The tongue's targets (th, l) before its contact with the teeth, which sees them.
        targets = self.targets.weights([windowed_activation(seconds, *i, TARGET_RAMPS)
                                        for i in self.target_intervals], library)
        contact = self.tongue.weights(library, self.targets.moves(targets, self.tongue.candidates))
        return np.concatenate([library, y, lower_z, targets, contact], axis=1)
