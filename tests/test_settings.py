"""One settings value: every command honours every directive and option the same way
(command line > script directive > default), one frame-rate reader, a renderer seam that
holds, and the command line's error messages."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest

import lipscript
from lipscript.batch import Job, JobOptions
from lipscript.cli import main
from lipscript.errors import LipscriptError
from lipscript.images import read_png
from lipscript.options import check_fps
from lipscript.settings import Settings
from lipscript.timeline import plan
from lipscript.video import MemorySink

BODY = "m a(0.2) p\n"

#: field -> (its directive, its command-line option, the directive's value, the option's
#: value, the default). ``blink`` has no option; None marks what does not apply.
FIELDS = {
    "fps": ("@fps 10", ["--fps", "20"], 10, 20, None),
    "interp": ("@interp linear", ["--interp", "smooth"], "linear", "smooth", "speech"),
    "blink": ("@blink off", None, "off", None, "on"),
    "head": ("@head still", ["--head", "natural"], "still", "natural", "natural"),
    "gaze": ("@gaze still", ["--gaze", "camera"], "still", "camera", "camera"),
    "brows": ("@brows off", ["--brows", "on"], "off", "on", "on"),
}


def _frame_count(fps) -> int:
    return plan(lipscript.parse(BODY, filename="<body>"), fps=fps).frame_count


def _measure(run, path):
    report = json.loads(run(["measure", str(path), "--json"]))
    names = report["frames"][0]["weights"]
    frames = report["frames"]
    return {"fps": (report["fps"], len(frames)), "interp": report["interpolation"],
            "blink": "on" if "blink.arc" in names else "off",
            "head": "natural" if any(f["head_yaw"] for f in frames) else "still",
            "gaze": "camera" if any(f["gaze_yaw"] for f in frames) else "still",
            "brows": "on" if "brows.raise" in names else "off"}


def _export(run, path):
    out = path.with_name("curves.json")
    run(["export", str(path), "-o", str(out), "--format", "curves-json"])
    data = json.loads(out.read_text())
    return {"fps": (data["fps"], data["frame_count"]), "interp": data["interpolation"]}


def _plan(run, path):
    data = json.loads(run(["plan", str(path), "--json"]))
    return {"fps": (data["fps"], data["frame_count"])}


def _frame(run, path):
    # The frame count, from the refusal of an index past the end (before any rendering).
    error = run(["frame", str(path), "--index", "9999", "-o", str(path.with_suffix(".png"))],
                status=1)
    count = int(re.search(r"outside the script's (\d+) frames", error).group(1))
    return {"fps": (None, count)}


#: command -> (what it gives for each field it reports, the options it takes).
COMMANDS = {"measure": (_measure, {"fps", "interp", "head", "gaze", "brows"}), "export": (_export, {"fps", "interp"}),
            "plan": (_plan, {"fps"}), "frame": (_frame, {"fps", "interp"})}

def _cases():
    rows = []
    reports = {"measure": ("fps", "interp", "blink", "head", "gaze", "brows"), "export": ("fps", "interp"),
               "plan": ("fps",), "frame": ("fps",)}
    for command, fields in reports.items():
        takes = COMMANDS[command][1]
        for field in fields:
            directive, option, _, _, default = FIELDS[field]
            sources = ["directive"]
            if default is not None:
                sources.insert(0, "default")
            if option is not None and field in takes:
                sources += ["option", "both"]
            rows += [(command, field, source) for source in sources]
    return rows


CASES = _cases()


@pytest.fixture
def run(capsys):
    def invoke(argv, status=0):
        assert main(argv) == status, capsys.readouterr().err
        captured = capsys.readouterr()
        return captured.out if status == 0 else captured.err

    return invoke


@pytest.mark.parametrize("command, field, source", CASES,
                         ids=[f"{c}-{f}-{s}" for c, f, s in CASES])
def test_every_command_honours_every_directive_and_option_alike(tmp_path, run, command,
                                                                 field, source):
    directive, option, written, given, default = FIELDS[field]
    lines = [directive] if source in ("directive", "both") else []
    path = tmp_path / "s.lips"
    path.write_text("\n".join([*lines, BODY]))
    observe, _ = COMMANDS[command]
    argv_option = option if source in ("option", "both") else []
    seen = observe(lambda argv, status=0: run([*argv[:2], *argv_option, *argv[2:]], status),
                   path)[field]
    expected = {"default": default, "directive": written, "option": given, "both": given}[source]
    if field == "fps":
        rate, count = seen
        if rate is not None:
            assert rate == expected
        assert count == _frame_count(expected)
    else:
        assert seen == expected


def test_the_table_covers_every_command_and_field():
    # 22, and 12 for the head, the gaze and the brows (default, directive, option, both).
    assert len(CASES) == 34
    assert {c for c, _, _ in CASES} == set(COMMANDS)


# -- rendering commands: compile, frame and a batch job agree (GL: slow) ---------------


@pytest.mark.slow
@pytest.mark.parametrize("source", ["directive", "both"])
def test_compile_frame_and_a_batch_job_honour_size_view_and_fps_alike(tmp_path, run, source):
    from lipscript.batch.worker import Task, run_task

    text = f"@size 64x48\n@view side\n@fps 10\n{BODY}"
    path = tmp_path / "s.lips"
    path.write_text(text)
    options = ["--size", "32x24", "--view", "front", "--fps", "20"] if source == "both" else []
    size, view, fps = ((32, 24), "front", 20) if source == "both" else ((64, 48), "side", 10)
    count = _frame_count(fps)
    folder = tmp_path / "frames"
    summary = run(["compile", str(path), "-o", f"{folder}/", *options])
    assert summary == (f"{folder}: {count} frames, {size[0]}x{size[1]}, {fps} fps, "
                       f"{view} view\n")
    frames = sorted(folder.iterdir())
    assert len(frames) == count
    assert read_png(frames[1]).shape == (size[1], size[0], 3)
    still = tmp_path / "one.png"
    run(["frame", str(path), "--index", "1", "-o", str(still), *options])
    assert np.array_equal(read_png(still), read_png(frames[1]))  # the same frame
    job_options = (JobOptions(format="png", views=("front",), size=(32, 24), fps="20")
                   if source == "both" else JobOptions(format="png"))
    outcome = run_task(Task(Job("s.lips", "s", job_options), text.encode(), str(tmp_path), "x"))
    assert (outcome.status, outcome.frames, outcome.fps, outcome.size, outcome.view) == \
        ("done", count, str(fps), size, view)


# -- one frame-rate reader ---------------------------------------------------------------


def test_one_frame_rate_reader_gives_the_same_fraction_everywhere():
    assert check_fps(100 / 3) == check_fps("100/3") == Fraction(100, 3)
    script = lipscript.parse(f"@fps 29.97\n{BODY}", filename="<fps>")
    readings = [check_fps(29.97), check_fps("29.97"), Settings.resolve(fps=29.97).fps,
                Settings.resolve(script).fps, JobOptions(fps="29.97").fps,
                JobOptions(fps=29.97).fps, MemorySink(29.97, (4, 4)).fps,
                plan(script).frame_rate]
    assert readings == [Fraction(2997, 100)] * len(readings)


@pytest.mark.parametrize("reader", [
    check_fps, lambda fps: Settings.resolve(fps=fps), lambda fps: JobOptions(fps=fps),
    lambda fps: MemorySink(fps, (4, 4)),
])
def test_every_reader_has_the_same_bound(reader):
    assert reader(1000) is not None
    with pytest.raises(LipscriptError, match="invalid frame rate 2000: it must be above 0 and "
                                             "at most 1000 frames per second"):
        reader(2000)


def test_settings_resolve_once_option_over_directive_over_default(tmp_path):
    script = lipscript.parse("@size 320x240\n@view side\n@face f.obj\n@audio a.wav\n" + BODY,
                             filename=str(tmp_path / "s.lips"))
    settings = Settings.resolve(script)
    assert (settings.size, settings.view, settings.fps, settings.interpolation) == \
        ((320, 240), "side", None, "speech")
    assert (settings.face, settings.audio) == (tmp_path / "f.obj", tmp_path / "a.wav")
    chosen = Settings.resolve(script, size="32x24", view="front", audio=False, crf=20)
    assert (chosen.size, chosen.view, chosen.audio, chosen.crf) == ((32, 24), "front", None, 20)
    assert Settings.resolve().size == (640, 480)
    with pytest.raises(LipscriptError, match="unknown view 'top'"):
        Settings.resolve(script, view="top")
    with pytest.raises(TypeError, match="unknown options: colour"):
        Settings.resolve(script, colour="#000000")


# -- the renderer seam -------------------------------------------------------------------


def test_a_compile_with_an_injected_renderer_loads_no_gl():
    code = """
