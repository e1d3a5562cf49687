"""The audio beside an exported animation: any file the bundled ffmpeg reads, as 16-bit PCM
WAV (what Blender's sequencer, three.js's AudioLoader and game engines all load)."""

from __future__ import annotations

import subprocess
from pathlib import Path

from ..atomic import atomic_path, refuse_input
from ..audio import ffmpeg, run_ffmpeg
from ..errors import LipscriptError


def convert_to_wav(source, target, protect=()) -> Path:
    """Write the audio of the file ``source`` to ``target`` as WAV (PCM s16le, its own rate
    and channels), atomically; an unreadable or soundless source is a LipscriptError naming
    it. (:func:`lipscript.audio.write_wav` writes decoded samples.) ffmpeg is waited for on
    every way out (:func:`lipscript.audio.run_ffmpeg`)."""
    source, target = Path(source), Path(target)
    if not source.is_file():
        raise LipscriptError(f"{source}: error: the audio file does not exist")
    refuse_input(target, (source, *protect))
    with atomic_path(target, suffix=".wav") as temporary:
        try:
            result = run_ffmpeg(
                [ffmpeg(), "-nostdin", "-v", "error", "-y", "-i", str(source),
                 "-vn", "-map", "0:a:0", "-c:a", "pcm_s16le", str(temporary)], timeout=600)
        except subprocess.TimeoutExpired:
            raise LipscriptError(f"{source}: error: converting the audio to WAV took longer "
                                 "than 600 s") from None
        if result.returncode != 0:
            stderr = result.stderr.decode("utf-8", errors="replace")
            reason = (stderr.strip().splitlines() or ["ffmpeg failed"])[-1]
            raise LipscriptError(f"{source}: error: cannot read the audio: {reason}")
    return target
