"""Speech in 20 languages (issue 25): lipc say and lipc text --lang for each language's
paragraph with every phone mapped, every bilabial closing as in English, French nasal
vowels never closing the lips, and the front rounded vowels' lips (protruded, narrow)."""

from __future__ import annotations

import sys
import unicodedata
from pathlib import Path

import numpy as np
import pytest

from lipscript.commands import text_script
from lipscript.compiler import measure_frames, prepare, resolve_face, solve
from lipscript.language import parse
from lipscript.speech.synth import synthesize
from lipscript.talk import _closures_on_the_sound, at_rest, say_script

sys.path.insert(0, str(Path(__file__).parent / "tools"))
from lipsync import LipClock, stop_figures, summary  # noqa: E402

LANGUAGES = "en de fr es it pt nl sv pl cs ru tr fi el hi ar cmn ja ko vi".split()
DATA = Path(__file__).resolve().parent / "data" / "languages"
#: How far from a bilabial neighbour a vowel's lips may still be in its closure's ramps, s.
RAMP = 0.02


@pytest.fixture(scope="module")
def face_and_library():
    face = resolve_face()
    return face, solve(face)


def _nasal(label: str) -> bool:
    return "\u0303" in unicodedata.normalize("NFD", label)


@pytest.mark.slow
@pytest.mark.parametrize("lang", LANGUAGES)
def test_say_and_text_speak_the_paragraph_and_the_lips_close_for_every_bilabial(
        lang, face_and_library, tmp_path):
    """The paragraph spoken by the language's voice: every phone mapped (a phone the
    inventory lacks is an error), the script an ordinary one; every /p b m/ closes the lips
    (within 0.3 mm of their rest gap) inside its phone, and at the silence's midpoint of
    >= 85 % of the stops with a heard closure (>= 80 % in the frame showing it), the
    closing within 20 ms of the silence's onset (median), as for English; a nasal vowel
    (French, Portuguese, Polish, Hindi) keeps them open but where a bilabial beside it
    closes them. lipc text --lang reads the same paragraph with 0 unmapped phones."""
    text = (DATA / f"{lang}.txt").read_text(encoding="utf-8")
    speech = at_rest(synthesize(text, lang))
    talk = say_script(speech, tmp_path / "s.wav", fps=30)
    assert parse(talk.text).poses
    face, library = face_and_library
    clock = LipClock(prepare(talk.script, face=face, solved=library))
    rows = _closures_on_the_sound(speech, 30)
    # Every millisecond of each bilabial and of each nasal vowel's inside (short of the
    # ramps into a bilabial beside it), the clock evaluated once over all of them.
    bilabial, nasal = [], []
    for index, (start, end, token, label, _) in enumerate(rows):
        times = np.arange(float(start), float(end), 0.001)
        if token.split(".")[0] in ("P", "B", "M"):
            bilabial.append(((lang, index, label), times))
        if _nasal(label):
            after = rows[index + 1][2].split(".")[0] if index + 1 < len(rows) else "_"
            before = rows[index - 1][2].split(".")[0]
            lo = float(start) + (RAMP if before in ("P", "B", "M") else 0.0)
            hi = float(end) - (RAMP if after in ("P", "B", "M") else 0.0)
            nasal.append(((lang, index, label), times[(times >= lo) & (times < hi)]))
    states = clock.closed_each([times for _, times in bilabial + nasal])
    for (case, _), closed in zip(bilabial, states):
        assert closed.any(), case
    for (case, _), closed in zip(nasal, states[len(bilabial):]):
        assert not closed.any(), case
    stops = stop_figures(clock, speech)
    if len(stops) >= 3:
        figures = summary(stops, [])
        assert figures["mid_closed"] >= 85 and figures["frame_mid_closed"] >= 80, figures
        assert abs(figures["closing_median"]) <= 20, figures
    written, script = text_script(text.replace("\n", " "), lang=lang)
    assert script.poses and parse(written).poses


def _front_rounded_frames(script, label):
    """[(protrusion, width) of each 30 fps frame] per front rounded vowel of ``script``."""
    frames = list(measure_frames(script, fps=30)["frames"])
    runs, current = [], None
    for frame in frames:
        phone = frame["phone"] or ""
        if phone.startswith("/") and any(c in phone for c in "yʏøœ"):
            if current is None or current[0] != (frame["word"], phone):
                current = ((frame["word"], phone), [])
                runs.append(current)
            current[1].append((frame["protrusion"], frame["width"]))
        else:
            current = None
    assert runs, label
    return runs


