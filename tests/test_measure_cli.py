"""``lipc measure``: every frame's lip features, weights and articulation (the jaw, the
tongue's tip, the teeth, the phone under it), as a table or JSON."""

from __future__ import annotations

import json
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
import yaml

import lipscript
from lipscript.cli import main
from lipscript.compiler import measure, prepare

ROOT = Path(__file__).resolve().parent.parent


def _run(capsys, *argv):
    status = main(list(argv))
    captured = capsys.readouterr()
    return status, captured.out, captured.err


@pytest.mark.slow
def test_measure_json_has_the_documented_shape_and_the_solved_features(capsys):
    status, out, _ = _run(capsys, "measure", str(ROOT / "samples" / "loop.lips"), "--json")
    assert status == 0
    report = json.loads(out)
    assert (report["fps"], report["interpolation"]) == (10.0, "linear")
    assert [f["index"] for f in report["frames"]] == list(range(8))
    assert [round(f["time"], 9) for f in report["frames"]] == [k / 10 for k in range(8)]
    # The lip features, the head's, the weights as before (outside tools read them), then
    # the articulation.
    assert list(report["frames"][0]) == ["index", "time", "opening", "width", "protrusion",
                                         "head_pitch", "head_yaw", "head_roll", "gaze_yaw",
                                         "gaze_pitch", "brow", "weights", "jaw", "tongue_tip",
                                         "teeth_visible", "phone", "word", "stress"]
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


@pytest.mark.slow  # seconds: a compile under the speech model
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
    assert lines[0].split() == ["#", "time", "opening", "width", "protrusion", "weights", "jaw",
                                "tip_fwd", "tip_up", "pitch", "yaw", "roll", "gaze.yaw",
                                "gaze.pitch", "brow", "teeth", "phone", "word", "stress"]
    # Frame 3, halfway from l to u: the jaw halfway from ll's 4 degrees to ou's 3.
    row = lines[4].split()
    assert row[:15] + row[16:] == ["3", "0.300", "0.751", "4.230", "0.326", "ou=0.50", "ll=0.50",
                                   "3.50", "-0.617", "-0.289", "0.00", "0.00", "0.00", "0.00",
                                   "0.00", "yes", "u", "-", "-"]
    assert abs(float(row[15])) < 1e-3  # the brows: where the lips' FE pull leaves them
    assert lines[-1] == "8 frames at 10 fps, linear motion; lengths in cm, angles in degrees"
    # The numbers after the weights end under the end of their headers.
    for name in ("jaw", "tip_fwd", "tip_up", "pitch", "yaw", "roll", "gaze.yaw", "gaze.pitch",
                 "brow", "teeth"):
        end = lines[0].index(name) + len(name)
        assert all(line[end - 1] != " " and line[end] == " " for line in lines[1:9])


def test_measure_rejects_a_rate_above_1000_as_usage(capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["measure", str(ROOT / "samples" / "loop.lips"), "--fps", "1001"])
    assert exit_.value.code == 2


# -- the articulation: jaw, tongue tip, teeth, phone ------------------------------------------


def _held(token: str) -> dict:
    """The one frame of ``token``'s pose held (its viseme's solved pose alone)."""
    script = lipscript.parse(f"@interp linear\n{token}(0.5)\n", filename="held.lips")
    return measure(script)["frames"][0]


def _viseme_jaw(name: str) -> float:
    data = yaml.safe_load((ROOT / "visemes" / f"{name}.yaml").read_text())
    return float(data["jaw"]["angle"])


def test_the_jaw_of_a_pose_alone_is_its_viseme_files_angle():
    assert _held("_")["jaw"] == pytest.approx(0.0, abs=1e-9)
    for token, viseme in (("AA", "aa"), ("OW", "oh"), ("f", "FF"), ("th", "TH")):
        frame = _held(token)
        assert frame["weights"][viseme] == 1.0
        assert frame["jaw"] == pytest.approx(_viseme_jaw(viseme), abs=0.05)


