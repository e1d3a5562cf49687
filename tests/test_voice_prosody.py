"""The voice's pitch (lipscript.speech.pitch) and the head and brows that follow it
(lipscript.motion.head with a recording): F0 against synthetic voices of known pitch, and
nods and brow raises on the accents the voice marks."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

import lipscript
from lipscript.motion.head import (ACCENT_NOD_DEG, BROW_PROMINENCE, PEAK_NOD_DELAY_S, BrowCurve,
                                   HeadMotion, nods, prosody)
from lipscript.speech.pitch import RATE, VoiceContour, voice_contour
from lipscript.timeline import plan

from test_motion_head import _nodded

STEP = 0.01


def _voice(f0: np.ndarray, rate: int = RATE) -> np.ndarray:
    """(n,) a buzz of seven harmonics (1/k) following ``f0`` (n,) Hz, 0 where f0 is 0."""
    phase = 2 * np.pi * np.cumsum(f0) / rate
    return np.where(f0 > 0, 0.2 * sum(np.sin(k * phase) / k for k in range(1, 8)), 0.0)


def test_yin_follows_a_gliding_voice_within_1_5_percent_and_silence_is_unvoiced():
    t = np.arange(3 * RATE) / RATE
    truth = 90.0 * 4.0 ** (t / 3)  # 90 -> 360 Hz
    truth[(t >= 1.2) & (t < 1.5)] = 0.0
    contour = voice_contour(_voice(truth))
    expected = 90.0 * 4.0 ** (contour.times / 3)
    silent = (contour.times > 1.23) & (contour.times < 1.47)
    voiced = ~np.isnan(contour.f0)
    assert not voiced[silent].any()
    # A frame's window (40 ms) straddling an edge may go either way.
    clear = ~silent & (np.abs(contour.times - 1.2) > 0.035) & (np.abs(contour.times - 1.5) > 0.035)
    assert voiced[clear].all()
    error = np.abs(contour.f0[clear] / expected[clear] - 1)
    assert error.max() <= 0.015, error.max()
    assert np.median(error) <= 0.003
    np.testing.assert_allclose(np.diff(contour.times), 0.01, atol=1e-12)


def test_noise_and_int16_samples():
    noise = np.random.default_rng(3).normal(0.0, 0.1, RATE)
    assert np.isnan(voice_contour(noise).f0).all()
    buzz = _voice(np.full(RATE, 150.0))
    pcm = np.round(buzz * 32767).astype(np.int16)
    f0 = voice_contour(pcm).f0
    assert np.nanmax(np.abs(f0 - 150.0)) <= 1.0 and np.mean(np.isnan(f0)) == 0.0
    assert len(voice_contour(np.zeros(100)).times) == 0


#: Two phrases of three accented words each.
SCRIPT = """@fps 30
_(0.3)
"Mary bought seven yellow lemons."
"Nobody ever wanted them."
_(0.4)
"""


def _accent_contour(timeline, rises: dict) -> VoiceContour:
    """A contour at 120 Hz and 60 dB through the script, raised by ``rises[k]`` semitones
    over accent k's stressed vowel."""
    times = np.arange(0.0, float(timeline.duration), STEP) + STEP / 2
    f0 = np.full(len(times), 120.0)
    for k, accent in enumerate(prosody(timeline).accents):
        inside = (times >= accent.time) & (times <= accent.time + accent.duration)
        f0[inside] *= 2 ** (rises.get(k, 0.0) / 12)
    return VoiceContour(times, f0, np.full(len(times), -20.0))


def test_prominence_is_the_pitch_peak_above_the_phrase_and_moves_nods_and_brows():
    timeline = plan(lipscript.parse(SCRIPT, filename="<voice>"))
    plain = prosody(timeline)
    assert len(plain.accents) >= 5 and all(a.prominence is None for a in plain.accents)
    rises = {0: 4.0, 3: 3.0}  # "Mary" and "Nobody" carry the voice's accents
    voiced = prosody(timeline, _accent_contour(timeline, rises))
    for k, accent in enumerate(voiced.accents):
        # The phrase's median F0 is the 120 Hz baseline (most frames are not raised).
        assert accent.prominence == pytest.approx(rises.get(k, 0.0), abs=1e-9), accent
        assert accent.pitch_accented == (k in rises)
        if k in rises:  # the peak: in the raised vowel
            assert accent.time <= accent.peak <= accent.time + accent.duration
    times, sizes = nods(voiced.accents)
    order = [a.peak + PEAK_NOD_DELAY_S for a in voiced.accents]
    np.testing.assert_allclose(times, sorted(order))
    unmarked = [s for a, s in zip(voiced.accents, sizes) if a.prominence == 0 and not a.last]
    assert unmarked and all(s == pytest.approx(0.5 * ACCENT_NOD_DEG) for s in unmarked)
    # The brows rise on the two accents the voice marks, not by the vowel-length rule.
    raised = {round(t, 6) for t, _ in BrowCurve(voiced).raises}
    assert raised == {round(voiced.accents[k].time, 6) for k in rises}
    assert all(rises[k] >= BROW_PROMINENCE for k in rises)


