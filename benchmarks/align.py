"""How well and how fast ``lipc align`` places words and phones, clean and in noise, and
whether it notices a transcript that does not match.

    python benchmarks/align.py [--quick]

Two kinds of speech, each aligned clean and with white noise at 20, 10 and 5 dB SNR
(seeded; the SNR is over the speech between its first and last phone):

- **real read speech**: three LibriVox utterances (public domain: Jane Austen, *Sense and
  Sensibility*, chapter 1), from the test data of the pocketsphinx 5.1.1 source
  distribution (``tests/data/speech/librivox-*.flac``). Their reference alignment
  (``benchmarks/data/librivox-alignments.json``) is the one shipped with them, made by
  PocketSphinx itself with its own dictionary and default settings: it is not an
  independent, hand-made reference (none could be obtained offline here), so on clean
  audio it measures agreement with PocketSphinx's stock alignment, and under noise how far
  noise moves ours from it;
- **synthesised speech**: Harvard sentences (IEEE 1969) spoken by espeak-ng in three voices
  and rates; the reference is espeak-ng's own phoneme events, the true times of the sounds
  it made.

Printed per condition: the word-onset error (median, and the share within 50 ms), the
phone-onset error median, and the speed: seconds of audio per second of aligning (wall
clock, which other work on the machine slows, and CPU time of this process; one core;
both passes and the check for unheard words, as ``lipc align`` runs them), the decoder's
one-time load excluded, then included for one file of all the audio. Goals: word onsets median
<= 20 ms and >= 90 % within 50 ms; >= 5x real time. Then the mismatch checks: each
sentence's transcript with one word replaced by another (is it reported?) and the true
transcripts (is any wrongly reported?). Needs the speech extra.
"""

from __future__ import annotations

import argparse
import difflib
import json
import statistics
import time
from pathlib import Path

import numpy as np

from lipscript.audio import read_audio
from lipscript.speech.align import SAMPLE_RATE, AlignmentError, aligner, arpabet_for_sphinx
from lipscript.speech.synth import synthesizer
from lipscript.talk import aligned, transcript_words

ROOT = Path(__file__).resolve().parent.parent
LIBRIVOX = ("0880", "0890", "0930")
HARVARD = (
    "The birch canoe slid on the smooth planks.",
    "Glue the sheet to the dark blue background.",
    "It's easy to tell the depth of a well.",
    "These days a chicken leg is a rare dish.",
    "Rice is often served in round bowls.",
    "The juice of lemons makes fine punch.",
    "The box was thrown beside the parked truck.",
    "The hogs were fed chopped corn and garbage.",
    "Four hours of steady work faced us.",
    "A large size in stockings is hard to sell.",
    "The boy was there when the sun rose.",
    "A rod is used to catch pink salmon.",
)
VOICES = (("en-us", 175), ("en-us+f3", 150), ("en-us+m3", 210))
SNRS = (None, 20, 10, 5)


def with_noise(samples: np.ndarray, snr, speech: tuple[int, int], seed: int) -> np.ndarray:
    """``samples`` plus white noise at ``snr`` dB below the speech's power (None: as is)."""
    if snr is None:
        return samples
    power = float(np.mean(samples[speech[0]:speech[1]].astype(np.float64) ** 2))
    noise = np.random.default_rng(seed).normal(0.0, np.sqrt(power / 10 ** (snr / 10)),
                                               len(samples))
    return np.clip(samples + noise, -1, 1).astype(np.float32)


def librivox_cases():
    reference = {u["id"]: u for u in json.loads(
        (ROOT / "benchmarks/data/librivox-alignments.json").read_text())["utterances"]}
    for key in LIBRIVOX:
        utterance = reference[key]
        phones = []
        for word in utterance["words"]:
            if word["word"].startswith("<"):
                continue
            clock = word["start"]
            for symbol, length in word["phones"]:
                phones.append((symbol, clock))
                clock += length
        audio = read_audio(ROOT / f"tests/data/speech/librivox-{key}.flac", SAMPLE_RATE)
        yield f"librivox-{key}", audio.samples, utterance["text"], phones


def synthetic_cases(count: int):
    engine = synthesizer()
    for index, sentence in enumerate(HARVARD[:count]):
        voice, rate = VOICES[index % len(VOICES)]
        speech = engine.synthesize(sentence, voice, rate)
        samples = speech.samples.astype(np.float32) / 32768.0
        # Resampled to the aligner's rate by the same ffmpeg path a file takes.
        import tempfile

        from lipscript.audio import Audio, write_wav

        with tempfile.TemporaryDirectory() as folder:
            path = Path(folder) / "speech.wav"
            write_wav(path, Audio(samples, speech.sample_rate))
            resampled = read_audio(path, SAMPLE_RATE).samples
        phones = [(arpabet_for_sphinx(p.phone.symbol), p.start) for p in speech.phones
                  if p.phone is not None]
        yield f"{voice}@{rate}", resampled, sentence, phones


