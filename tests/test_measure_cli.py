"""``lipc measure``: every frame's lip features and weights, as a table or JSON."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from lipscript.cli import main

ROOT = Path(__file__).resolve().parent.parent


def _run(capsys, *argv):
    status = main(list(argv))
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def test_measure_json_has_the_documented_shape_and_the_solved_features(capsys):
    status, out, _ = _run(capsys, "measure", str(ROOT / "samples" / "loop.lips"), "--json")
    assert status == 0
    report = json.loads(out)
    assert (report["fps"], report["interpolation"]) == (10.0, "linear")
    assert [f["index"] for f in report["frames"]] == list(range(8))
    assert [round(f["time"], 9) for f in report["frames"]] == [k / 10 for k in range(8)]
    assert set(report["frames"][0]) == {"index", "time", "opening", "width", "protrusion",
                                        "head_pitch", "head_yaw", "head_roll", "gaze_yaw",
                                        "gaze_pitch", "brow", "weights"}
    # @head still, @gaze still, @brows off: the thesis's sample keeps its head still.
    assert all(f[k] == 0 for f in report["frames"]
               for k in ("head_pitch", "head_yaw", "head_roll", "gaze_yaw", "gaze_pitch"))
    # The visemes barely touch the brows (a few microns where the FE skin pulls them).
    assert all(abs(f["brow"]) < 1e-3 for f in report["frames"])
    # Frame 5 is the u keyframe (l(0.3) u~(0.2) u ...): exactly ou's solved pose.
    assert main(["solve", "ou", "--json"]) == 0
    solved = json.loads(capsys.readouterr().out)
    frame = report["frames"][5]
    assert frame["weights"]["ou"] == 1.0
    for key in ("opening", "width", "protrusion"):
        assert frame[key] == pytest.approx(solved[key], abs=1e-9)


def test_measure_samples_densely_under_the_speech_model(capsys, tmp_path):
    script = tmp_path / "mama.lips"
    script.write_text("_(0.2) m aa m _(0.2)\n")
    status, out, _ = _run(capsys, "measure", str(script), "--fps", "1000", "--json")
    assert status == 0
    report = json.loads(out)
    assert report["fps"] == 1000.0 and report["interpolation"] == "speech"
    frames = report["frames"]
    # 0.2 + 0.09 (m) + 0.24 (aa) + 0.09 + 0.2 s of hold: 820 frames of 1 ms.
    assert len(frames) == 820
    closure = [f["opening"] for f in frames if 0.200 <= f["time"] < 0.250]
    assert max(closure) <= 0.03
    assert any("lip.y.upper.0" in f["weights"] for f in frames[:1])


def test_measure_table_names_the_strongest_weights(capsys):
    status, out, _ = _run(capsys, "measure", str(ROOT / "samples" / "loop.lips"))
    assert status == 0
    lines = out.splitlines()
    assert lines[0].split() == ["#", "time", "opening", "width", "protrusion", "pitch", "yaw",
                                "roll", "gaze.yaw", "gaze.pitch", "brow", "weights"]
    row = lines[4].split()
    assert row[:10] + row[11:] == ["3", "0.300", "0.751", "4.230", "0.326", "0.000", "0.000",
                                   "0.000", "0.000", "0.000", "ou=0.50", "ll=0.50"]
    assert abs(float(row[10])) < 1e-3  # the brows: where the lips' FE pull leaves them
    assert lines[-1] == "8 frames at 10 fps, linear motion; lengths in cm"


def test_measure_rejects_a_rate_above_1000_as_usage(capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["measure", str(ROOT / "samples" / "loop.lips"), "--fps", "1001"])
    assert exit_.value.code == 2
