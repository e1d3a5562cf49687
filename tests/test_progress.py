"""What the slow stages say they do: the progress hook, the stderr reporter (a line redrawn
at a terminal, plain lines elsewhere) and a first run's messages."""

from __future__ import annotations

import io
import os
import subprocess
import sys
import threading
from pathlib import Path

import numpy as np
import pytest

import lipscript
from lipscript.compiler import compile_script
from lipscript import progress as progress_module
from lipscript.progress import (PlainBar, Progress, StderrReporter, in_context, progress,
                                reporting, stage)
from lipscript.video import MemorySink

SAMPLES = Path(__file__).resolve().parent.parent / "samples"
BLINKS = "solving the default face's blinks (first run only)"
VISEMES = "solving the default face's visemes (first run only)"
BROWS = "solving the default face's brows (first run only)"
FACE = "building the default face (first run only)"


class Terminal(io.StringIO):
    def isatty(self):
        return True


def test_a_stage_tells_the_hook_it_starts_each_step_and_its_end():
    events = []
    with reporting(events.append):
        with stage("counting", 3) as running:
            for _ in range(3):
                running.advance()
    assert events == [Progress("counting", 0, 3), Progress("counting", 1, 3),
                      Progress("counting", 2, 3), Progress("counting", 3, 3),
                      Progress("counting", 3, 3, finished=True)]


def test_a_stage_without_a_hook_says_nothing_and_a_failed_one_still_ends():
    with stage("alone", 2) as running:
        running.advance()  # nobody listens: no error
    events = []
    with pytest.raises(ValueError), reporting(events.append), stage("failing") as running:
        raise ValueError("broken")
    assert events == [Progress("failing", 0, None), Progress("failing", 0, None, finished=True)]


def test_the_hook_follows_work_sent_to_a_thread():
    events = []

    def work():
        with stage("on a thread"):
            pass

    with reporting(events.append):
        thread = threading.Thread(target=in_context(work))
        thread.start()
        thread.join()
    outside = threading.Thread(target=work)  # a thread of its own hears no hook
    outside.start()
    outside.join()
    assert [event.text for event in events] == ["on a thread", "on a thread"]


def test_a_log_gets_plain_lines_at_every_tenth():
    stream = io.StringIO()
    reporter = StderrReporter(stream)
    with reporting(reporter):
        with stage("solving", 20) as running:
            for _ in range(20):
                running.advance()
        with stage("building"):
            pass
    assert stream.getvalue() == "solving\n" + "".join(
        f"solving: {k}/20\n" for k in range(2, 21, 2)) + "building\n"


def test_a_terminal_gets_one_line_redrawn_and_done_at_the_end(monkeypatch):
    monkeypatch.setattr(progress_module, "_MIN_INTERVAL_S", 0.0)  # every step drawn
    stream = Terminal()
    with reporting(StderrReporter(stream)):
        with stage("solving", 4) as running:
            running.advance(4)
    text = stream.getvalue()
    assert "\n" not in text[:-1]  # one line, redrawn in place
    assert text.startswith("\rsolving [" + "." * 30 + "] 0/4")
    assert "\rsolving [" + "#" * 30 + "] 4/4" in text
    assert text.rsplit("\r", 1)[1] == "solving: done\n"  # the bar erased, the end said


@pytest.mark.slow
def test_a_first_solve_says_what_it_does_through_the_hook(cache_dir):
    from lipscript.face import default_face

    face = default_face("coarse")
    script = lipscript.parse("l a p\n", filename="<memory>")

    class Blank:
        size = (8, 6)

        def render(self, positions):
            return np.zeros((6, 8, 3), dtype=np.uint8)

    def run():
        events = []
        with reporting(events.append):
            compile_script(script, sink=MemorySink(10, Blank.size), renderer=Blank(), face=face,
                           fps=10, quiet=True)
        return events

    events = run()
    # The two solves run at once (on two threads): each stage's events in order.
    for text, total in ((VISEMES, 2 * len(lipscript.viseme.load_library().pose_keys())),
                        (BLINKS, 6 * 19),  # rounds × (a solve and 18 closures checked)
                        (BROWS, 1)):  # one solve, after the blinks on their thread
        own = [event for event in events if event.text == text]
        assert own[0] == Progress(text, 0, total) and own[-1] == Progress(text, total, total, True)
        assert [event.done for event in own[:-1]] == sorted(event.done for event in own[:-1])
    assert len(events) == len([e for e in events if e.text in (VISEMES, BLINKS, BROWS)])
    assert run() == []  # cached: nothing to say


