"""How speech-like the motion is: the goals of docs/motion.md measured on sentences at 24, 25
and 30 fps, under `@interp linear` (eq. 24, the baseline), `@interp speech` as it was
before the jaw channel ("speech-before": one weighting for jaw and lips, no prosody: the
parameters without their `jaw:` and `prosody:` sections) and `@interp speech`; the
prosody goals (stress, the consonants' jaw, rounding) on sentences at 165 wpm; and what
computing the weights of a minute of speech costs, against the linear model's cost in the
same run; and the worst interpenetration over every frame of the samples and of sentences
whose tongue passes the teeth, with and without the speech model's tongue columns.

    python benchmarks/motion.py [--strips DIR] [--sync]

The tongue targets' goals (benchmarks/tongue.py) follow; with --sync, the closures on the
sound of `lipc say` too (benchmarks/sync.py --quick: needs the speech extra).

With --strips, also writes mouth close-up frame strips (linear row above speech row) of
the sentences as PNGs into DIR, and of the prosody sentences (speech-before above speech)
in the front, side and three-quarter views (the pictures in docs/motion.md).
"""

from __future__ import annotations

import argparse
import dataclasses
import time
from functools import lru_cache
from pathlib import Path

import numpy as np

import lipscript
from lipscript.compiler import Prepared, plan, render, resolve_face, solve
from lipscript.motion import pose
from lipscript.motion.basis import library_basis
from lipscript.motion.evaluation import (REFERENCE_SENTENCES, Evaluation, rounding_lead,
                                         width_at_middle)
from lipscript.motion.prosody_evaluation import (SENTENCES as PROSODY_SENTENCES,
                                                 SIBILANTS, ProsodyEvaluation, isolated_shapes,
                                                 sentence_script, summary)
from lipscript.motion.speech import load_parameters

SENTENCES = REFERENCE_SENTENCES
RATES = (24, 25, 30)
MODELS = ("linear", "speech-before", "speech")


@lru_cache(maxsize=None)
def parameters_of(model):
    """The speech model's parameters for ``model`` (None: linear); "speech-before" is the
    built-in file without its jaw channel and prosody (the model before them)."""
    if model == "linear":
        return None
    parameters = load_parameters()
    if model == "speech-before":
        parameters = dataclasses.replace(parameters, jaw=None, prosody=None)
    return parameters


def prepared(face, library, text, fps, model):
    script = lipscript.parse(f"@fps {fps}\n{text}\n", filename="<benchmark>")
    return prepared_script(face, library, script, model)


def prepared_script(face, library, script, model):
    timeline = plan(script)
    interpolation = "linear" if model == "linear" else "speech"
    return Prepared(script, timeline, face, library,
                    pose(timeline, library, interpolation, parameters_of(model)))


def _worst(values, pick):
    values = list(values)
    return pick(values) if values else float("nan")


def sentence_rows(face, library):
    rows = []
    for name, text in SENTENCES.items():
        for fps in RATES:
            for model in MODELS:
                e = Evaluation(prepared(face, library, text, fps, model))
                closures, contacts, vowels = e.closures(), e.contacts(), e.open_vowels()
                smooth = e.smoothness()
                rows.append({
                    "sentence": name, "fps": fps, "model": model,
                    "closure_frame_cm": _worst((c.values["frame_opening"] for c in closures), max),
                    "closed_share": _worst((c.values["closed_share"] for c in closures), min),
                    "contact_cm": _worst((c.values["frame_distance"] for c in contacts), max),
                    "open_vowel_share": _worst((c.values["frame_share"] for c in vowels), min),
                    "peak_speed": smooth["peak_speed"],
                    "velocity_jump": smooth["velocity_step"],
                    "motion_ratio": smooth["motion_ratio"],
                })
    return rows


