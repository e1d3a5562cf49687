"""How well and how fast ``lipc align`` places words and phones, clean and in noise, on
short and long recordings, and whether it notices a transcript that does not match.

    python benchmarks/align.py [--quick] [--calibrate]

Three kinds of speech, each aligned clean and with white noise at 20, 10 and 5 dB SNR
(seeded; the SNR is over the speech between its first and last sample above 1e-3):

- **real read speech, PocketSphinx's reference**: three LibriVox utterances (public domain:
  Jane Austen, *Sense and Sensibility*, chapter 1), from the test data of the pocketsphinx
  5.1.1 source distribution (``tests/data/speech/librivox-*.flac``). Their reference
  alignment (``benchmarks/data/librivox-alignments.json``) is the one shipped with them,
  made by PocketSphinx itself with its own dictionary and default settings, so on clean
  audio it measures agreement with PocketSphinx's stock alignment;
- **real speech, an independent reference**: praatio's two example recordings ("Bobby
  ripped the ledger", "Mary rolled the barrel"; MIT) with their word tiers annotated in
  Praat (``tests/data/speech/praatio-*``): 8 words;
- **synthesised speech**: Harvard sentences (IEEE 1969) spoken by espeak-ng in three voices
  and rates; the reference is espeak-ng's own phoneme events, the true times of the sounds
  it made.

Printed per condition: the word-onset error (median, and the share within 50 ms), the
phone-onset error median, and the speed: seconds of audio per second of aligning (wall
clock, which other work on the machine slows, and CPU time of this process; one core;
the alignment and the transcript check, as ``lipc align`` runs them). Goals: word onsets
median <= 20 ms and >= 90 % within 50 ms; >= 5x real time.

Then a long recording: ten minutes of espeak-ng reading (the Harvard sentences over and
over), aligned in chunks, in a fresh process: its speed, its peak memory against a 60 s
recording's aligned whole in another (the baseline, measured in the same run), and its
word-onset error (goal: >= 5x real time, bounded memory).

Then the transcript check: wrong transcripts of each sentence — a word replaced, a short
word replaced, a word inserted, a short word inserted, a word left out, a short word left
out, another sentence, the sentence shifted by two words — and the true ones, clean, at
10 and 5 dB: how many of each are reported; and what each one missed costs the viewer:
the share of video frames (30 fps) whose viseme class differs from the true transcript's
video of the same recording, and the longest such run (ms). ``--calibrate`` sweeps the
check's three thresholds (the median fit, two words' fit below it, a pause's fit) over the
calibration set (the LibriVox utterances and Harvard list 1 by espeak-ng, clean and at
10 dB) first; praatio's recordings and list 2 are held out. Needs the speech extra.
"""

from __future__ import annotations

import argparse
import difflib
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from lipscript.audio import Audio, read_audio, write_wav
from lipscript.interchange.located import Problems, read_text
from lipscript.interchange.textgrid import WORD_TIER_NAMES, read_tiers
from lipscript.language.phonemes import load_table
from lipscript.speech import align as align_module
from lipscript.speech.align import (SAMPLE_RATE, AlignmentError, aligner, arpabet_for_sphinx,
                                    mismatches)
from lipscript.speech.synth import synthesizer
from lipscript.talk import transcript_words

ROOT = Path(__file__).resolve().parent.parent
SPEECH = ROOT / "tests" / "data" / "speech"
LIBRIVOX = ("0880", "0890", "0930")
PRAATIO = ("bobby", "mary")
#: Harvard sentences, lists 1 and 2 (the first twelve of each).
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
    "The source of the huge river is the clear spring.",
    "Kick the ball straight and follow through.",
    "Help the woman get back to her feet.",
    "A pot of tea helps to pass the evening.",
    "Smoky fires lack flame and heat.",
    "The soft cushion broke the man's fall.",
    "The salt breeze came across from the sea.",
    "The girl at the booth sold fifty bonds.",
    "The small pup gnawed a hole in the sock.",
    "The fish twisted and turned on the bent hook.",
    "Press the pants and sew a button on the vest.",
    "The swan dive was far short of perfect.",
)
VOICES = (("en-us", 175), ("en-us+f3", 150), ("en-us+m3", 210))
SNRS = (None, 20, 10, 5)
#: The video frame rate at which a missed wrong transcript's cost is counted.
VIDEO_FPS = 30
#: Short words, and the short word each is replaced by in a wrong transcript.
SHORT = {"the": "a", "a": "the", "an": "the", "of": "in", "to": "for", "in": "of",
         "is": "was", "on": "in", "and": "or", "was": "is", "at": "in", "he": "she",
         "his": "her", "be": "we", "her": "his"}
CONTENT = ("elephant", "yesterday", "window", "seventeen", "garden", "pocket", "marble",
           "thunder")
KINDS = ("replaced word", "replaced short word", "inserted word", "inserted short word",
         "left-out word", "left-out short word", "another sentence", "shifted sentence")