def test_the_jaw_is_read_through_explicit_jaw_columns_too(face):
    """A column set with a jaw column: a pure rotation of the mandible reads as its angle,
    and blends as the weighted sum; the speech model's jaw channel (``jaw.sin``,
    ``jaw.cos``: weights sin θ and 1 − cos θ over lips-only columns) reads as θ."""
    from lipscript.motion.jaw_channel import JAW_NAMES, jaw_weights
    from lipscript.motion.measures import ArticulationProbe

    basis = prepare(lipscript.parse("@interp linear\n_(0.5)\n", filename="rest.lips")).motion.basis
    column = np.zeros((basis.node_count, 3))
    column[face.jaw.nodes] = face.jaw.carried_motion(face.skin.vertices, 5.0)
    extended = basis.extended(["jaw.open"], column[None])
    probe = ArticulationProbe(face, extended)
    weights = np.array([extended.one_hot("jaw.open"),
                        0.5 * extended.one_hot("jaw.open") + 0.5 * extended.one_hot("aa")])
    np.testing.assert_allclose(probe.jaw(weights), [5.0, 0.5 * 5.0 + 0.5 * _viseme_jaw("aa")],
                               atol=0.05)
    speech = prepare(lipscript.parse("_(0.5)\n", filename="rest.lips")).motion.basis
    assert set(JAW_NAMES) <= set(speech.names)
    probe = ArticulationProbe(face, speech)
    pair = [speech.index(n) for n in JAW_NAMES]
    rows = np.zeros((3, speech.column_count))
    rows[:, speech.index("aa")] = 1.0  # aa's lips alone turn no jaw
    rows[:, pair] = jaw_weights(np.array([0.0, 7.0, 12.0]))
    np.testing.assert_allclose(probe.jaw(rows), [0.0, 7.0, 12.0], atol=0.05)


def test_the_tongue_tip_at_rest_is_where_docs_face_puts_it(face):
    """docs/face.md: the tip rests 0.35 cm below the lower incisors' edge, against their
    lingual face; that edge stands 0.15 cm above the upper one (overbite), its labial face
    0.33 cm behind the upper's (overjet)."""
    from lipscript.face.parts import mouth_dentition
    from lipscript.face.teeth import OVERBITE, TONGUE_TIP_BELOW_EDGE

    dent = mouth_dentition(face.skin)
    edge = dent.upper.at(np.array([0.0]))[0][0]  # the upper edge's labial point, midline
    expected = dent.tongue_tip() - edge
    forward, up = _held("_")["tongue_tip"]
    assert up == pytest.approx(OVERBITE - TONGUE_TIP_BELOW_EDGE, abs=0.01)  # -0.20 cm
    assert (forward, up) == pytest.approx((expected[2], expected[1]), abs=0.01)
    assert -1.0 < forward < -0.8  # behind the lower incisors, inside the arch


def test_the_tongue_tip_of_th_lies_between_the_incisal_edges(face):
    forward, up = _held("th")["tongue_tip"]
    assert abs(forward) < 0.1  # at the upper incisors' edge, front to back
    # Below the upper edge and above the lower edge, which the jaw's 3.5 degrees dropped.
    from lipscript.face.teeth import OVERBITE

    lower_edge = OVERBITE - face.jaw.opening(_viseme_jaw("TH"))
    assert lower_edge < up < 0.0


def test_teeth_show_through_an_open_mouth_and_not_through_closed_lips():
    assert _held("_")["teeth_visible"] is False
    assert _held("p.start")["teeth_visible"] is False
    assert _held("m")["teeth_visible"] is False
    assert _held("AA")["teeth_visible"] is True
    assert _held("IY")["teeth_visible"] is True