import sys
import numpy as np
import lipscript
from lipscript.compiler import compile_script
from lipscript.video import MemorySink

class Stamp:
    size = (8, 6)
    def render(self, positions):
        return np.zeros((6, 8, 3), dtype=np.uint8)

script = lipscript.parse("@default 0.1\\nl a p _(0.2)\\n", filename="<memory>")
result = compile_script(script, sink=MemorySink(10, Stamp.size), renderer=Stamp(), quiet=True)
assert result.frame_count == 6, result.frame_count
print(sorted(m for m in sys.modules if m.split(".")[0] in ("moderngl", "glcontext")
             or m.startswith("lipscript.render")))
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert out.strip() == "[]"


# -- the command line's error messages ----------------------------------------------------


def test_every_error_starts_with_error_after_its_location(tmp_path, capsys):
    script = tmp_path / "s.lips"
    script.write_text("@fps 10\n" + BODY)
    cases = [
        (["frame", str(script), "--at", "99", "-o", str(tmp_path / "x.png")],
         f"{script}: error: time 99 s is outside the script's timeline (0 to 0.34 s)"),
        (["compile", str(script), "-o", str(tmp_path / "missing" / "x.gif")],
         f"{tmp_path / 'missing' / 'x.gif'}: error: cannot write: folder "
         f"{tmp_path / 'missing'} does not exist"),
        (["compile", str(script), "-o", str(script)],
         f"{script}: error: refusing to overwrite the input {script.resolve()}; "
         "write to another name"),
    ]
    for argv, message in cases:
        assert main(argv) == 1
        assert capsys.readouterr().err == message + "\n"


