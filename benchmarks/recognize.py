"""How close the video of a recording alone comes to the video of its true transcript.

    python benchmarks/recognize.py [--quick] [--beams default|tuned|both] [--no-enhance]
                                   [--ceilings]

Without a transcript, ``lipc align`` recognises the words (PocketSphinx's en-us language
model and dictionary, :mod:`lipscript.speech.recognize`) and aligns them. Measured here on
the LibriVox clips and praatio's recordings (tests/data/speech) and espeak-ng's Harvard
list 2 (``tests/data/speech/harvard-list-2.txt``, spoken in three voices and rates), clean
and at 10 dB SNR (white noise, seeded):

- **frames' agreement**: the share of 30 fps video frames whose viseme class (the phoneme
  table's; ``sil`` in a pause) is the one the true transcript's alignment of the same
  recording shows. Goals: >= 85 % clean, >= 75 % at 10 dB;
- **word error rate** of the recogniser against the true words (substitutions, insertions
  and deletions over the true words; numbers and abbreviations as the lexicon spells them);
- **speed**: seconds of audio per CPU second of this process (one core), recognising and
  aligning as ``lipc align`` does without a transcript (goal >= 2x), and the wall-clock
  speed of a whole ``lipc align`` process on every recording above joined into one file
  (goal >= 1.5x), both against PocketSphinx's default beams measured in the same run; at
  10 dB, the noisy recordings' HMM cap against the clean ones', interleaved in one run;
- ``--no-enhance``: the same without the log-MMSE enhancer (:mod:`lipscript.speech.denoise`)
  that a noisy recording is recognised through, the baseline of its figures at 10 dB;
- ``--ceilings``: where the goals stand against the shipped models, two oracles (the tuned
  beams): **the N-best ceiling**, each recording's best frames' agreement over the distinct
  hypotheses of its :data:`~lipscript.speech.recognize.NBEST`-best list (the most a
  rescoring of the list could give), clean and at 10 dB; and **a perfect enhancer**, at
  10 dB the words recognised from the clean recording, aligned with the noisy one (the most
  any enhancer in front of this recogniser could give);
- **a hint with one word wrong** (``--hint``): for each Harvard sentence, one content word
  replaced; whether a warning names the word, and whether the video differs from the true
  transcript's only within one word of it.
"""

from __future__ import annotations

import argparse
import difflib
import itertools
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from align import (CONTENT, librivox_cases, praatio_cases, synthetic_cases,  # noqa: E402
                   viseme_track, with_noise)

from lipscript.audio import Audio, write_wav  # noqa: E402
from lipscript.speech import denoise  # noqa: E402
from lipscript.speech import recognize as recognize_module  # noqa: E402
from lipscript.speech.align import SAMPLE_RATE, AlignmentError, aligner  # noqa: E402
from lipscript.speech.recognize import NBEST, Recognizer  # noqa: E402
from lipscript.talk import hinted_words, transcript_words  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
HARVARD_2 = ROOT / "tests" / "data" / "speech" / "harvard-list-2.txt"
DEFAULT_BEAMS = {"beam": 1e-48, "wbeam": 7e-29, "pbeam": 1e-48, "maxhmmpf": 30000}
GOALS = {"clean": 0.85, "10 dB": 0.75}


def cases(quick: bool = False):
    """(name, samples (n,) float32 at 16 kHz, true transcript) of every recording."""
    sentences = HARVARD_2.read_text().splitlines()
    found = [(name, samples, text) for name, samples, text, _, _ in librivox_cases()]
    found += [(name, samples, text) for name, samples, text, _, _ in praatio_cases()]
    found += [(f"harvard-{k + 1} {name}", samples, text) for k, (name, samples, text, _, _)
              in enumerate(synthetic_cases(sentences[:3] if quick else sentences))]
    return found


def spoken(text: str) -> list[str]:
    """The true transcript's words as the recogniser spells them (numbers spelled out)."""
    return [written.lower().strip(".,;:!?'\"") for written, _ in transcript_words(text)]


