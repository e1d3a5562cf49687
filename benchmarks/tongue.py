"""Tongue targets in running speech: does every th bring the tongue's tip to the upper
incisal edge and every l to the ridge behind the upper incisors?

    python benchmarks/tongue.py

Sentences of quoted words at 165 words a minute, 30 fps, under the speech model, each
twice in the same run: without the tongue targets (the blend, its lip corrections and the
tongue-teeth contact: the model before them) and with them (docs/motion.md "Tongue
targets"). Columns, over the output frames:

- th up / th fwd: for the worst th of the sentence, its best frame's tip position relative to
  the upper incisal edge (lipscript.motion.measures.tongue_tip), cm. Goal: |up| <= 0.15 and
  fwd >= minus the edge's thickness (not behind the incisors' back) in at least one frame;
- l ridge: for the worst l, its best frame's tip distance to the ridge
  (lipscript.motion.measures.tongue_ridge), cm. Goal <= 0.2;
- l shown: of the l frames with the tip within 0.2 cm of the ridge and the lips open at
  least 0.5 cm, how many show the tip in the front view (Contacts.tongue_tip_visible). Goal:
  all;
- tongue-teeth, lip-lip: the worst depth over every frame, cm. Goal <= 0.02.

Figures are for whatever machine runs it; nothing here is timed.
"""

from __future__ import annotations

import sys
from contextlib import contextmanager
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

SENTENCES = ('"thank you"', '"the bath"', '"Hello, Lily"', '"thank"', '"the"', '"bath"',
             '"Hello"', '"with the lather"', '"I think the little lamb is there."')
FPS = 30
RATE = "165wpm"


@contextmanager
def targets_off():
    """The speech model without its tongue targets (no class is targeted)."""
    from lipscript.motion import tongue_targets

    kept = tongue_targets.TARGET_CLASSES
    tongue_targets.TARGET_CLASSES = ()
    try:
        yield
    finally:
        tongue_targets.TARGET_CLASSES = kept


def figures(face, library, contacts, text) -> dict:
    """The measured figures of one sentence (see the module's docstring)."""
    import lipscript
    from lipscript.compiler import plan
    from lipscript.motion import pose
    from lipscript.motion.measures import (LipProbe, incisal_edge, phone_frames, tongue_ridge,
                                           tongue_tip)

    script = lipscript.parse(f"@fps {FPS}\n@rate {RATE}\n{text}\n", filename="<benchmark>")
    timeline = plan(script)
    motion = pose(timeline, library, "speech")
    positions = np.array(list(motion.positions()))
    opening = LipProbe(face, motion.basis).shapes(motion.weights)["opening"]
    _, thickness = incisal_edge(face)
    tip = tongue_tip(face, positions)
    out = {"th_up": np.nan, "th_fwd": np.nan, "l_ridge": np.nan, "shown": 0, "open": 0}
    worst = -1.0
    for indices in phone_frames(timeline, "TH", len(positions)):
        # The phone's best frame: nearest the edge's plane among those not behind its back.
        forward, up = tip[indices].T
        score = np.where(forward >= -thickness, np.abs(up), np.inf)
        best = int(np.argmin(score)) if np.isfinite(score).any() else int(np.argmin(np.abs(up)))
        if abs(up[best]) > worst:
            worst = abs(up[best])
            out["th_up"], out["th_fwd"] = float(up[best]), float(forward[best])
    node = face.skin.node_count + face.tongue.landmarks["tongue.tip"]
    distance = np.linalg.norm(positions[:, node] - tongue_ridge(face), axis=1)
    for indices in phone_frames(timeline, "ll", len(positions)):
        out["l_ridge"] = float(np.nanmax([out["l_ridge"], distance[indices].min()]))
        for f in indices:
            if distance[f] <= 0.2 and opening[f] >= 0.5:
                out["open"] += 1
                out["shown"] += bool(contacts.tongue_tip_visible(positions[f]))
    depths = [contacts.penetration(p) for p in positions]
    out["tongue_teeth"] = max(d["tongue-teeth"] for d in depths)
    out["lip_lip"] = max(d["lip-lip"] for d in depths)
    return out


def main() -> int:
    from lipscript.compiler import resolve_face, solve
    from lipscript.face.contact import Contacts
    from lipscript.motion.measures import incisal_edge

    face = resolve_face()
    library = solve(face)
    contacts = Contacts(face)
    _, thickness = incisal_edge(face)
    print("sentence (165 wpm, 30 fps) | model | th up cm | th fwd cm | l ridge cm | l shown "
          "| tongue-teeth cm | lip-lip cm")
    print("--- | --- | --- | --- | --- | --- | --- | ---")
    met = True
    for text in SENTENCES:
        with targets_off():
            before = figures(face, library, contacts, text)
        after = figures(face, library, contacts, text)
        for label, row in (("without targets", before), ("tongue targets", after)):
            def cell(key):
                return "–" if np.isnan(row[key]) else f"{row[key]:+.3f}"
            shown = f"{row['shown']}/{row['open']}" if row["open"] else "–"
            print(f"{text.strip(chr(34))} | {label} | {cell('th_up')} | {cell('th_fwd')} | "
                  f"{'–' if np.isnan(row['l_ridge']) else format(row['l_ridge'], '.3f')} | "
                  f"{shown} | {row['tongue_teeth']:.4f} | {row['lip_lip']:.4f}")
        met &= bool(np.isnan(after["th_up"]) or (abs(after["th_up"]) <= 0.15
                                                  and after["th_fwd"] >= -thickness))
        met &= (np.isnan(after["l_ridge"]) or after["l_ridge"] <= 0.2)
        met &= after["shown"] == after["open"]
        met &= after["tongue_teeth"] <= 0.02 and after["lip_lip"] <= 0.02
    print(f"\nWith the tongue targets every goal is {'met' if met else 'NOT met'}.")
    return 0 if met else 1


if __name__ == "__main__":
    sys.exit(main())