def with_noise(samples: np.ndarray, snr, seed: int) -> np.ndarray:
    """``samples`` plus white noise at ``snr`` dB below the speech's power (None: as is)."""
    if snr is None:
        return samples
    speech = np.flatnonzero(np.abs(samples) > 1e-3)
    power = float(np.mean(samples[speech[0]:speech[-1]].astype(np.float64) ** 2))
    noise = np.random.default_rng(seed).normal(0.0, np.sqrt(power / 10 ** (snr / 10)),
                                               len(samples))
    return np.clip(samples + noise, -1, 1).astype(np.float32)


def librivox_cases():
    """(name, samples, text, [(phone, onset s)...], [word onset s...]) per utterance."""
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
        audio = read_audio(SPEECH / f"librivox-{key}.flac", SAMPLE_RATE)
        yield f"librivox-{key}", audio.samples, utterance["text"], phones, None


def praatio_cases():
    """The praatio recordings with their hand-placed word onsets (no phone reference)."""
    for key in PRAATIO:
        problems = Problems(read_text(SPEECH / f"praatio-{key}.TextGrid"))
        tiers = read_tiers(problems)
        problems.raise_if_any()
        words = next(t for t in tiers if t.name.lower() in WORD_TIER_NAMES)
        onsets = [(i.label.strip().lower(), float(i.start)) for i in words.intervals
                  if i.label.strip()]
        audio = read_audio(SPEECH / f"praatio-{key}.flac", SAMPLE_RATE)
        yield (f"praatio-{key}", audio.samples, " ".join(w for w, _ in onsets), None,
               [t for _, t in onsets])


def synthetic_cases(sentences, offset: int = 0):
    engine = synthesizer()
    for index, sentence in enumerate(sentences):
        voice, rate = VOICES[(index + offset) % len(VOICES)]
        speech = engine.synthesize(sentence, voice, rate)
        samples = speech.samples.astype(np.float32) / 32768.0
        # Resampled to the aligner's rate by the same ffmpeg path a file takes.
        with tempfile.TemporaryDirectory() as folder:
            path = write_wav(Path(folder) / "speech.wav", Audio(samples, speech.sample_rate))
            resampled = read_audio(path, SAMPLE_RATE).samples
        phones = [(arpabet_for_sphinx(p.phone.symbol), p.start) for p in speech.phones
                  if p.phone is not None]
        yield f"{voice}@{rate}", resampled, sentence, phones, None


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


def errors_of(alignment, phones, word_onsets) -> tuple[list, list]:
    if word_onsets is not None:  # a word reference only, word for word
        return [abs(w.start - t) * 1000 for w, t in zip(alignment.words, word_onsets)], []
    return onset_errors(alignment, phones)


def wrong_transcripts(text: str, others, index: int) -> dict:
    """{kind: transcript}: ``text`` made wrong in each of :data:`KINDS` (where it can be:
    a sentence without short words has no short word to replace), never at its first or
    last word; the choice of word turns with ``index``."""
    words = text.split()
    inner = list(range(1, len(words) - 1)) or [0]
    short = [k for k in inner if words[k].lower().strip(".,") in SHORT]
    long = [k for k in inner if len(words[k].strip(".,'")) >= 5] or inner
    made = {}

    def changed(edit):
        copy = list(words)
        edit(copy)
        return " ".join(copy)

    k = long[index % len(long)]
    made["replaced word"] = changed(lambda w: w.__setitem__(k, CONTENT[index % 8]))
    if short:
        j = short[index % len(short)]
        made["replaced short word"] = changed(
            lambda w: w.__setitem__(j, SHORT[words[j].lower()]))
    at = inner[(index * 3) % len(inner)]
    made["inserted word"] = changed(lambda w: w.insert(at, CONTENT[(index + 3) % 8]))
    at2 = inner[(index * 5 + 1) % len(inner)]
    made["inserted short word"] = changed(lambda w: w.insert(at2, ("the", "a", "of",
                                                                   "and")[index % 4]))
    gone = long[(index + 1) % len(long)]
    if len(words) > 2:
        made["left-out word"] = changed(lambda w: w.pop(gone))
    if short and len(words) > 2:
        gone_short = short[(index + 1) % len(short)]
        made["left-out short word"] = changed(lambda w: w.pop(gone_short))
    other = others[(index + 1) % len(others)]
    made["another sentence"] = other
    made["shifted sentence"] = " ".join(words[2:] + other.split()[:2])
    return made


def check_verdicts(items, snr):
    """[(kind, verdict, cost, changed), ...] for each transcript (true and wrong) of
    ``items`` at ``snr``: the verdict 'align' where the alignment itself fails, else (fit,
    alignment, short-word edits), to be judged at any thresholds (:func:`reported`);
    ``cost``: what the
    wrong transcript's video would show wrong if it went unreported (:func:`viseme_cost`
    against the true transcript's alignment of the same recording; None for the true one
    or where there is no alignment); ``changed``: the indices of the wrong transcript's
    words that differ from the true one's (a left-out word: the two words beside the
    gap)."""
    engine = aligner()
    texts = [item[2] for item in items]
    verdicts = []
    for index, (name, samples, text, _, _) in enumerate(items):
        noisy = with_noise(samples, snr, index)
        others = [t for t in texts + list(HARVARD[:4]) if t != text]
        truth = None
        for kind, transcript in [("true", text)] + list(
                wrong_transcripts(text, others, index).items()):
            words = transcript_words(transcript)
            changed = changed_words(text, transcript)
            try:
                alignment = engine.align(noisy, words)
            except AlignmentError:
                verdicts.append((kind, "align", None, changed))
                continue
            if kind == "true":
                truth = alignment
            cost = (viseme_cost(truth, alignment) if kind != "true" and truth is not None
                    else None)
            verdicts.append((kind, (engine.fit(noisy, alignment), alignment,
                                    engine.short_word_edits(noisy, alignment)), cost, changed))
    return verdicts