def word_errors(truth: list[str], heard: list[str]) -> int:
    """Substitutions + insertions + deletions turning ``truth`` into ``heard``."""
    matcher = difflib.SequenceMatcher(a=truth, b=heard, autojunk=False)
    return sum(max(a2 - a1, b2 - b1) for tag, a1, a2, b1, b2 in matcher.get_opcodes()
               if tag != "equal")


def agreement(samples, text, recognition) -> float:
    """The share of 30 fps frames whose viseme class is the true transcript's."""
    engine = aligner()
    truth = engine.align(samples, transcript_words(text))
    heard = engine.align(samples, [(w.text, w.phones) for w in recognition.words])
    a, b = viseme_track(truth), viseme_track(heard)
    return float(np.mean([x == y for x, y in zip(a, b)]))


def measure(engine: Recognizer, items, snr) -> dict:
    """Agreement, word errors and CPU speed over ``items`` at ``snr`` (None: clean)."""
    shares, errors, words, audio, spent = [], 0, 0, 0.0, 0.0
    for index, (name, samples, text) in enumerate(items):
        noisy = with_noise(samples, snr, seed=index)
        began = time.process_time()
        recognition = engine.recognize(noisy)
        aligner().align(noisy, [(w.text, w.phones) for w in recognition.words])
        spent += time.process_time() - began
        audio += len(noisy) / SAMPLE_RATE
        truth = spoken(text)
        errors += word_errors(truth, [w.text for w in recognition.words])
        words += len(truth)
        shares.append(agreement(noisy, text, recognition))
        print(f"    {name:28s} {shares[-1]:6.1%}  heard: {recognition.text}")
    real = [share for share, (name, _, _) in zip(shares, items)
            if not name.startswith("harvard")]
    synthetic = shares[len(real):]
    return {"agreement": float(np.mean(shares)), "worst": min(shares),
            "real": float(np.mean(real)), "espeak": float(np.mean(synthetic or [np.nan])),
            "wer": errors / words, "speed": audio / spent}


def shares_of(samples, text, hypotheses) -> list[float]:
    """The frames' agreement with the true ``text``'s video of each of ``hypotheses``
    (lists of (word, phones)) aligned with ``samples``; 0 for one that does not align."""
    engine = aligner()
    truth = viseme_track(engine.align(samples, transcript_words(text)))
    shares = []
    for words in hypotheses:
        try:
            track = viseme_track(engine.align(samples, list(words)))
        except AlignmentError:
            track = []
        shares.append(float(np.sum([x == y for x, y in zip(truth, track)]) / len(truth)))
    return shares


def nbest_lists(engine: Recognizer, samples) -> list[tuple]:
    """The distinct hypotheses (fillers left out) of the N-best list of ``samples`` (one
    chunk: the benchmark's recordings are short), each ((word, phones), ...), the best
    first, decoded as :meth:`Recognizer.recognize` decodes."""
    enhanced, noisy = recognize_module._enhanced(samples)
    decoder = engine._decoder_for(noisy)
    decoder.reinit_feat()
    decoder.start_utt()
    decoder.process_raw(recognize_module._padded(enhanced), full_utt=True)
    decoder.end_utt()
    found: dict = {}
    for hypothesis in itertools.islice(decoder.nbest(), NBEST):
        names = tuple(w for w in hypothesis.hypstr.split() if not recognize_module._filler(w))
        found.setdefault(names, tuple((recognize_module._spelling(w),
                                       recognize_module._phones(decoder, w)) for w in names))
    return [words for words in found.values() if words]


