"""Closures on the sound (issue 23): the acoustic closure finder, and the lips of lipc say's
scripts against the real espeak-ng's sound (closing at the silence before each /p/ and /b/
burst, opening at the burst and at the end of each /m/ murmur); say, sync and text videos
from rest to rest."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

import lipscript
from lipscript.audio import Audio, write_wav
from lipscript.commands import text_script
from lipscript.compiler import plan, prepare, resolve_face, solve
from lipscript.speech.arpabet import Phone
from lipscript.speech.closures import closures, murmurs
from lipscript.speech.synth import Speech, SpokenPhone, synthesize
from lipscript.talk import LEAD_IN, align_script, at_rest, say_script

sys.path.insert(0, str(Path(__file__).parent / "tools"))
from lipsync import (RATES, SENTENCES, VOICES, LipClock, murmur_figures,  # noqa: E402
                     stop_figures, summary)

RATE = 22050



def _noise(seconds: float, level: float, seed: int) -> np.ndarray:
    return level * np.random.default_rng(seed).standard_normal(int(round(seconds * RATE)))


def _speech(parts, phones) -> Speech:
    """A Speech of noise parts ((seconds, level)...) and phones ((symbol or None, start,
    end)...)."""
    samples = np.concatenate([_noise(s, a, k) for k, (s, a) in enumerate(parts)])
    return Speech((np.clip(samples, -1, 1) * 32767).astype(np.int16), RATE, (),
                  tuple(SpokenPhone(None if p is None else Phone(p), "", a, b, 0)
                        for p, a, b in phones), "test", 175)


def test_the_finder_puts_a_closure_on_the_silence_before_the_burst():
    """A vowel, 50 ms of silence, the /p/ event at the burst: the closure is the silence;
    a voiced closure 40 dB down is found the same; /m/'s murmur ends where the level
    rises."""
    speech = _speech([(0.2, 0.3), (0.05, 0.0), (0.1, 0.3), (0.04, 0.003), (0.1, 0.3)],
                     [("AA", 0.0, 0.25), ("P", 0.25, 0.3), ("AA", 0.3, 0.35),
                      ("B", 0.35, 0.4), ("AA", 0.4, 0.49)])
    found = closures(speech)
    assert [c.symbol for c in found] == ["P", "B"]
    assert found[0].onset == pytest.approx(0.2, abs=0.004)
    assert found[0].burst == pytest.approx(0.25, abs=0.004)
    assert found[1].onset == pytest.approx(0.35, abs=0.004)
    assert found[1].burst == pytest.approx(0.39, abs=0.004)
    murmur = _speech([(0.2, 0.3), (0.1, 0.02), (0.1, 0.3)],
                     [("AA", 0.0, 0.2), ("M", 0.2, 0.32), ("AA", 0.32, 0.4)])
    assert [m.end for m in murmurs(murmur)] == [pytest.approx(0.3, abs=0.003)]


def test_a_stop_after_a_pause_has_no_heard_onset():
    speech = _speech([(0.2, 0.0), (0.1, 0.3)], [(None, 0.0, 0.2), ("P", 0.2, 0.25),
                                               ("AA", 0.25, 0.3)])
    found = closures(speech)
    assert len(found) == 1 and found[0].onset is None
    assert found[0].burst == pytest.approx(0.2, abs=0.004)


@pytest.fixture(scope="module")
def face_and_library():
    face = resolve_face()
    return face, solve(face)


def _clock(face_and_library, script) -> LipClock:
    face, library = face_and_library
    return LipClock(prepare(script, face=face, solved=library))


@pytest.mark.slow
def test_lipc_say_closes_on_the_silence_and_opens_at_the_burst(face_and_library, tmp_path):
    """Goals over 12 utterances (3 voices, 120-220 wpm) at 30 fps: closing median within
    ±15 ms of the silence's onset and its 90th percentile ≤ +30 ms; ≥ 85 % closed at the
    silence's midpoint and ≥ 80 % in the frame that shows it; releases within ±20 ms of
    the burst; /m/ opening within ±20 ms of the murmur's end; first and last frames at
    rest."""
    stops, murmur = [], []
    for index, text in enumerate(SENTENCES):
        voice, rate = VOICES[index % 3], RATES[(index // 3) % 3]
        speech = at_rest(synthesize(text, voice, rate))
        clock = _clock(face_and_library, say_script(speech, tmp_path / "s.wav", fps=30).script)
        stops += stop_figures(clock, speech)
        murmur += murmur_figures(clock, speech)
        first, last = clock.end_openings()
        assert first <= 0.03 and last <= 0.03, (text, first, last)
    figures = summary(stops, murmur)
    assert figures["closings"] >= 30 and figures["murmurs"] >= 10, figures
    assert abs(figures["closing_median"]) <= 15, figures
    assert figures["closing_p90"] <= 30, figures
    assert figures["mid_closed"] >= 85 and figures["frame_mid_closed"] >= 80, figures
    assert abs(figures["release_median"]) <= 20 and figures["release_within_20"] >= 90, figures
    assert abs(figures["murmur_median"]) <= 20 and figures["murmur_within_20"] >= 90, figures


@pytest.mark.slow
def test_sync_and_text_videos_start_and_end_at_rest(face_and_library, tmp_path):
    """A recording that speaks from its first millisecond: lipc sync's script starts after
    a lead-in on a padded copy and ends after a lead-out; a lipc text script starts and
    ends at rest."""
    speech = synthesize("Thank you for the maple pie.")
    recording = tmp_path / "thanks.wav"
    write_wav(recording, Audio(speech.samples.astype(np.float32) / 32768, speech.sample_rate))
    talk = align_script(recording, speech.text, fps=30, script_path=tmp_path / "t.lips",
                        rest_sound=tmp_path / "t-rest.wav")
    assert talk.sound == tmp_path / "t-rest.wav" and "@audio t-rest.wav" in talk.text
    clock = _clock(face_and_library, talk.script)
    assert max(clock.end_openings()) <= 0.03
    keyframes = plan(talk.script).keyframes
    assert float(next(k.time for k in keyframes if k.word)) >= LEAD_IN - 0.011
    text, _ = text_script("Thank you for the maple pie.")
    clock = _clock(face_and_library, lipscript.parse(text, filename="<text>"))
    assert max(clock.end_openings()) <= 0.03
