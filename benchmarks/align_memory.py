"""Peak memory of reading a recording for ``lipc align``: a 10-minute WAV against a 1-minute
one, each in a fresh process, the streamed 16 kHz int16 read (:func:`lipscript.audio.
read_pcm16`, what ``lipc align`` uses) against the whole-file float32 decode
(:func:`lipscript.audio.read_audio`, what it used before) as the baseline of the same run.

    python benchmarks/align_memory.py [--minutes 10]

The recordings are espeak-ng reading the Harvard sentences over and over, written as a
recorder would: 44.1 kHz, stereo, 16-bit (10.6 MB a minute). Printed per reader and length:
the process's peak RSS while it reads (Linux's VmHWM, restarted after the imports), what
the read added to the RSS before it, and the long/short ratio of that growth; the goal is the int16 buffer (1.92 MB a minute at 16 kHz) plus a bounded
overhead. (The aligner's own memory after the read, bounded by its chunks, is measured by
``benchmarks/align.py``'s long recording.)
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import wave
from pathlib import Path

import numpy as np

#: Harvard sentences (IEEE 1969), one a line; the long-recording tests read them too.
HARVARD = Path(__file__).resolve().parent.parent / "tests" / "data" / "speech" / "harvard.txt"
#: The first twelve, each followed by a space.
SENTENCES = "".join(f"{line} " for line in HARVARD.read_text().splitlines()[:12])

#: The recorder's format.
RATE, CHANNELS = 44100, 2

#: Run in a fresh process: the peak RSS after the imports, then after ``task``.
CHILD = """
import json, sys
from lipscript.audio import read_audio, read_pcm16

def status(key):
    for line in open("/proc/self/status"):
        if line.startswith(key + ":"):
            return int(line.split()[1]) / 1024

with open("/proc/self/clear_refs", "w") as refs:  # 5: the peak (VmHWM) restarts from now
    refs.write("5")
before = status("VmRSS")
task, path = sys.argv[1], sys.argv[2]
if task == "float32":
    samples = read_audio(path, 16000).samples
else:
    samples = read_pcm16(path, 16000, energy_frame=160)  # as lipc align reads
print(json.dumps({"before": before, "after": status("VmHWM")}))
"""


def reading(seconds: float, folder: Path) -> tuple[Path, Path]:
    """A WAV of about ``seconds`` of espeak-ng reading (whole readings of the sentences,
    so that the transcript is what it says; 44.1 kHz stereo 16-bit) and its transcript,
    in ``folder``."""
    from lipscript.speech.synth import synthesize

    speech = synthesize(SENTENCES)
    once = speech.samples.astype(np.float64)
    repeats = max(1, round(seconds * speech.sample_rate / len(once)))
    # Resampled one repeat at a time, so that building the long file needs no more memory
    # than the file itself.
    times = np.arange(int(len(once) * RATE / speech.sample_rate)) * speech.sample_rate / RATE
    piece = np.interp(times, np.arange(len(once)), once).clip(-32768, 32767).astype("<i2")
    stereo = np.repeat(piece[:, None], CHANNELS, axis=1).tobytes()
    path = folder / f"reading-{seconds:.0f}s.wav"
    with wave.open(str(path), "wb") as out:
        out.setnchannels(CHANNELS)
        out.setsampwidth(2)
        out.setframerate(RATE)
        for _ in range(repeats):
            out.writeframes(stereo)
    transcript = folder / f"reading-{seconds:.0f}s.txt"
    transcript.write_text(SENTENCES * repeats)
    return path, transcript


def measure(task: str, path: Path, transcript: Path) -> dict:
    done = subprocess.run([sys.executable, "-c", CHILD, task, str(path)],
                          capture_output=True, text=True, check=False)
    if done.returncode != 0:
        raise SystemExit(f"{task} {path.name} failed:\n{done.stderr}")
    return json.loads(done.stdout.splitlines()[-1])


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--minutes", type=float, default=10.0, help="the long recording")
    args = parser.parse_args()
    tasks = ["float32", "int16"]
    with tempfile.TemporaryDirectory() as folder:
        short = reading(60.0, Path(folder))
        long = reading(args.minutes * 60.0, Path(folder))
        mb = {p.name: os.path.getsize(p) / 2**20 for p, _ in (short, long)}
        seconds = [(os.path.getsize(p) - 44) / (RATE * CHANNELS * 2) for p, _ in (short, long)]
        print(f"recordings: {seconds[0]:.0f} s {mb[short[0].name]:.1f} MB, {seconds[1]:.0f} s "
              f"{mb[long[0].name]:.1f} MB ({RATE} Hz, {CHANNELS} channels, 16-bit)")
        int16_mb = seconds[1] * 16000 * 2 / 2**20
        print(f"the long one's 16 kHz int16 samples: {int16_mb:.1f} MB")
        for task in tasks:
            one, ten = (measure(task, *recording) for recording in (short, long))
            grown = [r["after"] - r["before"] for r in (one, ten)]
            ratio = grown[1] / grown[0] if grown[0] > 0 else float("inf")
            print(f"{task:>8}: peak RSS {one['after']:.0f} MB (+{grown[0]:.0f}) for the short, "
                  f"{ten['after']:.0f} MB (+{grown[1]:.0f}) for the long one: "
                  f"growth x{ratio:.1f}; peak {ten['after'] / one['after']:.2f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())
