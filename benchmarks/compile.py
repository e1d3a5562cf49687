"""End-to-end compile time against encoding alone, per render quality; image quality; memory.

For a 10-second sentence at 30 fps (and, with ``--words``, the thesis's three words), prints
the wall time of ``lipc compile`` run as a subprocess (Python start-up and imports included,
as a user sees it) with the viseme cache filled (warm), at each ``--quality``, and the wall
time of encoding the same frames alone: a subprocess that loads the already rendered
frames (memory-mapped) and writes them through lipscript's sink (start-up included too).
Both are measured in the same run, interleaved, best of ``--repeat``. Then:

- image quality: PSNR of each preset's frames against a 64-sample render of the same frames
  (drawn at 8 x 8 times the size, one sample a pixel, box-filtered), over ``--psnr-frames``
  frames spread over the sentence;
- memory: the GPU memory of the uploaded pose columns (the default face and library), and
  the peak resident memory of a warm compile of the 10 s sentence and of a 60 s one.

Goals (issue 16): warm compile at ``normal`` <= 2.5x encode-only and >= 1.0x real time at
640x480; ``draft`` <= 2.0x; ``normal`` <= 2.5x at 1280x720 (``--size 1280x720``); ``normal``
>= 43 dB; pose columns < 64 MiB; a 60 s compile's peak memory not growing with length.

    python benchmarks/compile.py [--size 640x480] [--fps 30] [--repeat 3] [--words]
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
from fractions import Fraction
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
WORDS = ("lip", "loop", "lull")
QUALITIES = ("draft", "normal", "best")
#: Goals: warm compile / encode-only per frame size and quality (best has none), and
#: whether normal must also keep up with real time.
RATIO_GOALS = {(640, 480): {"draft": 2.0, "normal": 2.5}, (1280, 720): {"normal": 2.5}}
REAL_TIME_GOAL_SIZES = ((640, 480),)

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


def _children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _timed(function, *args, **kwargs):
    start = time.perf_counter()
    result = function(*args, **kwargs)
    return time.perf_counter() - start, result


def _timed_cpu(function, *args, **kwargs):
    """(wall s, CPU s of the subprocesses it ran and their children, result)."""
    cpu = _children_cpu()
    wall, result = _timed(function, *args, **kwargs)
    return wall, _children_cpu() - cpu, result


def sentence_script(folder: Path, seconds: float = 10.0, name: str = "sentence") -> Path:
    """The sentence, repeated to fill ``seconds`` and padded with a final hold to exactly
    that length."""
    from lipscript.language import parse
    from lipscript.timeline import plan

    one = plan(parse(SENTENCE)).duration
    text = SENTENCE * max(1, int(seconds // float(one)))
    duration = plan(parse(text)).duration
    if duration < seconds:
        text += f"_({float(seconds - duration):.2f})\n"
    path = folder / f"{name}.lips"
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


def render_to_file(script: Path, size, view, fps, path: Path, quality="normal"):
    """Render the script's frames in-process into the .npy file ``path`` (memory-mapped, so
    a long sentence never sits in memory whole); returns (frame count, exact frame rate,
    seconds spent rendering, pose-column bytes on the GPU)."""
    from lipscript.compiler import prepare, render
    from lipscript.render import Renderer

    prepared = prepare(script, fps=fps)
    motion = prepared.motion
    width, height = size
    frames = np.lib.format.open_memmap(path, mode="w+", dtype=np.uint8,
                                       shape=(motion.frame_count, height, width, 3))
    with Renderer(prepared.face, size=size, view=view, quality=quality) as renderer:
        start = time.perf_counter()
        for index, frame in enumerate(render(motion, renderer)):
            frames[index] = frame
        rendering = time.perf_counter() - start
        column_bytes = renderer.column_bytes
    frames.flush()
    del frames
    return motion.frame_count, motion.frame_rate, rendering, column_bytes


#: Runs a command as its child and prints the peak resident memory (kB) of its children:
#: a small launcher, since a child forked from this (large) process would count our pages.
_PEAK_MEMORY = ("import resource, subprocess, sys; "
                "status = subprocess.run(sys.argv[1:], stdout=subprocess.DEVNULL).returncode; "
                "print(status, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)")


def peak_memory_mib(command, env) -> tuple:
    """(exit status, peak resident memory in MiB) of ``command`` and the processes it
    waited for (ffmpeg)."""
    out = subprocess.run([sys.executable, "-c", _PEAK_MEMORY, *command], env=env,
                         capture_output=True, text=True, check=True).stdout.split()
    return int(out[0]), int(out[1]) / 1024  # kB on Linux


def psnr(image, reference) -> float:
    error = np.mean((image.astype(float) - reference) ** 2)
    return float("inf") if error == 0 else 10 * np.log10(255.0 ** 2 / error)


def reference_factor(size) -> int:
    """Samples per pixel side of the reference: 8 (64 a pixel), fewer where the enlarged
    frame would pass the largest frame side."""
    from lipscript.options import MAX_SIDE

    return min(8, MAX_SIDE // max(size))


def solid_strands(face):
    """``face`` with its thin parts (the lashes) drawn as solid meshes, as before thin
    strands were drawn with their coverage: the baseline of docs/render.md "Thin strands"."""
    import dataclasses

    return dataclasses.replace(face, parts=tuple(dataclasses.replace(p, partner=None)
                                                 for p in face.parts))


def image_quality(script: Path, size, view, fps, frames: int, solid: bool = False) -> dict:
    """Mean and worst PSNR (dB) of every quality against the many-sample reference
    (:func:`reference_factor`), over ``frames`` frames spread over the script; ``solid``:
    with the thin strands drawn solid (:func:`solid_strands`), reference included."""
    import dataclasses

    from lipscript.compiler import prepare
    from lipscript.render import Renderer

    factor = reference_factor(size)

    prepared = prepare(script, fps=fps)
    if solid:
        prepared = dataclasses.replace(prepared, face=solid_strands(prepared.face))
    motion = prepared.motion
    picks = np.linspace(0, motion.frame_count - 1, frames).round().astype(int)
    width, height = size
    with Renderer(prepared.face, size=(width * factor, height * factor), view=view,
                  quality="draft") as renderer:
        renderer.use_basis(motion.basis)
        references = [renderer.render_weights(motion.weights[i]).astype(np.float32)
                      .reshape(height, factor, width, factor, 3).mean(axis=(1, 3))
                      for i in picks]
    out = {}
    for quality in QUALITIES:
        with Renderer(prepared.face, size=size, view=view, quality=quality) as renderer:
            renderer.use_basis(motion.basis)
            values = [psnr(renderer.render_weights(motion.weights[i]), reference)
                      for i, reference in zip(picks, references)]
        out[quality] = (float(np.mean(values)), float(np.min(values)))
    return out


def _met(ok: bool) -> str:
    return "met" if ok else "NOT met"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--size", default="640x480")
    parser.add_argument("--view", default="front")
    parser.add_argument("--fps", default="30")
    parser.add_argument("--format", default="mp4", choices=("mp4", "webm", "gif"))
    parser.add_argument("--repeat", type=int, default=3, help="take the best of N warm runs")
    parser.add_argument("--qualities", default=",".join(QUALITIES))
    parser.add_argument("--psnr-frames", type=int, default=8)
    parser.add_argument("--long", type=float, default=60.0,
                        help="seconds of the long compile for the memory check (0: skip)")
    parser.add_argument("--processes", default="",
                        help="render in 1 or 2 processes (LIPSCRIPT_RENDER_PROCESSES; "
                             "default: lipc's choice, two for 4 s of work or more)")
    parser.add_argument("--words", action="store_true",
                        help="also the three words, cold (empty cache) and warm")
    args = parser.parse_args(argv)
    width, height = (int(v) for v in args.size.split("x"))
    qualities = [q for q in args.qualities.split(",") if q]

    with tempfile.TemporaryDirectory() as folder:
        folder = Path(folder)
        cache = folder / "cache"
        env = dict(os.environ, LIPSCRIPT_CACHE_DIR=str(cache))
        if args.processes:
            env["LIPSCRIPT_RENDER_PROCESSES"] = args.processes
        script = sentence_script(folder)
        print(f"lipc compile, {args.size}, {args.view} view, {args.fps} fps, .{args.format}; "
              f"wall times in s (subprocesses, start-up included), best of {args.repeat}, "
              f"{os.cpu_count()} CPUs, render processes: {args.processes or 'lipc chooses'}, "
              f"load average {os.getloadavg()[0]:.1f}")
        output = folder / f"out.{args.format}"

        def compile_command(quality, path=script):
            return ("compile", str(path), "-o", str(output), "--size", args.size,
                    "--view", args.view, "--fps", args.fps, "--quiet", "--quality", quality)

        cold, result = _timed(_lipc, *compile_command("normal"), env=env)  # fills the cache
        if result.returncode != 0:
            print(result.stderr, file=sys.stderr)
            return 1
        frames_path = folder / "frames.npy"
        count, rate, rendering, column_bytes = render_to_file(
            script, (width, height), args.view, Fraction(args.fps), frames_path)
        video_seconds = float(count / rate)
        encoded = folder / f"encode.{args.format}"
        encode_command = [sys.executable, "-c", ENCODE_ONLY, str(frames_path), str(encoded),
                          str(rate)]
        warm = {q: [] for q in qualities}
        warm_cpu = {q: [] for q in qualities}
        encode, encode_cpu = [], []
        for _ in range(args.repeat):  # interleaved, so that load from elsewhere hits both
            wall, cpu, _ = _timed_cpu(subprocess.run, encode_command, check=True)
            encode.append(wall)
            encode_cpu.append(cpu)
            for quality in qualities:
                wall, cpu, _ = _timed_cpu(_lipc, *compile_command(quality), env=env)
                warm[quality].append(wall)
                warm_cpu[quality].append(cpu)
        encode_s = min(encode)
        print(f"sentence: {count} frames, {video_seconds:.2f} s of video; cold compile "
              f"{cold:.2f} s; encode-only {encode_s:.2f} s")
        # Start-up: the same commands on one frame (a 1/fps-second hold).
        still = folder / "still.lips"
        still.write_text(f"_({1 / float(Fraction(args.fps)):.4f})\n")
        one_frame = folder / "one.npy"
        np.save(one_frame, np.lib.format.open_memmap(frames_path, mode="r")[:1])
        startup = min(_timed(_lipc, *compile_command("normal", still), env=env)[0]
                      for _ in range(args.repeat))
        encode_one = [sys.executable, "-c", ENCODE_ONLY, str(one_frame), str(encoded), str(rate)]
        encode_startup = min(_timed(subprocess.run, encode_one, check=True)[0]
                             for _ in range(args.repeat))
        print(f"start-up (one frame, best of {args.repeat}): warm compile {startup:.2f} s, "
              f"encode-only {encode_startup:.2f} s")
        # CPU seconds (all processes and threads) hardly depend on other jobs: the ratio of
        # CPU is the steadier figure on a shared machine; wall / (CPU / cores) shows how
        # well the cores were kept busy.
        print(f"{'quality':<8} {'warm s':>7} {'warm/encode':>11} {'x real time':>11} "
              f"{'CPU s':>7} {'CPU/encode':>10}")
        ratios = {}
        for quality in qualities:
            best = min(warm[quality])
            ratios[quality] = best / encode_s
            cpu = min(warm_cpu[quality])
            print(f"{quality:<8} {best:>7.2f} {ratios[quality]:>11.2f} "
                  f"{video_seconds / best:>11.2f} {cpu:>7.2f} {cpu / min(encode_cpu):>10.2f}")
        print(f"{'encode':<8} {encode_s:>7.2f} {1:>11.2f} {video_seconds / encode_s:>11.2f} "
              f"{min(encode_cpu):>7.2f} {1:>10.2f}")
        for quality, goal in RATIO_GOALS.get((width, height), {}).items():
            if quality in ratios:
                print(f"goal {quality} <= {goal}x encode-only: {ratios[quality]:.2f}x "
                      f"({_met(ratios[quality] <= goal)})")
        if "normal" in warm and (width, height) in REAL_TIME_GOAL_SIZES:
            speed = video_seconds / min(warm["normal"])
            print(f"goal normal >= 1.0x real time: {speed:.2f}x ({_met(speed >= 1.0)})")
        frames_path.unlink()

        factor = reference_factor((width, height))
        print(f"image quality, PSNR in dB against a {factor * factor}-sample render, "
              f"{args.psnr_frames} frames (mean / worst):")
        quality_args = (script, (width, height), args.view, Fraction(args.fps), args.psnr_frames)
        solid = image_quality(*quality_args, solid=True)
        for quality, (mean, worst) in image_quality(*quality_args).items():
            goal = (f"  goal >= 43: mean {_met(mean >= 43)}, worst {_met(worst >= 43)}"
                    if quality == "normal" else "")
            print(f"  {quality:<8} {mean:6.2f} / {worst:6.2f}  (thin strands drawn solid: "
                  f"{solid[quality][0]:.2f} / {solid[quality][1]:.2f}){goal}")

        print(f"GPU memory of the pose columns (default face and library): "
              f"{column_bytes / 2 ** 20:.1f} MiB (goal < 64: {_met(column_bytes < 64 * 2 ** 20)})")
        if args.long:
            long_script = sentence_script(folder, args.long, "long")
            peaks = {}
            for name, path in (("10 s", script), (f"{args.long:g} s", long_script)):
                status, peak = peak_memory_mib(
                    [sys.executable, "-m", "lipscript.cli", *compile_command("normal", path)], env)
                if status != 0:
                    print(f"the {name} compile failed", file=sys.stderr)
                    return 1
                peaks[name] = peak
            (short, short_peak), (long_name, long_peak) = peaks.items()
            print(f"peak resident memory of a warm compile: {short} {short_peak:.0f} MiB, "
                  f"{long_name} {long_peak:.0f} MiB (goal: no growth with length: "
                  f"{_met(long_peak <= short_peak * 1.1 + 16)})")

        if args.words:
            print(f"{'word':<6} {'cold s':>7} {'warm s':>7}   (goal: cold < 5 s)")
            for word in WORDS:
                path = ROOT / "samples" / f"{word}.lips"
                word_env = dict(os.environ, LIPSCRIPT_CACHE_DIR=str(folder / f"cache-{word}"))
                command = ("compile", str(path), "-o", str(folder / f"{word}.{args.format}"),
                           "--size", args.size, "--view", args.view, "--quiet")
                cold, result = _timed(_lipc, *command, env=word_env)
                if result.returncode != 0:
                    print(result.stderr, file=sys.stderr)
                    return 1
                warm_word = min(_timed(_lipc, *command, env=word_env)[0]
                                for _ in range(args.repeat))
                print(f"{word:<6} {cold:>7.2f} {warm_word:>7.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