@pytest.mark.slow
def test_front_rounded_vowels_protrude_with_the_width_of_u(tmp_path):
    """/y/ in "Une lune sur le mur." (fr) and /yː ʏ/ in "Über grüne Brücken." (de), spoken
    by lipc say: in some 30 fps frame of each such vowel the lips protrude >= 0.5 cm with
    the mouth no wider than /u/'s (a held UW, measured alike) + 0.2 cm."""
    held = list(measure_frames(parse("@fps 30\n_(0.3) UW(0.4) _(0.3)\n"), fps=30)["frames"])
    u_width = max((f for f in held if f["phone"] == "UW"), key=lambda f: f["protrusion"])["width"]
    for text, voice in (("Une lune sur le mur.", "fr"), ("Über grüne Brücken.", "de")):
        script = say_script(at_rest(synthesize(text, voice)), tmp_path / "s.wav", fps=30).script
        runs = _front_rounded_frames(script, text)
        assert len(runs) == (4 if voice == "fr" else 3), runs   # each such vowel
        for key, frames in runs:
            assert any(p >= 0.5 and w <= u_width + 0.2 for p, w in frames), (key, frames, u_width)


@pytest.mark.slow
def test_lipc_say_in_french_makes_a_video_that_plays(tmp_path, lipc):
    from lipscript.video import probe_video

    out, lips = tmp_path / "lune.mp4", tmp_path / "lune.lips"
    result = lipc("say", "Une lune sur le mur.", "--voice", "fr", "-o", out, "--lips", lips,
                  "--size", "64x48", "--quality", "draft")
    assert result.returncode == 0, result.stderr
    assert '"mur": M.start' in lips.read_text(encoding="utf-8") and "/ʁ/" in \
        lips.read_text(encoding="utf-8")
    assert probe_video(out).frame_count > 30


def test_text_a_voice_cannot_read_is_one_error_naming_the_word_and_the_voice(capsys):
    from lipscript.cli import main

    assert main(["say", "こんにちは 世界", "-o", "x.mp4"]) == 1
    assert capsys.readouterr().err == (
        "error: the voice 'en-us' cannot read 'こんにちは' (Japanese kana)\n"
        "  hint: the ja voice reads it: --voice ja (in a script, @lang ja)\n")


def test_a_script_word_its_language_cannot_read_is_one_error():
    from lipscript.errors import ScriptError

    with pytest.raises(ScriptError) as caught:
        parse('"hello こんにちは 世界"\n')
    assert len(caught.value.diagnostics) == 1
    assert str(caught.value) == (
        "<string>:1:8: error: 'こんにちは' is written in Japanese kana, which the script's "
        "language (en) cannot read\n\"hello こんにちは 世界\"\n       ^~~~~\n"
        "  hint: write @lang ja at the top of the script to read its words as ja "
        "(lipc say --voice ja speaks them)")


def test_lang_words_are_espeaks_phones_and_an_ipa_pron_pins_one():
    script = parse('@lang fr\n@pron bonjour = /bɔ̃ˈʒuʁ/\n"bonjour la lune"\n')
    by_word = {}
    for pose in script.poses:
        by_word.setdefault(pose.word, []).append(pose.symbol)
    assert by_word["bonjour"] == ["B", "B", "AO", "ZH", "UW1", "/ʁ/"]   # B: closure, release
    assert by_word["lune"] == ["L", "/ˈy/", "N"]
    with pytest.raises(Exception, match="is not a language code"):
        parse('@lang 12\n"la lune"\n')


@pytest.mark.slow
def test_every_espeak_voice_of_the_twenty_languages_speaks_with_every_phone_mapped():
    """Each of espeak-ng's voices for the 20 languages (fr-be, pt-br, vi-vn-x-south, ...)
    speaks its language's first sentence; a phone the inventory lacks would be an error."""
    from lipscript.speech.ipa import language_of
    from lipscript.speech.synth import synthesizer

    engine = synthesizer()
    voices = [v for v in engine.voices() if language_of(v) in LANGUAGES]
    assert len(voices) >= 20
    for voice in voices:
        text = (DATA / f"{language_of(voice)}.txt").read_text(encoding="utf-8")
        speech = engine.synthesize(text.split(".")[0].split("。")[0].split("।")[0], voice)
        assert any(p.phone is not None for p in speech.phones), voice
