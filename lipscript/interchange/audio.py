"""The audio beside an exported animation: any file the bundled ffmpeg reads, as 16-bit PCM
WAV (what Blender's sequencer, three.js's AudioLoader and game engines all load)."""

from __future__ import annotations

import subprocess
from pathlib import Path

from ..atomic import atomic_path, refuse_input
from ..audio import ffmpeg
from ..errors import LipscriptError


def write_wav(source, target, protect=()) -> Path:
    """Write the audio of ``source`` to ``target`` as WAV (PCM s16le, its own rate and
    channels), atomically; an unreadable or soundless source is a LipscriptError naming it."""
    source, target = Path(source), Path(target)
    if not source.is_file():
        raise LipscriptError(f"{source}: error: the audio file does not exist")
    refuse_input(target, (source, *protect))
    with atomic_path(target, suffix=".wav") as temporary:
        result = subprocess.run(
            [ffmpeg(), "-nostdin", "-v", "error", "-y", "-i", str(source),
             "-vn", "-map", "0:a:0", "-c:a", "pcm_s16le", str(temporary)],
            capture_output=True, text=True, timeout=600)
        if result.returncode != 0:
            reason = (result.stderr.strip().splitlines() or ["ffmpeg failed"])[-1]
            raise LipscriptError(f"{source}: error: cannot read the audio: {reason}")
    return target
