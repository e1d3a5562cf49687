"""The duration model against natural read speech, and the cost of a cold lookup.

    python benchmarks/durations.py

Reference: five sentences of a LibriVox reading (Sense and Sensibility, ch. 1) with their
forced alignments (benchmarks/data/librivox-alignments.json, from the pocketsphinx source
distribution's test data). Each sentence is planned as a quoted string at @rate 1 and
compared with the reading:

- the utterance's duration: the model's total against the reader's, from the first word's
  start to the last word's end, with and without the reader's own short pauses (the text
  has no punctuation, so the model pauses nowhere); goal: within 15 %;
- the mean phone duration (a bilabial's closure and release count as one phone); goal:
  65 to 95 ms; the reading's own mean is printed beside it;
- stressed (1, 2) against unstressed (0) vowels; goal: stressed longer.

Then the speed goal: a sentence's pronunciations looked up in a fresh process (< 100 ms),
against loading the whole dictionary into Python dicts, the baseline, in the same run.
"""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

from lipscript.language import parse
from lipscript.timeline import plan

DATA = Path(__file__).resolve().parent / "data" / "librivox-alignments.json"
_SILENCE = ("<sil>", "<s>", "</s>", "[NOISE]")


def reading(utterance) -> tuple[float, float, list[tuple[str, float]]]:
    """(speech time s, the reader's pauses inside it s, [(phone, s)])."""
    words = [w for w in utterance["words"] if w["word"] not in _SILENCE]
    start, end = words[0]["start"], words[-1]["start"] + words[-1]["duration"]
    pauses = sum(w["duration"] for w in utterance["words"]
                 if w["word"] in _SILENCE and start < w["start"] < end)
    phones = [(p, d) for w in words for p, d in w["phones"]]
    return end - start, pauses, phones


def model_phones(timeline) -> list[tuple[str, float, str]]:
    """[(phone token without state, s, stress digit or '')] with bilabial states merged."""
    phones = []
    for k in timeline.keyframes:
        if k.phoneme == "_":
            continue
        duration = float(k.duration or 0)
        if k.state == "end" and phones and phones[-1][0] == k.token.split(".")[0]:
            symbol, previous, stress = phones[-1]
            phones[-1] = (symbol, previous + duration, stress)
            continue
        symbol = k.token.split(".")[0]
        phones.append((symbol, duration, symbol[-1] if symbol[-1] in "012" else ""))
    return phones


def cold_lookup_seconds(sentence: str) -> float:
    code = ("import time; t = time.perf_counter()\n"
            "from lipscript.speech.lexicon import Lexicon\n"
            "lexicon = Lexicon()\n"
            f"assert all(lexicon.variants(w) for w in {sentence.split()!r})\n"
            "print(time.perf_counter() - t)\n")
    best = min(float(subprocess.run([sys.executable, "-c", code], capture_output=True,
                                    text=True, check=True).stdout) for _ in range(3))
    return best


def dict_baseline_seconds() -> float:
    code = ("import time, gzip; t = time.perf_counter()\n"
            "from lipscript.speech.lexicon import DATA_FILE\n"
            "from lipscript.speech.arpabet import parse_phones\n"
            "lines = gzip.decompress(DATA_FILE.read_bytes()).decode().splitlines()[1:]\n"
            "table = {}\n"
            "for line in lines:\n"
            "    word, *prons = line.split('\\t')\n"
            "    table[word] = [parse_phones(p.split(), None) for p in prons]\n"
            "print(time.perf_counter() - t)\n")
    return float(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                                check=True).stdout)


def main() -> int:
    data = json.loads(DATA.read_text(encoding="utf-8"))
    print(f"{'utterance':9s} {'words':>5s} {'reading':>8s} {'no pauses':>9s} {'model':>7s} "
          f"{'error':>7s}")
    total_reading = total_articulation = total_model = 0.0
    natural_phones, ours = [], []
    for utterance in data["utterances"]:
        speech, pauses, phones = reading(utterance)
        timeline = plan(parse(f'"{utterance["text"]}"', filename=utterance["id"]))
        duration = float(timeline.duration)
        error = (duration - speech) / speech
        print(f"{utterance['id']:9s} {len(utterance['text'].split()):5d} {speech:7.2f}s "
              f"{speech - pauses:8.2f}s {duration:6.2f}s {100 * error:+6.1f}%")
        total_reading += speech
        total_articulation += speech - pauses
        total_model += duration
        natural_phones += phones
        ours += model_phones(timeline)
    error = (total_model - total_reading) / total_reading
    articulation_error = (total_model - total_articulation) / total_articulation
    print(f"{'all':9s} {'':5s} {total_reading:7.2f}s {total_articulation:8.2f}s "
          f"{total_model:6.2f}s {100 * error:+6.1f}%   (goal: within 15 %: "
          f"{'met' if abs(error) <= 0.15 else 'NOT MET'}; against the reading without its "
          f"pauses {100 * articulation_error:+.1f}%)")
    mean = sum(d for _, d, _ in ours) / len(ours)
    natural_mean = sum(d for _, d in natural_phones) / len(natural_phones)
    print(f"mean phone duration: model {1000 * mean:.1f} ms over {len(ours)} phones "
          f"(goal 65-95 ms: {'met' if 0.065 <= mean <= 0.095 else 'NOT MET'}); "
          f"the reading {1000 * natural_mean:.1f} ms over {len(natural_phones)}")
    stressed = [d for _, d, s in ours if s in ("1", "2")]
    unstressed = [d for _, d, s in ours if s == "0"]
    s_mean, u_mean = sum(stressed) / len(stressed), sum(unstressed) / len(unstressed)
    print(f"vowels: stressed {1000 * s_mean:.1f} ms (n={len(stressed)}), unstressed "
          f"{1000 * u_mean:.1f} ms (n={len(unstressed)}), ratio {s_mean / u_mean:.2f} "
          f"(goal: stressed longer: {'met' if s_mean > u_mean else 'NOT MET'})")
    sentence = data["utterances"][0]["text"]
    cold = cold_lookup_seconds(sentence)
    baseline = dict_baseline_seconds()
    print(f"cold lookup of a {len(sentence.split())}-word sentence in a fresh process: "
          f"{1000 * cold:.1f} ms (goal < 100 ms: {'met' if cold < 0.1 else 'NOT MET'}); "
          f"the whole dictionary as Python dicts: {1000 * baseline:.0f} ms "
          f"({baseline / cold:.0f}x slower)")
    started = time.perf_counter()
    text = " ".join(u["text"] for u in data["utterances"]) + "."
    plan(parse(f'"{text}"', filename="all"))
    print(f"planning all {len(text.split())} words as one string: "
          f"{1000 * (time.perf_counter() - started):.0f} ms")
    return 0


if __name__ == "__main__":
    sys.exit(main())
