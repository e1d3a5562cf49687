"""Where the eyes look: fixations on the camera, saccades away and back, micro-saccades.

A statistical gaze model after Lee, Badler & Badler 2002 ("Eyes alive", SIGGRAPH), for a
speaker addressing the camera (the viewer):

- the eyes fixate the camera (mutual gaze) for a while, then make a saccade away, hold
  there, and make a saccade back; the time between saccades is drawn from a gamma law whose
  mean depends on the mode (talking: the speaker looks away more often and longer than
  when listening; figures are choices within the ranges reported for face-to-face talk,
  set so a talk keeps the gaze on the camera about 80 % of the time);
- a saccade's magnitude A follows the paper's fit of how often each magnitude occurs,
  P(A) = 15.7 exp(-A / 6.9) %, drawn by inverting it (A = -6.9 ln(P / 15.7) for P uniform
  in (0, 15)), capped at :data:`MAX_SACCADE_DEG` (larger shifts come with a turn of the head);
  its direction is one of eight, with the paper's shares rounded (mostly horizontal or
  vertical, down a little more often than up);
- a saccade lasts D = D0 + d A (the main sequence: :data:`SACCADE_D0_S` = 21 ms,
  :data:`SACCADE_D_S_PER_DEG` = 2.2 ms per degree) and follows a minimum-jerk profile (the
  bell-shaped velocity of real saccades);
- during every fixation, micro-saccades (about 1.5 a second, 0.1-0.5 deg) keep the eyes
  jittering about the fixation point, never more than :data:`MICRO_REACH_DEG` from it.

Deterministic: fixed seeds, one per block of :data:`BLOCK_S` seconds, drawn in order from
the block's start (a longer script gets the same gaze over its first seconds), so the same
script gives the same frames, and a frame's gaze costs the same anywhere in a long script.

Conventions (:mod:`.rigid`): degrees, (yaw, pitch), positive yaw toward +x, positive pitch
looking down; (0, 0) looks straight ahead, at the camera of the front view.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

_SEED = 24
#: Main sequence: a saccade of A degrees lasts D0 + d A seconds.
SACCADE_D0_S, SACCADE_D_S_PER_DEG = 0.021, 0.0022
#: The magnitude law P(A) = P0 exp(-A / A0) (% of saccades of magnitude A, deg).
MAGNITUDE_P0, MAGNITUDE_A0 = 15.7, 6.9
#: Largest saccade away from the camera, deg, and largest vertical share of one, deg
#: (gaze shifts beyond need the head; looking far up or down drags the lids).
MAX_SACCADE_DEG, MAX_PITCH_DEG = 12.0, 8.0
#: Saccade directions (deg, counter-clockwise from +x: 90 is up) and their shares.
DIRECTIONS_DEG = np.array([0.0, 45.0, 90.0, 135.0, 180.0, 225.0, 270.0, 315.0])
DIRECTION_SHARES = np.array([0.16, 0.065, 0.17, 0.075, 0.165, 0.08, 0.205, 0.08])
#: Mean durations, s, of a fixation on the camera and of one away from it, per mode (gamma
#: laws of shape :data:`INTERVAL_SHAPE`): a talker looks away every few seconds, briefly; a
#: listener holds the speaker's eyes longer.
MUTUAL_MEAN_S = {"talking": 2.0, "listening": 3.5}
AWAY_MEAN_S = {"talking": 0.6, "listening": 0.45}
INTERVAL_SHAPE = 3.0
#: No fixation shorter than this, s (the eyes need ~100 ms between saccades).
MIN_FIXATION_S = 0.15
#: Micro-saccades during a fixation: mean interval, s, magnitude range, deg, and how far
#: from the fixation point they may wander, deg.
MICRO_MEAN_S, MICRO_DEG, MICRO_REACH_DEG = 0.65, (0.1, 0.5), 0.5
MODES = tuple(MUTUAL_MEAN_S)


def saccade_duration(magnitude) -> np.ndarray:
    """Seconds a saccade of ``magnitude`` degrees (array) lasts: the main sequence."""
    return SACCADE_D0_S + SACCADE_D_S_PER_DEG * np.asarray(magnitude, dtype=float)


def _minimum_jerk(u: np.ndarray) -> np.ndarray:
    """The share of a saccade done at ``u`` (0 to 1) of its duration (C2, bell velocity)."""
    u = np.clip(u, 0.0, 1.0)
    return u**3 * (10.0 + u * (-15.0 + 6.0 * u))


def _gamma(rng, mean: float, count=None):
    return rng.gamma(INTERVAL_SHAPE, mean / INTERVAL_SHAPE, count)


def _away_target(rng) -> np.ndarray:
    """(2,) deg: where a saccade away from the camera lands (yaw, pitch)."""
    percent = rng.uniform(0.0, 15.0)
    magnitude = min(-MAGNITUDE_A0 * np.log(max(percent, 1e-9) / MAGNITUDE_P0), MAX_SACCADE_DEG)
    direction = np.radians(rng.choice(DIRECTIONS_DEG, p=DIRECTION_SHARES / DIRECTION_SHARES.sum())
                           + rng.normal(0.0, 6.0))
    # Up (90 deg) is negative pitch.
    yaw, pitch = magnitude * np.cos(direction), -magnitude * np.sin(direction)
    return np.array([yaw, np.clip(pitch, -MAX_PITCH_DEG, MAX_PITCH_DEG)])


def _fixation(rng, start: float, length: float, point: np.ndarray) -> list:
    """Micro-saccades of a fixation at ``point`` (2,) deg from ``start`` for ``length`` s:
    a list of (start s, from (2,), to (2,)) within :data:`MICRO_REACH_DEG` of the point."""
    events, t, here = [], start, point
    while True:
        t += max(rng.exponential(MICRO_MEAN_S), MIN_FIXATION_S)
        turn, size = rng.uniform(0.0, 2.0 * np.pi), rng.uniform(*MICRO_DEG)
        if t + saccade_duration(size) + MIN_FIXATION_S > start + length:
            return events
        there = here + size * np.array([np.cos(turn), np.sin(turn)])
        off = there - point
        reach = np.linalg.norm(off)
        if reach > MICRO_REACH_DEG:  # back toward the fixation point instead
            there = point + off * (MICRO_REACH_DEG / reach) * -0.5
        events.append((t, here, there))
        here = there


#: The schedule is drawn in blocks of this many seconds, each from its own seed: a frame's
#: gaze needs its block and the one before (whose last look away may reach into it), not
#: every saccade since time 0, so an hours-long script's frame costs what a minute's does.
BLOCK_S = 30.0
#: No fixation, on the camera or away, longer than this, s (a block's cycles stay in reach
#: of the next block's).
MAX_FIXATION_S = 10.0


def gaze_schedule(duration: float, mode: str = "talking") -> tuple:
    """(starts (k,) s, durations (k,) s, origins (k, 2) deg, targets (k, 2) deg): every
    saccade and micro-saccade that starts before ``duration`` s, in order, none overlapping
    the next; the eyes start on the camera."""
    return _events(range(int(np.ceil(float(duration) / BLOCK_S)) + 1), float(duration), mode)


def _events(blocks, duration: float, mode: str) -> tuple:
    """:func:`gaze_schedule`'s arrays for the events of ``blocks`` (increasing) that start
    before ``duration`` s."""
    if mode not in MODES:
        raise ValueError(f"unknown gaze mode {mode!r}; expected one of {', '.join(MODES)}")
    parts = [_block(k, mode) for k in blocks]
    starts, origins, targets = (np.concatenate([p[i] for p in parts]) if parts else np.zeros((0, 2))[:, 0]
                                for i in range(3))
    keep = starts < duration
    starts, origins, targets = starts[keep], origins.reshape(-1, 2)[keep], targets.reshape(-1, 2)[keep]
    return starts, saccade_duration(np.linalg.norm(targets - origins, axis=1)), origins, targets


@lru_cache(maxsize=64)
def _block(block: int, mode: str) -> tuple:
    """(starts (k,) s, origins (k, 2), targets (k, 2) deg), read-only: the events of block
    ``block``'s cycles (a fixation on the camera, a look away, the way back) that begin on
    the camera after the previous block's last cycle has come back to it."""
    previous = _cycles(block - 1, mode)[-1][1] if block > 0 else 0.0
    events = [e for start, _, cycle in _cycles(block, mode) if start >= previous for e in cycle]
    arrays = (np.array([e[0] for e in events]).reshape(-1),
              np.array([e[1] for e in events]).reshape(-1, 2),
              np.array([e[2] for e in events]).reshape(-1, 2))
    for array in arrays:
        array.setflags(write=False)
    return arrays