def print_sentences(rows):
    header = ("sentence", "fps", "model", "closed cm", "closed %", "f/v cm", "open %",
              "peak cm/s", "v-jump", "peak/median")
    print(" | ".join(header))
    print(" | ".join("---" for _ in header))
    for r in rows:
        cells = (r["sentence"], str(r["fps"]), r["model"], f"{r['closure_frame_cm']:.3f}",
                 f"{100 * r['closed_share']:.0f}", f"{r['contact_cm']:.3f}",
                 f"{100 * r['open_vowel_share']:.0f}", f"{r['peak_speed']:.1f}",
                 f"{r['velocity_jump']:.2f}", f"{r['motion_ratio']:.1f}")
        print(" | ".join(cells))


def print_coarticulation(face, library):
    print("\nmodel | tea-two width cm | see-sue width cm | stew rounding lead s | "
          "long-vowel hold deviation %")
    print("--- | --- | --- | --- | ---")
    for model in MODELS:
        widths = {(c, v): width_at_middle(prepared(face, library, f"_(0.3) {c} {v} _(0.3)", 30,
                                                   model), 1)
                  for c in ("T", "S") for v in ("IY1", "UW1")}
        lead = rounding_lead(prepared(face, library, "_(0.3) S T UW1 _(0.3)", 30, model), 3)
        holds = Evaluation(prepared(face, library, "_(0.3) M UW1(0.5) AA1(0.5) M _(0.3)", 30,
                                    model)).holds()
        deviation = max(h.values["deviation"] for h in holds)
        print(f"{model} | {widths['T', 'IY1'] - widths['T', 'UW1']:.2f} | "
              f"{widths['S', 'IY1'] - widths['S', 'UW1']:.2f} | {lead:.3f} | "
              f"{100 * deviation:.1f}")


def print_cost(face, library, repeat=3):
    words = " | ".join(["HH AH0 L OW1", "W ER1 L D", "M AA1 M AH0", "F AY1 V"] * 32)
    script = lipscript.parse(f"@fps 30\n_(0.2) {words} _(0.2)\n", filename="<minute>")
    timeline = plan(script)
    seconds = {}
    for model in MODELS:
        best = float("inf")
        interpolation = "linear" if model == "linear" else "speech"
        for _ in range(repeat):
            start = time.perf_counter()
            pose(timeline, library, interpolation, parameters_of(model))
            best = min(best, time.perf_counter() - start)
        seconds[model] = best
    print(f"\nweights of {float(timeline.duration):.1f} s of speech at 30 fps "
          f"({timeline.frame_count} frames): linear {seconds['linear']:.3f} s, "
          f"speech {seconds['speech']:.3f} s, ratio speech/linear "
          f"{seconds['speech'] / seconds['linear']:.2f}; goal speech < 0.5 s: "
          f"{'met' if seconds['speech'] < 0.5 else 'NOT met'}")


#: Sentences whose tongue passes the teeth (th/dh, l, f/v next to open vowels).
CONTACT_SENTENCES = {
    "Dr. Smith said": '"Dr. Smith said"',
    "the thin theft": '"the thin theft"',
    "with the lather": '"with the lather"',
    "thanks": '"Thanks. Think of this thing."',
}


def print_contacts(face, library):
    """The worst depth (cm) of each contact pair over every frame at 30 fps, of the samples,
    the reference sentences and the contact sentences, under `speech` with its tongue
    columns and without them (their weights zeroed: the blend and lip corrections alone)."""
    from lipscript.compiler import prepare
    from lipscript.face.contact import PAIRS, Contacts

    contacts = Contacts(face)
    samples = sorted((Path(__file__).resolve().parent.parent / "samples").glob("*.lips"))
    motions = [(f"sample {p.stem}", prepare(p, fps=30).motion) for p in samples]
    for name, text in list(SENTENCES.items()) + list(CONTACT_SENTENCES.items()):
        motions.append((name, prepared(face, library, text, 30, "speech").motion))
    print("\nsentence (30 fps) | frames | " + " | ".join(PAIRS) + " | tongue-teeth without "
          "tongue columns | frames pushed")
    print(" | ".join("---" for _ in range(len(PAIRS) + 4)))
    overall = 0.0
    for name, motion in motions:
        tongue = [j for j, n in enumerate(motion.names) if n.startswith("tongue.")]
        blend = motion.weights.copy()
        blend[:, tongue] = 0.0
        worst = dict.fromkeys(PAIRS, 0.0)
        for positions in motion.positions():
            for pair, depth in contacts.penetration(positions).items():
                worst[pair] = max(worst[pair], depth)
        without = max(contacts.penetration(p)["tongue-teeth"]
                      for p in motion.basis.positions(blend))
        pushed = int((np.abs(motion.weights[:, tongue]) > 0).any(axis=1).sum()) if tongue else 0
        overall = max(overall, *worst.values())
        print(f"{name} | {motion.frame_count} | " + " | ".join(f"{worst[p]:.4f}" for p in PAIRS)
              + f" | {without:.4f} | {pushed}")
    print(f"worst depth over every frame: {overall:.4f} cm; goal <= 0.02 cm: "
          f"{'met' if overall <= 0.02 else 'NOT met'}")


