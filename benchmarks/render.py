"""Rendering vs encoding throughput, per render quality, with the render's stages split.

The frames are those of the benchmark sentence (benchmarks/compile.py) at 30 fps on the
default face: weight vectors over the library's pose columns, uploaded once, and the head
turning with the speech (``@head natural``, the default: each frame's rigid row; ``--still``
draws a still head). It prints the triangles drawn per view and frame, and for each size
and ``--quality``

- ms/frame in each stage of a frame drawn alone, waiting for the GPU after every stage:
  ``prepare`` (weights in, positions and normals posed on the GPU), ``draw`` (the views),
  ``resolve`` (multisample resolve and the post pass), ``read-back``;
- frames per second rendering alone (frames in flight, as a compile draws them), encoding
  alone (the same frames from memory through the sink) and both together (rendered
  straight into the encoder, which runs in its own process), and both / encode-only;
- for the run of both together, where the CPU went, ms per frame (Linux, from
  /proc/self/task and the children's rusage): the calling thread (Python and the GL
  driver's front end: llvmpipe shades vertices and bins triangles there), the rasteriser's
  threads (llvmpipe-N), the sink's writer thread, ffmpeg (x264), their total, the wall time,
  and the cores left idle (cores x wall - total).

``--images DIR`` also writes DIR/render-quality.png: close-ups of the mouth and an eye of one
frame at 640x480 in each preset beside the 64-sample reference (docs/render.md).

    python benchmarks/render.py [--frames N] [--format mp4|webm] [--qualities draft,normal]
                                [--solid-strands] [--still] [--images DIR]
"""

from __future__ import annotations

import argparse
import os
import resource
import sys
import tempfile
import threading
import time
from fractions import Fraction
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from compile import sentence_script, solid_strands  # noqa: E402  (the benchmark sentence)

from lipscript.compiler import prepare  # noqa: E402
from lipscript.render import Renderer  # noqa: E402
from lipscript.video import open_sink  # noqa: E402

SIZES = ((640, 480), (1280, 720))
QUALITIES = ("draft", "normal", "best")
STAGES = ("prepare", "draw", "resolve", "read-back")
ACCOUNTS = ("calling", "rasteriser", "writer", "ffmpeg")


def thread_cpu() -> dict:
    """{thread id: (name, CPU seconds)} of this process's threads (Linux; else empty)."""
    clock = os.sysconf("SC_CLK_TCK") if hasattr(os, "sysconf") else 100
    out = {}
    for task in Path("/proc/self/task").glob("*"):
        try:
            name = (task / "comm").read_text().strip()
            fields = (task / "stat").read_text().rsplit(")", 1)[1].split()
        except OSError:  # the thread ended meanwhile
            continue
        out[int(task.name)] = (name, (int(fields[11]) + int(fields[12])) / clock)
    return out


def children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def cpu_accounts(before: dict, after: dict, writer: int | None, children: float) -> dict:
    """CPU seconds per account between two :func:`thread_cpu` snapshots; ``writer`` the
    sink thread's id, ``children`` the waited-for children's CPU (ffmpeg)."""
    calling = threading.get_native_id()
    accounts = dict.fromkeys(ACCOUNTS, 0.0)
    accounts["ffmpeg"] = children
    for tid, (name, cpu) in after.items():
        spent = cpu - before.get(tid, (name, 0.0))[1]
        if tid == calling:
            accounts["calling"] += spent
        elif tid == writer:
            accounts["writer"] += spent
        elif name.startswith("llvmpipe"):
            accounts["rasteriser"] += spent
        else:  # any other driver or library thread counts with the rasteriser's
            accounts["rasteriser"] += spent
    return accounts


def measure(face, motion, weights, size, suffix, quality, rigid=None):
    """Stage ms/frame, and render, encode and combined frames per second; ``rigid``: the
    frames' rigid rows ((F, 5) deg; None: a still head)."""
    count = len(weights)
    rows = [None] * count if rigid is None else rigid
    with Renderer(face, size=size, view="front", quality=quality) as renderer, \
            tempfile.TemporaryDirectory() as folder:
        renderer.use_basis(motion.basis)
        renderer.render_weights(weights[0])  # compile shaders, warm caches
        timings = {}
        for row, turn in zip(weights, rows):
            renderer.render_weights(row, timings, rigid=turn)
        stages = {stage: 1000 * timings[stage] / count for stage in STAGES}

        start = time.perf_counter()
        frames = list(renderer.render_weights_sequence(weights, rigid=rigid))
        render_s = time.perf_counter() - start

        start = time.perf_counter()
        with open_sink(Path(folder) / f"encode{suffix}", motion.frame_rate, size) as sink:
            for frame in frames:
                sink.write(frame)
        encode_s = time.perf_counter() - start
        del frames

        before, children = thread_cpu(), children_cpu()
        start = time.perf_counter()
        with open_sink(Path(folder) / f"both{suffix}", motion.frame_rate, size) as sink:
            writer = getattr(getattr(sink, "_thread", None), "native_id", None)
            for frame in renderer.render_weights_sequence(weights, rigid=rigid):
                sink.write(frame)
            after = thread_cpu()  # before the writer thread ends
        both_s = time.perf_counter() - start
        after = {**thread_cpu(), **after}
        accounts = cpu_accounts(before, after, writer, children_cpu() - children)
        accounts = {name: 1000 * seconds / count for name, seconds in accounts.items()}
        accounts["wall"] = 1000 * both_s / count
        renderer_name = renderer.gl_info["GL_RENDERER"]
        accounts["triangles"] = renderer.triangles_drawn
    return stages, count / render_s, count / encode_s, count / both_s, both_s / encode_s, \
        renderer_name, accounts


