"""How speech-like a motion is: the measured goals of docs/motion.md, one definition each
(used by the tests and by ``benchmarks/motion.py``).

All dense measures sample the motion's curves every millisecond; "output frames" are the
motion's own frame times.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .measures import LipProbe

#: Dense sampling step, s.
STEP = 0.001
#: Opening at or below which the lips count as closed, cm.
CLOSED = 0.03
#: Distance at or below which the lower lip touches the upper incisors, cm.
TOUCHING = 0.05
OPEN_VOWELS = ("aa",)

#: The sentences the goals are measured on (tests and ``benchmarks/motion.py``), in ARPAbet
#: with the phoneme table's default durations, and one in connected-speech timing (40 ms
#: closures, 30 ms releases, 60 ms phones).
REFERENCE_SENTENCES = {
    "mama papa": "_(0.3) M AA1 M AH0 | P AA1 P AH0 _(0.3)",
    "hello world": "_(0.3) HH AH0 L OW1 | W ER1 L D _(0.3)",
    "five brave men moved off": "_(0.3) F AY1 V | B R EY1 V | M EH1 N | M UW1 V D | AO1 F _(0.3)",
    "fast bilabials": ("@default 0.06\n_(0.3) b.start(0.04) b.end(0.03) aa m.start(0.04) "
                       "m.end(0.03) aa p.start(0.04) p.end(0.03) ih f ih v aa _(0.3)"),
}


@dataclass(frozen=True)
class PhoneCheck:
    """One phone's measured goal: ``token`` and its interval (s), and the figures."""

    token: str
    start: float
    end: float
    values: dict


def library_pose(motion, name: str) -> np.ndarray:
    """(J,) the weights over ``motion``'s basis of the library pose ``name`` as solved:
    its column, and under the speech model's jaw channel (lips-only columns) its own jaw."""
    weights = motion.basis.one_hot(name)
    split = getattr(motion.curves, "split", None)
    if split is not None:
        from .jaw_channel import JAW_NAMES, jaw_weights

        angle = split.angles[motion.basis.index(name)]
        weights[[motion.basis.index(n) for n in JAW_NAMES]] = jaw_weights([angle])[0]
    return weights


def dense_times(start: float, end: float) -> np.ndarray:
    """Millisecond samples covering [start, end]."""
    count = max(int(round((end - start) / STEP)), 0) + 1
    return start + STEP * np.arange(count)


