"""Rendering vs encoding throughput, per render quality, with the render's stages split.

The frames are those of the benchmark sentence (benchmarks/compile.py) at 30 fps on the
default face: weight vectors over the library's pose columns, uploaded once. For each size
and ``--quality`` it prints

- ms/frame in each stage of a frame drawn alone, waiting for the GPU after every stage:
  ``prepare`` (weights in, positions and normals posed on the GPU), ``draw`` (the views),
  ``resolve`` (multisample resolve and the post pass), ``read-back``;
- frames per second rendering alone (frames in flight, as a compile draws them), encoding
  alone (the same frames from memory through the sink) and both together (rendered
  straight into the encoder, which runs in its own process), and both / encode-only.

    python benchmarks/render.py [--frames N] [--format mp4|webm] [--qualities draft,normal]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from fractions import Fraction
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from compile import sentence_script  # noqa: E402  (the benchmark sentence)

from lipscript.compiler import prepare  # noqa: E402
from lipscript.render import Renderer  # noqa: E402
from lipscript.video import open_sink  # noqa: E402

SIZES = ((640, 480), (1280, 720))
QUALITIES = ("draft", "normal", "best")
STAGES = ("prepare", "draw", "resolve", "read-back")


def measure(face, motion, weights, size, suffix, quality):
    """Stage ms/frame, and render, encode and combined frames per second."""
    count = len(weights)
    with Renderer(face, size=size, view="front", quality=quality) as renderer, \
            tempfile.TemporaryDirectory() as folder:
        renderer.use_basis(motion.basis)
        renderer.render_weights(weights[0])  # compile shaders, warm caches
        timings = {}
        for row in weights:
            renderer.render_weights(row, timings)
        stages = {stage: 1000 * timings[stage] / count for stage in STAGES}

        start = time.perf_counter()
        frames = list(renderer.render_weights_sequence(weights))
        render_s = time.perf_counter() - start

        start = time.perf_counter()
        with open_sink(Path(folder) / f"encode{suffix}", motion.frame_rate, size) as sink:
            for frame in frames:
                sink.write(frame)
        encode_s = time.perf_counter() - start
        del frames

        start = time.perf_counter()
        with open_sink(Path(folder) / f"both{suffix}", motion.frame_rate, size) as sink:
            for frame in renderer.render_weights_sequence(weights):
                sink.write(frame)
        both_s = time.perf_counter() - start
        renderer_name = renderer.gl_info["GL_RENDERER"]
    return stages, count / render_s, count / encode_s, count / both_s, both_s / encode_s, \
        renderer_name


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=150)
    parser.add_argument("--format", choices=("mp4", "webm"), default="mp4")
    parser.add_argument("--qualities", default=",".join(QUALITIES))
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as folder:
        prepared = prepare(sentence_script(Path(folder)), fps=Fraction(30))
    motion = prepared.motion
    weights = motion.weights[: args.frames]
    face = prepared.face
    print(f"default face: {face.node_count} deformable nodes, {motion.basis.column_count} pose "
          f"columns; {len(weights)} frames of the benchmark sentence to .{args.format}")
    header = "  ".join(f"{s:>9}" for s in STAGES)
    print(f"{'size':>9} {'quality':<7} {header}  {'render fps':>10} {'encode fps':>10} "
          f"{'both fps':>8} {'both/encode':>11}")
    name = None
    for size in SIZES:
        for quality in args.qualities.split(","):
            stages, render_fps, encode_fps, both_fps, ratio, name = measure(
                face, motion, weights, size, f".{args.format}", quality)
            split = "  ".join(f"{stages[s]:>9.2f}" for s in STAGES)
            print(f"{size[0]:>4}x{size[1]:<4} {quality:<7} {split}  {render_fps:>10.1f} "
                  f"{encode_fps:>10.1f} {both_fps:>8.1f} {ratio:>11.2f}")
    print(f"stages in ms per frame, each waited for; renderer: {name}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