def test_a_glb_whose_sound_would_overwrite_the_audio_says_so(tmp_path, capsys):
    from lipscript.audio import Audio, write_wav

    sound = write_wav(tmp_path / "es1.wav", Audio(np.zeros(1600, dtype=np.float32), 16000))
    script = tmp_path / "es1.lips"
    script.write_text(BODY)
    glb = tmp_path / "es1.glb"
    assert main(["export", str(script), "--audio", str(sound), "-o", str(glb)]) == 1
    assert capsys.readouterr().err == (
        f"{glb}: error: a .glb's sound is written beside it as {sound}, which is the audio "
        "file itself; export to another name (e.g. es1-face.glb)\n")
    assert not glb.exists()


def test_frame_and_golden_describe_themselves(capsys):
    for command, words in (("frame", "Render one instant of a script"),
                           ("golden", "Render every keyframe of each script")):
        with pytest.raises(SystemExit):
            main([command, "--help"])
        assert words in capsys.readouterr().out


def test_a_batch_text_row_is_a_script_at_30_fps_as_lipc_text_writes_it():
    from lipscript.batch.driver import _input_bytes

    source = _input_bytes(Job("<text m.csv:2>", "hi.mp4", JobOptions(format="mp4"),
                              text='Hello, "world".\nHow are you?'))
    assert source == b'@fps 30\n_(0.3)\n"Hello, world."\n"How are you?"\n'
    assert plan(lipscript.parse(source.decode(), filename="<text>")).frame_rate == 30
