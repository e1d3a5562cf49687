"""What a new user hits (issue 9 §3): each rough edge, with its exact text and exit code."""

from __future__ import annotations

import json
import os
import signal
import shlex
import subprocess
import time
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest

import lipscript
from lipscript import golden
from lipscript.cli import build_parser, main
from lipscript.language import load_script, parse
from lipscript.timeline import plan
from lipscript.video import probe_video

ROOT = Path(__file__).resolve().parent.parent
SAMPLES = ROOT / "samples"
# -- 1. @interp and @face are checked at check time -------------------------------------


def test_check_reports_an_unknown_interpolation_and_a_missing_face(tmp_path, capsys):
    script = tmp_path / "bad.lips"
    script.write_text("@interp cubic\n@face missing.obj\nl a\n")
    assert main(["check", str(script)]) == 1
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err == (
        f"{script}:1:9: error: unknown interpolation 'cubic': the interpolations are "
        "'linear', 'smooth' or 'speech'\n"
        "@interp cubic\n"
        "        ^~~~~\n"
        "  hint: write @interp linear|smooth|speech\n"
        f"{script}:2:7: error: face mesh 'missing.obj' not found\n"
        "@face missing.obj\n"
        "      ^~~~~~~~~~~\n"
        f"  hint: @face is relative to the script's folder: there is no file "
        f"{tmp_path / 'missing.obj'}\n"
        f"{script}: 2 errors\n"
    )


def test_a_face_folder_is_not_a_mesh_and_an_existing_mesh_passes_the_check(tmp_path, capsys):
    (tmp_path / "faces").mkdir()
    (tmp_path / "mine.obj").write_text("v 0 0 0\n")
    script = tmp_path / "s.lips"
    script.write_text("@face faces\nl a\n")
    assert main(["check", str(script)]) == 1
    assert "error: face mesh 'faces' is a folder, not a mesh file" in capsys.readouterr().err
    script.write_text("@face mine.obj\nl a\n")
    assert main(["check", str(script)]) == 0
    # Text that is not a file has no folder to look in: not checked.
    assert parse("@face nowhere.obj\nl a").directives.face == "nowhere.obj"


def test_a_missing_mesh_is_reported_as_the_mesh_not_its_sidecar(tmp_path, capsys):
    script = tmp_path / "s.lips"
    script.write_text("l a\n")
    missing = tmp_path / "gone.obj"
    assert main(["compile", str(script), "-o", str(tmp_path / "s.gif"), "--face", str(missing)]) == 1
    assert capsys.readouterr().err == f"{missing}: no such mesh file\n"


# -- 2. SIGTERM and SIGHUP clean up like Ctrl-C ------------------------------------------