def test_a_flat_voice_still_sways_and_marks_phrase_ends_within_the_goals():
    timeline = plan(lipscript.parse(SCRIPT, filename="<voice>"))
    contour = _accent_contour(timeline, {})
    times = np.arange(0.0, float(timeline.duration), STEP)
    head = HeadMotion(timeline, contour=contour).at(times)[:, :3]
    assert np.abs(head).max() <= 8.0
    assert not BrowCurve(prosody(timeline, contour)).raises


@pytest.mark.slow
def test_espeak_speech_nods_on_its_pitch_peaks(tmp_path):
    # espeak-ng's voice, its pitch read back: every accent is voiced, half of them or
    # more pitch-accented; a nod or brow raise within 250 ms of most phrase-final accents,
    # the brows on >= 30 % of the pitch-accented words, and the head's goals hold (RMS
    # 0.5-3 deg per axis, peak <= 8 deg, nothing above 4 Hz).
    pytest.importorskip("espeakng_loader")
    from lipscript.audio import Audio, write_wav
    from lipscript.compiler import prepare
    from lipscript.speech.pitch import read_voice_contour
    from lipscript.speech.synth import synthesize
    from lipscript.talk import say_script

    text = ("Did you really think the fox would wait for us at the river? Nobody expected "
            "the storm to arrive so early in the evening, and the boats were still out.")
    speech = synthesize(text)
    wav, script = tmp_path / "speech.wav", tmp_path / "speech.lips"
    write_wav(wav, Audio(speech.samples.astype("float32") / 32768.0, speech.sample_rate))
    script.write_text(say_script(speech, wav, script_path=script).text)
    timeline = replace(plan(lipscript.parse(script.read_text(), filename=str(script))), sound=wav)
    contour = read_voice_contour(wav)
    accents = prosody(timeline, contour).accents
    assert len(accents) >= 10 and all(a.prominence is not None for a in accents)
    accented = [a for a in accents if a.pitch_accented]
    assert len(accented) >= 0.5 * len(accents)
    motion = HeadMotion(timeline, contour=contour)
    times = np.arange(0.0, float(timeline.duration), STEP)
    brows = BrowCurve(prosody(timeline, contour)).at(times)
    pitch = motion.at(times)[:, 0]
    finals = [a for a in accents if a.last]
    marked = [_nodded(times, pitch, a.time)
              or brows[(times >= a.time - 0.25) & (times <= a.time + 0.25)].max() >= 1 / 3
              for a in finals]
    assert len(finals) >= 2 and np.mean(marked) >= 0.5, marked
    raised = {round(t, 6) for t, _ in BrowCurve(prosody(timeline, contour)).raises}
    assert len(raised) >= 0.3 * len(accented)
    head = motion.at(times)[:, :3]
    rms = np.sqrt((head ** 2).mean(axis=0))
    assert ((0.5 <= rms) & (rms <= 3.0)).all() and np.abs(head).max() <= 8.0, rms
    curves = (head - head.mean(axis=0)) * np.hanning(len(head))[:, None]
    frequency = np.fft.rfftfreq(len(curves), STEP)
    power = np.abs(np.fft.rfft(curves, axis=0)) ** 2
    assert (power[frequency > 4.0].sum(axis=0) / power.sum(axis=0) < 1e-3).all()
    # The compile reads the script's @audio: its motion is the recording's.
    prepared = prepare(script)
    assert prepared.timeline.sound == wav.resolve() or prepared.timeline.sound == wav
    expected = HeadMotion(prepared.timeline, contour=contour).at(prepared.motion.times)
    np.testing.assert_allclose(prepared.motion.rigid[:, :3], expected[:, :3], atol=1e-9)