def changed_words(true: str, wrong: str) -> tuple:
    """The indices of ``wrong``'s words that are not ``true``'s (for a word left out, the
    words either side of where it was)."""
    a = [w.strip(".,").lower() for w in true.split()]
    b = [w.strip(".,").lower() for w in wrong.split()]
    found: set = set()
    for tag, _, _, b1, b2 in difflib.SequenceMatcher(a=a, b=b, autojunk=False).get_opcodes():
        if tag in ("replace", "insert"):
            found.update(range(b1, b2))
        elif tag == "delete":
            found.update(k for k in (b1 - 1, b1) if 0 <= k < len(b))
    return tuple(sorted(found))


def separability(verdicts) -> dict:
    """{kind: [share of true words fitting at least as badly, ...]}: for each wrong
    transcript with a path, its worst changed word's fit below the median around it, as
    the share of the true transcripts' words (same set and noise) whose fit is that low or
    lower. Near 0: a threshold can catch it without refusing true words; tens of percent:
    no test on the words' fit can, at any threshold."""
    true = np.array([d for kind, verdict, _, _ in verdicts
                     if kind == "true" and not isinstance(verdict, str)
                     for d in np.nan_to_num(verdict[0].words - verdict[0].local)])
    shares: dict = {}
    for kind, verdict, _, changed in verdicts:
        if kind == "true" or isinstance(verdict, str) or not changed or not len(true):
            continue
        fit = verdict[0]
        below = np.nan_to_num(fit.words - fit.local)
        worst = min(below[k] for k in changed if k < len(below))
        shares.setdefault(kind, []).append(float(np.mean(true <= worst)))
    return shares


def viseme_track(alignment, fps: int = VIDEO_FPS) -> list:
    """The viseme class each video frame of ``alignment``'s recording shows (frame k at
    k / ``fps`` s): its phone's class in the phoneme table, ``sil`` in a pause. Classes,
    not poses: coarticulation blends neighbours, so this counts what the script asks for."""
    table = load_table()
    frames = int(alignment.duration * fps)
    track = ["sil"] * frames
    for word in alignment.words:
        for phone in word.phones:
            first, last = int(np.ceil(phone.start * fps)), int(np.ceil(phone.end * fps))
            for k in range(first, min(last, frames)):
                track[k] = table.lookup(phone.symbol).viseme
    return track


def viseme_cost(truth, wrong) -> tuple[float, float]:
    """(share of video frames, longest run in ms): where the video made from the ``wrong``
    transcript's alignment shows another viseme class than the one made from the true
    transcript's (``truth``), over the same recording."""
    a, b = viseme_track(truth), viseme_track(wrong)
    differ = [x != y for x, y in zip(a, b)]
    longest = run = 0
    for wrong_frame in differ:
        run = run + 1 if wrong_frame else 0
        longest = max(longest, run)
    return sum(differ) / max(len(differ), 1), longest * 1000 / VIDEO_FPS


#: The check's thresholds, as the module has them (:func:`mismatches`'s keywords).
THRESHOLDS = {"poor": align_module.POOR_FIT, "pair": align_module.PAIR_SHORTFALL,
              "word": align_module.WORD_SHORTFALL,
              "evidence": (align_module.WORD_EVIDENCE, align_module.PAIR_EVIDENCE),
              "pause": align_module.PAUSE_FIT, "short": align_module.SHORT_WORD_SHORTFALL}
#: The values --calibrate tries for each threshold, the others kept.
SWEEP = {"poor": (-40, -45, -55, -60), "pair": (-40, -45, -55, -60),
         "word": (-70, -80, -100, -110),
         "evidence": ((-250, -250), (-350, -300), (-300, -350), (-350, -350)),
         "pause": (-20, -25, -35, -40), "short": (-20, -25, -30, -45, float("inf"))}


def reported(verdict, thresholds=None) -> bool:
    """Whether ``verdict`` (:func:`check_verdicts`) is an error at ``thresholds`` (None:
    the module's)."""
    if isinstance(verdict, str):
        return True
    fit, alignment, edits = verdict
    thresholds = dict(thresholds or THRESHOLDS)
    short = thresholds.pop("short")
    return bool(mismatches(fit, alignment, **thresholds)
                or mismatches(fit, alignment, edits, short=short))


def tally(verdicts, thresholds=None) -> dict:
    """{kind: (reported, count)}."""
    counts: dict = {}
    for kind, verdict, *_ in verdicts:
        hit, total = counts.get(kind, (0, 0))
        counts[kind] = (hit + reported(verdict, thresholds), total + 1)
    return counts


def missed_costs(verdicts, thresholds=None) -> list:
    """[(kind, share of frames, longest run ms)] of the wrong transcripts not reported."""
    return [(kind, *cost) for kind, verdict, cost, _ in verdicts
            if kind != "true" and cost is not None and not reported(verdict, thresholds)]