def onset_errors(alignment, reference) -> tuple[list, list]:
    """(word-onset errors, phone-onset errors), ms. The aligned phones are matched with the
    reference's by their symbols (difflib: the synthesiser may say a word otherwise than
    the dictionary); a word counts where its first phone is matched."""
    found = [(p.symbol, p.start, k == 0) for w in alignment.words
             for k, p in enumerate(w.phones)]
    matcher = difflib.SequenceMatcher(a=[f[0] for f in found], b=[r[0] for r in reference],
                                      autojunk=False)
    words, phones = [], []
    for block in matcher.get_matching_blocks():
        for k in range(block.size):
            symbol, start, first = found[block.a + k]
            error = abs(start - reference[block.b + k][1]) * 1000
            phones.append(error)
            if first:
                words.append(error)
    return words, phones


def replaced(text: str, index: int) -> str:
    """``text`` with one word (chosen by ``index``) replaced by a word that is not there."""
    words = text.split()
    position = 1 + index % max(len(words) - 2, 1)
    words[position] = ("elephant", "yesterday", "window", "seventeen")[index % 4]
    return " ".join(words)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="4 synthesised sentences")
    args = parser.parse_args()
    started = time.perf_counter()
    engine = aligner()
    load = time.perf_counter() - started
    cases = {"real (LibriVox)": list(librivox_cases()),
             "synthesised (espeak-ng)": list(synthetic_cases(4 if args.quick else len(HARVARD)))}
    print(f"aligner: {engine.name} {engine.version}; decoder load {load:.2f} s "
          "(once per process)")
    print(f"{'speech':24} {'SNR':>5} {'words':>6} {'word median':>12} {'<=50 ms':>8} "
          f"{'phone median':>13} {'speed':>7} {'(CPU)':>7}")
    goals_met = True
    for kind, items in cases.items():
        for snr in SNRS:
            word_errors, phone_errors, failures = [], [], 0
            audio_seconds = align_seconds = cpu_seconds = 0.0
            for seed, (_, samples, text, reference) in enumerate(items):
                nonzero = np.flatnonzero(np.abs(samples) > 1e-3)
                noisy = with_noise(samples, snr, (nonzero[0], nonzero[-1]), seed)
                words = transcript_words(text)
                began, began_cpu = time.perf_counter(), time.process_time()
                try:
                    alignment = engine.align(noisy, words)
                except AlignmentError:
                    failures += 1
                    continue
                engine.unheard(noisy, words, alignment)  # lipc align's check, timed with it
                align_seconds += time.perf_counter() - began
                cpu_seconds += time.process_time() - began_cpu
                audio_seconds += len(noisy) / SAMPLE_RATE
                found_words, found_phones = onset_errors(alignment, reference)
                word_errors += found_words
                phone_errors += found_phones
            label = "clean" if snr is None else f"{snr} dB"
            if not word_errors:
                print(f"{kind:24} {label:>5} all {failures} failed")
                goals_met = False
                continue
            within = np.mean(np.array(word_errors) <= 50) * 100
            median = statistics.median(word_errors)
            phone_median = statistics.median(phone_errors) if phone_errors else float("nan")
            speed = audio_seconds / align_seconds
            cpu_speed = audio_seconds / max(cpu_seconds, 1e-9)
            failed = f"  ({failures} failed)" if failures else ""
            print(f"{kind:24} {label:>5} {len(word_errors):>6} {median:>9.1f} ms "
                  f"{within:>7.1f}% {phone_median:>10.1f} ms {speed:>6.1f}x "
                  f"{cpu_speed:>6.1f}x{failed}")
            if snr is None or snr >= 10:
                goals_met &= median <= 20 and within >= 90 and speed >= 5 and not failures
    total_audio = sum(len(s) for items in cases.values() for _, s, *_ in items) / SAMPLE_RATE
    print(f"speed with the decoder's load: {total_audio:.1f} s of audio; a single file of "
          f"{total_audio:.1f} s aligns at about "
          f"{total_audio / (load + total_audio / max(speed, 1e-9)):.1f}x real time")

    print("\nmismatched transcripts (one word replaced, never the last) and true ones:")
    for kind, items in cases.items():
        for snr in (None, 10):
            caught = false_alarms = 0
            for index, (name, samples, text, _) in enumerate(items):
                nonzero = np.flatnonzero(np.abs(samples) > 1e-3)
                noisy = with_noise(samples, snr, (nonzero[0], nonzero[-1]), index)
                for transcript, wrong in ((replaced(text, index), True), (text, False)):
                    try:
                        aligned(noisy, transcript_words(transcript), name)
                        flagged = False
                    except AlignmentError:
                        flagged = True
                    if wrong:
                        caught += flagged
                    else:
                        false_alarms += flagged
            label = "clean" if snr is None else f"{snr} dB"
            print(f"  {kind:24} {label:>5}: {caught} of {len(items)} wrong transcripts "
                  f"reported; {false_alarms} of {len(items)} true ones wrongly reported")
    print(f"\ngoals (clean, 20 and 10 dB): {'met' if goals_met else 'NOT met'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
