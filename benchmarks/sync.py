"""Closures on the sound (issue 23): the lips of lipc say's and lipc align's scripts against
espeak-ng's sound, before and after, measured in the same run.

For sentences rich in p, b and m, spoken by three voices at 120-220 words per minute, the
acoustic closure of each /p/ and /b/ (the 1-8 kHz silence before its burst,
:mod:`lipscript.speech.closures`) and each /m/ murmur's end, against the lips of the script
(tests/tools/lipsync.py: "closed" is every inner-lip pair within 0.03 cm of its rest gap,
sampled every ms or at the 30 fps frames):

- before: the synthesiser's phoneme events as they are (a stop's event marks its burst),
  and no rest before or after;
- after: lipc say as it is (each closure on its silence, p/b released at the burst, m ended
  with its murmur, 0.3 s at rest before and after);
- align: PocketSphinx's alignment of the same sound (lipc align; its figures should stay).

Then whether espeak-ng's own timing could place the closures instead of its audio: the
silence's length and the event's place against it, by voice and rate.

    python benchmarks/sync.py [--quick]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "tools"))

from lipsync import (RATES, SENTENCES, VOICES, LipClock, murmur_figures,  # noqa: E402
                     stop_figures, summary)

from lipscript.audio import Audio, write_wav  # noqa: E402
from lipscript.compiler import prepare, resolve_face, solve  # noqa: E402
from lipscript.speech.closures import BILABIAL_STOPS, closures  # noqa: E402
from lipscript.speech.synth import synthesize  # noqa: E402
from lipscript.talk import align_script, at_rest, say_script  # noqa: E402



def utterances(quick: bool):
    """(text, voice, rate): every sentence by every voice at every rate (quick: each
    sentence once, the voices and rates taken in turn)."""
    for index, text in enumerate(SENTENCES):
        if quick:
            yield text, VOICES[index % 3], RATES[(index // 3) % 3]
            continue
        for voice in VOICES:
            for rate in RATES:
                yield text, voice, rate


def _row(name: str, figures: dict, ends) -> str:
    return (f"{name} | {figures['closings']} | {figures['closing_median']:+.0f} | "
            f"{figures['closing_p90']:+.0f} | {figures['frame_closing_median']:+.0f} | "
            f"{figures['mid_closed']:.0f} | {figures['frame_mid_closed']:.0f} | "
            f"{figures['release_median']:+.0f} | {figures['release_within_20']:.0f} | "
            f"{figures['murmurs']} | {figures['murmur_median']:+.0f} | "
            f"{figures['murmur_within_20']:.0f} | {max(e[0] for e in ends):.2f} | "
            f"{max(e[1] for e in ends):.2f}")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="12 utterances, not 108")
    parser.add_argument("--no-align", action="store_true", help="leave out lipc align")
    args = parser.parse_args(argv)
    face = resolve_face()
    library = solve(face)
    figures = {name: ([], [], []) for name in ("before", "after", "align")}
    timing = []   # (voice, rate, silence s, event - burst s)
    started = time.perf_counter()
    with tempfile.TemporaryDirectory() as folder:
        wav = Path(folder) / "speech.wav"
        for text, voice, rate in utterances(args.quick):
            raw = synthesize(text, voice, rate)
            rested = at_rest(raw)
            scripts = {"before": (raw, say_script(raw, wav, fps=30, on_the_sound=False)),
                       "after": (rested, say_script(rested, wav, fps=30))}
            if not args.no_align:
                write_wav(wav, Audio(raw.samples.astype(np.float32) / 32768, raw.sample_rate))
                scripts["align"] = (raw, align_script(wav, text, fps=30, check_words=False))
            for name, (speech, talk) in scripts.items():
                clock = LipClock(prepare(talk.script, face=face, solved=library))
                stops, murmur, ends = figures[name]
                stops += stop_figures(clock, speech)
                murmur += murmur_figures(clock, speech)
                ends.append(clock.end_openings())
            for found in closures(raw, BILABIAL_STOPS):
                if found.onset is not None:
                    event = raw.phones[found.phone].start
                    timing.append((voice, rate, found.burst - found.onset, event - found.burst))
    seconds = time.perf_counter() - started
    print(f"{sum(1 for _ in utterances(args.quick))} utterances, {seconds:.0f} s\n")
    print("script | closures | closing median ms | closing p90 ms | frame closing median ms | "
          "closed at mid % | closed in mid's frame % | release median ms | releases within "
          "20 ms % | m | m opening median ms | m within 20 ms % | first frame cm | "
          "last frame cm")
    print(" | ".join(["---"] * 14))
    for name, (stops, murmur, ends) in figures.items():
        if stops:
            print(_row(name, summary(stops, murmur), ends))
    print("\nespeak-ng's own timing: the silence before a p/b burst (ms) and its PHONEME "
          "event less the burst (ms), median [10th-90th percentile]")
    print("voice | wpm | closures | silence | event - burst")
    print("--- | --- | --- | --- | ---")
    table = np.array([(r, s, e) for _, r, s, e in timing])
    for voice in VOICES:
        for rate in RATES:
            pick = [(s, e) for v, r, s, e in timing if v == voice and r == rate]
            if not pick:
                continue
            silence, event = np.array(pick).T * 1000
            print(f"{voice} | {rate} | {len(pick)} | {np.median(silence):.0f} "
                  f"[{np.percentile(silence, 10):.0f}-{np.percentile(silence, 90):.0f}] | "
                  f"{np.median(event):+.0f} [{np.percentile(event, 10):+.0f}-"
                  f"{np.percentile(event, 90):+.0f}]")
    # A closure placed by the events alone: each burst at its event, the silence a fixed
    # length before it (the median over all): its onset's error against the sound.
    silence = np.median(table[:, 1])
    error = np.abs((table[:, 2] + table[:, 1]) - silence) * 1000
    print(f"\nOnsets from the events (event - {silence * 1000:.0f} ms) against the sound: "
          f"median error {np.median(error):.0f} ms, 90th percentile {np.percentile(error, 90):.0f}"
          " ms; from the audio: 0 by construction (the finder's own figure; the window's "
          "edge is within 3 ms, tests/test_sync_closures.py).")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
