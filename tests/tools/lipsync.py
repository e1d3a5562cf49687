"""The lips of a talking script against its sound: for each /p/ and /b/ of synthesised
speech, when the lips close and open against the acoustic closure
(:mod:`lipscript.speech.closures`), and for each /m/ when they open against its murmur's
end; the opening of the first and last frames. Shared by tests/test_say.py,
tests/test_sync_closures.py and benchmarks/sync.py.

"Closed" is every inner-lip pair within :data:`CLOSED` cm of its rest gap
(:meth:`lipscript.motion.measures.LipProbe.gaps`), sampled every millisecond, or at the
video's frame times for the frame figures.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lipscript.motion.measures import LipProbe
from lipscript.speech.closures import BILABIAL_STOPS, closures, murmurs


#: Sentences rich in p, b and m, each spoken by one of the voices at one of the rates (the
#: goals' test and benchmarks/sync.py share them).
SENTENCES = (
    "Please put the paper bag back by the pump.",
    "My mother made a maple pie.",
    "Bob bought a big blue map.",
    "The puppy pulled the rope apart.",
    "Maybe the baby will sleep in the cab.",
    "Peter picked a peck of pickled peppers.",
    "A bumblebee bumped into my lamp.",
    "Pam keeps the brown lamb by the pen.",
    "The boat rope snapped above the bay.",
    "Put the lamp up on the top shelf, Ben.",
    "Remember to buy some plums and bread.",
    "Bill and Mabel ate apple pie at home.",
)
VOICES = ("en-us", "en-us+f3", "en-us+m3")
RATES = (120, 170, 220)


#: How far above its rest gap an inner-lip pair may be and count as closed, cm.
CLOSED = 0.03
STEP = 0.001
#: How long before a closure's onset the lips' closing is looked for, and how long after
#: the burst or the murmur's end their opening, s.
BEFORE, AFTER = 0.12, 0.15


@dataclass(frozen=True)
class StopFigures:
    """One stop: ``symbol``; ``onset``, ``burst`` (s); ``closing`` when the lips close for
    it (the first closed millisecond after the last open one before the silence's
    midpoint; the first closed one after the midpoint where they are open there, else the
    burst), less the onset (s; None where they are closed from :data:`BEFORE` before the
    onset on: a bilabial before it); ``frame_closing`` the same over the frames; ``mid``
    and ``frame_mid`` whether the lips are closed at the midpoint and in the frame whose
    interval holds it; ``release`` the first open millisecond after the midpoint, less
    the burst (s; None where a pause or a bilabial follows: nothing opens them)."""

    symbol: str
    onset: float
    burst: float
    closing: float | None
    frame_closing: float | None
    mid: bool
    frame_mid: bool
    release: float | None


@dataclass(frozen=True)
class MurmurFigures:
    """One /m/: ``end`` the murmur's end (s), ``opening`` the first open millisecond after
    the lips closed in the murmur, less its end (s)."""

    end: float
    opening: float


class LipClock:
    """The closed/open state of a prepared script's lips (a
    :class:`lipscript.compiler.Prepared`) at any times."""

    def __init__(self, prepared):
        self.motion = prepared.motion
        self.probe = LipProbe(prepared.face, self.motion.basis)
        rest = np.zeros((1, self.motion.basis.column_count))
        self.rest_gap = self.probe.gaps(rest)[0]
        self.rate = float(prepared.timeline.frame_rate)
        self.frame_count = prepared.timeline.frame_count

    def excess(self, times) -> np.ndarray:
        """(F,) the widest inner-lip pair's gap above its rest gap at ``times`` (s), cm."""
        weights = self.motion.weights_at(list(np.asarray(times, dtype=float)))
        return (self.probe.gaps(weights) - self.rest_gap[None, :]).max(axis=1)

    def closed(self, times) -> np.ndarray:
        return self.excess(times) <= CLOSED

    def closed_each(self, runs) -> list[np.ndarray]:
        """:meth:`closed` at each array of times of ``runs``, evaluated in one call: the
        motion's curves cost some milliseconds a call besides their cost a sample, and a
        paragraph's checks are a few hundred short runs (the same samples, fewer calls)."""
        runs = [np.asarray(run, dtype=float).ravel() for run in runs]
        if not runs:
            return []
        closed = self.closed(np.concatenate(runs)) if sum(map(len, runs)) else np.zeros(0, bool)
        return np.split(closed, np.cumsum([len(run) for run in runs])[:-1])

    def frame_times(self) -> np.ndarray:
        return np.arange(self.frame_count) / self.rate

    def end_openings(self) -> tuple:
        """(first frame's, last frame's) opening above rest, cm."""
        times = self.frame_times()
        first, last = self.excess([times[0], times[-1]])
        return float(first), float(last)


