"""The speech model (`@interp speech`): the measured goals of docs/motion.md, on sentences at
24, 25 and 30 fps, sampled every millisecond where a goal says so."""

from __future__ import annotations


import numpy as np
import pytest

import lipscript
from lipscript.compiler import Prepared, plan, resolve_face, solve
from lipscript.motion import pose
from lipscript.motion.evaluation import (REFERENCE_SENTENCES, Evaluation, rounding_lead,
                                         width_at_middle)
from lipscript.motion.speech import activation, covering_frames, load_parameters

SENTENCES = REFERENCE_SENTENCES


@pytest.fixture(scope="module")
def face_and_library():
    """(the compiler's default face, its solved library); not conftest's ``solved``, which
    is the library alone."""
    face = resolve_face()
    return face, solve(face)


def prepared(face_and_library, text, fps=30, interpolation="speech", parameters=None):
    face, library = face_and_library
    script = lipscript.parse(f"@fps {fps}\n{text}\n", filename="<test>")
    timeline = plan(script)
    return Prepared(script, timeline, face, library,
                    pose(timeline, library, interpolation, parameters))


@pytest.fixture(scope="module")
def evaluations(face_and_library):
    return {(name, fps): Evaluation(prepared(face_and_library, text, fps))
            for name, text in SENTENCES.items() for fps in (24, 25, 30)}


CASES = [(name, fps) for name in SENTENCES for fps in (24, 25, 30)]


@pytest.mark.parametrize("case", [c for c in CASES if c[0] != "hello world"],
                         ids=lambda c: f"{c[0]}@{c[1]}")
def test_every_bilabial_closes_in_a_frame_and_stays_closed(evaluations, case):
    closures = evaluations[case].closures()
    assert closures, "the sentence has bilabials"
    for check in closures:
        assert check.values["frame_opening"] <= 0.03, check
        assert check.values["closed_share"] >= 0.8, check


@pytest.mark.parametrize("case", [c for c in CASES if c[0] in ("five brave men moved off",
                                                               "fast bilabials")],
                         ids=lambda c: f"{c[0]}@{c[1]}")
def test_every_labiodental_touches_the_upper_incisors(evaluations, case):
    contacts = evaluations[case].contacts()
    assert contacts
    for check in contacts:
        assert check.values["frame_distance"] <= 0.05, check


@pytest.mark.parametrize("case", CASES, ids=lambda c: f"{c[0]}@{c[1]}")
def test_open_vowels_still_open(evaluations, case):
    for check in evaluations[case].open_vowels():
        assert check.values["frame_share"] >= 0.7, check


@pytest.mark.parametrize("case", CASES, ids=lambda c: f"{c[0]}@{c[1]}")
def test_motion_is_smooth_and_within_human_speeds(evaluations, case):
    figures = evaluations[case].smoothness()
    if case[0] != "fast bilabials":  # its 30-40 ms phones are exempt from the speed goal
        assert figures["peak_speed"] <= 30.0, figures
    # Peak over median frame-to-frame motion: reduced syllables (a schwa) move little by
    # design, which lowers the median of a sentence that alternates them with open
    # stressed vowels ("mama papa": 5.8; 2.7 when the schwa opened like /a/); the peak
    # speed above bounds the fast frames themselves.
    assert figures["motion_ratio"] <= 6.0, figures
    # C¹: velocities 0.1 ms apart differ by at most 1 cm/s anywhere (a velocity jump would
    # show whole; a 0.3 cm release in 40 ms has accelerations of ~1100 cm/s², 0.1 cm/s here).
    assert figures["velocity_step"] <= 1.0, figures


def test_linear_keyframes_glide_with_velocity_jumps(face_and_library):
    """The same measures tell eq. 24 apart: its velocity jumps at every keyframe."""
    linear = Evaluation(prepared(face_and_library, SENTENCES["mama papa"], 30,
                                 "linear")).smoothness()
    assert linear["velocity_step"] > 10.0


@pytest.mark.parametrize("consonant", ["T", "S"])
def test_a_consonant_takes_the_shape_of_the_vowel_after_it(face_and_library, consonant):
    spread = width_at_middle(prepared(face_and_library, f"_(0.3) {consonant} IY1 _(0.3)"), 1)
    rounded = width_at_middle(prepared(face_and_library, f"_(0.3) {consonant} UW1 _(0.3)"), 1)
    assert spread - rounded >= 0.3
    # Under eq. 24 the consonant's own keyframe is one pose whatever follows it.
    linear = [prepared(face_and_library, f"_(0.3) {consonant} {v} _(0.3)",
                       interpolation="linear")
              for v in ("IY1", "UW1")]
    at_keyframe = [p.motion.positions_at([p.timeline.keyframes[1].time])[0] for p in linear]
    assert np.array_equal(*at_keyframe)