LONG_CHILD = """
import json, resource, sys, time
import numpy as np
sys.path.insert(0, {bench!r})
from align import long_reading, onset_errors
from lipscript.speech import align as align_module
from lipscript.speech.align import SAMPLE_RATE, aligner
from lipscript.talk import transcript_words
seconds, whole = float(sys.argv[1]), sys.argv[2] == "whole"
samples, text, phones = long_reading(seconds)
engine = aligner()
if whole:
    align_module.CHUNK_LONGEST = 1e9
before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
began, cpu = time.perf_counter(), time.process_time()
alignment = engine.align(samples, transcript_words(text))
wall, cpu = time.perf_counter() - began, time.process_time() - cpu
words, _ = onset_errors(alignment, phones)
print(json.dumps({{"audio": len(samples) / SAMPLE_RATE, "wall": wall, "cpu": cpu,
                  "rss_before": before / 1024,
                  "rss": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
                  "words": len(alignment.words), "median": float(np.median(words)),
                  "within": float(np.mean(np.array(words) <= 50) * 100)}}))
"""


def long_reading(seconds: float):
    """(samples at 16 kHz, text, espeak-ng's [(phone, onset s)...]): the Harvard sentences
    read over and over by espeak-ng (one voice) until ``seconds`` of speech."""
    from scipy.signal import resample_poly

    engine = synthesizer()
    parts, texts, phones, clock, index = [], [], [], 0.0, 0
    while clock < seconds:
        sentence = HARVARD[index % len(HARVARD)]
        speech = engine.synthesize(sentence, "en-us", 175)
        parts.append(speech.samples.astype(np.float32) / 32768.0)
        texts.append(sentence)
        phones += [(arpabet_for_sphinx(p.phone.symbol), clock + p.start)
                   for p in speech.phones if p.phone is not None]
        clock += len(speech.samples) / speech.sample_rate
        index += 1
    samples = resample_poly(np.concatenate(parts), 320, 441).astype(np.float32)
    return samples, " ".join(texts), phones


def long_run(seconds: float, whole: bool) -> dict:
    code = LONG_CHILD.format(bench=str(Path(__file__).resolve().parent))
    result = subprocess.run([sys.executable, "-c", code, str(seconds),
                             "whole" if whole else "chunked"], capture_output=True,
                            text=True, timeout=1800, check=True)
    return json.loads(result.stdout.strip().splitlines()[-1])


def accuracy(sets, goals: list) -> None:
    engine = aligner()
    print(f"{'speech':34} {'SNR':>5} {'words':>6} {'word median':>12} {'<=50 ms':>8} "
          f"{'phone median':>13} {'speed':>7} {'(CPU)':>7}")
    for kind, items in sets.items():
        for snr in SNRS:
            word_errors, phone_errors, failures = [], [], 0
            audio_seconds = align_seconds = cpu_seconds = 0.0
            for seed, (_, samples, text, phones, onsets) in enumerate(items):
                noisy = with_noise(samples, snr, seed)
                words = transcript_words(text)
                began, began_cpu = time.perf_counter(), time.process_time()
                try:
                    alignment = engine.align(noisy, words)
                except AlignmentError:
                    failures += 1
                    continue
                engine.unmatched(noisy, alignment)  # lipc align's check, timed too
                align_seconds += time.perf_counter() - began
                cpu_seconds += time.process_time() - began_cpu
                audio_seconds += len(noisy) / SAMPLE_RATE
                found_words, found_phones = errors_of(alignment, phones, onsets)
                word_errors += found_words
                phone_errors += found_phones
            label = "clean" if snr is None else f"{snr} dB"
            if not word_errors:
                print(f"{kind:34} {label:>5} all {failures} failed")
                goals.append(False)
                continue
            within = np.mean(np.array(word_errors) <= 50) * 100
            median = statistics.median(word_errors)
            phone_median = (f"{statistics.median(phone_errors):>10.1f} ms" if phone_errors
                            else f"{'-':>13}")
            speed = audio_seconds / align_seconds
            cpu_speed = audio_seconds / max(cpu_seconds, 1e-9)
            failed = f"  ({failures} failed)" if failures else ""
            print(f"{kind:34} {label:>5} {len(word_errors):>6} {median:>9.1f} ms "
                  f"{within:>7.1f}% {phone_median} {speed:>6.1f}x {cpu_speed:>6.1f}x{failed}")
            if snr is None:
                goals.append(median <= 20 and within >= 90 and cpu_speed >= 5)


# -- issue 26: true transcripts never refused, weak evidence, onsets against the sound --


#: The lipsync sentences (rich in p, b, m) the onsets and the true-transcript set add.
LIPSYNC_SENTENCES = (
    "Please put the paper bag back by the pump.", "My mother made a maple pie.",
    "Bob bought a big blue map.", "The puppy pulled the rope apart.",
    "Maybe the baby will sleep in the cab.", "Peter picked a peck of pickled peppers.",
    "A bumblebee bumped into my lamp.", "Pam keeps the brown lamb by the pen.",
    "The boat rope snapped above the bay.", "Put the lamp up on the top shelf, Ben.",
    "Remember to buy some plums and bread.", "Bill and Mabel ate apple pie at home.")