def ceilings(engine: Recognizer, items) -> dict:
    """The oracles of ``--ceilings``: {"N-best clean", "N-best 10 dB", "perfect enhancer"
    -> (mean over ``items``, real speech's mean, espeak-ng's)}, and the recogniser's own
    agreement beside each ("first ...")."""
    rows: dict = {key: [] for key in ("first clean", "N-best clean", "first 10 dB",
                                      "N-best 10 dB", "perfect enhancer")}
    for index, (name, samples, text) in enumerate(items):
        noisy = with_noise(samples, 10, seed=index)
        for label, heard in (("clean", samples), ("10 dB", noisy)):
            shares = shares_of(heard, text, nbest_lists(engine, heard))
            rows[f"first {label}"].append(shares[0])
            rows[f"N-best {label}"].append(max(shares))
        clean_words = [(w.text, w.phones) for w in engine.recognize(samples).words]
        rows["perfect enhancer"].append(shares_of(noisy, text, [clean_words])[0])
        print(f"    {name:28s} " + ", ".join(f"{key} {values[-1]:.1%}"
                                             for key, values in rows.items()))
    real = [k for k, (name, _, _) in enumerate(items) if not name.startswith("harvard")]
    synthetic = [k for k in range(len(items)) if k not in real]
    return {key: (float(np.mean(values)), float(np.mean([values[k] for k in real])),
                  float(np.mean([values[k] for k in synthetic] or [np.nan])))
            for key, values in rows.items()}


def noisy_cap_speed(items) -> dict:
    """At 10 dB SNR, recognising and aligning's speed (audio s per CPU s) with
    :data:`~lipscript.speech.recognize.NOISY_BEAMS` and with the clean recordings' cap in
    its place (the baseline), interleaved recording by recording in this run so that the
    machine's load weighs on both alike: {maxhmmpf: speed}."""
    caps = (recognize_module.BEAMS["maxhmmpf"], recognize_module.NOISY_BEAMS["maxhmmpf"])
    engines = {cap: Recognizer(recognize_module.BEAMS,
                               {**recognize_module.NOISY_BEAMS, "maxhmmpf": cap})
               for cap in caps}
    for engine in engines.values():  # each decoder made and warm before the clock
        engine.recognize(with_noise(items[0][1], 10, seed=0))
    spent, audio = dict.fromkeys(caps, 0.0), 0.0
    for index, (_, samples, _) in enumerate(items):
        noisy = with_noise(samples, 10, seed=index)
        audio += len(noisy) / SAMPLE_RATE
        for cap in (caps if index % 2 else caps[::-1]):
            began = time.process_time()
            words = engines[cap].recognize(noisy).words
            aligner().align(noisy, [(w.text, w.phones) for w in words])
            spent[cap] += time.process_time() - began
    return {cap: audio / seconds for cap, seconds in spent.items()}


def process_speed(items, beams: str) -> tuple[float, float]:
    """Audio seconds per second of one ``lipc align`` process (no transcript) on every
    recording of ``items`` joined (0.3 s of silence between them): (wall clock, the
    process's CPU time; the wall clock counts the machine's other work too)."""
    gap = np.zeros(int(0.3 * SAMPLE_RATE), np.float32)
    joined = np.concatenate([piece for _, samples, _ in items for piece in (samples, gap)])
    with tempfile.TemporaryDirectory() as folder:
        wav = write_wav(Path(folder) / "all.wav", Audio(joined, SAMPLE_RATE))
        code = ("import sys; from lipscript.speech import recognize as r; "
                f"r.BEAMS = {DEFAULT_BEAMS!r} if {beams == 'default'} else r.BEAMS; "
                "from lipscript.cli import main; sys.exit(main(sys.argv[1:]))")
        began, used = time.perf_counter(), _child_cpu()
        subprocess.run([sys.executable, "-c", code, "align", str(wav), "-o",
                        str(Path(folder) / "all.lips")], check=True, capture_output=True)
        seconds = len(joined) / SAMPLE_RATE
        return (seconds / (time.perf_counter() - began), seconds / (_child_cpu() - used))