def test_rounding_starts_100_ms_before_a_rounded_vowel_after_two_consonants(face_and_library):
    # "stew": s (110 ms) t (80 ms) uw.
    lead = rounding_lead(prepared(face_and_library, "_(0.3) S T UW1 _(0.3)"), 3)
    assert lead >= 0.1


def test_long_vowels_hold_their_target(face_and_library):
    evaluation = Evaluation(prepared(face_and_library, "_(0.3) M UW1(0.5) AA1(0.5) M _(0.3)"))
    holds = evaluation.holds()
    assert [h.token for h in holds] == ["UW1(0.5)", "AA1(0.5)"]
    for check in holds:
        assert check.values["deviation"] <= 0.05, check


def test_leading_and_trailing_pauses_hold_the_rest_pose_exactly(face_and_library):
    evaluation = Evaluation(prepared(face_and_library, "_(0.5) M AA1 UW1 _(0.5)"))
    held = evaluation.rest_held()
    # Exactly the rest pose until the first phone's anticipation (0.10 s for PP) begins,
    # and again after the last one's carry-over (0.12 s for ou) ends.
    assert held["leading"] == pytest.approx(0.4, abs=0.0011)
    assert held["trailing"] == pytest.approx(0.38, abs=0.0011)


def test_a_closure_shorter_than_a_frame_is_widened_to_a_frame():
    start, end = covering_frames(np.array([0.305, 0.40]), np.array([0.325, 0.45]), 24)
    # 0.305-0.325 holds no 1/24 s frame; the nearer one is 8/24 = 0.3333 (after it:
    # 8.3 ms away, against 13.3 ms to 7/24).
    assert start[0] == 0.305 and end[0] == pytest.approx(8 / 24)
    assert (start[1], end[1]) == (0.40, 0.45)  # 0.416667 lies inside already


def test_activation_is_one_inside_and_ramps_smoothly_outside():
    times = np.array([0.0, 0.05, 0.1, 0.2, 0.3, 0.325, 0.35, 0.5])
    level = activation(times, np.array([0.1]), np.array([0.3]), (0.1, 0.05))
    assert level == pytest.approx([0.0, 0.5, 1.0, 1.0, 1.0, 0.5, 0.0, 0.0], abs=1e-12)


def test_a_minute_of_speech_has_a_weight_row_per_frame(face_and_library):
    # Its cost (goal < 0.5 s) is printed by benchmarks/motion.py, against the linear model's
    # in the same run; a timed test would fail on a loaded machine, not on slow code.
    words = " | ".join(["HH AH0 L OW1", "W ER1 L D", "M AA1 M AH0", "F AY1 V"] * 32)
    face, library = face_and_library
    script = lipscript.parse(f"@fps 30\n_(0.2) {words} _(0.2)\n", filename="<minute>")
    timeline = plan(script)
    assert 55 <= float(timeline.duration) <= 75
    motion = pose(timeline, library, "speech")
    assert motion.weights.shape == (timeline.frame_count, len(motion.names))
    assert np.isfinite(motion.weights).all()


def test_the_weights_blend_the_library_and_sum_to_one(face_and_library):
    motion = prepared(face_and_library, SENTENCES["hello world"]).motion
    library = motion.weights[:, : motion.names.index("jaw.sin")]
    np.testing.assert_allclose(library.sum(axis=1), 1.0, rtol=0, atol=1e-12)
    assert (library >= -1e-12).all()


def test_a_bad_parameter_file_names_the_file_and_key(tmp_path):
    path = tmp_path / "coarticulation.yaml"
    path.write_text("defaults: {magnitude: 1, anticipation: 0.1, carryover: 0.1}\nhold: 0.03\n"
                    "classes:\n  aa: {magnitude: -1}\nconstraints: {}\n")
    with pytest.raises(lipscript.errors.VisemeError) as error:
        load_parameters(path)
    assert str(error.value) == (f"{path}:4:19: error: classes.aa.magnitude: must be a positive "
                                "number, got -1")


