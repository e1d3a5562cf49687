"""Rendering vs encoding throughput: is the renderer ever the bottleneck?

Prints frames per second for rendering alone, encoding alone (the same frames piped to
ffmpeg from memory) and both together (rendered straight into the encoder, which runs in
its own process fed by a writer thread), at 640x480 and 1280x720, and the ratio of the
combined time to the encode-only time. Goal: ratio <= 1.5.

    python benchmarks/render.py [--frames N] [--format mp4|webm] [--samples S]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from lipscript.render import Renderer
from lipscript.video import open_sink

SIZES = ((640, 480), (1280, 720))


def benchmark_face():
    """The default face, or (before it exists) a synthetic face of similar size."""
    try:
        from lipscript.face import default_face
    except ImportError:
        sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))
        from conftest import make_synthetic_face

        return make_synthetic_face(columns=65, rows=80), "synthetic"
    return default_face(), "default"


def jaw_poses(face, count: int) -> np.ndarray:
    """(count, N, 3): the lower face swinging open and shut by up to 1.5 cm."""
    rest = face.rest_positions()
    below = rest[:, 1] < np.percentile(rest[:, 1], 35)
    opening = 1.5 * np.sin(np.linspace(0, 2 * np.pi, count)) ** 2
    poses = np.repeat(rest[None], count, axis=0)
    poses[:, below, 1] -= opening[:, None]
    return poses


def measure(face, poses, size, suffix, samples):
    count = len(poses)
    with Renderer(face, size=size, view="front", samples=samples) as renderer, \
            tempfile.TemporaryDirectory() as folder:
        renderer.render(poses[0])  # compile shaders, warm caches
        start = time.perf_counter()
        frames = list(renderer.render_sequence(poses))
        render_s = time.perf_counter() - start

        start = time.perf_counter()
        with open_sink(Path(folder) / f"encode{suffix}", 30, size) as sink:
            for frame in frames:
                sink.write(frame)
        encode_s = time.perf_counter() - start

        start = time.perf_counter()
        with open_sink(Path(folder) / f"both{suffix}", 30, size) as sink:
            for frame in renderer.render_sequence(poses):
                sink.write(frame)
        both_s = time.perf_counter() - start
    return count / render_s, count / encode_s, count / both_s, both_s / encode_s


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=90)
    parser.add_argument("--format", choices=("mp4", "webm"), default="mp4")
    parser.add_argument("--samples", type=int, default=4, help="multisampling (0 = none)")
    args = parser.parse_args(argv)
    face, kind = benchmark_face()
    poses = jaw_poses(face, args.frames)
    with Renderer(face, size=(32, 32)) as probe:
        renderer_name = probe.gl_info["GL_RENDERER"]
    print(f"{kind} face: {face.node_count} deformable nodes, "
          f"{face.triangles.shape[0]} skin triangles; {renderer_name}; "
          f"{args.frames} frames to .{args.format}, {args.samples}x multisampling")
    print(f"{'size':>10}  {'render fps':>10}  {'encode fps':>10}  {'both fps':>9}  "
          f"{'both/encode':>11}")
    worst = 0.0
    for size in SIZES:
        render_fps, encode_fps, both_fps, ratio = measure(face, poses, size, f".{args.format}",
                                                     args.samples)
        worst = max(worst, ratio)
        print(f"{size[0]:>5}x{size[1]:<4}  {render_fps:>10.1f}  {encode_fps:>10.1f}  "
              f"{both_fps:>9.1f}  {ratio:>11.2f}")
    print(f"goal: render + encode within 1.5x of encode alone -> worst {worst:.2f}x "
          f"({'met' if worst <= 1.5 else 'NOT met'})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
