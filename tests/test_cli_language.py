"""``lipc check`` and ``lipc plan``: output, exit status, no tracebacks."""

import json
from pathlib import Path

import pytest

from lipscript.cli import main

SAMPLES = Path(__file__).resolve().parent.parent / "samples"


@pytest.fixture
def script(tmp_path):
    def write(text: str, name: str = "s.lips", raw: bytes | None = None) -> str:
        path = tmp_path / name
        path.write_bytes(raw if raw is not None else text.encode("utf-8"))
        return str(path)

    return write


def test_check_clean_files(capsys):
    files = [str(SAMPLES / "lip.lips"), str(SAMPLES / "loop.lips")]
    assert main(["check", *files]) == 0
    captured = capsys.readouterr()
    assert captured.out == "".join(f"{f}: ok\n" for f in files)
    assert captured.err == ""


def test_check_reports_every_file_and_fails_if_any_has_errors(capsys, script):
    good = script("a e", "good.lips")
    bad = script("a qq e(0)\n", "bad.lips")
    assert main(["check", bad, good]) == 1
    captured = capsys.readouterr()
    assert captured.out == f"{good}: ok\n"
    assert captured.err == (
        f"{bad}:1:3: error: unknown phoneme 'qq'\n"
        "a qq e(0)\n"
        "  ^~\n"
        f"{bad}:1:7: error: zero duration '0'\n"
        "a qq e(0)\n"
        "      ^~~\n"
        "  hint: a duration is a positive number of seconds, (0.3), or of milliseconds, "
        "(300ms)\n"
        f"{bad}: 2 errors\n"
    )


@pytest.mark.parametrize(
    "text, raw, message",
    [
        ("", None, "error: empty script: there are no poses"),
        (None, b"a \xff e", ":1:3: error: the file is not UTF-8 text (byte 0xff at offset 2)"),
    ],
)
def test_check_bad_files(capsys, script, text, raw, message):
    path = script(text or "", raw=raw)
    assert main(["check", path]) == 1
    assert message in capsys.readouterr().err


def test_check_missing_file(capsys, tmp_path):
    missing = tmp_path / "nope.lips"
    assert main(["check", str(missing)]) == 1
    assert capsys.readouterr().err == (
        f"{missing}: error: cannot read the file: No such file or directory\n{missing}: 1 error\n"
    )


def test_plan_table(capsys):
    assert main(["plan", str(SAMPLES / "loop.lips")]) == 0
    assert capsys.readouterr().out == (
        "#  keyframe  state       viseme  word  time  duration  span  inserted\n"
        "1  l(0.3)    -           ll      -        0       0.3     3         2\n"
        "2  u~(0.2)   transition  ou      -      0.3       0.2     2         1\n"
        "3  u         -           ou      -      0.5       0.1     1         0\n"
        "4  p.start   start       PP      -      0.6       0.1     1         0\n"
        "5  p.end     end         PP      -      0.7         -     -         -\n"
        "\n"
        "frame period 1/10 s (10 fps), 8 frames, duration 0.7 s\n"
    )


def test_plan_json(capsys, script):
    path = script("l(1.0) i(0.3) p.start(0.5) p.end")
    assert main(["plan", path, "--json"]) == 0
    document = json.loads(capsys.readouterr().out)
    assert document["frame_period"] == "1/10"
    assert (document["fps"], document["frame_count"], document["duration"]) == (10.0, 19, 1.8)
    assert [k["span"] for k in document["keyframes"]] == [10, 3, 5, None]
    assert [k["inserted"] for k in document["keyframes"]] == [9, 2, 4, None]


def test_plan_fixed_rate(capsys, script):
    path = script("l(1.0) i(0.3) p.start(0.5) p.end")
    assert main(["plan", path, "--json", "--fps", "24"]) == 0
    document = json.loads(capsys.readouterr().out)
    assert (document["frame_period"], document["fps"], document["frame_count"]) == (None, 24.0, 44)
    assert main(["plan", path, "--fps", "24"]) == 0
    assert capsys.readouterr().out.endswith(
        "fixed rate 24 fps, 44 frames, duration 1.8 s\n")


def test_plan_errors_exit_1_without_a_traceback(script, lipc):
    path = script("l(0.3) a(0.013) e")
    result = lipc("plan", path)
    assert result.returncode == 1
    assert result.stdout == ""
    assert result.stderr.startswith(
        f"{path}:1:8: error: the frame period would be 0.001 s (1000 fps), faster than 120 fps\n")
    assert "Traceback" not in result.stderr
    result = lipc("plan", path, "--fps", "0")
    assert result.returncode == 2  # a bad option value is a usage error
    assert result.stderr.endswith("lipc plan: error: argument --fps: invalid frame rate 0: it "
                                  "must be above 0 and at most 1000 frames per second\n")