def write_strips(face, library, folder: Path, fps=20, size=(480, 360)):
    """A mouth close-up per frame, linear above speech, 12 frames a row."""
    from PIL import Image, ImageDraw

    from lipscript.render import Renderer

    folder.mkdir(parents=True, exist_ok=True)
    crop = (170, 190, 310, 280)  # the mouth at 480x360, front view
    cell_w, cell_h, per_row = crop[2] - crop[0], crop[3] - crop[1], 12
    with Renderer(face, size=size, view="front") as renderer:
        for name, text in SENTENCES.items():
            if name == "fast bilabials":
                continue
            rows = []
            for model in ("linear", "speech"):
                p = prepared(face, library, text, fps, model)
                rows.append((model, p, list(render(p.motion, renderer))))
            count = len(rows[0][2])
            lines = (count + per_row - 1) // per_row
            sheet = Image.new("RGB", (cell_w * per_row, cell_h * 2 * lines), "white")
            for r, (model, p, frames) in enumerate(rows):
                for i, frame in enumerate(frames):
                    cell = Image.fromarray(frame).crop(crop)
                    t = float(p.motion.times[i])
                    token = [k.token for k in p.timeline.keyframes if float(k.time) <= t + 1e-9][-1]
                    ImageDraw.Draw(cell).text((3, 2), f"{model[0]} {t:.2f} {token}", fill="white")
                    sheet.paste(cell, ((i % per_row) * cell_w, ((i // per_row) * 2 + r) * cell_h))
            path = folder / f"motion-{name.replace(' ', '-')}.png"
            sheet.save(path)
            print(f"wrote {path}")


#: The prosody table's columns: (key of prosody_evaluation.summary, header, format).
PROSODY_COLUMNS = (
    ("primary_median", "stressed median cm", ".2f"),
    ("unstressed_median", "unstressed median cm", ".2f"),
    ("stress_ratio", "ratio (goal <= 0.75)", ".2f"),
    ("schwa_max", "schwa max cm (<= 0.9)", ".2f"),
    ("open_min", "stressed /a/ min cm (>= 1.3)", ".2f"),
    ("sibilant_share", "sibilants <= 0.6 cm & 3 deg %", "pct"),
    ("sibilant_max", "sibilant max cm", ".2f"),
    ("sibilant_jaw_max", "sibilant jaw max deg", ".1f"),
    ("alveolar_max", "t d n max cm (<= 0.8)", ".2f"),
    ("rounding_protrusion_min", "rounding protrusion min (>= 0.75)", ".2f"),
    ("rounding_width_max", "rounding width max (<= 1.25)", ".2f"),
)


def prosody_rows(face, library):
    """Per prosody sentence and speech model, its summary (prosody_evaluation.summary),
    and per model the sibilants pooled over every sentence."""
    isolated = isolated_shapes(face, library_basis(library))
    rows, pooled = [], {}
    for name, text in PROSODY_SENTENCES.items():
        script = lipscript.parse(sentence_script(text), filename="<benchmark>")
        for model in ("speech-before", "speech"):
            evaluation = ProsodyEvaluation(prepared_script(face, library, script, model))
            rows.append({"sentence": name, "model": model, **summary(evaluation, isolated)})
            pooled.setdefault(model, []).extend(
                s.values["opening"] <= 0.6 and s.values["jaw"] <= 3.0
                for s in evaluation.consonants(SIBILANTS))
    return rows, {model: float(np.mean(v)) for model, v in pooled.items()}


def print_prosody(face, library):
    rows, pooled = prosody_rows(face, library)
    print(f"\nprosody at 165 wpm, 30 fps (vowel peaks over the middle 60 % of the vowel)")
    print("sentence | model | " + " | ".join(h for _, h, _ in PROSODY_COLUMNS))
    print(" | ".join("---" for _ in range(len(PROSODY_COLUMNS) + 2)))
    for r in rows:
        cells = [f"{100 * r[k]:.0f}" if f == "pct" else format(r[k], f)
                 for k, _, f in PROSODY_COLUMNS]
        print(f"{r['sentence']} | {r['model']} | " + " | ".join(cells).replace("nan", "–"))
    print("sibilants within 0.6 cm and 3 deg, over every sentence (goal >= 90 %): " +
          ", ".join(f"{m} {100 * v:.0f} %" for m, v in pooled.items()))


#: Mouth crops (left, top, right, bottom) at 480x360 per view.
CROPS = {"front": (170, 190, 310, 280), "side": (90, 170, 230, 260),
         "three-quarter": (130, 180, 270, 270)}


def write_prosody_strips(face, library, folder: Path, names=("table", "will"), fps=15,
                         size=(480, 360)):
    """Mouth close-ups of the prosody sentences, speech-before above speech, per view."""
    from PIL import Image, ImageDraw

    from lipscript.render import Renderer

    for view, crop in CROPS.items():
        cell_w, cell_h, per_row = crop[2] - crop[0], crop[3] - crop[1], 12
        with Renderer(face, size=size, view=view) as renderer:
            for name in names:
                script = lipscript.parse(sentence_script(PROSODY_SENTENCES[name], fps),
                                         filename="<benchmark>")
                rows = []
                for model in ("speech-before", "speech"):
                    p = prepared_script(face, library, script, model)
                    rows.append((model, p, list(render(p.motion, renderer))))
                count = len(rows[0][2])
                lines = (count + per_row - 1) // per_row
                sheet = Image.new("RGB", (cell_w * per_row, cell_h * 2 * lines), "white")
                for r, (model, p, frames) in enumerate(rows):
                    keys = p.timeline.keyframes
                    for i, frame in enumerate(frames):
                        cell = Image.fromarray(frame).crop(crop)
                        t = float(p.motion.times[i])
                        token = [k.token for k in keys if float(k.time) <= t + 1e-9][-1]
                        label = "b" if model == "speech-before" else "s"
                        ImageDraw.Draw(cell).text((3, 2), f"{label} {t:.2f} {token}", fill="white")
                        sheet.paste(cell, ((i % per_row) * cell_w,
                                           ((i // per_row) * 2 + r) * cell_h))
                path = folder / f"prosody-{name}-{view}.png"
                sheet.save(path)
                print(f"wrote {path}")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--strips", metavar="DIR", type=Path, help="write frame strips here")
    parser.add_argument("--sync", action="store_true",
                        help="also the closures on the sound (benchmarks/sync.py --quick)")
    args = parser.parse_args(argv)
    face = resolve_face()
    library = solve(face)
    print_sentences(sentence_rows(face, library))
    print_coarticulation(face, library)
    print_cost(face, library)
    print_contacts(face, library)
    print_prosody(face, library)
    # The tongue's and the sound's goals live in their own scripts beside this one.
    import tongue

    print("\n## Tongue targets (benchmarks/tongue.py)\n")
    status = tongue.main()
    if args.sync:
        import sync

        print("\n## Closures on the sound (benchmarks/sync.py --quick)\n")
        status |= sync.main(["--quick"])
    if args.strips:
        write_strips(face, library, args.strips)
        write_prosody_strips(face, library, args.strips)
    return status


if __name__ == "__main__":
    raise SystemExit(main())