@lru_cache(maxsize=64)
def _cycles(block: int, mode: str) -> tuple:
    """((start s, end s, events), ...): the cycles drawn from block ``block``'s seed, the
    first starting on the camera at the block's start, the last the one begun before its
    end; the eyes are on the camera again at every cycle's end."""
    rng = np.random.default_rng((_SEED, block))
    t, end, centre, cycles = block * BLOCK_S, (block + 1) * BLOCK_S, np.zeros(2), []
    while t < end:
        start, events = t, []
        mutual = min(max(_gamma(rng, MUTUAL_MEAN_S[mode]), 2.0 * MIN_FIXATION_S), MAX_FIXATION_S)
        events += _fixation(rng, t, mutual, centre)
        here = events[-1][2] if events else centre
        t += mutual
        target = _away_target(rng)
        away = min(max(_gamma(rng, AWAY_MEAN_S[mode]), MIN_FIXATION_S), MAX_FIXATION_S)
        events.append((t, here, target))
        t += float(saccade_duration(np.linalg.norm(target - here)))
        events += _fixation(rng, t, away, target)
        back_from = events[-1][2] if events[-1][0] >= t else target
        t += away
        events.append((t, back_from, centre))
        t += float(saccade_duration(np.linalg.norm(back_from)))
        cycles.append((start, t, tuple(events)))
    return tuple(cycles)


