"""Mouth cues: a planned timeline as a sequence of shapes of another tool's set.

A cue is one shape held from ``start`` to ``end`` (s). Each keyframe of the timeline is
a phone over its interval (its time to the next keyframe's; the last one's hold), so it
becomes a cue of the shape its pose exports as (``visemes/maps/<set>.yaml``,
``from_poses``); neighbours of the same shape merge. A last keyframe without a hold is the
final pose, shown one frame period (as in the video); a final rest pose without a hold
only marks the end.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from math import floor

from .maps import load_shape_map


@dataclass(frozen=True)
class Cue:
    start: Fraction
    end: Fraction
    label: str


def keyframe_pose(keyframe) -> str:
    """The pose a keyframe shows: its class, or ``class.state`` for a plosive state (a
    transition ``u~`` shows its target's class)."""
    if keyframe.state in ("start", "end"):
        return f"{keyframe.viseme}.{keyframe.state}"
    return keyframe.viseme


def timeline_cues(timeline, shape_set: str) -> tuple:
    """(cues, end time): the timeline's keyframes as cues of ``shape_set``."""
    shapes = load_shape_map(shape_set)
    keyframes = timeline.keyframes
    cues = []
    end = timeline.duration
    for index, keyframe in enumerate(keyframes):
        label = shapes.label_of(keyframe_pose(keyframe))
        if index + 1 < len(keyframes):
            stop = keyframes[index + 1].time
        elif timeline.hold:
            stop = timeline.duration
        elif keyframe.viseme == "sil" and cues:
            break
        else:
            stop = end = keyframe.time + 1 / timeline.frame_rate
        if stop <= keyframe.time:
            continue
        if cues and cues[-1].label == label and cues[-1].end == keyframe.time:
            cues[-1] = Cue(cues[-1].start, stop, label)
        else:
            cues.append(Cue(keyframe.time, stop, label))
    return cues, end


def cue_time_text(time: Fraction, places: int) -> str:
    """``time`` (s) rounded half up to ``places`` decimals, all of them written (``0.50``)."""
    scale = 10 ** places
    units = floor(Fraction(time) * scale + Fraction(1, 2))
    whole, part = divmod(units, scale)
    return f"{whole}.{part:0{places}d}" if places else str(whole)