def quality_strip(face, motion, frame: int, folder: Path) -> Path:
    """Close-ups (mouth, left eye; 3x, nearest) of one frame per preset and the reference."""
    from PIL import Image, ImageDraw

    from lipscript.images import write_png

    size, factor, zoom = (640, 480), 8, 3
    with Renderer(face, size=(size[0] * factor, size[1] * factor), quality="draft") as r:
        r.use_basis(motion.basis)
        reference = (r.render_weights(motion.weights[frame]).astype(float)
                     .reshape(size[1], factor, size[0], factor, 3).mean(axis=(1, 3)))
    columns = []
    for quality in QUALITIES:
        with Renderer(face, size=size, quality=quality) as r:
            r.use_basis(motion.basis)
            columns.append((quality, r.render_weights(motion.weights[frame])))
    columns.append(("64 samples", reference.round().astype(np.uint8)))
    boxes = ((250, 340, 230, 410), (140, 185, 200, 290))  # rows, columns: mouth, left eye
    tiles = []
    for name, image in columns:
        crops = [np.kron(image[r0:r1, c0:c1], np.ones((zoom, zoom, 1), np.uint8))
                 for r0, r1, c0, c1 in boxes]
        width = max(c.shape[1] for c in crops)
        crops = [np.pad(c, ((0, 4), (0, width - c.shape[1]), (0, 0))) for c in crops]
        tile = Image.fromarray(np.concatenate(crops))
        labelled = Image.new("RGB", (tile.width, tile.height + 16), (0, 0, 0))
        labelled.paste(tile, (0, 16))
        ImageDraw.Draw(labelled).text((4, 2), name, fill=(255, 255, 255))
        tiles.append(np.asarray(labelled))
    strip = np.concatenate([np.pad(t, ((0, 0), (0, 4), (0, 0))) for t in tiles], axis=1)
    return write_png(folder / "render-quality.png", strip)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=150)
    parser.add_argument("--format", choices=("mp4", "webm"), default="mp4")
    parser.add_argument("--qualities", default=",".join(QUALITIES))
    parser.add_argument("--solid-strands", action="store_true",
                        help="draw the thin strands (lashes) as solid meshes: the baseline")
    parser.add_argument("--still", action="store_true",
                        help="a still head (no rigid rows): the baseline of the head's motion")
    parser.add_argument("--images", metavar="DIR", type=Path,
                        help="write DIR/render-quality.png and stop")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as folder:
        prepared = prepare(sentence_script(Path(folder)), fps=Fraction(30))
    motion = prepared.motion
    weights = motion.weights[: args.frames]
    rigid = None if args.still else motion.frame_rigid(0, motion.frame_count)[: args.frames]
    face = solid_strands(prepared.face) if args.solid_strands else prepared.face
    if args.images:
        print(quality_strip(face, motion, int(np.argmax(motion.weights[:, 0] == 0)) + 60,
                            args.images))
        return 0
    head = "a still head" if rigid is None else (
        f"the head turning (up to {np.abs(rigid[:, :3]).max():.1f} deg)")
    print(f"default face: {face.node_count} deformable nodes, {motion.basis.column_count} pose "
          f"columns; {len(weights)} frames of the benchmark sentence to .{args.format}, {head}")
    header = "  ".join(f"{s:>9}" for s in STAGES)
    print(f"{'size':>9} {'quality':<7} {header}  {'render fps':>10} {'encode fps':>10} "
          f"{'both fps':>8} {'both/encode':>11}")
    name = None
    cpu = []
    for size in SIZES:
        for quality in args.qualities.split(","):
            stages, render_fps, encode_fps, both_fps, ratio, name, accounts = measure(
                face, motion, weights, size, f".{args.format}", quality, rigid)
            split = "  ".join(f"{stages[s]:>9.2f}" for s in STAGES)
            print(f"{size[0]:>4}x{size[1]:<4} {quality:<7} {split}  {render_fps:>10.1f} "
                  f"{encode_fps:>10.1f} {both_fps:>8.1f} {ratio:>11.2f}", flush=True)
            cpu.append((size, quality, accounts))
    print(f"stages in ms per frame, each waited for; renderer: {name}; "
          f"{cpu[0][2]['triangles']:,} triangles drawn per view and frame")
    cores = os.cpu_count() or 1
    print(f"\nrendering and encoding together: CPU ms per frame by thread, {cores} cores")
    header = "  ".join(f"{a:>10}" for a in (*ACCOUNTS, "total", "wall", "idle"))
    print(f"{'size':>9} {'quality':<7} {header}")
    for size, quality, accounts in cpu:
        total = sum(accounts[a] for a in ACCOUNTS)
        idle = max(cores * accounts["wall"] - total, 0.0)
        values = "  ".join(f"{v:>10.2f}" for v in
                           (*(accounts[a] for a in ACCOUNTS), total, accounts["wall"], idle))
        print(f"{size[0]:>4}x{size[1]:<4} {quality:<7} {values}")
    print("calling: Python and the GL front end (vertex shading, binning); rasteriser: the "
          "driver's threads; writer: the sink's thread feeding ffmpeg; idle: cores x wall - "
          "total (other jobs on a shared machine count as idle here)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
