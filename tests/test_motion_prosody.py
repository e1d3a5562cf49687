"""The speech model's jaw channel and prosody (docs/motion.md "Jaw and lips"): measured on
sentences at 165 wpm (the issue's and ours, lipscript.motion.prosody_evaluation), 30 fps.
The tests that pose speech are slow: a session's first speech pose solves the lip and
tongue columns (about 20 s on a fresh cache)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import lipscript
from lipscript.compiler import Prepared, plan, resolve_face, solve
from lipscript.errors import VisemeError
from lipscript.motion import pose
from lipscript.motion.basis import library_basis
from lipscript.motion.jaw_channel import JAW_NAMES, JawSplit, jaw_angles, jaw_weights
from lipscript.motion.prosody import syllable_stress
from lipscript.motion.prosody_evaluation import (ALVEOLARS, SENTENCES, SIBILANTS,
                                                 ProsodyEvaluation, isolated_shapes,
                                                 sentence_script)
from lipscript.motion.speech import load_parameters


@pytest.fixture(scope="module")
def face_and_library():
    face = resolve_face()
    return face, solve(face)


def prepared(face_and_library, source, parameters=None):
    face, library = face_and_library
    script = lipscript.parse(source, filename="<test>")
    timeline = plan(script)
    return Prepared(script, timeline, face, library,
                    pose(timeline, library, "speech", parameters))


@pytest.fixture(scope="module")
def evaluations(face_and_library):
    return {name: ProsodyEvaluation(prepared(face_and_library, sentence_script(text)))
            for name, text in SENTENCES.items()}


@pytest.fixture(scope="module")
def isolated(face_and_library):
    face, library = face_and_library
    return isolated_shapes(face, library_basis(library))


def test_the_jaw_columns_rebuild_every_library_pose_exactly(face_and_library):
    face, library = face_and_library
    basis = library_basis(library)
    split = JawSplit(face, basis)
    assert split.basis.names[-2:] == JAW_NAMES
    own = split.own_weights(np.eye(basis.column_count))
    np.testing.assert_allclose(split.basis.displacements(own), basis.columns, rtol=0, atol=1e-12)
    # Each pose's jaw, read back from its carried skin, is the viseme file's angle.
    assert split.angles[basis.index("aa")] == pytest.approx(7.0, abs=1e-9)
    assert split.angles[basis.index("sil")] == 0.0


@pytest.mark.parametrize("angle", [1.0, 4.0, 11.0])
def test_the_jaw_columns_turn_the_carried_skin_rigidly_at_any_angle(face_and_library, angle):
    face, library = face_and_library
    split = JawSplit(face, library_basis(library))
    weights = np.zeros(split.basis.column_count)
    weights[-2:] = jaw_weights([angle])[0]
    moved = split.basis.displacements(weights)[0]
    jaw = face.jaw
    skin = np.asarray(face.skin.vertices)
    np.testing.assert_allclose(moved[jaw.nodes], jaw.carried_motion(skin, angle), atol=1e-9)
    assert jaw.angle_of(moved[:face.skin.node_count]) == pytest.approx(angle, abs=1e-9)
    assert jaw_angles(weights[-2:])[0] == pytest.approx(angle, abs=1e-12)
    # The lips-only columns carry no jaw: a frame's jaw is its jaw columns' alone.
    lips_only = np.zeros(split.basis.column_count)
    lips_only[split.basis.index("aa")] = 1.0
    assert jaw.angle_of(split.basis.displacements(lips_only)[0][:face.skin.node_count]) == \
        pytest.approx(0.0, abs=1e-9)


def test_stress_rides_the_timeline_and_reaches_consonants_through_their_syllable():
    timeline = plan(lipscript.parse('"the station" AA1 aa\n', filename="<t>"))
    keys = timeline.keyframes
    assert [(k.token, k.stress) for k in keys] == [
        ("DH", None), ("AH0", 0), ("S", None), ("T", None), ("EY1", 1), ("SH", None),
        ("AH0", 0), ("N", None), ("AA1", 1), ("aa", None)]
    # s t take the stressed EY1 (the nearest vowel of their word), sh the -tion (a tie: the
    # following vowel, an onset).
    assert syllable_stress(keys) == [0, 0, 1, 1, 1, 0, 0, 0, 1, None]


@pytest.mark.slow
def test_unstressed_vowels_open_less_than_stressed_ones(evaluations):
    for name, evaluation in evaluations.items():
        peaks = evaluation.vowel_peaks()
        primary = [p.values["opening"] for p in peaks if p.stress == 1]
        unstressed = [p.values["opening"] for p in peaks if p.stress == 0]
        assert np.median(unstressed) <= 0.75 * np.median(primary), name
        for p in peaks:
            if p.stress == 0 and p.phoneme in ("AH", "AX", "ER", "IH"):
                assert p.values["opening"] <= 0.9, (name, p)
            if p.stress == 1 and p.phoneme in ("AA", "AE"):
                assert p.values["opening"] >= 1.3, (name, p)


@pytest.mark.slow  # a speech pose: the lip and tongue columns' first solve
def test_the_issue_sentence_reduces_its_schwas(face_and_library):
    """"Put it on the table, then go back to the station.": the schwas of "the", "-ble" and
    "-tion" opened 1.32-1.48 cm under one weighting, more than "TAble" (0.89)."""
    evaluation = ProsodyEvaluation(prepared(face_and_library, sentence_script(SENTENCES["table"])))
    peaks = evaluation.vowel_peaks()
    schwas = [p.values["opening"] for p in peaks if p.stress == 0]
    stressed_a = [p.values["opening"] for p in peaks if p.phoneme in ("AA", "AE")]
    assert len(schwas) == 4 and max(schwas) <= 0.6
    assert min(stressed_a) >= 1.3
    sibilants = evaluation.consonants(SIBILANTS)
    assert [s.phoneme for s in sibilants] == ["s", "sh"]
    for s in sibilants:
        assert s.values["opening"] <= 0.6 and s.values["jaw"] <= 3.0, s


@pytest.mark.slow
def test_sibilants_and_alveolars_nearly_close_the_teeth(evaluations):
    sibilants = [s for e in evaluations.values() for s in e.consonants(SIBILANTS)]
    within = [s.values["opening"] <= 0.6 and s.values["jaw"] <= 3.0 for s in sibilants]
    assert len(sibilants) >= 25 and np.mean(within) >= 0.9
    for name, evaluation in evaluations.items():
        for t in evaluation.consonants(ALVEOLARS):
            assert t.values["opening"] <= 0.8, (name, t)


@pytest.mark.slow
def test_rounding_reaches_its_target_in_stressed_syllables(evaluations, isolated):
    checked = 0
    for name, evaluation in evaluations.items():
        for r in evaluation.rounding(isolated):
            assert r.values["protrusion_share"] >= 0.75, (name, r)
            assert r.values["width_share"] <= 1.25, (name, r)
            checked += 1
    assert checked >= 10


@pytest.mark.slow  # a speech pose: the lip and tongue columns' first solve
def test_closures_after_open_vowels_let_the_jaw_rise(face_and_library):
    """Under one weighting the closures of this sentence held the jaw at up to 4.2 degrees
    (after "map"'s /ae/); the p pose alone is 2."""
    evaluation = ProsodyEvaluation(prepared(face_and_library,
                                            sentence_script("Bob picked a map back at camp.")))
    angles = []
    for k in evaluation.keyframes:
        if k.state == "start":
            middle = float(k.time) + 0.5 * float(k.duration)
            angles.append(evaluation.jaw_angles(evaluation.motion.weights_at([middle]))[0])
    assert len(angles) == 8 and max(angles) <= 3.3, angles


@pytest.mark.slow  # a speech pose: the lip and tongue columns' first solve
def test_a_vowel_written_stressed_or_without_a_digit_takes_its_full_target(face_and_library):
    openings = {}
    for vowel in ("AH0", "AH1", "AH"):
        evaluation = ProsodyEvaluation(prepared(face_and_library,
                                                f"@fps 30\n_(0.3) {vowel}(0.14) _(0.3)\n"))
        start = 0.3
        weights = evaluation.motion.weights_at(list(np.linspace(start, start + 0.14, 15)))
        openings[vowel] = float(evaluation.probe.shapes(weights)["opening"].max())
    assert openings["AH0"] < 0.6 * openings["AH1"]
    assert openings["AH"] == pytest.approx(openings["AH1"], rel=0.2)


@pytest.mark.slow  # a speech pose: the lip and tongue columns' first solve
def test_without_a_jaw_section_the_model_is_one_weighting(face_and_library):
    parameters = dataclasses.replace(load_parameters(), jaw=None, prosody=None)
    motion = prepared(face_and_library, "@fps 30\n_(0.3) M AA1 M AH0 _(0.3)\n", parameters).motion
    assert "jaw.sin" not in motion.names
    library = motion.weights[:, : motion.names.index("lip.y.upper.0")]
    np.testing.assert_allclose(library.sum(axis=1), 1.0, rtol=0, atol=1e-12)


def test_a_bad_prosody_value_names_the_file_and_key(tmp_path):
    from lipscript.resources import visemes_dir

    text = (visemes_dir() / "coarticulation.yaml").read_text()
    path = tmp_path / "coarticulation.yaml"
    path.write_text(text.replace("reduced: {phonemes: [AH, AX, ER, IH], jaw: 1.0, lips: 0.35}",
                                 "reduced: {phonemes: [AH, AX, ER, IH], jaw: 1.0, lips: 1.5}"))
    with pytest.raises(VisemeError, match=r"coarticulation\.yaml:\d+:\d+: error: "
                                          r"prosody\.reduced\.lips: must be at most 1, got 1\.5"):
        load_parameters(path)
    path.write_text(text.replace("CH: {magnitude: 6.0, anticipation: 0.07, carryover: 0.06, "
                                 "angle: 1.0}", "CH: {magnitude: 6.0, angle: 45}"))
    with pytest.raises(VisemeError, match=r"jaw\.classes\.CH\.angle: must be a number of "
                                          r"degrees from 0 to 30"):
        load_parameters(path)
