"""``lipc frame``, ``lipc golden``, ``lipc doctor`` and the progress bar."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
import pytest

from lipscript import doctor
from lipscript.cli import main
from lipscript.images import read_png
from lipscript.progress import progress

SAMPLE = Path(__file__).resolve().parent.parent / "samples" / "lip.lips"


def test_frame_writes_a_png(tmp_path, capsys):
    out = tmp_path / "f.png"
    assert main(["frame", str(SAMPLE), "--index", "0", "-o", str(out), "--size", "64x48",
                 "--background", "#000000"]) == 0
    image = read_png(out)
    assert image.shape == (48, 64, 3)
    assert image.any(axis=2).mean() > 0.05
    assert capsys.readouterr().out == f"{out}\n"


@pytest.mark.slow
def test_frame_equals_the_compiled_frame_in_each_quality(tmp_path):
    folder = tmp_path / "frames"
    assert main(["compile", str(SAMPLE), "-o", str(folder), "--size", "96x72", "--quiet",
                 "--quality", "draft"]) == 0
    compiled = read_png(folder / "frame_000002.png")
    images = {}
    for quality in ("draft", "normal", "best"):
        out = tmp_path / f"{quality}.png"
        assert main(["frame", str(SAMPLE), "--index", "2", "-o", str(out), "--size", "96x72",
                     "--quality", quality]) == 0
        images[quality] = read_png(out)
    np.testing.assert_array_equal(images["draft"], compiled)
    assert len({image.tobytes() for image in images.values()}) == 3


def test_a_bad_quality_is_a_usage_error(tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["frame", str(SAMPLE), "--index", "0", "-o", str(tmp_path / "f.png"),
              "--quality", "ultra"])
    assert exit_.value.code == 2
    assert "argument --quality: invalid choice: 'ultra'" in capsys.readouterr().err
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize(
    "extra, message",
    [
        (["--index", "4"], "lip.lips: error: frame index 4 is outside the script's 4 frames (0 to 3)"),
        (["--at", "0.5"], "lip.lips: error: time 0.5 s is outside the script's timeline (0 to 0.3 s)"),
        (["--at", "0.1", "-o", "f.jpg"], "f.jpg: pictures are written as PNG; give a name ending "
                                         "in .png"),
    ],
)
def test_frame_errors_are_messages_not_tracebacks(tmp_path, capsys, extra,
                                                  message):
    out = tmp_path / "f.png"
    assert main(["frame", str(SAMPLE), "-o", str(out), *extra]) == 1
    assert capsys.readouterr().err.strip().endswith(message)
    assert not out.exists()
    assert not list(tmp_path.iterdir())


def test_frame_of_a_missing_script(tmp_path, capsys):
    missing = tmp_path / "nope.lips"
    assert main(["frame", str(missing), "--at", "0", "-o", str(tmp_path / "f.png")]) == 1
    err = capsys.readouterr().err
    assert str(missing) in err and "cannot read the file" in err


def test_golden_update_then_check(tmp_path, capsys):
    controls = tmp_path / "golden"
    assert main(["golden", "update", str(SAMPLE), "--dir", str(controls),
                 "--size", "48x32"]) == 0
    recorded = sorted(p.name for p in controls.iterdir())
    assert recorded == [f"lip.front.{k:02d}.png" for k in range(4)]
    capsys.readouterr()
    assert main(["golden", "check", str(SAMPLE), "--dir", str(controls), "--size", "48x32"]) == 0
    assert capsys.readouterr().out == "golden frames: all 4 match\n"
    # A different view has no controls yet: every frame fails, by name.
    assert main(["golden", "check", str(SAMPLE), "--dir", str(controls), "--size", "48x32",
                 "--view", "side"]) == 1
    err = capsys.readouterr().err
    assert err.startswith("golden frames: 4 of 4 failed\n")
    assert f"lip.side.00: no control image {controls / 'lip.side.00.png'}" in err


def test_doctor_reports_gl_ffmpeg_and_cache(capsys):
    assert main(["doctor"]) == 0
    lines = capsys.readouterr().out.splitlines()
    names = [line.split()[1] for line in lines if not line.startswith(" ")]
    assert names == ["GL", "GL", "GL", "multisampling", "ffmpeg", "libx264", "libvpx-vp9", "aac",
                     "libopus", "espeak-ng", "PocketSphinx", "cache"]
    assert all(line.startswith("ok") for line in lines)


def test_doctor_without_gl_says_how_to_install(monkeypatch):
    import moderngl

    def no_egl(**kwargs):
        raise Exception("EGL: no display")

    monkeypatch.setattr(moderngl, "create_standalone_context", no_egl)
    gl = doctor.run()[0]
    assert (gl.name, gl.ok, gl.detail) == ("OpenGL (EGL)", False,
                                           "cannot create an OpenGL context: EGL: no display")
    assert "apt-get install libegl1 libgl1-mesa-dri libegl-mesa0" in gl.fix
    report = doctor.format_report([gl])
    assert report.splitlines()[1].strip().startswith("fix: lipscript renders headless")


def test_doctor_without_ffmpeg(monkeypatch, tmp_path):
    monkeypatch.setenv("IMAGEIO_FFMPEG_EXE", str(tmp_path / "no-ffmpeg"))
    ffmpeg = [c for c in doctor._ffmpeg_checks()]
    assert len(ffmpeg) == 1 and ffmpeg[0].name == "ffmpeg" and not ffmpeg[0].ok
    assert "IMAGEIO_FFMPEG_EXE" in ffmpeg[0].fix


def test_doctor_cache_not_writable(monkeypatch, tmp_path):
    import platformdirs

    blocker = tmp_path / "a-file"
    blocker.write_text("")
    monkeypatch.delenv("LIPSCRIPT_CACHE_DIR", raising=False)
    monkeypatch.setattr(platformdirs, "user_cache_dir", lambda name: str(blocker / name))
    cache = doctor._cache_check()
    assert not cache.ok
    assert cache.detail == f"{blocker / 'lipscript'} (cannot create it: Not a directory)"
    assert cache.fix == ("set LIPSCRIPT_CACHE_DIR to a writable folder (without one, every "
                         "compile solves again)")


@pytest.mark.skipif(not Path("/proc/self").is_dir(), reason="needs Linux's /proc")
def test_doctor_fails_a_cache_folder_it_cannot_create_even_as_root(monkeypatch, capsys):
    """/proc is a folder that os.access calls writable for root, where nothing can be made."""
    monkeypatch.setenv("LIPSCRIPT_CACHE_DIR", "/proc/nope")
    cache = doctor._cache_check()
    assert (cache.ok, cache.detail) == (False, "/proc/nope (cannot create it: No such file or directory)")
    report = doctor.format_report([cache])
    assert report.splitlines() == [
        "FAIL  cache  /proc/nope (cannot create it: No such file or directory)",
        "             fix: set LIPSCRIPT_CACHE_DIR to a writable folder (without one, every "
        "compile solves again)"]


def test_doctor_writes_a_probe_file_and_leaves_nothing(monkeypatch, tmp_path):
    import tempfile

    monkeypatch.setenv("LIPSCRIPT_CACHE_DIR", str(tmp_path / "a" / "b"))
    assert doctor._cache_check().ok
    assert list(tmp_path.iterdir()) == []  # the folders made for the probe are gone again
    (tmp_path / "a").mkdir()

    def refused(*args, **kwargs):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(tempfile, "mkstemp", refused)
    cache = doctor._cache_check()
    assert not cache.ok
    assert cache.detail == f"{tmp_path / 'a' / 'b'} (cannot write in it: Permission denied)"
    assert cache.fix == (f"make {tmp_path / 'a'} writable, or set LIPSCRIPT_CACHE_DIR to a "
                         "writable folder (without one, every compile solves again)")
    assert [p.name for p in tmp_path.iterdir()] == ["a"] and not (tmp_path / "a" / "b").exists()


def test_doctor_reports_the_cache_the_solver_uses(monkeypatch, tmp_path):
    monkeypatch.setenv("LIPSCRIPT_CACHE_DIR", str(tmp_path / "solved"))
    cache = doctor._cache_check()
    assert cache.ok
    assert cache.detail == f"{tmp_path / 'solved'} (will be created)"
    (tmp_path / "solved").mkdir()
    assert doctor._cache_check().detail == f"{tmp_path / 'solved'} (exists)"


def test_doctor_says_missing_optional_extras_are_missing_not_ok(monkeypatch):
    import builtins

    import lipscript.speech.lts as lts

    real_import = builtins.__import__

    def no_pocketsphinx(name, *args, **kwargs):
        if name == "pocketsphinx":
            raise ImportError("No module named 'pocketsphinx'")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(lts, "letter_to_sound", lambda: None)
    monkeypatch.setattr(builtins, "__import__", no_pocketsphinx)
    checks = {c.name: c for c in doctor._speech_checks()}
    report = doctor.format_report([checks["espeak-ng"], checks["PocketSphinx"]])
    assert report.splitlines() == [
        "miss  espeak-ng     missing (optional: pip install 'lipscript[speech]'; for lipc say "
        "and guessed words)",
        "miss  PocketSphinx  missing (optional: pip install 'lipscript[speech]'; for lipc align "
        "and lipc sync)"]
    assert checks["espeak-ng"].ok and checks["PocketSphinx"].ok  # optional: doctor exits 0


class _Terminal(io.StringIO):
    def isatty(self):
        return True


def test_progress_draws_only_on_a_terminal(monkeypatch):
    from lipscript import progress as progress_module

    monkeypatch.setattr(progress_module, "_MIN_INTERVAL_S", 0.0)  # every frame drawn
    quiet = io.StringIO()
    assert list(progress(range(5), 5, stream=quiet)) == list(range(5))
    assert quiet.getvalue() == ""
    terminal = _Terminal()
    assert list(progress(range(5), 5, label="frames", stream=terminal)) == list(range(5))
    text = terminal.getvalue()
    assert f"\rframes [{'#' * 30}] 5/5" in text
    assert text.rsplit("\r", 1)[1] == "" and "\n" not in text  # erased at the end
    silenced = _Terminal()
    assert list(progress(range(5), 5, quiet=True, stream=silenced)) == list(range(5))
    assert silenced.getvalue() == ""