@pytest.mark.slow
@pytest.mark.parametrize("signum, name", [(signal.SIGTERM, "SIGTERM"), (signal.SIGHUP, "SIGHUP")])
def test_a_termination_signal_leaves_no_temporary_output(tmp_path, signum, name, lipc):
    process = lipc.start("compile", SAMPLES / "hello.lips", "-o", "out.mp4", cwd=tmp_path,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 240
        while not any(".partial" in p for p in os.listdir(tmp_path)):
            assert process.poll() is None, process.communicate()
            assert time.monotonic() < deadline, "no temporary output appeared"
            time.sleep(0.02)
        process.send_signal(signum)
        out, err = process.communicate(timeout=120)
    finally:
        if process.poll() is None:
            process.kill()
            process.communicate()
    assert process.returncode == 128 + signum, (name, err)
    assert err.endswith("lipc: terminated\n")
    assert "Traceback" not in err
    assert os.listdir(tmp_path) == []


# -- 3. a closed pipe is a quiet exit ----------------------------------------------------


def test_a_closed_pipe_is_a_quiet_exit(lipc):
    process = lipc.start("visemes", "--json", stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    process.stdout.close()  # as `| head -1` does once it has its line
    err = process.stderr.read()
    process.stderr.close()
    assert process.wait(timeout=120) == 141
    assert err == b""


def test_visemes_json_into_head_prints_no_traceback(lipc):
    result = subprocess.run(f"{shlex.join(lipc.command)} visemes --json | head -1",
                            shell=True, capture_output=True, text=True, timeout=120)
    assert result.stdout == "{\n"
    assert result.stderr == ""


# -- 4. a binary file is shown escaped ---------------------------------------------------


def test_a_png_given_as_a_script_is_shown_escaped(tmp_path, check_error):
    from lipscript.images import write_png

    picture = write_png(tmp_path / "face.png", np.zeros((4, 4, 3), np.uint8))
    check_error(picture, "1:1: error: the file is not UTF-8 text (byte 0x89 at offset 0)",
                "\\x89PNG", "^~~~", "this looks like a binary file, not a .lips script")


def test_control_characters_never_reach_the_terminal(tmp_path, capsys):
    script = tmp_path / "s.lips"
    script.write_bytes(b"a e\x00\x1b[31m o\n")
    assert main(["check", str(script)]) == 1
    err = capsys.readouterr().err
    assert "\x00" not in err and "\x1b" not in err
    assert "a e\\x00\\x1b[31m o\n" in err


def test_a_long_line_is_cut_to_an_excerpt_around_the_error(tmp_path, capsys):
    script = tmp_path / "s.lips"
    script.write_text("a " * 100 + "qq" + " e" * 100 + "\n")
    assert main(["check", str(script)]) == 1
    lines = capsys.readouterr().err.splitlines()
    assert lines[0] == f"{script}:1:201: error: unknown phoneme 'qq'"
    shown, caret = lines[1], lines[2]
    assert shown.startswith("...") and shown.endswith("...") and len(shown) == 106
    assert shown[caret.index("^"):caret.index("^") + 2] == "qq" and caret.endswith("^~")


# -- 5. bad option values are usage errors -----------------------------------------------


@pytest.mark.parametrize("option, value, message", [
    ("--fps", "0", "argument --fps: invalid frame rate 0: it must be above 0 and at most 1000 "
                   "frames per second"),
    ("--fps", "-1", "argument --fps: invalid frame rate -1: it must be above 0 and at most "
                    "1000 frames per second"),
    ("--fps", "fast", "argument --fps: invalid frame rate 'fast': a number is needed"),
    ("--size", "big", "argument --size: frame size 'big' is not of the form WxH (e.g. 640x480)"),
    ("--size", "0x0", "argument --size: frame size 0x0 must be between 2x2 and 8192x8192 pixels"),
    ("--background", "red", "argument --background: background colour 'red' is not of the form "
                            "#rrggbb (e.g. #202020)"),
    ("--crf", "99", "argument --crf: quality '99' must be a whole CRF value from 0 "
                    "(best) to 63"),
    ("--crf", "60", "argument --crf: quality 60 must be a whole CRF value from 0 (best) "
                    "to 51 for .mp4"),
    ("--quality", "40", "argument --quality: invalid choice: '40' (choose from 'draft', "
                        "'normal', 'best')"),
    ("--view", "top", "argument --view: invalid choice: 'top' (choose from 'front', 'side', "
                      "'both', 'three-quarter')"),
])
def test_a_bad_option_value_is_a_usage_error(tmp_path, option, value, message, lipc):
    result = lipc("compile", SAMPLES / "lip.lips", "-o", tmp_path / "lip.mp4",
                  option, value)
    assert result.returncode == 2
    assert result.stdout == ""
    assert result.stderr.startswith("usage: lipc compile ")
    last = result.stderr.splitlines()[-1]
    if "(choose from " in last and "(choose from '" not in last:  # some Pythons quote none
        message = message.replace("'", "").replace(f"choice: {value}", f"choice: '{value}'")
    assert last == f"lipc compile: error: {message}"
    assert os.listdir(tmp_path) == []


def test_a_crf_for_an_output_without_one_is_a_usage_error(tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["compile", str(SAMPLES / "lip.lips"), "-o", str(tmp_path / "lip.gif"),
              "--crf", "20"])
    assert exit_.value.code == 2
    assert capsys.readouterr().err.endswith(
        "lipc compile: error: argument --crf: applies only to .mp4 and .webm outputs\n")


def test_other_commands_check_their_values_the_same_way(capsys):
    for argv in (["plan", "x.lips", "--fps", "0"], ["frame", "x.lips", "--at", "0", "-o", "f.png",
                                                    "--size", "12"],
                 ["golden", "check", "x.lips", "--dir", "g", "--size", "1x1"]):
        with pytest.raises(SystemExit) as exit_:
            main(argv)
        assert exit_.value.code == 2
        assert f"lipc {argv[0]}: error: argument " in capsys.readouterr().err


# -- 6. a video ends at its plan's duration ----------------------------------------------


@pytest.mark.parametrize("text, fps, seconds, frames", [
    ("_(2)\n", None, Fraction(2), 1),                        # a single held pose: 0.5 fps
    ("@default 0.1\nl a(0.5)\n", None, Fraction(6, 10), 6),  # 0.1 s, then a 0.5 s hold
    ("@default 0.1\nl a(0.5)\n", 4, Fraction(6, 10), 3),     # 4 fps: frames at 0, 0.25, 0.5 s
])
@pytest.mark.parametrize("suffix", [".mp4", ".gif"])
def test_the_video_ends_at_the_plans_duration(tmp_path, text, fps, seconds, frames, suffix):
    script = tmp_path / "held.lips"
    script.write_text(text)
    timeline = plan(load_script(script), fps=fps)
    assert (timeline.duration, timeline.frame_count) == (seconds, frames)
    output = tmp_path / f"held{suffix}"
    args = ["compile", str(script), "-o", str(output), "--size", "32x24", "--quiet"]
    assert main(args + (["--fps", str(fps)] if fps else [])) == 0
    info = probe_video(output)
    period = 1 / float(timeline.frame_rate)
    if fps is None:  # the GCD period: exact
        assert info.duration == pytest.approx(float(seconds), abs=period / 2)
    else:  # 0.75 s: the last frame (0.5 s) plays its whole period
        assert info.duration == pytest.approx(float(timeline.video_duration), abs=period / 2)
    if suffix == ".mp4":  # (a GIF stores identical consecutive frames once)
        assert info.frame_count == frames


def test_an_hour_long_hold_is_one_frame_not_two():
    timeline = plan(parse("_(3600)"))
    assert timeline.frame_count == 1
    assert timeline.video_duration == timeline.duration == 3600


def test_without_a_hold_the_final_pose_plays_one_period():
    timeline = plan(load_script(SAMPLES / "lip.lips"))
    assert timeline.hold == 0 and timeline.frame_times()[-1] == timeline.duration
    assert timeline.video_duration == timeline.duration + timeline.frame_period
    document = timeline.to_json()
    assert (document["duration"], document["video_duration"]) == (0.3, 0.4)


def test_a_gif_that_would_hold_one_picture_too_long_is_an_error(tmp_path, capsys):
    script = tmp_path / "hour.lips"
    script.write_text("_(3600)\n")
    assert main(["compile", str(script), "-o", str(tmp_path / "hour.gif"), "--size", "16x12"]) == 1
    assert capsys.readouterr().err == (
        f"{tmp_path / 'hour.gif'}: a GIF shows one picture for at most 655.35 s, and this one "
        "would show a picture for 3600 s; use an .mp4 or .webm output, or a faster --fps\n")
    assert os.listdir(tmp_path) == ["hour.lips"]


# -- 7. keyframes that no frame shows ----------------------------------------------------

BETWEEN = "l(0.3) a(0.02) e(0.02) i(0.3) o\n"


def test_unshown_keyframes_are_the_ones_between_frames():
    timeline = plan(parse(BETWEEN), fps=10)
    # a at 0.3 s is a frame; e at 0.32 s lasts to 0.34 s, no frame; i's stage holds 0.4 s;
    # o, the last, at 0.64 s, is after the last frame (0.6 s).
    assert [(k.token, k.time) for k in timeline.unshown_keyframes()] == [
        ("e(0.02)", Fraction(32, 100)), ("o", Fraction(64, 100))]
    assert plan(parse(BETWEEN)).unshown_keyframes() == ()  # the GCD period shows all
    assert plan(parse(BETWEEN), fps=100).unshown_keyframes() == ()
    held = plan(parse("l(0.3) a(0.05)"), fps=10)  # a at 0.3 s is a frame
    assert held.unshown_keyframes() == ()
    held = plan(parse("l(0.33) a(0.3)"), fps=10)  # a's hold shows it from 0.4 s
    assert held.unshown_keyframes() == ()


def test_plan_warns_about_keyframes_no_frame_shows(tmp_path, capsys):
    script = tmp_path / "s.lips"
    script.write_text(BETWEEN)
    assert main(["plan", str(script), "--fps", "10", "--json"]) == 0
    captured = capsys.readouterr()
    assert json.loads(captured.out)["frame_count"] == 7
    assert captured.err == (
        f"{script}: warning: at 10 fps no frame shows these keyframes: 'e(0.02)' (1:16), "
        "'o' (1:31)\n"
        "  hint: they fall between frames; use a higher --fps, or none (the script's exact "
        "frame period shows every keyframe)\n")
    assert main(["plan", str(script)]) == 0
    assert capsys.readouterr().err == ""


@pytest.mark.slow
def test_compile_warns_about_keyframes_no_frame_shows_unless_quiet(tmp_path, capsys):
    script = tmp_path / "s.lips"
    script.write_text("@interp linear\n" + BETWEEN)
    out = tmp_path / "s.gif"
    assert main(["compile", str(script), "-o", str(out), "--fps", "10", "--size", "16x12"]) == 0
    captured = capsys.readouterr()
    render = "compiling\n" + "".join(f"compiling: {k}/7\n" for k in range(1, 8))
    assert render in captured.err  # the render's lines (stderr is not a terminal), then:
    assert captured.err.split(render)[1].startswith(
        f"{script}: warning: at 10 fps no frame shows these keyframes: 'e(0.02)' (2:16), "
        "'o' (2:31)\n")
    assert captured.out == f"{out}: 7 frames, 16x12, 10 fps, front view\n"
    assert main(["compile", str(script), "-o", str(out), "--fps", "10", "--size", "16x12",
                 "--quiet"]) == 0
    assert capsys.readouterr() == ("", "")


# -- 8. the chosen rate is explained; counts and rates read well -------------------------


def test_plan_says_one_frame_and_a_third_of_a_frame_per_second(tmp_path, capsys):
    script = tmp_path / "s.lips"
    script.write_text("_(3)\n")
    assert main(["plan", str(script)]) == 0
    assert capsys.readouterr().out.splitlines()[-1] == (
        "frame period 3 s (1/3 fps), 1 frame, duration 3 s, final hold 3 s")


@pytest.mark.parametrize("rate, text", [
    (Fraction(10), "10 fps"), (Fraction(1, 2), "0.5 fps"), (Fraction(1, 3), "1/3 fps"),
    (Fraction(2997, 100), "29.97 fps"), (Fraction(100, 3), "33.33 fps (100/3)"),
    (Fraction(1, 3600), "1/3600 fps"), (Fraction(24000, 1001), "23.98 fps (24000/1001)"),
])
def test_rates_read_well(rate, text):
    from lipscript.commands import rate_text

    assert rate_text(rate) == text


@pytest.mark.slow
def test_compile_says_which_rate_it_chose_and_why(tmp_path, capsys):
    script = tmp_path / "held.lips"
    script.write_text("_(2)\n")
    out = tmp_path / "held.gif"
    # A first run in the session's cache also says what it solves (tests/test_progress.py).
    assert main(["compile", str(script), "-o", str(out), "--size", "16x12", "--quiet"]) == 0
    assert main(["compile", str(script), "-o", str(out), "--size", "16x12"]) == 0
    captured = capsys.readouterr()
    assert captured.err == (
        "lipc: note: 0.5 fps: the greatest common divisor of the stage durations is 2 s, so "
        "each frame lasts 2 s\n"
        "  hint: write '@fps 25' at the top of the script (or use --fps 25) to sample at a "
        "fixed rate\n")
    assert captured.out == f"{out}: 1 frame, 16x12, 0.5 fps, front view\n"
    assert main(["compile", str(script), "-o", str(out), "--size", "16x12", "--quiet"]) == 0
    assert capsys.readouterr() == ("", "")


def test_the_mitalk_grid_and_the_thesis_grid():
    from lipscript.commands import rate_note

    note = rate_note(plan(parse("l u p")))  # table defaults: a 10 ms grid
    assert note.splitlines()[0] == (
        "lipc: note: 100 fps: the greatest common divisor of the stage durations is 1/100 s "
        "(the phoneme table's default durations are on a 10 ms grid)")
    assert rate_note(plan(load_script(SAMPLES / "loop.lips"))) is None  # 10 fps: no note
    assert rate_note(plan(parse("l u p"), fps=30)) is None  # a rate the user chose


# -- 9. golden check: stale control images, stale diff images ----------------------------


def _images_for(count):
    def images_for(script, view, size):
        return [np.full((size[1], size[0], 3), 40 * k, np.uint8) for k in range(count)]

    return images_for


def test_golden_check_fails_when_a_control_image_has_no_keyframe_any_more(tmp_path):
    script = tmp_path / "word.lips"
    golden.update([script], tmp_path, size=(8, 6), images_for=_images_for(3))
    other = golden.update_frames({"other.front.00": np.zeros((6, 8, 3), np.uint8)}, tmp_path)
    with pytest.raises(golden.GoldenMismatch) as failure:  # the script lost a keyframe
        golden.check([script], tmp_path, size=(8, 6), images_for=_images_for(2))
    assert str(failure.value) == (
        "golden frames: 1 of 3 failed\n"
        f"  word.front.02: control image {tmp_path / 'word.front.02.png'} has no frame any more "
        "(the script has fewer keyframes); run 'lipc golden update' to re-record")
    golden.update([script], tmp_path, size=(8, 6), images_for=_images_for(2))
    assert sorted(p.name for p in tmp_path.glob("*.png")) == [
        "other.front.00.png", "word.front.00.png", "word.front.01.png"]
    assert len(golden.check([script], tmp_path, size=(8, 6), images_for=_images_for(2))) == 2
    assert other[0].is_file()  # another script's controls are not this check's business


def test_golden_check_removes_a_stale_diff_image_on_a_pass(tmp_path):
    script = tmp_path / "word.lips"
    golden.update([script], tmp_path, size=(8, 6), images_for=_images_for(2))

    def changed(script, view, size):
        return [np.full((size[1], size[0], 3), 200, np.uint8) for _ in range(2)]

    with pytest.raises(golden.GoldenMismatch):
        golden.check([script], tmp_path, size=(8, 6), images_for=changed)
    assert (tmp_path / "word.front.00.diff.png").is_file()
    golden.check([script], tmp_path, size=(8, 6), images_for=_images_for(2))
    assert not list(tmp_path.glob("*.diff.png"))


# -- 10. --version, FILE help, examples, compile first -----------------------------------


def test_version(capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["--version"])
    assert exit_.value.code == 0
    assert capsys.readouterr().out == f"lipc {lipscript.__version__}\n"


def test_help_lists_compile_first_and_describes_file(lipc):
    parser = build_parser()
    text = parser.format_help()
    commands = [line.split()[0] for line in text.splitlines() if line.startswith("    ")
                and line.split()[0].isalpha()]
    assert commands[0] == "compile"
    assert "--version" in text
    compile_help = lipc("compile", "--help").stdout
    assert "  FILE                  a .lips script\n" in compile_help
    assert compile_help.endswith(
        "examples:\n"
        "  lipc compile samples/loop.lips -o loop.mp4\n"
        "  lipc compile samples/hello.lips -o hello.gif --size 320x240 --view both\n"
        "  lipc compile word.lips -o frames/ --fps 25          (a folder of numbered PNGs)\n"
        "  lipc compile word.lips -o word.webm --crf 40 --interp smooth\n"
        "  lipc compile word.lips -o word.mp4 --quality best    (smoothest edges, slower)\n"
        "  lipc compile word.lips -o word.mp4 --audio word.wav  (with sound: AAC; .webm: Opus)\n")
    for command in ("check", "plan", "frame"):
        assert ".lips script" in lipc(command, "--help").stdout


# -- 11. README: the first command on a system Python that refuses pip (PEP 668) ---------


def test_readme_starts_with_a_virtual_environment():
    text = (ROOT / "README.md").read_text()
    venv = text.index("    python3 -m venv .venv && . .venv/bin/activate\n")
    first = text.index("    pip install . && lipc compile samples/loop.lips -o loop.mp4\n")
    tests = text.index('    pip install ".[test]" && pytest\n')
    assert venv < first < tests


# -- 12. the terminal output lives in the command-line layer -----------------------------


def test_check_and_plan_output_live_with_the_command_line():
    import importlib.util

    assert importlib.util.find_spec("lipscript.language.check") is None
    from lipscript import commands, timeline

    assert callable(commands.check_files) and callable(commands.format_table)
    assert timeline.plosive_stages.__module__ == "lipscript.timeline"
    assert timeline.plosive_split_error.__module__ == "lipscript.timeline"