def _child_cpu() -> float:
    import resource

    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def one_word_wrong(text: str, index: int) -> tuple[str, int]:
    """``text`` with its longest word from the middle half replaced by a content word not
    in it, and that word's index."""
    words = text.rstrip(".").split()
    middle = range(len(words) // 4, max(len(words) * 3 // 4, len(words) // 4 + 1))
    k = max(middle, key=lambda i: (len(words[i]), -i))
    words[k] = next(w for w in CONTENT[index % len(CONTENT):] + CONTENT if w not in words)
    return " ".join(words), k


def hint_check(engine: Recognizer, items) -> dict:
    """For each recording, its transcript with one word wrong as a hint: the share whose
    warnings name exactly that word, and the share whose video differs from the true
    transcript's only within one word of it."""
    named = confined = 0
    for index, (name, samples, text) in enumerate(items):
        wrong, k = one_word_wrong(text, index)
        recognition = engine.recognize(samples)
        words, _, warnings = hinted_words(samples, recognition, wrong, "<text>", name)
        truth = aligner().align(samples, transcript_words(text))
        hinted = aligner().align(samples, words)
        a, b = viseme_track(truth), viseme_track(hinted)
        low = truth.words[max(k - 1, 0)].start
        high = truth.words[min(k + 1, len(truth.words) - 1)].end
        outside = [f for f, (x, y) in enumerate(zip(a, b)) if x != y
                   and not low - 1 / 30 <= f / 30 <= high + 1 / 30]
        said = wrong.split()[k]
        hit = len(warnings) == 1 and f"the transcript says '{said}' (word {k + 1})" in warnings[0]
        named += hit
        confined += not outside
        print(f"    {name:28s} '{said}' for '{text.rstrip('.').split()[k]}': "
              f"{'named' if hit else 'NOT named'}, {len(outside)} frames differ outside; "
              f"{len(warnings)} warning(s)")
    return {"named": named / len(items), "confined": confined / len(items)}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="three Harvard sentences")
    parser.add_argument("--beams", choices=("tuned", "default", "both"), default="both")
    parser.add_argument("--ceilings", action="store_true",
                        help="only the oracles: the N-best ceiling and a perfect enhancer")
    parser.add_argument("--no-enhance", action="store_true",
                        help="recognise noisy recordings as they are (the enhancer's baseline)")
    args = parser.parse_args()
    if args.no_enhance:
        denoise.NOISY_BELOW = -np.inf
    items = cases(args.quick)
    print(f"{len(items)} recordings, {sum(len(s) for _, s, _ in items) / SAMPLE_RATE:.1f} s")
    chosen = {"tuned": (recognize_module.BEAMS, recognize_module.NOISY_BEAMS),
              "default": (DEFAULT_BEAMS, DEFAULT_BEAMS)}
    if args.ceilings:
        for key, (mean, real, synthetic) in ceilings(Recognizer(), items).items():
            print(f"  {key:16s}: frames agreeing {mean:.1%} (real speech {real:.1%}, "
                  f"espeak-ng {synthetic:.1%})")
        return 0
    for label in (("default", "tuned") if args.beams == "both" else (args.beams,)):
        engine = Recognizer(*chosen[label])
        for condition, snr in (("clean", None), ("10 dB", 10)):
            print(f"  {label} beams, {condition}:")
            found = measure(engine, items, snr)
            print(f"  {label:7s} {condition:5s}: frames agreeing {found['agreement']:.1%} "
                  f"(worst {found['worst']:.1%}; real speech {found['real']:.1%}, espeak-ng "
                  f"{found['espeak']:.1%}; goal >= {GOALS[condition]:.0%}), word error "
                  f"{found['wer']:.1%}, {found['speed']:.2f}x real time in-process (CPU, "
                  "goal >= 2x)")
        if label == "tuned":
            speeds = noisy_cap_speed(items)
            print("  10 dB, interleaved in this run: " + ", ".join(
                f"{speed:.2f}x real time in-process with {cap} HMMs a frame"
                for cap, speed in speeds.items()) + " (the noisy recordings' cap "
                f"{recognize_module.NOISY_BEAMS['maxhmmpf']}; goal >= 2x)")
            print("  a hint with one word wrong:")
            found = hint_check(engine, items)
            print(f"  hint, one word wrong: named by its warning in {found['named']:.0%}, the "
                  f"video differs only within a word of it in {found['confined']:.0%}")
        wall, cpu = process_speed(items, label)
        print(f"  {label:7s} whole lipc align process: {wall:.2f}x real time wall clock, "
              f"{cpu:.2f}x of its CPU time (goal >= 1.5x)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