def gaze_angles(times, duration: float, mode: str = "talking") -> np.ndarray:
    """(n, 2) degrees (yaw, pitch) the eyes look at ``times`` (n,) s in a script of
    ``duration`` s (:func:`gaze_schedule`; :mod:`.rigid`'s conventions). Draws only the
    blocks the times fall in and the ones before them (:data:`BLOCK_S`)."""
    t = np.asarray(times, dtype=float).reshape(-1)
    if not len(t):
        return np.zeros((0, 2))
    near = np.unique(np.floor(np.clip(t, 0.0, None) / BLOCK_S).astype(np.int64))
    blocks = np.unique(np.concatenate([near - 1, near]))
    starts, lengths, origins, targets = _events([int(k) for k in blocks if k >= 0], float(duration), mode)
    if not len(starts):
        return np.zeros((len(t), 2))
    latest = np.searchsorted(starts, t, side="right") - 1  # the last saccade begun by t
    index = np.maximum(latest, 0)
    done = _minimum_jerk((t - starts[index]) / lengths[index])[:, None]
    angles = origins[index] + done * (targets[index] - origins[index])
    return np.where((latest >= 0)[:, None], angles, 0.0)  # on the camera before any


#: The upper lid follows the eye's vertical rotation: it turns about the ball's centre by
#: this share of the eye's downward pitch (lid saccades match eye saccades in size: Becker
#: & Fuchs 1988, about 1:1 in degrees; a little less keeps the lid off the pupil) ...
LID_FOLLOW = 0.85
#: ... over an eye of this radius, cm (the anatomical eyeball: the iris moves 1.2 cm x sin
#: of its rotation in the front view, and so does the lid's margin above it).
EYE_RADIUS = 1.2


def upper_lid_drop(pitch) -> np.ndarray:
    """How far, cm, the upper lid's margin comes down (array like ``pitch``) for a gaze
    pitch (deg, positive down): :data:`LID_FOLLOW` of the eye's rotation over a ball of
    :data:`EYE_RADIUS`, about 0.18 mm per degree; none looking up (the blink columns can
    only lower the lid)."""
    down = np.radians(np.clip(np.asarray(pitch, dtype=float), 0.0, 60.0))
    return EYE_RADIUS * np.sin(LID_FOLLOW * down)