def test_phone_word_and_stress_are_the_keyframes_under_each_frame(tmp_path):
    from lipscript.timeline import Keyframe

    script = tmp_path / "hello.lips"
    script.write_text('@fps 100\n_(0.2) "hello" _(0.2)\n')
    frames = measure(script)["frames"]
    timeline = prepare(script).timeline
    keys = timeline.keyframes
    assert [k.phoneme for k in keys] == ["_", "HH", "AH", "l", "OW", "_"]
    for frame in frames:
        key = max((k for k in keys if k.time <= Fraction(round(frame["time"] * 100), 100)),
                  key=lambda k: k.time)
        assert (frame["phone"], frame["word"]) == (key.phoneme, key.word)
        assert frame["stress"] == getattr(key, "stress", None)
    by_time = {round(f["time"], 2): f for f in frames}
    assert (by_time[0.1]["phone"], by_time[0.1]["word"]) == ("_", None)  # the pause
    assert (by_time[0.2]["phone"], by_time[0.2]["word"]) == ("HH", "hello")  # on its keyframe
    assert (by_time[0.27]["phone"], by_time[0.45]["phone"]) == ("AH", "OW")
    assert (by_time[0.7]["phone"], by_time[0.7]["word"]) == ("_", None)
    if "stress" in getattr(Keyframe, "__dataclass_fields__", {}):
        assert (by_time[0.27]["stress"], by_time[0.45]["stress"]) == (0, 1)  # AH0, OW1
        assert by_time[0.7]["stress"] is None


def test_a_face_without_jaw_or_teeth_measures_nan_and_no_teeth(face):
    import dataclasses

    from lipscript.motion.measures import ArticulationProbe

    basis = prepare(lipscript.parse("_(0.5)\n", filename="rest.lips")).motion.basis
    bare = dataclasses.replace(face, jaw=None, parts=())
    probe = ArticulationProbe(bare, basis)
    weights = np.array([basis.one_hot("aa")])
    assert np.isnan(probe.jaw(weights)).all() and np.isnan(probe.tongue_tip(weights)).all()
    assert probe.teeth_visible(weights).tolist() == [False]


@pytest.mark.slow
def test_teeth_visible_agrees_with_the_teeth_the_renderer_draws():
    """Rendered with and without the crowns (front view, 640x480), a frame whose pixels
    differ shows teeth. Every frame flagged shows some and a frame not flagged shows none
    (the lips' linings hide the crowns behind a slit, docs/face.md "The mouth's inside")."""
    import dataclasses

    from lipscript.motion.measures import ArticulationProbe
    from lipscript.render.renderer import Renderer

    text = ("@fps 10\n_(0.2) HH AH0 L OW1 | W ER1 L D | _(0.2) m AA1 M AH0 | f AY1 v | "
            "TH IH1 NG K | P IY1 P AH0 L _(0.3)\n")
    prepared = prepare(lipscript.parse(text, filename="teeth.lips"))
    motion, face = prepared.motion, prepared.face
    flags = ArticulationProbe(face, motion.basis).teeth_visible(motion.weights)
    bare = dataclasses.replace(face, parts=tuple(p for p in face.parts
                                                 if not p.name.startswith("teeth.")))
    shown = []
    with Renderer(face, size=(640, 480), view="front") as full, \
            Renderer(bare, size=(640, 480), view="front") as toothless:
        full.use_basis(motion.basis)
        toothless.use_basis(motion.basis)
        for weights in motion.weights:
            difference = np.abs(full.render_weights(weights).astype(int)
                                - toothless.render_weights(weights).astype(int)).sum(axis=2)
            shown.append(int((difference > 30).sum()))
    shown = np.array(shown)
    assert flags.sum() >= len(flags) // 2
    assert (shown[flags] > 0).all() and (shown[~flags] == 0).all(), (flags, shown)


def test_the_lip_edges_are_interpolated_row_by_row_as_np_interp_does():
    from lipscript.motion.measures import _edge_at

    rng = np.random.default_rng(7)
    x = np.sort(rng.uniform(-2.5, 2.5, size=(40, 27)), axis=1)
    y = rng.normal(size=(40, 27))
    at = np.linspace(-3.0, 3.0, 61)
    expected = np.array([np.interp(at, a, b, left=np.nan, right=np.nan) for a, b in zip(x, y)])
    ours = _edge_at(x, y, at)
    inside = (at > x[:, :1]) & (at < x[:, -1:])  # the ends themselves may read either way
    np.testing.assert_allclose(ours[inside], expected[inside], rtol=0, atol=1e-12)
    assert np.isnan(ours[(at < x[:, :1]) | (at > x[:, -1:])]).all()
