"""Head motion and brows from the speech (issue 24): the goals' figures, and render speed.

For a paragraph read at 165 words a minute (tests/test_motion_head.py's) it prints, with
``@head natural``: the head's rotation RMS and peak per axis (deg; goal 0.5-3° RMS, peak
≤ 8°), the share of the angle curves' energy above 4 Hz (goal: none), the share of
phrase-final stressed words marked by a nod or a brow raise within 250 ms (goal ≥ 50 %), the
share of accented words the brows rise 1-3 mm on (goal ≥ 30 %); for 12 s of silence the RMS
(goal ≤ 1°). Then the render speed: frames per second drawing the same frames of the
benchmark sentence with a still head (the baseline, measured in the same run), with the
head turning and the eyes fixed in it (every frame draws the meshes the static layer holds
at rest, turned) and with the head and the gaze (@gaze camera: the iris drawn where each
frame's gaze puts it), and with a still head whose eyes follow the gaze model (the eyes
leave the static layer). Between them, the wired gaze's figures over a minute of talk.

    python benchmarks/head.py [--frames N] [--size WxH]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from compile import sentence_script  # noqa: E402  (the benchmark sentence)
from test_gaze_wired import _degrees_between, _rows, _talk, _world  # noqa: E402
from test_motion_head import PARAGRAPH, STEP, _nodded, _spectrum  # noqa: E402

import lipscript  # noqa: E402
from lipscript.compiler import prepare  # noqa: E402
from lipscript.motion.brows import RAISE_CM  # noqa: E402
from lipscript.motion.gaze import gaze_angles  # noqa: E402
from lipscript.motion.head import BrowCurve, HeadMotion, prosody  # noqa: E402
from lipscript.render import Renderer  # noqa: E402
from lipscript.timeline import plan  # noqa: E402


def goals() -> None:
    timeline = plan(lipscript.parse(PARAGRAPH, filename="<paragraph>"))
    times = np.arange(0.0, float(timeline.duration), STEP)
    rows = HeadMotion(timeline).at(times)
    head = rows[:, :3]
    rms, peak = np.sqrt((head ** 2).mean(axis=0)), np.abs(head).max(axis=0)
    frequency, power = _spectrum(head)
    above = power[frequency > 4].sum(axis=0) / power.sum(axis=0)
    print(f"paragraph: {float(timeline.duration):.1f} s at 165 wpm")
    for k, axis in enumerate(("pitch", "yaw", "roll")):
        print(f"  head {axis:<5} RMS {rms[k]:.2f} deg  peak {peak[k]:.2f} deg  "
              f"energy above 4 Hz {above[k]:.1e}   (goal 0.5-3, <= 8, none)")
    found = prosody(timeline)
    brows = BrowCurve(found).at(times)
    finals = [a for a in found.accents if a.last]
    marked = [_nodded(times, head[:, 0], a.time)
              or brows[np.abs(times - a.time) <= 0.25].max() >= 1 / 3 for a in finals]
    print(f"  phrase-final accents nodded or raised: {sum(marked)}/{len(finals)} "
          f"({np.mean(marked):.0%}; goal >= 50 %)")
    heights = np.array([brows[np.abs(times - a.time) <= 0.25].max() * RAISE_CM * 10
                        for a in found.accents])
    raised = (heights >= 1.0) & (heights <= 3.0)
    sizes = [w * RAISE_CM * 10 for _, w in BrowCurve(found).raises]
    print(f"  accents with the brows 1-3 mm up within 250 ms: {raised.sum()}/{len(heights)} "
          f"({raised.mean():.0%}; goal >= 30 %); raises made on {len(sizes)} of them "
          f"({len(sizes) / len(heights):.0%}), {min(sizes):.1f}-{max(sizes):.1f} mm")
    silence = plan(lipscript.parse("_(12)\n", filename="<silence>"))
    quiet = HeadMotion(silence).at(np.arange(0.0, 12.0, STEP))[:, :3]
    print(f"silence: head RMS {np.sqrt((quiet ** 2).mean(axis=0)).round(2).tolist()} deg "
          "(goal <= 1)")


def render_speed(frames: int, size: tuple) -> None:
    with tempfile.TemporaryDirectory() as folder:
        prepared = prepare(sentence_script(Path(folder), seconds=4.0), fps=30)  # a video's rate
    motion = prepared.motion
    count = min(frames, motion.frame_count)
    weights = motion.frame_weights(0, count)
    rigid = motion.frame_rigid(0, count)
    if not np.abs(rigid[:, :3]).max() > 0:
        raise SystemExit("the sentence's head does not move: nothing to measure")
    fixed_eyes = rigid.copy()
    fixed_eyes[:, 3:] = 0.0
    gaze_only = np.zeros_like(rigid)
    seconds = np.arange(count) / float(motion.frame_rate)
    gaze_only[:, 3:] = gaze_angles(seconds, seconds[-1] + 1.0)
    cases = (("still head", None), ("still head, gaze", gaze_only),
             ("turning head, eyes fixed", fixed_eyes), ("turning head and gaze", rigid))
    results = {}
    # A renderer for each run: the first new gaze takes the eyes out of its static layer
    # for good, which would slow the runs after it.
    for label, turns in cases + cases:
        with Renderer(prepared.face, size=size) as renderer:
            renderer.use_basis(motion.basis)
            start = time.perf_counter()
            for _ in renderer.render_weights_sequence(weights, rigid=turns):
                pass
            results.setdefault(label, []).append(count / (time.perf_counter() - start))
    base = max(results["still head"])
    rate = float(motion.frame_rate)
    for label, rates in results.items():
        best = max(rates)
        print(f"render {size[0]}x{size[1]} {label:<24}: {best:6.1f} frames/s, "
              f"{1000 / best:5.1f} ms a frame, {best / rate:.2f}x real time at {rate:g} fps "
              f"({best / base:.0%} of the still head's, best of {len(rates)})")


def gaze_goals() -> None:
    """The wired gaze over a minute of talk (tests/test_gaze_wired.py's): the share of
    frames the eyes look within 2 deg of the camera's axis in the world (goal >= 70 %), the
    largest frame-to-frame jump (goal <= 15 deg), with @gaze camera and @gaze still."""
    for gaze in ("camera", "still"):
        timeline, rows = _rows(_talk(10, gaze=gaze))
        world = _world(rows)
        off = _degrees_between(world, np.array([[0.0, 0.0, 1.0]]))
        jump = _degrees_between(world[1:], world[:-1]).max()
        print(f"@gaze {gaze:<6} over {float(timeline.duration):.1f} s: within 2 deg of the camera "
              f"{(off <= 2.0).mean():.0%} of frames (goal >= 70 %), largest jump {jump:.1f} deg "
              f"(goal <= 15), gaze in the head up to {np.abs(rows[:, 3:]).max():.1f} deg")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=60)
    parser.add_argument("--size", default="640x480")
    args = parser.parse_args()
    goals()
    gaze_goals()
    width, height = (int(v) for v in args.size.lower().split("x"))
    render_speed(args.frames, (width, height))


if __name__ == "__main__":
    main()
