"""``lipc doctor``: is this machine able to render and encode, and where is the cache?

Each check reports what it found and, when something is wrong, how to fix it.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from .errors import LipscriptError


@dataclass(frozen=True)
class Check:
    """One line of the doctor's report.

    ``ok`` is False when lipscript cannot work as intended; ``fix`` then says what to do.
    ``missing``: an optional extra that is not installed (``ok``, since lipscript works
    without it, but reported as ``miss``, not ``ok``; ``detail`` says how to install it).
    """

    name: str
    ok: bool
    detail: str
    fix: str = ""
    missing: bool = False

    @property
    def label(self) -> str:
        """``ok``, ``miss`` (an optional extra not installed) or ``FAIL``."""
        return "FAIL" if not self.ok else "miss" if self.missing else "ok"


def run() -> list:
    """All checks, in report order."""
    return [*_gl_checks(), *_ffmpeg_checks(), *_speech_checks(), _cache_check()]


def format_report(checks) -> str:
    """The report as text: ``ok`` / ``miss`` / ``FAIL`` per check, fixes indented below
    failures."""
    width = max(len(c.name) for c in checks)
    lines = []
    for c in checks:
        lines.append(f"{c.label:<4}  {c.name:<{width}}  {c.detail}")
        if not c.ok and c.fix:
            lines.append(f"      {'':<{width}}  fix: {c.fix}")
    return "\n".join(lines)


def _gl_checks() -> list:
    from .render.context import INSTALL_HINT, probe_gl

    try:
        info = probe_gl()
    except LipscriptError as error:
        return [Check("OpenGL (EGL)", False, str(error).split(". ")[0], INSTALL_HINT)]
    checks = [
        Check("GL vendor", True, info["GL_VENDOR"]),
        Check("GL renderer", True, info["GL_RENDERER"]),
        Check("GL version", True, info["GL_VERSION"]),
    ]
    samples = info["GL_MAX_SAMPLES"]
    checks.append(Check(
        "multisampling", samples >= 4, f"up to {samples} samples",
        "--quality best draws fewer samples a pixel than it promises; update Mesa or the GPU "
        "driver" if samples < 4 else ""))
    return checks


def _ffmpeg_checks() -> list:
    from .video import FFMPEG_INSTALL_HINT, ffmpeg_encoders, ffmpeg_executable, ffmpeg_version

    try:
        executable = ffmpeg_executable()
        version = ffmpeg_version(executable)
        encoders = ffmpeg_encoders(executable)
    except LipscriptError as error:
        return [Check("ffmpeg", False, str(error).split(";")[0], FFMPEG_INSTALL_HINT)]
    checks = [Check("ffmpeg", True, f"{executable} ({version})")]
    for encoder, output in (("libx264", ".mp4"), ("libvpx-vp9", ".webm")):
        present = encoder in encoders
        checks.append(Check(
            encoder, present, f"{'present' if present else 'missing'} ({output} output)",
            "" if present else f"install an ffmpeg built with {encoder} and set "
                               "IMAGEIO_FFMPEG_EXE to it, or write another output type"))
    return checks


def _speech_checks() -> list:
    """The sound encoders of videos with sound, and the speech extra's engines (optional:
    ``lipc say`` needs espeak-ng, ``lipc align``/``sync`` PocketSphinx)."""
    from .audio import AudioError, audio_encoders

    checks = []
    try:
        encoders = audio_encoders()
    except AudioError as error:
        encoders = None
        checks.append(Check("sound encoders", False, str(error).splitlines()[0]))
    for encoder, output in (("aac", ".mp4"), ("libopus", ".webm")):
        if encoders is not None:
            present = encoder in encoders
            checks.append(Check(
                encoder, present, f"{'present' if present else 'missing'} (sound in {output})",
                "" if present else f"install an ffmpeg built with {encoder} and set "
                                   "IMAGEIO_FFMPEG_EXE to it"))
    hint = "optional: pip install 'lipscript[speech]'"
    from .speech.lts import letter_to_sound

    engine = letter_to_sound()
    if engine is None:
        checks.append(Check("espeak-ng", True, f"missing ({hint}; for lipc say and guessed "
                                               "words)", missing=True))
    else:
        checks.append(Check("espeak-ng", True, f"{engine.version} ({engine.library_path}; "
                                               f"{engine.sample_rate} Hz speech)"))
    try:
        import pocketsphinx
    except ImportError:
        checks.append(Check("PocketSphinx", True, f"missing ({hint}; for lipc align and "
                                                  "lipc sync)", missing=True))
    else:
        model = Path(pocketsphinx.get_model_path()) / "en-us" / "en-us"
        found = model.is_dir()
        version = getattr(pocketsphinx, "__version__", None)
        if version is None:
            from importlib.metadata import PackageNotFoundError, version as package_version

            try:
                version = package_version("pocketsphinx")
            except PackageNotFoundError:
                version = "unknown version"
        checks.append(Check("PocketSphinx", found,
                            f"{version} (US English model {'at ' + str(model) if found else 'missing'})",
                            "" if found else "reinstall it: pip install --force-reinstall "
                                             "pocketsphinx"))
    return checks


def _cache_check() -> Check:
    """Whether the cache folder can be kept: created if missing, and a probe file written
    and removed in it (what a permission bit or ``os.access`` says is not enough: root, a
    read-only mount, ``/proc``). Without it every compile solves the visemes again."""
    from .viseme.cache import CACHE_ENV, cache_dir

    location = cache_dir()  # honours LIPSCRIPT_CACHE_DIR, as the solver does
    existed = location.is_dir()
    problem = _write_probe(location)
    state = "exists" if existed else "will be created"
    if problem is None:
        return Check("cache", True, f"{location} ({state})")
    action, error = problem
    existing = location
    while not existing.exists() and existing != existing.parent:
        existing = existing.parent
    fix = f"set {CACHE_ENV} to a writable folder (without one, every compile solves again)"
    if isinstance(error, PermissionError):
        fix = f"make {existing} writable, or {fix}"
    return Check("cache", False, f"{location} ({'exists; ' if existed else ''}cannot {action}: "
                                 f"{error.strerror or error})", fix)


def _write_probe(location: Path):
    """``None`` when a file can be written to and removed from ``location`` (the folders
    made for the probe are removed again), else ``(what failed, the OSError)``."""
    import tempfile

    made = []
    action = "create it"
    try:
        missing = [folder for folder in (location, *location.parents) if not folder.exists()]
        for folder in reversed(missing):
            folder.mkdir()
            made.append(folder)
        action = "write in it"
        handle, probe = tempfile.mkstemp(prefix=".lipc-doctor-", dir=location)
        try:
            os.write(handle, b"lipc doctor")
        finally:
            os.close(handle)
            os.unlink(probe)
    except OSError as error:
        return action, error
    finally:
        for folder in reversed(made):
            try:
                folder.rmdir()
            except OSError:
                pass
    return None
