"""How fast ``lipc say`` gets from text to a planned script: espeak-ng's synthesis (in its
fresh process), the script made of its events, and the plan.

    python benchmarks/say.py [--seconds 60]

Speaks Harvard sentences until the speech lasts at least ``--seconds`` (default 60 s) and
prints each step's time and the whole against the goal (60 s of speech synthesised and
planned in under 2 s) and against the speech's own length (times faster than real time).
Needs the speech extra.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from lipscript.speech.synth import synthesize, synthesizer
from lipscript.talk import say_script
from lipscript.timeline import plan

HARVARD = (
    "The birch canoe slid on the smooth planks. Glue the sheet to the dark blue background. "
    "It's easy to tell the depth of a well. These days a chicken leg is a rare dish. "
    "Rice is often served in round bowls. The juice of lemons makes fine punch. "
    "The box was thrown beside the parked truck. The hogs were fed chopped corn and garbage. "
    "Four hours of steady work faced us. A large size in stockings is hard to sell. "
)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=60.0)
    args = parser.parse_args()
    synthesizer()  # the library's load in this process, as lipc say does before speaking
    one = synthesize(HARVARD)
    text = HARVARD * max(1, int(args.seconds / one.duration + 0.999))
    began = time.perf_counter()
    speech = synthesize(text)
    spoken = time.perf_counter()
    with tempfile.TemporaryDirectory() as folder:
        talk = say_script(speech, Path(folder) / "speech.wav", script_path=Path(folder) / "s.lips")
    scripted = time.perf_counter()
    timeline = plan(talk.script)
    planned = time.perf_counter()
    total = planned - began
    print(f"speech: {speech.duration:.1f} s, {len(speech.words)} words, "
          f"{len(timeline.keyframes)} keyframes")
    print(f"synthesis (fresh process) {spoken - began:.2f} s, script {scripted - spoken:.2f} s, "
          f"plan {planned - scripted:.2f} s: {total:.2f} s in all")
    goal = 2.0 * speech.duration / 60
    print(f"{speech.duration / total:.0f}x real time; {goal / total:.1f}x faster than the goal "
          f"({goal:.2f} s for {speech.duration:.0f} s of speech): "
          f"{'met' if total <= goal else 'NOT met'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