def test_the_upper_lip_never_passes_below_the_lower(face_and_library):
    # No library pose crosses (the face's contact correction, docs/face.md), so neither do
    # their blends (a pair's gap is linear in the weights); the speech model's no-crossing
    # correction must keep it so through its closure and contact corrections too.
    text = "_(0.3) L OW1 | HH OW1(0.5) _(0.3)"
    linear = Evaluation(prepared(face_and_library, text, 30, "linear"))
    speech = Evaluation(prepared(face_and_library, text, 30, "speech"))
    seconds = np.arange(0.0, 1.5, 0.001)
    assert linear.probe.gaps(linear.motion.weights_at(seconds)).min() >= -0.002
    # The rounded corner's width, 0.05 mm (the blend of the corrections adds < 0.1 µm).
    assert speech.probe.gaps(speech.motion.weights_at(seconds)).min() >= -0.005 - 1e-5


def test_lip_corrections_leave_the_chin_where_the_jaw_put_it(face_and_library):
    from lipscript.motion.constraints import lip_basis

    face, _ = face_and_library
    pairs, names, columns = lip_basis(face)
    count = len(pairs)
    # Every lip column is zero on the skin the jaw carries (the chin block and the rim).
    assert np.abs(columns[:, face.jaw.nodes]).max() == 0.0
    # A 1 cm closure (every upper node 0.5 cm down, every lower one 0.5 cm up): the
    # controlled coordinates move exactly, the mentolabial sulcus above the chin block
    # by under 0.05 cm (0.22 cm when only the inner-lip coordinates were held).
    closing = np.zeros(3 * count)
    closing[0:2 * count:2], closing[1:2 * count:2] = -0.5, 0.5
    moved = np.einsum("j,jnc->nc", closing, columns)
    np.testing.assert_allclose(moved[pairs[:, 0], 1], -0.5, atol=1e-9)
    np.testing.assert_allclose(moved[pairs[:, 1], 1], 0.5, atol=1e-9)
    assert np.linalg.norm(moved[face.skin.landmarks["chin.0"]]) < 0.05


#: Sentences whose tongue passes the teeth: th/dh, l and f/v next to open vowels.
CONTACT_SENTENCES = ('"Dr. Smith said"', '"the thin theft"', '"with the lather"',
                     '"Thanks. Think of this thing."')


@pytest.fixture(scope="module")
def contacts(face_and_library):
    from lipscript.face.contact import Contacts

    return Contacts(face_and_library[0])


@pytest.mark.parametrize("text", CONTACT_SENTENCES + tuple(SENTENCES.values()),
                         ids=lambda t: t.strip('"').split("\n")[-1][:24])
def test_no_frame_interpenetrates_at_30_fps(face_and_library, contacts, text):
    motion = prepared(face_and_library, text, 30).motion
    worst = {}
    for positions in motion.positions():
        for pair, depth in contacts.penetration(positions).items():
            worst[pair] = max(worst.get(pair, 0.0), depth)
    assert max(worst.values()) <= 0.02, worst


def test_the_tongue_is_pushed_out_of_the_teeth_only_where_it_touches(face_and_library, contacts):
    # "Thanks. Think": from the pause's closed jaw the tongue targets bring the tip toward
    # the upper incisal edge through the lower incisors' lingual face (0.6 mm deep without
    # the contact); the contact's tongue columns push it out, and leave every frame in
    # which it is clear of the teeth exactly as the blend and the targets put it.
    motion = prepared(face_and_library, '"Thanks. Think of this thing."', 30).motion
    tongue = [j for j, name in enumerate(motion.names)
              if name.startswith("tongue.") and not name.startswith("tongue.target.")]
    assert tongue, "the speech basis has tongue columns"
    blend = motion.weights.copy()
    blend[:, tongue] = 0.0
    before = [contacts.penetration(p)["tongue-teeth"] for p in motion.basis.positions(blend)]
    after = [contacts.penetration(p)["tongue-teeth"] for p in motion.positions()]
    assert max(before) > 0.025 and max(after) == 0.0
    pushed = np.abs(motion.weights[:, tongue]).max(axis=1) > 0
    assert pushed[int(np.argmax(before))]
    assert 0 < pushed.sum() < len(pushed) // 2


def test_the_tongue_correction_is_continuous(face_and_library):
    # Sampled every millisecond through "thanks" (a pause to th, 0.29 cm of correction at
    # most), no tongue node moves more than 0.05 cm between samples (50 cm/s).
    motion = prepared(face_and_library, '"Thanks. Think of this thing."', 30).motion
    face = face_and_library[0]
    seconds = np.arange(0.0, 0.6, 0.001)
    tongue = motion.positions_at(seconds)[:, face.skin.node_count:]
    assert np.linalg.norm(np.diff(tongue, axis=0), axis=2).max() < 0.05