FUNCTION_WORDS = ("a", "the", "to", "of")
SET_VOICES = ("en-us", "en-us+f3", "en-us+m3")


def spoken(text: str, voice: str, rate: int):
    """(espeak-ng's Speech, its samples as ``lipc align`` reads them: int16 at 16 kHz
    through a WAV file and ffmpeg)."""
    from lipscript.audio import read_pcm16
    from lipscript.speech.synth import synthesize

    speech = synthesize(text, voice, rate)
    with tempfile.TemporaryDirectory() as folder:
        path = write_wav(Path(folder) / "speech.wav",
                         Audio(speech.samples.astype(np.float32) / 32768, speech.sample_rate))
        samples, _ = read_pcm16(path, rate=SAMPLE_RATE, energy_frame=SAMPLE_RATE // 100)
    return speech, samples


def true_set(quick: bool) -> list:
    """[(name, samples, transcript)]: every LibriVox and praatio recording clean and at
    10 dB; every Harvard sentence of tests/data/speech/harvard.txt by espeak-ng (voices in
    turn) at 175, 220 and 120 words a minute and at 175 with 10 dB of noise; the lipsync
    sentences at 120 in each voice, at 170 and 220 in one (quick: a quarter)."""
    items = []
    for name, samples, text, _, _ in list(librivox_cases()) + list(praatio_cases()):
        items += [(name, samples, text), (f"{name} 10 dB", with_noise(samples, 10, 1), text)]
    harvard = [t for t in (SPEECH / "harvard.txt").read_text().splitlines() if t.strip()]
    for index, text in enumerate(harvard[::4] if quick else harvard):
        voice = SET_VOICES[index % 3]
        for rate in (175, 220, 120):
            items.append((f"{voice}@{rate}", spoken(text, voice, rate)[1], text))
        noisy = with_noise(spoken(text, voice, 175)[1].astype(np.float32) / 32767, 10, index)
        items.append((f"{voice}@175 10 dB", noisy, text))
    for index, text in enumerate(LIPSYNC_SENTENCES[::4] if quick else LIPSYNC_SENTENCES):
        for rate in (120, 170, 220):
            for voice in (SET_VOICES if rate == 120 else SET_VOICES[index % 3:][:1]):
                items.append((f"{voice}@{rate}", spoken(text, voice, rate)[1], text))
    return items


def content_word_changes(text: str, index: int) -> dict:
    """{kind: transcript}: one content word (not a short word, not the first or last)
    left out, another replaced by one of :data:`CONTENT`; the word turns with ``index``."""
    words = text.split()
    inner = [k for k in range(1, len(words) - 1)
             if words[k].lower().strip(".,") not in align_module.SHORT_WORDS] \
        or [len(words) // 2]
    gone, replaced = inner[index % len(inner)], inner[(index + 1) % len(inner)]
    return {"left out": " ".join(words[:gone] + words[gone + 1:]),
            "replaced": " ".join(words[:replaced] + [CONTENT[index % 8]]
                                 + words[replaced + 1:])}


def old_check(engine, samples, alignment) -> bool:
    """Whether the check as it was (every place beyond the thresholds an error, short-word
    edits confirmed at -35) refuses ``alignment``."""
    fit = engine.fit(samples, alignment)
    return bool(mismatches(fit, alignment) or mismatches(
        fit, alignment, engine.short_word_edits(samples, alignment)))


def refusals_and_detection(items) -> None:
    """Print the refusals of true transcripts (before: the old check and no weak forms;
    after: :meth:`~lipscript.speech.align.Aligner.check` as lipc align runs it) and how
    often a content word left out or replaced is an error or a warning within a word."""
    from lipscript.talk import transcript_variants

    engine = aligner()
    before = after = warned = no_path = 0
    found = {"left out": [0, 0], "replaced": [0, 0]}
    # The check's thresholds were chosen on the calibration set (--calibrate's split):
    # [wrong reported, wrong, true warned, true] on it and on the rest, held out.
    split = {"calibration": [0, 0, 0, 0], "held out": [0, 0, 0, 0]}
    audio = cpu = 0.0
    for index, (name, samples, text) in enumerate(items):
        words = transcript_words(text)
        part = split["calibration" if name.startswith("librivox") or text in HARVARD[:12]
                     else "held out"]
        try:
            old = engine.align(samples, words)
            began = time.process_time()
            alignment = engine.align(samples, words, variants=transcript_variants(words))
        except AlignmentError:
            no_path += 1
            continue
        errors, weak = engine.check(samples, alignment)
        cpu += time.process_time() - began
        audio += len(samples) / SAMPLE_RATE
        before += old_check(engine, samples, old)
        after += bool(errors)
        warned += bool(weak)
        part[2] += bool(weak)
        part[3] += 1
        if errors:
            print(f"  refused: {name} {text!r}: {errors[0]}")
        for kind, wrong in content_word_changes(text, index).items():
            changed = changed_words(text, wrong)
            near = {k + d for k in changed for d in (-1, 0, 1)}
            found[kind][1] += 1
            wrong_words = transcript_words(wrong)
            try:
                alignment = engine.align(samples, wrong_words,
                                         variants=transcript_variants(wrong_words))
            except AlignmentError:
                found[kind][0] += 1   # no path: an error, at the first word not said
                part[0] += 1
                part[1] += 1
                continue
            places = [r for group in engine.check(samples, alignment) for r in group]
            hit = any(r.whole or set(r.words or (r.before - 1, r.before)) & near
                      for r in places)
            found[kind][0] += hit
            part[0] += hit
            part[1] += 1
    print(f"true transcripts: {len(items)}; refused before {before + no_path}, after "
          f"{after + no_path} ({no_path} without a path); {warned} with a warning where the "
          f"evidence is weak; alignment, weak forms and the check {audio / max(cpu, 1e-9):.1f}x "
          "real time (CPU)")
    total = [sum(v[k] for v in found.values()) for k in (0, 1)]
    print("a content word left out or replaced, an error or a warning within a word of it: "
          + ", ".join(f"{kind} {hit}/{count}" for kind, (hit, count) in found.items())
          + f"; {100 * total[0] / max(total[1], 1):.1f} % (goal >= 90 %)")
    print("  by set: " + "; ".join(
        f"{key} {hit}/{count} ({100 * hit / max(count, 1):.1f} %), true warned {w}/{t}"
        for key, (hit, count, w, t) in split.items())
        + " (calibration: LibriVox and Harvard list 1; held out: praatio, list 2 and the "
        "lipsync sentences)")


def sound_onsets(quick: bool) -> None:
    """Print word onsets against the sound's on espeak-ng speech (the closure's start for a
    stop-initial word, :func:`lipscript.speech.closures.word_onsets`): before (the
    aligner's own segments, no weak forms) and after (lipc align's: weak forms, no pause
    under 150 ms, a stop's closure its own)."""
    from lipscript.speech.closures import closures
    from lipscript.talk import aligned

    engine = aligner()
    harvard = [t for t in (SPEECH / "harvard.txt").read_text().splitlines() if t.strip()]
    texts = (harvard + list(LIPSYNC_SENTENCES))[::3 if quick else 1]
    errors: dict = {"before": [], "after": []}
    for index, text in enumerate(texts):
        voice, rate = SET_VOICES[index % 3], (120, 170, 220)[(index // 3) % 3]
        speech, samples = spoken(text, voice, rate)
        truth = [p.start for p in speech.phones]
        for closure in closures(speech):
            if closure.onset is not None:
                truth[closure.phone] = closure.onset
        reference = [(arpabet_for_sphinx(p.phone.symbol), truth[k])
                     for k, p in enumerate(speech.phones) if p.phone is not None]
        words = transcript_words(text)
        for key, alignment in (("before", engine.align(samples, words)),
                               ("after", aligned(samples, words, "x", check_words=False))):
            found = [(p.symbol, p.start, k == 0, w.index) for w in alignment.words
                     for k, p in enumerate(w.phones)]
            matcher = difflib.SequenceMatcher(a=[f[0] for f in found],
                                              b=[r[0] for r in reference], autojunk=False)
            for block in matcher.get_matching_blocks():
                for k in range(block.size):
                    _, start, first, word = found[block.a + k]
                    if first:
                        errors[key].append((words[word][0].lower().strip(".,"),
                                            (start - reference[block.b + k][1]) * 1000))
    print(f"word onsets against the sound on espeak-ng speech ({len(texts)} utterances, "
          "120-220 wpm, the closure's start for stop-initial words): goals median <= 10 ms, "
          ">= 97 % within 50 ms, a/the/to/of >= 95 % within 50 ms")
    for key, rows in errors.items():
        error = np.abs([e for _, e in rows])
        function = np.abs([e for w, e in rows if w in FUNCTION_WORDS])
        misses = sorted(((w, e) for w, e in rows if abs(e) > 50), key=lambda r: -abs(r[1]))
        print(f"  {key:6} {len(error)} words: median {np.median(error):.1f} ms, "
              f"{np.mean(error <= 50) * 100:.1f} % within 50 ms; a/the/to/of "
              f"{np.mean(function <= 50) * 100:.1f} % of {len(function)}; worst: "
              + ", ".join(f"'{w}' {e:+.0f}" for w, e in misses[:8]))


SPEED_CHILD = """
import json, os, sys, time
os.sched_setaffinity(0, {{min(os.sched_getaffinity(0))}})
sys.path.insert(0, {bench!r})
from align import SPEECH, librivox_cases, praatio_cases, spoken
from lipscript.speech.align import SAMPLE_RATE, aligner
from lipscript.talk import aligned, transcript_words
harvard = [t for t in (SPEECH / "harvard-list-2.txt").read_text().splitlines() if t.strip()]
items = [(samples, text) for _, samples, text, _, _ in list(librivox_cases())
         + list(praatio_cases())] + [spoken(t, "en-us", 175)[1:] + (t,) for t in harvard[:6]]
items = [(item[0], item[-1]) for item in items]
aligner()
aligned(items[0][0], transcript_words(items[0][1]), "warm-up")   # the lexicon, the model
audio = cpu = wall = 0.0
for samples, text in items:
    words = transcript_words(text)
    began, began_cpu = time.perf_counter(), time.process_time()
    aligned(samples, words, "x")
    cpu += time.process_time() - began_cpu
    wall += time.perf_counter() - began
    audio += len(samples) / SAMPLE_RATE
print(json.dumps({{"audio": audio, "cpu": cpu, "wall": wall, "items": len(items)}}))
"""


def _one_core() -> None:
    """Run the calling (child) process on one CPU core: the speed goals' machine."""
    import os

    os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})


def transcript_speed() -> bool:
    """Print transcript alignment's speed on one core, as ``lipc align --text`` runs it
    (the alignment with weak forms, the transcript check, the words put on their sound:
    :func:`lipscript.talk.aligned`): in a process whose model and lexicon are loaded, over
    the LibriVox and praatio recordings and six Harvard list 2 sentences by espeak-ng;
    and as whole ``lipc align FILE --text ... -o F.lips`` processes (start-up, decoding
    the file with ffmpeg, writing the script; CPU of the process and its children) on
    each LibriVox recording and on 30 s of espeak-ng reading. Real time is the baseline:
    seconds of audio per CPU second. Whether both meet the goal (>= 5x)."""
    import resource

    code = SPEED_CHILD.format(bench=str(Path(__file__).resolve().parent))
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            timeout=1800, check=True)
    inside = json.loads(result.stdout.strip().splitlines()[-1])
    print(f"transcript alignment on one core (lipc align --text's aligned(): weak forms, "
          f"the check, words on their sound): in-process {inside['audio']:.1f} s of audio "
          f"({inside['items']} recordings) in {inside['cpu']:.2f} s CPU: "
          f"{inside['audio'] / inside['cpu']:.1f}x real time "
          f"(wall {inside['audio'] / inside['wall']:.1f}x); goal >= 5x")
    reference = {u["id"]: u["text"] for u in json.loads(
        (ROOT / "benchmarks/data/librivox-alignments.json").read_text())["utterances"]}
    lipc = Path(sys.executable).with_name("lipc")
    audio = cpu = 0.0
    with tempfile.TemporaryDirectory() as folder:
        samples, text, _ = long_reading(30.0)
        reading = write_wav(Path(folder) / "reading.wav", Audio(samples, SAMPLE_RATE))
        runs = [(SPEECH / f"librivox-{key}.flac", reference[key]) for key in LIBRIVOX]
        runs.append((reading, text))
        rows = []
        for path, transcript in runs:
            before = resource.getrusage(resource.RUSAGE_CHILDREN)
            began = time.perf_counter()
            subprocess.run([str(lipc), "align", str(path), "--text", transcript, "-o",
                            str(Path(folder) / "out.lips")], capture_output=True,
                           check=True, preexec_fn=_one_core)
            wall = time.perf_counter() - began
            after = resource.getrusage(resource.RUSAGE_CHILDREN)
            spent = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
            seconds = len(read_audio(path, SAMPLE_RATE).samples) / SAMPLE_RATE
            audio += seconds
            cpu += spent
            rows.append(f"{path.stem} {seconds:.1f} s: {seconds / spent:.1f}x "
                        f"(wall {seconds / wall:.1f}x)")
    print(f"  whole lipc align --text processes on one core: {audio / cpu:.1f}x real time "
          f"over {audio:.1f} s (CPU); " + "; ".join(rows))
    return inside["audio"] / inside["cpu"] >= 5 and audio / cpu >= 5


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true",
                        help="4 synthesised sentences, 3 minutes of long reading, clean and "
                             "10 dB checks only")
    parser.add_argument("--calibrate", action="store_true",
                        help="sweep the check's thresholds over the calibration set first")
    parser.add_argument("--speed", action="store_true",
                        help="only transcript alignment's speed on one core, in-process and "
                             "as whole lipc align processes")
    parser.add_argument("--truth", action="store_true",
                        help="only the true transcripts' refusals, the content words left "
                             "out or replaced, and the onsets against the sound")
    args = parser.parse_args()
    if args.truth:
        refusals_and_detection(true_set(args.quick))
        sound_onsets(args.quick)
        transcript_speed()
        return 0
    if args.speed:
        return 0 if transcript_speed() else 1
    started = time.perf_counter()
    engine = aligner()
    load = time.perf_counter() - started
    count = 4 if args.quick else 12
    real = list(librivox_cases())
    independent = list(praatio_cases())
    synthetic = list(synthetic_cases(HARVARD[12:12 + count], offset=0))
    print(f"aligner: {engine.name} {engine.version}; decoder load {load:.2f} s "
          "(once per process); figures on a machine other work shares")
    goals: list = []
    accuracy({"LibriVox (PocketSphinx's reference)": real,
              "praatio (hand-made reference)": independent,
              "espeak-ng (its own phone times)": synthetic}, goals)

    seconds = 180.0 if args.quick else 600.0
    long = long_run(seconds, whole=False)
    base = long_run(60.0, whole=True)
    grown = long["rss"] - long["rss_before"]
    print(f"\nlong recording: {long['audio']:.0f} s of espeak-ng reading in chunks: "
          f"{long['audio'] / long['wall']:.1f}x real time ({long['audio'] / long['cpu']:.1f}x "
          f"CPU), peak memory {long['rss']:.0f} MB ({grown:.0f} MB for aligning); "
          f"word onsets {long['median']:.1f} ms median, {long['within']:.1f} % within 50 ms "
          f"({long['words']} words)")
    base_grown = base["rss"] - base["rss_before"]
    # Peak memory (ru_maxrss) only grows: the chunked run's aligning may stay under the
    # peak its synthesis reached, so the peaks of the two processes are compared.
    print(f"  baseline: {base['audio']:.0f} s aligned whole: peak {base['rss']:.0f} MB "
          f"({base_grown:.0f} MB above its peak before aligning); the {long['audio']:.0f} s "
          f"in chunks peaked at {long['rss'] / base['rss']:.2f}x the baseline's peak for "
          f"{long['audio'] / base['audio']:.0f}x the audio")
    goals.append(long["audio"] / long["cpu"] >= 5 and long["rss"] <= 1.5 * base["rss"])

    if args.calibrate:
        calibration = real + list(synthetic_cases(HARVARD[:count], offset=1))
        print("\ncalibration (LibriVox and Harvard list 1 by espeak-ng), clean and 10 dB: "
              "wrong reported / true refused, one threshold changed at a time")
        sweeps = [check_verdicts(calibration, snr) for snr in (None, 10)]
        settings = [("as the module has them", THRESHOLDS)] + [
            (f"{name} {value}", {**THRESHOLDS, name: value})
            for name, values in SWEEP.items() for value in values]
        for label, thresholds in settings:
            cells = []
            for verdicts in sweeps:
                counts = tally(verdicts, thresholds)
                wrong = [v for k, v in counts.items() if k != "true"]
                cells.append(f"{sum(h for h, _ in wrong)}/{sum(t for _, t in wrong)} "
                             f"{counts['true'][0]}/{counts['true'][1]}")
            print(f"  {label:28} " + "   ".join(cells))
    print(f"\nthe transcript check ({THRESHOLDS}): wrong transcripts reported, by kind; "
          "true ones refused")
    header = " ".join(f"{k.split()[0][:4]}{' short' if 'short' in k else '':<6}"
                      for k in KINDS)
    print(f"  {'speech':24} {'SNR':>5}  {header}  {'all wrong':>9}  {'true refused':>12}")
    missed: list = []
    separable: list = []
    for kind, items in (("LibriVox (calibration)", real), ("praatio", independent),
                        ("espeak-ng", synthetic)):
        for snr in ((None, 10) if args.quick else (None, 10, 5)):
            verdicts = check_verdicts(items, snr)
            counts = tally(verdicts)
            cells = " ".join(f"{'%d/%d' % counts[k] if k in counts else '-':>10}"
                             for k in KINDS)
            wrong = [v for k, v in counts.items() if k != "true"]
            label = "clean" if snr is None else f"{snr} dB"
            print(f"  {kind:24} {label:>5}  {cells}  "
                  f"{sum(h for h, _ in wrong):>4}/{sum(t for _, t in wrong):<4}  "
                  f"{counts['true'][0]:>6}/{counts['true'][1]}")
            missed.append((kind, label, missed_costs(verdicts)))
            separable.append((kind, label, separability(verdicts)))
    print(f"\nwhat a missed wrong transcript costs the viewer: video frames ({VIDEO_FPS} fps) "
          "whose viseme class differs from the true transcript's video of the same "
          "recording")
    print(f"  {'speech':24} {'SNR':>5} {'missed':>6} {'frames wrong: median':>21} "
          f"{'worst':>7} {'longest run: median':>20} {'worst':>8}")
    for kind, label, costs in missed:
        if not costs:
            print(f"  {kind:24} {label:>5} {0:>6}")
            continue
        shares = [c[1] * 100 for c in costs]
        runs = [c[2] for c in costs]
        print(f"  {kind:24} {label:>5} {len(costs):>6} {statistics.median(shares):>19.1f} % "
              f"{max(shares):>5.1f} % {statistics.median(runs):>17.0f} ms "
              f"{max(runs):>5.0f} ms")
        by_kind: dict = {}
        for name, share, run in costs:
            by_kind.setdefault(name, []).append((share * 100, run))
        for name, values in by_kind.items():
            print(f"      {name:22} {len(values):>3} missed: frames wrong up to "
                  f"{max(v[0] for v in values):.1f} %, runs up to "
                  f"{max(v[1] for v in values):.0f} ms")
    print("\nhow far a wrong transcript's changed word fits from true words: the share of the "
          "true transcripts' words fitting at least as badly as it (median over the "
          "transcripts of each kind; 0 % where a threshold could catch them all)")
    print(f"  {'speech':24} {'SNR':>5}  {header}")
    for kind, label, shares in separable:
        cells = " ".join(f"{100 * statistics.median(shares[k]):>9.1f}%" if k in shares
                         else f"{'-':>10}" for k in KINDS)
        print(f"  {kind:24} {label:>5}  {cells}")
    print()
    refusals_and_detection(true_set(args.quick))
    sound_onsets(args.quick)
    goals.append(transcript_speed())
    print(f"\ngoals (alignment on clean speech, speed, long recordings): "
          f"{'met' if all(goals) else 'NOT met'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