def _first(times: np.ndarray, mask: np.ndarray, default: float) -> float:
    hits = np.flatnonzero(mask)
    return float(times[hits[0]]) if len(hits) else default


def _closing(times: np.ndarray, closed: np.ndarray, mid: float, burst: float):
    """When the lips close about ``mid`` (:class:`StopFigures`), or None."""
    before = times <= mid
    if closed[before][-1:].all() and len(closed[before]):
        opened = np.flatnonzero(~closed & before)
        return None if not len(opened) else float(times[opened[-1] + 1])
    return _first(times, closed & ~before & (times <= burst), burst)


def stop_figures(clock: LipClock, speech) -> list[StopFigures]:
    """The figures of every /p/ and /b/ of ``speech`` (the Speech whose sound the script
    speaks, times as in the script) whose closure has a heard onset."""
    out = []
    frames = clock.frame_times()
    phones = speech.phones
    heard = [found for found in closures(speech, BILABIAL_STOPS) if found.onset is not None]
    # Each stop's samples: 1 ms about its closure, the frames before its burst, and its
    # midpoint with the frame showing it; the clock evaluates them all at once.
    runs = []
    for found in heard:
        mid = 0.5 * (found.onset + found.burst)
        shown = min(math.floor(mid * clock.rate + 1e-9), clock.frame_count - 1) / clock.rate
        runs += [np.arange(found.onset - BEFORE, found.burst + AFTER, STEP),
                 frames[(frames >= found.onset - BEFORE) & (frames <= found.burst)],
                 np.array([mid, shown])]
    states = clock.closed_each(runs)
    for k, found in enumerate(heard):
        onset, burst = found.onset, found.burst
        mid = 0.5 * (onset + burst)
        (dense, near, _), (closed, near_closed, (mid_closed, frame_closed)) = (
            runs[3 * k:3 * k + 3], states[3 * k:3 * k + 3])
        first = _closing(dense, closed, mid, burst)
        frame_first = _closing(near, near_closed, mid, burst) if len(near) else burst
        following = phones[found.phone + 1] if found.phone + 1 < len(phones) else None
        opens = following is not None and following.phone is not None \
            and following.phone.symbol not in ("P", "B", "M")
        opened = _first(dense, ~closed & (dense > mid), dense[-1])
        out.append(StopFigures(
            found.symbol, onset, burst, None if first is None else first - onset,
            None if frame_first is None else frame_first - onset, bool(mid_closed),
            bool(frame_closed), opened - burst if opens else None))
    return out


def murmur_figures(clock: LipClock, speech) -> list[MurmurFigures]:
    """The figures of every /m/ of ``speech`` whose murmur's end is found (before a sound
    the lips open for)."""
    out = []
    found_all = murmurs(speech)
    runs = [np.arange(speech.phones[found.phone].start, found.end + AFTER, STEP)
            for found in found_all]
    for found, dense, closed in zip(found_all, runs, clock.closed_each(runs)):
        phone = speech.phones[found.phone]
        shut = np.flatnonzero(closed)
        if not len(shut):
            out.append(MurmurFigures(found.end, phone.start - found.end))
            continue
        later = dense[shut[0]:]
        opened = _first(later, ~closed[shut[0]:], later[-1])
        out.append(MurmurFigures(found.end, opened - found.end))
    return out


def summary(stops, murmur) -> dict:
    """The goals' figures over many utterances (the stops that have each): closing median
    and 90th percentile (ms),
    frame closing median (ms), shares closed at the midpoint and in its frame (%),
    release median and worst (ms), /m/ opening median and worst (ms)."""
    closing = np.array([s.closing for s in stops if s.closing is not None]) * 1000
    frame = np.array([s.frame_closing for s in stops if s.frame_closing is not None]) * 1000
    release = np.array([s.release for s in stops if s.release is not None]) * 1000
    opening = np.array([m.opening for m in murmur]) * 1000 if murmur else np.zeros(1)
    return {
        "stops": len(stops), "closings": len(closing), "releases": len(release),
        "murmurs": len(murmur),
        "closing_median": float(np.median(closing)),
        "closing_p90": float(np.percentile(closing, 90)),
        "frame_closing_median": float(np.median(frame)),
        "mid_closed": 100.0 * float(np.mean([s.mid for s in stops])),
        "frame_mid_closed": 100.0 * float(np.mean([s.frame_mid for s in stops])),
        "release_median": float(np.median(release)),
        "release_worst": float(release[np.argmax(np.abs(release))]),
        "release_within_20": 100.0 * float(np.mean(np.abs(release) <= 20)),
        "murmur_median": float(np.median(opening)),
        "murmur_worst": float(opening[np.argmax(np.abs(opening))]),
        "murmur_within_20": 100.0 * float(np.mean(np.abs(opening) <= 20)),
    }
