"""Frames drawn in two processes (lipscript.render.worker): the same pixels as one process,
bit for bit, whichever process drew a frame; the child gone after every way out; a child
that fails costs nothing but time."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from lipscript.compiler import compile_script, prepare, render
from lipscript.options import DEFAULT_BACKGROUND
from lipscript.render import Renderer
from lipscript.render import worker as workers
from lipscript.video import MemorySink

SIZE = (160, 120)
#: Three seconds of speech: the head, gaze and brows moving in every frame.
SPEECH = "HH AH0 L OW1 | W ER1 L D | DH AH0 | N AO1 R TH | W IH1 N D\n"
SCRIPT = "@head natural\n" + SPEECH


@pytest.fixture(scope="module")
def prepared(tmp_path_factory):
    path = tmp_path_factory.mktemp("worker") / "hello.lips"
    path.write_text(SCRIPT)
    return prepare(path, fps=30)


def _ready(pool, timeout=60.0):
    """Wait until the child has its pose columns (so that it draws frames)."""
    deadline = time.monotonic() + timeout
    while not pool._worker.check_ready():
        assert pool._worker.alive, "the child renderer failed to start"
        assert time.monotonic() < deadline
        time.sleep(0.05)


def _command_line(process) -> str:
    try:
        return " ".join(process.cmdline())
    except Exception:  # gone, or a zombie (ffmpeg's version probe) meanwhile
        return ""


def _alive(pid: int) -> bool:
    return Path(f"/proc/{pid}").exists()


@pytest.mark.slow  # seconds: a second renderer's start-up
def test_two_processes_draw_the_same_frames_bit_for_bit(prepared):
    motion = prepared.motion
    with Renderer(prepared.face, size=SIZE, view="front") as renderer:
        alone = list(render(motion, renderer))
    worker = workers.Worker()
    with workers.TwoProcessRenderer(prepared.face, None, worker, size=SIZE, view="front",
                                    background=DEFAULT_BACKGROUND, quality="normal") as pool:
        pool.use_basis(motion.basis)
        _ready(pool)
        pid = worker._process.pid
        rows = [motion.weights[i] for i in range(motion.frame_count)]
        turns = [motion.rigid[i] for i in range(motion.frame_count)]
        both = list(pool.render_weights_sequence(rows, rigid=turns))
        assert pool.child_frames > motion.frame_count // 4  # it did draw its share
    assert worker._process is None and not _alive(pid)  # stopped and reaped
    with Renderer(prepared.face, size=SIZE, view="front") as renderer:
        renderer.use_basis(motion.basis)
        reference = [renderer.render_weights(w, rigid=r) for w, r in zip(rows, turns)]
    assert len(both) == len(reference) == motion.frame_count
    for index, (image, expected) in enumerate(zip(both, reference)):
        assert np.array_equal(image, expected), f"frame {index} differs"
    assert len(alone) == motion.frame_count


@pytest.mark.slow  # seconds: a second renderer's start-up
def test_a_child_that_dies_leaves_its_frames_to_the_parent(prepared):
    motion = prepared.motion
    worker = workers.Worker()
    with workers.TwoProcessRenderer(prepared.face, None, worker, size=SIZE, view="front",
                                    background=DEFAULT_BACKGROUND, quality="draft") as pool:
        pool.use_basis(motion.basis)
        _ready(pool)
        rows, turns = list(motion.weights[:30]), list(motion.rigid[:30])
        frames = []
        for index, image in enumerate(pool.render_weights_sequence(rows, rigid=turns)):
            frames.append(image.copy())
            if index == 3:
                worker._process.kill()
        with Renderer(prepared.face, size=SIZE, view="front", quality="draft") as renderer:
            renderer.use_basis(motion.basis)
            for index, (row, turn) in enumerate(zip(rows, turns)):
                assert np.array_equal(frames[index], renderer.render_weights(row, rigid=turn))
    assert worker._process is None  # reaped


def test_the_number_of_processes_follows_the_work(monkeypatch):
    monkeypatch.delenv(workers.PROCESSES_VARIABLE, raising=False)
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: {0, 1, 2, 3})
    assert workers.processes_wanted(300, (640, 480)) == 2  # 10 s of video
    assert workers.processes_wanted(25, (640, 480)) == 1  # a word: the child would not pay
    assert workers.processes_wanted(120, (96, 72)) == 1
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: {0, 1})
    assert workers.processes_wanted(300, (640, 480)) == 1  # two cores: it did not pay
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: {0})
    assert workers.processes_wanted(300, (640, 480)) == 1
    monkeypatch.setenv(workers.PROCESSES_VARIABLE, "2")
    assert workers.processes_wanted(5, (96, 72)) == 2
    monkeypatch.setenv(workers.PROCESSES_VARIABLE, "1")
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: {0, 1})
    assert workers.processes_wanted(300, (640, 480)) == 1


@pytest.mark.slow
def test_a_compile_gives_the_same_frames_from_one_or_two_processes(prepared, monkeypatch):
    frames = {}
    for count in ("1", "2"):
        monkeypatch.setenv(workers.PROCESSES_VARIABLE, count)
        sink = MemorySink(30, SIZE)
        compile_script(prepared.script, sink=sink, size=SIZE, fps=30, quiet=True)
        frames[count] = np.stack(sink.frames)
    assert frames["1"].shape[0] == prepared.timeline.frame_count
    assert np.array_equal(frames["1"], frames["2"])


@pytest.mark.slow
@pytest.mark.parametrize("signame", ["SIGINT", "SIGTERM"])
def test_a_two_process_compile_stopped_leaves_no_child_and_no_output(tmp_path, signame):
    import psutil

    script = tmp_path / "long.lips"
    script.write_text(SCRIPT + SPEECH * 5)
    output = tmp_path / "out.mp4"
    env = dict(os.environ, **{workers.PROCESSES_VARIABLE: "2"})
    process = subprocess.Popen([sys.executable, "-m", "lipscript.cli", "compile", str(script),
                                "-o", str(output), "--size", "160x120"], env=env,
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    children, deadline = [], time.monotonic() + 120
    while time.monotonic() < deadline and process.poll() is None:
        children = psutil.Process(process.pid).children(recursive=True)
        names = " ".join(_command_line(c) for c in children)
        if "lipscript.render.worker" in names and "ffmpeg" in names:
            break
        time.sleep(0.05)
    assert process.poll() is None, process.communicate()
    time.sleep(0.5)  # frames on their way
    process.send_signal(getattr(signal, signame))
    _, err = process.communicate(timeout=60)
    assert process.returncode == {"SIGINT": 130, "SIGTERM": 143}[signame], err
    assert "Traceback" not in err
    assert list(tmp_path.iterdir()) == [script]
    time.sleep(0.2)
    assert [c.pid for c in children if c.is_running() and c.status() != "zombie"] == []