@pytest.mark.slow
def test_a_first_lipc_compile_says_what_it_does_and_quiet_says_nothing(tmp_path):
    environment = dict(os.environ, LIPSCRIPT_CACHE_DIR=str(tmp_path / "cache"))
    command = [sys.executable, "-m", "lipscript.cli", "compile", str(SAMPLES / "loop.lips"),
               "-o", str(tmp_path / "loop.mp4")]
    first = subprocess.run(command, capture_output=True, text=True, env=environment, timeout=600)
    assert first.returncode == 0, first.stderr
    lines = first.stderr.splitlines()
    starts = [line for line in lines if ": " not in line]  # the solves run at once
    assert starts[0] == FACE and sorted(starts[1:3]) == [BLINKS, VISEMES]
    assert starts[3:] == ["compiling"]  # then the render counts its frames (loop: @brows off)
    assert lines[1:5] == [f"{FACE}: {k}/4" for k in range(1, 5)]
    assert f"{VISEMES}: 38/38" in lines and f"{BLINKS}: 114/114" in lines
    assert all(line.split(": ")[0] in (FACE, VISEMES, BLINKS, "compiling")
               for line in lines if ": " in line)
    render = lines[lines.index("compiling"):]
    again = subprocess.run(command, capture_output=True, text=True, env=environment, timeout=600)
    assert again.returncode == 0
    warm = again.stderr.splitlines()  # a warm run: the render's lines only
    assert warm[0] == "compiling" and all(line.startswith("compiling: ") for line in warm[1:])
    counts = [tuple(map(int, line.split(": ")[1].split("/"))) for line in warm[1:]]
    frames = counts[-1][1]
    assert counts[-1] == (frames, frames) and [done for done, _ in counts] == sorted(
        done for done, _ in counts)
    tenths = {10 * done // frames for done, _ in counts}  # a line at every tenth reached
    assert {10 * k // frames for k in range(1, frames + 1)} - {0} <= tenths  # (more: 2 s)
    assert render[-1] == f"compiling: {frames}/{frames}"
    environment["LIPSCRIPT_CACHE_DIR"] = str(tmp_path / "other")
    quiet = subprocess.run(command + ["--quiet"], capture_output=True, text=True, env=environment,
                           timeout=600)
    assert quiet.returncode == 0 and quiet.stderr == "" and quiet.stdout == ""


def test_a_terminal_shows_stages_running_at_once_a_line_each(monkeypatch):
    monkeypatch.setattr(progress_module, "_MIN_INTERVAL_S", 0.0)
    stream = Terminal()
    reporter = StderrReporter(stream)
    reporter(Progress("visemes", 0, 38))
    reporter(Progress("blinks", 0, 114))
    reporter(Progress("visemes", 38, 38))
    reporter(Progress("visemes", 38, 38, finished=True))
    text = stream.getvalue()
    empty, full = "." * 30, "#" * 30
    assert text.index(f"visemes [{empty}] 0/38") < text.index("\n") < text.index(
        f"blinks [{empty}] 0/114")  # the second stage on a line of its own
    done = text.index("visemes: done\n")
    assert text.index(f"visemes [{full}] 38/38") < done
    assert f"blinks [{empty}] 0/114" in text[done:]  # still drawn after the first ended


def test_a_render_counts_its_frames_to_the_hook_in_plain_lines_in_a_log():
    """A render of 25 frames under a command's reporter, stderr not a terminal: a line at
    every tenth, never redrawn; without a hook (a library's caller) a log gets nothing."""
    from lipscript.compiler import encode

    frames = [np.zeros((6, 8, 3), dtype=np.uint8)] * 25
    log = io.StringIO()
    with reporting(StderrReporter(log)):
        assert encode(iter(frames), MemorySink(10, (8, 6)), total=25, quiet=False) == 25
    assert log.getvalue() == "compiling\n" + "".join(
        f"compiling: {k}/25\n" for k in (3, 5, 8, 10, 13, 15, 18, 20, 23, 25))
    silent = io.StringIO()
    with reporting(StderrReporter(silent)):
        encode(iter(frames), MemorySink(10, (8, 6)), total=25, quiet=True)
    assert silent.getvalue() == ""
    unhooked = io.StringIO()
    assert list(progress(range(25), 25, stream=unhooked)) == list(range(25))
    assert unhooked.getvalue() == ""


def test_plain_lines_are_never_more_than_the_interval_apart(monkeypatch):
    """A long render in a log: a line at a step that comes PLAIN_INTERVAL_S after the last
    one, between the tenths."""
    now = [0.0]
    log = io.StringIO()
    plain = PlainBar(1000, "compiling", log, clock=lambda: now[0])
    for _ in range(150):
        now[0] += 0.5  # 2 frames a second
        plain.update()
    assert log.getvalue() == "compiling\n" + "".join(
        f"compiling: {k}/1000\n" for k in (4, 8, 12, 16, 20, 24, 28, 32, 36, 40, 44, 48, 52,
                                             56, 60, 64, 68, 72, 76, 80, 84, 88, 92, 96, 100,
                                             104, 108, 112, 116, 120, 124, 128, 132, 136, 140,
                                             144, 148))


def _solving(*_, **__):
    """A first run's solve as the hook hears it (the real one takes a minute)."""
    with stage(VISEMES, 20) as running:
        running.advance(20)


def test_lipc_measure_and_frame_say_a_first_solve_on_stderr_only(tmp_path, capsys, monkeypatch):
    from lipscript import compiler
    from lipscript.cli import main

    script = tmp_path / "hi.lips"
    script.write_text("l a p\n")
    said = f"{VISEMES}\n{VISEMES}: 20/20\n"  # a log: its start, then its tenths

    def measure_frames(*args, **kwargs):
        _solving()
        return {"fps": 10, "frames": iter(())}

    def frame_png(script, path, **kwargs):
        _solving()
        return path

    monkeypatch.setattr(compiler, "measure_frames", measure_frames)
    monkeypatch.setattr(compiler, "frame_png", frame_png)
    assert main(["measure", str(script), "--json"]) == 0
    captured = capsys.readouterr()
    assert captured.err == said
    assert captured.out == '{\n  "fps": 10,\n  "frames": []\n}\n'  # stdout stays JSON
    out = tmp_path / "hi.png"
    assert main(["frame", str(script), "--at", "0.1", "-o", str(out)]) == 0
    assert capsys.readouterr() == (f"{out}\n", said)
    for command in (["measure", str(script), "--json"],
                    ["frame", str(script), "--at", "0.1", "-o", str(out)]):
        assert main(command + ["--quiet"]) == 0
        assert capsys.readouterr().err == ""


def test_lipc_compile_in_a_log_prints_its_render_progress(tmp_path, capsys, monkeypatch):
    """A render of 12 frames, stderr not a terminal: plain lines at every tenth; --quiet: none
    (the face's solves and the render are faked: this is the command's wiring)."""
    from types import SimpleNamespace

    from lipscript import compiler
    from lipscript.cli import main
    from lipscript.timeline import plan

    script = tmp_path / "hi.lips"
    script.write_text("@fps 10\n_(1.2)\n")

    def compile_script(script, output, settings=None, **kwargs):
        frames = [np.zeros((6, 8, 3), dtype=np.uint8)] * 12
        compiler.encode(iter(frames), MemorySink(10, (8, 6)), 12, settings.quiet)
        return SimpleNamespace(timeline=plan(script), output=output, size=(8, 6),
                               frame_count=12, frame_rate=10, view="front", audio=None,
                               audio_duration=None)

    monkeypatch.setattr(compiler, "compile_script", compile_script)
    out = tmp_path / "hi.gif"
    assert main(["compile", str(script), "-o", str(out)]) == 0
    captured = capsys.readouterr()
    assert captured.err == "compiling\n" + "".join(
        f"compiling: {k}/12\n" for k in (2, 3, 4, 5, 6, 8, 9, 10, 11, 12))
    assert captured.out == f"{out}: 12 frames, 8x6, 10 fps, front view\n"
    assert main(["compile", str(script), "-o", str(out), "--quiet"]) == 0
    assert capsys.readouterr() == ("", "")


def test_lipc_batch_has_the_same_bar_redrawn_at_a_terminal_plain_in_a_log(monkeypatch):
    from lipscript.batch.driver import _progress_bar

    monkeypatch.setattr(progress_module, "_MIN_INTERVAL_S", 0.0)
    terminal = Terminal()
    bar = _progress_bar(4, False, terminal)
    for _ in range(4):
        bar.set_postfix_str("12 fps", refresh=False)
        bar.update(1)
    bar.write("lip.lips: error: broken", file=terminal)
    bar.close()
    text = terminal.getvalue()
    assert f"\rrendering jobs [{'.' * 30}] 0/4" in text
    assert f"\rrendering jobs [{'#' * 30}] 4/4, 12 fps" in text
    assert "lip.lips: error: broken\n" in text and text.endswith("\r")  # erased at the end
    log = io.StringIO()
    bar = _progress_bar(4, False, log)
    for _ in range(4):
        bar.set_postfix_str("12 fps", refresh=False)
        bar.update(1)
    bar.close()
    assert log.getvalue() == "rendering jobs\n" + "".join(
        f"rendering jobs: {k}/4, 12 fps\n" for k in range(1, 5))
    assert _progress_bar(4, True, terminal) is None  # --quiet


@pytest.mark.skipif(not hasattr(os, "openpty"), reason="needs a pseudo-terminal")
def test_a_terminal_that_tells_no_size_still_gets_its_bar(monkeypatch):
    """A pseudo-terminal nobody sized (0 x 0, as some CI runners give): tqdm alone drew
    nothing there; the bar is drawn at $COLUMNS."""
    monkeypatch.setenv("COLUMNS", "100")
    master, slave = os.openpty()
    try:
        with os.fdopen(slave, "w", closefd=False) as stream:
            assert os.get_terminal_size(slave).columns == 0
            drawn = progress_module.bar(4, "solving", stream)
            drawn.update(4)
            drawn.close()
        text = os.read(master, 4096).decode()
    finally:
        os.close(master)
        os.close(slave)
    assert f"solving [{'.' * 30}] 0/4" in text
