"""End-to-end compile time: cold (empty viseme cache) and warm, against encoding alone.

For the thesis's three words (samples lip, loop, lull) and a 10-second sentence, prints the
wall time of ``lipc compile`` run as a subprocess (Python start-up and imports included, as
a user sees it) with an empty cache folder (cold: the viseme library is FE-solved) and again
with the cache filled (warm), and the wall time of encoding the same frames alone: a
subprocess that loads the already rendered frames and writes them to the same kind of
output through lipscript's sink (Python start-up included too; the frames are read from a
memory-mapped file). Goals: warm / encode-only <= 2; cold under 5 s for a word on 2 cores.
The last column is the in-process time spent interpolating and rendering those frames (no
encoding), to show where the warm time goes.

    python benchmarks/compile.py [--size 640x480] [--format mp4] [--repeat 1]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
WORDS = ("lip", "loop", "lull")

#: "the north wind and the sun were disputing which was the stronger | when a traveller came
#: along wrapped in a warm cloak", in ARPAbet (CMU dictionary spellings), timed to 10.0 s.
SENTENCE = """\
# A 10-second sentence for the benchmark (phoneme-table default durations, pauses as _).
_(0.2)
DH AH0 | N AO1 R TH | W IH1 N D | AH0 N D | DH AH0 | S AH1 N |
W ER1 | d IH0 S p Y UW1 T IH0 NG | W IH1 CH | W AA1 Z | DH AH0 | S T R AO1 NG G ER0 |
_(0.3)
W EH1 N | AH0 | T R AE1 V AH0 L ER0 | K EY1 M | AH0 L AO1 NG |
R AE1 p T | IH0 N | AH0 | W AO1 R M | K L OW1 K |
"""


def _lipc(*args, env):
    return subprocess.run([sys.executable, "-m", "lipscript.cli", *args], env=env,
                          capture_output=True, text=True)


def _timed(function, *args, **kwargs):
    start = time.perf_counter()
    result = function(*args, **kwargs)
    return time.perf_counter() - start, result


def sentence_script(folder: Path) -> Path:
    """The sentence script, padded with a final hold to exactly 10 s."""
    from lipscript.language import parse
    from lipscript.timeline import plan

    text = SENTENCE
    duration = plan(parse(text)).duration
    if duration < 10:
        text += f"_({float(10 - duration):.2f})\n"
    path = folder / "sentence.lips"
    path.write_text(text)
    return path


ENCODE_ONLY = """\
import sys, numpy as np
from fractions import Fraction
from lipscript.video import open_sink
frames = np.load(sys.argv[1], mmap_mode="r")
with open_sink(sys.argv[2], Fraction(sys.argv[3]), (frames.shape[2], frames.shape[1])) as sink:
    for frame in frames:
        sink.write(np.ascontiguousarray(frame))
"""


def render_to_file(script: Path, size, view, path: Path):
    """Render the script's frames in-process into the .npy file ``path`` (memory-mapped, so
    a long sentence never sits in memory whole); returns (frame count, exact frame rate,
    seconds spent interpolating and rendering)."""
    from lipscript.compiler import prepare, render
    from lipscript.render import Renderer

    prepared = prepare(script)
    motion = prepared.motion
    width, height = size
    frames = np.lib.format.open_memmap(path, mode="w+", dtype=np.uint8,
                                       shape=(motion.frame_count, height, width, 3))
    with Renderer(prepared.face, size=size, view=view) as renderer:
        start = time.perf_counter()
        for index, frame in enumerate(render(motion, renderer)):
            frames[index] = frame
        rendering = time.perf_counter() - start
    frames.flush()
    del frames
    return motion.frame_count, motion.frame_rate, rendering


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--size", default="640x480")
    parser.add_argument("--view", default="front")
    parser.add_argument("--format", default="mp4", choices=("mp4", "webm", "gif"))
    parser.add_argument("--repeat", type=int, default=1, help="take the best of N warm runs")
    args = parser.parse_args(argv)
    width, height = (int(v) for v in args.size.split("x"))

    with tempfile.TemporaryDirectory() as folder:
        folder = Path(folder)
        scripts = [ROOT / "samples" / f"{word}.lips" for word in WORDS]
        scripts.append(sentence_script(folder))
        print(f"lipc compile, {args.size}, {args.view} view, .{args.format}; wall times in s "
              f"(subprocesses, start-up included), {os.cpu_count()} CPUs")
        print(f"{'script':<10} {'frames':>6} {'cold':>7} {'warm':>7} {'encode':>7} "
              f"{'warm/encode':>11} {'render':>7}")
        worst_ratio, worst_cold_word = 0.0, 0.0
        for script in scripts:
            cache = folder / f"cache-{script.stem}"
            env = dict(os.environ, LIPSCRIPT_CACHE_DIR=str(cache))
            output = folder / f"{script.stem}.{args.format}"
            command = ("compile", str(script), "-o", str(output), "--size", args.size,
                       "--view", args.view, "--quiet")
            cold, result = _timed(_lipc, *command, env=env)
            if result.returncode != 0:
                print(result.stderr, file=sys.stderr)
                return 1
            warm = min(_timed(_lipc, *command, env=env)[0] for _ in range(args.repeat))

            frames_path = folder / f"{script.stem}.npy"
            count, rate, rendering = render_to_file(script, (width, height), args.view,
                                                    frames_path)
            encoded = folder / f"{script.stem}.encode.{args.format}"
            encode = min(_timed(subprocess.run, [sys.executable, "-c", ENCODE_ONLY,
                                                 str(frames_path), str(encoded), str(rate)],
                                check=True)[0] for _ in range(args.repeat))
            ratio = warm / encode
            worst_ratio = max(worst_ratio, ratio)
            if script.stem in WORDS:
                worst_cold_word = max(worst_cold_word, cold)
            frames_path.unlink()
            print(f"{script.stem:<10} {count:>6} {cold:>7.2f} {warm:>7.2f} "
                  f"{encode:>7.2f} {ratio:>11.2f} {rendering:>7.2f}")
        print(f"worst warm/encode ratio {worst_ratio:.2f} (goal <= 2); "
              f"slowest cold word {worst_cold_word:.2f} s (goal < 5)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