class Evaluation:
    """The goals measured on one prepared script (:class:`lipscript.compiler.Prepared`)."""

    def __init__(self, prepared, library_openings: dict | None = None):
        self.prepared = prepared
        self.motion = prepared.motion
        self.probe = LipProbe(prepared.face, self.motion.basis)
        self.keyframes = prepared.timeline.keyframes
        self.frame_seconds = np.array([float(t) for t in self.motion.times])
        solved = prepared.solved
        self.isolated = library_openings or {
            name if state is None else f"{name}.{state}": float(
                self.probe.shapes(library_pose(self.motion,
                    name if state is None else f"{name}.{state}"))["opening"][0])
            for name, state in solved.keys}

    # -- intervals ---------------------------------------------------------------------
    def phones(self, predicate):
        """(keyframe, start, end) of the keyframes ``predicate`` accepts."""
        out = []
        for k in self.keyframes:
            start = float(k.time)
            end = start + float(k.duration or 0)
            if predicate(k):
                out.append((k, start, end))
        return out

    def _weights(self, seconds) -> np.ndarray:
        return self.motion.weights_at(list(seconds))

    # -- goals -------------------------------------------------------------------------
    def closures(self) -> list:
        """Per bilabial closure: the share of its interval (1 ms samples) with opening
        ≤ 0.03 cm, and the smallest opening over the output frames in the interval and
        its ramps (the frames nearest it)."""
        results = []
        for k, start, end in self.phones(lambda k: k.viseme == "PP" and k.state != "end"):
            dense = self.probe.shapes(self._weights(dense_times(start, end)))["opening"]
            near = (self.frame_seconds >= start - 0.05) & (self.frame_seconds <= end + 0.03)
            frames = self.probe.shapes(self.motion.weights[near])["opening"]
            results.append(PhoneCheck(k.token, start, end, {
                "closed_share": float(np.mean(dense <= CLOSED)),
                "frame_opening": float(frames.min()) if len(frames) else float("nan"),
            }))
        return results

    def contacts(self) -> list:
        """Per f/v: the smallest lower-lip-to-upper-incisor distance over output frames
        near it, cm."""
        results = []
        for k, start, end in self.phones(lambda k: k.viseme == "FF"):
            near = (self.frame_seconds >= start - 0.04) & (self.frame_seconds <= end + 0.04)
            distance = self.probe.labiodental_distance(self.motion.weights[near])
            results.append(PhoneCheck(k.token, start, end, {
                "frame_distance": float(distance.min()) if len(distance) else float("nan")}))
        return results

    def open_vowels(self, shortest: float = 0.08) -> list:
        """Per open vowel (class aa, not unstressed) of ≥ ``shortest`` s: its largest opening over output
        frames and densely, as a share of the isolated viseme's opening."""
        results = []
        # An unstressed vowel (a schwa) is reduced on purpose (docs/motion.md "Jaw and lips").
        for k, start, end in self.phones(lambda k: k.viseme in OPEN_VOWELS
                                         and getattr(k, "stress", None) != 0
                                         and float(k.duration or 0) >= shortest):
            target = self.isolated[k.viseme]
            dense = self.probe.shapes(self._weights(dense_times(start, end)))["opening"]
            inside = (self.frame_seconds >= start) & (self.frame_seconds < end)
            frames = self.probe.shapes(self.motion.weights[inside])["opening"]
            results.append(PhoneCheck(k.token, start, end, {
                "dense_share": float(dense.max() / target),
                "frame_share": float(frames.max() / target) if len(frames) else float("nan"),
            }))
        return results

    def holds(self, longest: float = 0.4) -> list:
        """Per vowel-like phone of ≥ ``longest`` s (not the rest pose): the largest relative
        deviation of its opening from its target's over the middle 60 % (the isolated
        viseme's; under the speech model's prosody, the phone's own target: its stress and
        length scale the jaw)."""
        results = []
        target_of = getattr(self.motion.curves, "phone_target", None)
        for k, start, end in self.phones(lambda k: k.viseme != "sil" and k.state is None
                                         and float(k.duration or 0) >= longest):
            length = end - start
            dense = self.probe.shapes(self._weights(
                dense_times(start + 0.2 * length, end - 0.2 * length)))["opening"]
            target = self.isolated[k.viseme]
            if target_of is not None:
                own = target_of(self.keyframes.index(k))
                weights = np.zeros(self.motion.basis.column_count)
                weights[:len(own)] = own
                target = float(self.probe.shapes(weights)["opening"][0])
            results.append(PhoneCheck(k.token, start, end, {
                "deviation": float(np.abs(dense - target).max() / abs(target))}))
        return results

    def smoothness(self) -> dict:
        """Over the speech (the first non-rest phone's start to the last one's end):
        the peak lip-node speed (cm/s, 1 ms samples), the largest change of a lip node's
        velocity over 0.1 ms at any millisecond (cm/s: a velocity jump shows whole), and the
        ratio of the peak to the median frame-to-frame lip motion over the output frames
        that start inside a spoken phone."""
        spoken = self.phones(lambda k: k.viseme != "sil")
        start, end = spoken[0][1], max(e for _, _, e in spoken)
        seconds = dense_times(start, end)
        weights = self._weights(seconds)
        contour = self.probe._local(self.probe._contour)
        x = self.probe.positions(weights)[:, contour]
        speed = np.linalg.norm(np.diff(x, axis=0) / STEP, axis=2).max(axis=1)
        # A velocity jump J at a millisecond shows as a change of J between the velocities
        # just before and just after it (0.1 ms on either side), whatever the step; a C¹
        # motion changes by only (acceleration × 0.1 ms) there.
        fine = STEP / 10
        probes = np.concatenate([seconds - fine, seconds, seconds + fine])
        y = self.probe.positions(self._weights(probes))[:, contour].reshape(3, -1, len(contour), 3)
        jump = np.linalg.norm((y[2] - 2 * y[1] + y[0]) / fine, axis=2).max()
        # Frame-to-frame motion from each frame to the next, for the frames that start
        # inside a spoken (non-rest) phone: a pause inside the sentence is not motion.
        spoken_frames = np.zeros(len(self.frame_seconds), dtype=bool)
        for _, a, b in spoken:
            spoken_frames |= (self.frame_seconds >= a) & (self.frame_seconds < b)
        steps = self.probe.frame_motion(self.motion.weights)
        motion = steps[spoken_frames[:-1]]
        return {"peak_speed": float(speed.max()), "velocity_step": float(jump),
                "motion_ratio": float(motion.max() / np.median(motion))}

    def rest_held(self) -> dict:
        """For a leading and a trailing rest phone: how long (s) the pose is exactly the
        rest pose, from the script's start / up to its end."""
        out = {}
        keys = self.keyframes
        rest = self.motion.basis.one_hot("sil")
        if keys[0].viseme == "sil" and keys[0].duration:
            seconds = dense_times(0.0, float(keys[0].duration))
            still = (self._weights(seconds) == rest).all(axis=1)
            out["leading"] = float(STEP * (np.argmin(still) if not still.all() else len(still) - 1))
        if keys[-1].viseme == "sil" and keys[-1].duration:
            start = float(keys[-1].time)
            seconds = dense_times(start, start + float(keys[-1].duration))
            still = (self._weights(seconds) == rest).all(axis=1)[::-1]
            out["trailing"] = float(STEP * (np.argmin(still) if not still.all() else len(still) - 1))
        return out


def rounding_lead(prepared, vowel_index: int, share: float = 0.1) -> float:
    """How long (s) before keyframe ``vowel_index`` (a rounded vowel) the lips' protrusion
    first exceeds ``share`` of its value at the vowel's middle."""
    motion = prepared.motion
    probe = LipProbe(prepared.face, motion.basis)
    vowel = prepared.timeline.keyframes[vowel_index]
    start = float(vowel.time)
    middle = start + 0.5 * float(vowel.duration or 0)
    seconds = dense_times(0.0, middle)
    protrusion = probe.shapes(motion.weights_at(list(seconds)))["protrusion"]
    above = np.flatnonzero(protrusion > share * protrusion[-1])
    return float(start - seconds[above[0]]) if len(above) else float("-inf")


def width_at_middle(prepared, index: int) -> float:
    """The mouth width (cm) at the middle of keyframe ``index``'s interval."""
    motion = prepared.motion
    keyframe = prepared.timeline.keyframes[index]
    middle = float(keyframe.time) + 0.5 * float(keyframe.duration or 0)
    probe = LipProbe(prepared.face, motion.basis)
    return float(probe.shapes(motion.weights_at([middle]))["width"][0])
