"""How well and how fast ``lipc align --lang`` aligns without a language model: espeak-ng's
reading of the transcript warped onto the recording (lipscript.speech.warp_align).

    python benchmarks/align_warp.py [--quick]

- **five languages** (fr, de, es, it, ru; two sentences each, tests/tools/warp_cases.py):
  espeak-ng speech of one voice aligned with another voice's reading. The speaking voices:
  the language's voice with the variants +m3 at 150 wpm and +f2 at 200 wpm, and (not with
  --quick) +klatt at 160 (another synthesis method, Klatt's) and +whisper at 175 (no
  voicing); the reading: the plain voice at 175. Truth: the speaking voice's own events,
  a stop-initial word's onset the start of its closure's silence. Goals: word-onset median
  <= 30 ms, >= 85 % within 50 ms, in each language;
- **the English recordings** (LibriVox, against PocketSphinx's shipped alignment; praatio,
  hand-placed TextGrids), aligned with en-us's reading (``--aligner warp``, the cross-check
  of PocketSphinx): goal median <= 40 ms; beside it PocketSphinx's own figures on the same
  recordings, measured in the same run (the baseline);
- **a long recording** (not with --quick): 70 s of French (the sentences over and over),
  warped in two passes (coarse, then fine in stretches);
- **speed**: seconds of recording per second of warping (the features, the DTW and the
  mapping; wall clock of this process, after a warm-up; espeak-ng's reading, a child
  process of about 0.3 s, is not in it, nor the first call's loading of librosa and
  numba's compiled DTW, printed apart). Goal >= 5x real time.

Needs the speech extra.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests" / "tools"))

import warp_cases  # noqa: E402

from lipscript.speech import warp_align  # noqa: E402
from lipscript.speech.synth import synthesize  # noqa: E402

EXTRA_PAIRS = ((("+klatt", 160), ("", 175)), (("+whisper", 175), ("", 175)))


def _line(label: str, errors, seconds: float, took: float, goal: str = "") -> None:
    median, within = warp_cases.figures(errors)
    print(f"  {label:<34} {len(errors):>4} words  median {median:5.1f} ms  "
          f"within 50 ms {100 * within:5.1f} %  {seconds / took:6.1f}x real time  {goal}")


def languages(pairs) -> list:
    print("Five languages: espeak-ng speech of one voice, another voice's reading warped "
          "onto it")
    cases = []
    for lang, texts in warp_cases.TEXTS.items():
        own = [warp_cases.synthetic_case(lang, text, speaking, reading)
               for speaking, reading in pairs for text in texts]
        errors = np.concatenate([c.errors for c in own])
        median, within = warp_cases.figures(errors)
        met = median <= warp_cases.MEDIAN_MS and within >= warp_cases.WITHIN_SHARE
        _line(lang, errors, sum(c.seconds for c in own), sum(c.warp_seconds for c in own),
              "goal met" if met else "GOAL NOT MET")
        for speaking, reading in pairs:
            kept = [c for c in own if c.name.startswith(f"{lang}{speaking[0]}@")]
            _line(f"  {lang}{speaking[0]}@{speaking[1]}", np.concatenate([c.errors for c in kept]),
                  sum(c.seconds for c in kept), sum(c.warp_seconds for c in kept))
        cases += own
    return cases


def english() -> list:
    from lipscript.speech.align import aligner
    from lipscript.talk import transcript_words

    print("English recordings: en-us's reading warped onto them (--aligner warp), and "
          "PocketSphinx (the baseline)")
    cases, sphinx = [], []
    for name, samples, text, onsets in warp_cases.english_references():
        case = warp_cases.english_case(name, samples, text, onsets)
        cases.append(case)
        _line(f"warp {name}", case.errors, case.seconds, case.warp_seconds)
        started = time.perf_counter()
        alignment = aligner().align(samples, transcript_words(text))
        took = time.perf_counter() - started
        errors = (np.array([w.start for w in alignment.words]) - onsets) * 1000
        sphinx.append((errors, case.seconds, took))
        _line(f"PocketSphinx {name}", errors, case.seconds, took)
    errors = np.concatenate([c.errors for c in cases])
    median, _ = warp_cases.figures(errors)
    _line("warp, all", errors, sum(c.seconds for c in cases),
          sum(c.warp_seconds for c in cases),
          "goal met" if median <= warp_cases.ENGLISH_MEDIAN_MS else "GOAL NOT MET")
    _line("PocketSphinx, all", np.concatenate([e for e, _, _ in sphinx]),
          sum(s for _, s, _ in sphinx), sum(t for _, _, t in sphinx))
    return cases


def long_recording() -> warp_cases.Case:
    text = " ".join(warp_cases.TEXTS["fr"] * 7)
    spoken = synthesize(text, "fr+m3", 150, keep_unmapped=True)
    read = synthesize(text, "fr", 175, keep_unmapped=True)
    truth = np.array([onset for _, onset, _ in warp_align.word_onsets(spoken)])
    recording = warp_align.resample(spoken.samples, spoken.sample_rate)
    started = time.perf_counter()
    alignment = warp_align.warp(recording, warp_align.SAMPLE_RATE, read)
    took = time.perf_counter() - started
    errors = (np.array([w.start for w in alignment.words]) - truth) * 1000
    seconds = len(recording) / warp_align.SAMPLE_RATE
    print(f"A long recording: {seconds:.0f} s of French, coarse then fine warp")
    _line("fr+m3@150 / fr@175, long", errors, seconds, took)
    return warp_cases.Case("long", seconds, errors, took)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="two voice pairs, no long recording")
    args = parser.parse_args()
    started = time.perf_counter()
    warm = synthesize(warp_cases.TEXTS["fr"][1], "fr", 175, keep_unmapped=True)
    warp_align.warp(warm.samples, warm.sample_rate, warm)
    print(f"First warp in this process (loading librosa, numba's DTW): "
          f"{time.perf_counter() - started:.1f} s\n")
    pairs = warp_cases.PAIRS + (() if args.quick else EXTRA_PAIRS)
    cases = languages(pairs)
    print()
    cases += english()
    if not args.quick:
        print()
        cases.append(long_recording())
    seconds = sum(c.seconds for c in cases)
    took = sum(c.warp_seconds for c in cases)
    ratio = seconds / took
    print(f"\nSpeed over all: {seconds:.1f} s of recordings warped in {took:.1f} s: "
          f"{ratio:.1f}x real time ({'goal met' if ratio >= 5 else 'GOAL NOT MET'}: >= 5x)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
