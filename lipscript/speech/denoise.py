"""Speech enhancement before recognition: a log-MMSE short-time spectral amplitude
estimator (Ephraim and Malah, 1985) with the noise taken from the recording's quietest
frames.

PocketSphinx's en-us acoustic model was trained on clean speech: at 10 dB SNR of white
noise it hears the noise as words (and drops real ones), so the recogniser's words there
are mostly wrong. Each frequency bin of each short-time frame is scaled by the gain that
minimises the mean square error of the log amplitude, given the noise's power in that bin
and the a priori SNR (the "decision-directed" estimate: mostly the last frame's cleaned
power, so the gain changes smoothly and leaves little "musical" noise, which a spectral
subtraction leaves and the recogniser hears as phones). The gain never falls below
:data:`GAIN_FLOOR`, which keeps the speech's weak consonants audible to the model.

Only the recogniser hears the enhanced samples; the words are aligned with the recording
as it is. A recording whose quietest frames are :data:`NOISY_BELOW` dB or more below its
mean is clean enough: it is left as it is (measured in benchmarks/recognize.py).
"""

from __future__ import annotations

import numpy as np

#: STFT frame (samples at 16 kHz: 32 ms) and hop (8 ms).
FRAME = 512
HOP = 128
#: The share of frames, the quietest by energy, whose mean power per bin is the noise's.
QUIET_SHARE = 0.1
#: The decision-directed estimate's weight on the last frame's cleaned power.
SMOOTHING = 0.98
#: The least gain and a priori SNR (amplitude ratio, -15 dB). On the tuning set (LibriVox
#: 0880 and 0890, Harvard list 1 by espeak-ng; 10 dB white noise) -15 dB agreed on 1 point
#: more of video frames than -25 or -35 dB.
GAIN_FLOOR = 10 ** (-15 / 20)
#: The estimated SNR (dB: the mean frame power over the quietest frames') at or above which
#: the samples are left as they are: in a clean recording the quietest frames are quiet
#: speech (a consonant, a breath), not noise, and suppressing them cost the recogniser
#: words (LibriVox 0930 "amiable" heard as "a real blow"). The benchmark's clean recordings
#: estimate 15.6 to 43 dB (:func:`estimated_snr`), those at 10 dB SNR of white noise 9.3
#: to 10.6 dB.
NOISY_BELOW = 13.0


def estimated_snr(samples: np.ndarray) -> float:
    """The SNR (dB) of ``samples``, (n,) float: the mean power of its :data:`FRAME`-sample
    frames over the mean of its quietest :data:`QUIET_SHARE` of them (inf for digital
    silence there; -inf for a silent recording)."""
    frames = np.asarray(samples[:len(samples) // FRAME * FRAME], np.float64)
    energy = np.sort((frames.reshape(-1, FRAME) ** 2).sum(axis=1))      # (frames,)
    if not len(energy) or not energy[-1]:
        return -np.inf
    quiet = energy[:max(1, int(QUIET_SHARE * len(energy)))].mean()
    return float(10 * np.log10(energy.mean() / quiet)) if quiet else np.inf


def log_mmse(samples: np.ndarray, rate: int = 16000) -> np.ndarray:
    """``samples``, (n,) mono float in [-1, 1], with their stationary noise suppressed:
    (n,) float32 at the same ``rate`` (Hz). Recordings shorter than a frame, and those
    whose :func:`estimated_snr` is :data:`NOISY_BELOW` dB or more, are returned as they
    are."""
    samples = np.asarray(samples, np.float32)
    if len(samples) < FRAME or estimated_snr(samples) >= NOISY_BELOW:
        return samples
    from scipy import signal, special

    overlap = FRAME - HOP
    _, _, spectrum = signal.stft(samples, rate, nperseg=FRAME, noverlap=overlap)
    power = np.abs(spectrum) ** 2                               # (bins, frames)
    quiet = np.argsort(power.sum(axis=0))[:max(1, int(QUIET_SHARE * power.shape[1]))]
    # The floor keeps digital silence (synthesised speech, silence-padded files) finite.
    noise = power[:, quiet].mean(axis=1) + 1e-12                # (bins,)
    posterior = np.minimum(power / noise[:, None], 1e4)         # a posteriori SNR
    gains = np.empty_like(posterior)
    cleaned = np.ones(len(noise))                               # last frame's |S|^2 / noise
    least = GAIN_FLOOR ** 2
    # The a priori SNR depends on the last frame's result: a loop over frames, each
    # vectorised over the bins.
    for k in range(posterior.shape[1]):
        gamma = posterior[:, k]
        prior = np.maximum(SMOOTHING * cleaned + (1 - SMOOTHING) * np.maximum(gamma - 1, 0),
                           least)
        ratio = prior / (1 + prior)
        gain = ratio * np.exp(0.5 * special.exp1(np.maximum(ratio * gamma, 1e-8)))
        gains[:, k] = np.maximum(gain, GAIN_FLOOR)
        cleaned = gains[:, k] ** 2 * gamma
    _, restored = signal.istft(spectrum * gains, rate, nperseg=FRAME, noverlap=overlap)
    restored = restored[:len(samples)]
    return np.pad(restored, (0, len(samples) - len(restored))).astype(np.float32)
