"""One implementation of atomic writes (lipscript.atomic) and neutral modules that the
sinks can import without the renderer."""

import os
import subprocess
import sys

import pytest

from lipscript import atomic
from lipscript.errors import FaceError, LipscriptError, RenderError


def test_a_file_is_renamed_into_place_with_the_usual_permissions(tmp_path):
    target = tmp_path / "out.bin"
    with atomic.atomic_path(target, suffix=".bin") as temporary:
        assert temporary.parent == tmp_path
        assert temporary.name.startswith(".out.bin.") and temporary.name.endswith(".partial.bin")
        temporary.write_bytes(b"data")
        assert not target.exists()
    assert target.read_bytes() == b"data"
    assert target.stat().st_mode & 0o777 == 0o666 & ~atomic.current_umask()
    assert os.listdir(tmp_path) == ["out.bin"]


@pytest.mark.parametrize("interruption", [RuntimeError, KeyboardInterrupt])
def test_an_exception_leaves_the_old_file_and_no_temporary(tmp_path, interruption):
    target = tmp_path / "out.bin"
    target.write_bytes(b"old")
    with pytest.raises(interruption):
        with atomic.atomic_path(target) as temporary:
            temporary.write_bytes(b"new")
            raise interruption()
    assert target.read_bytes() == b"old"
    assert os.listdir(tmp_path) == ["out.bin"]


def test_one_wording_names_the_file(tmp_path, monkeypatch):
    missing = tmp_path / "nowhere" / "out.png"
    with pytest.raises(RenderError) as error:
        with atomic.atomic_path(missing, error=RenderError):
            pass
    assert str(error.value) == f"{missing}: error: cannot write: folder {missing.parent} does not exist"

    def full_disk(source, target):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(atomic.os, "replace", full_disk)
    for error_type in (LipscriptError, FaceError):
        with pytest.raises(error_type) as error:
            atomic.write_atomically(tmp_path / "face.obj", b"v 0 0 0\n", error=error_type)
        assert str(error.value) == f"{tmp_path / 'face.obj'}: error: cannot write: No space left on device"
    assert os.listdir(tmp_path) == []


def test_a_folder_is_swapped_in_whole(tmp_path):
    target = tmp_path / "frames"
    target.mkdir()
    (target / "old.png").write_bytes(b"old")
    with atomic.atomic_folder(target) as temporary:
        (temporary / "new.png").write_bytes(b"new")
        assert (target / "old.png").exists()
    assert os.listdir(target) == ["new.png"]
    assert os.listdir(tmp_path) == ["frames"]
    assert target.stat().st_mode & 0o777 == 0o777 & ~atomic.current_umask()
    with pytest.raises(KeyboardInterrupt):
        with atomic.atomic_folder(target) as temporary:
            (temporary / "newer.png").write_bytes(b"newer")
            raise KeyboardInterrupt
    assert os.listdir(target) == ["new.png"]
    assert os.listdir(tmp_path) == ["frames"]


def test_the_sinks_import_without_the_renderer():
    code = ("import sys, lipscript.video, lipscript.golden, lipscript.images, lipscript.progress; "
            "print(sorted(m for m in sys.modules if m.startswith(('moderngl', 'lipscript.render'))))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout == "[]\n"


def test_the_suites_leftover_finder_sees_every_kind_of_temporary(tmp_path, leftovers):
    # What a killed process (no clean-up runs) would leave: a file's temporary and a
    # folder's, at the top and in a subfolder, named by the writers themselves.
    (tmp_path / "sub").mkdir()
    names = []
    for target, suffix in ((tmp_path / "lip.mp4", ".mp4"), (tmp_path / "sub" / "face.glb", "")):
        with pytest.raises(RuntimeError):
            with atomic.atomic_path(target, suffix=suffix) as temporary:
                names.append(temporary)
                raise RuntimeError
    with pytest.raises(RuntimeError):
        with atomic.atomic_folder(tmp_path / "frames") as temporary:
            names.append(temporary)
            raise RuntimeError
    assert leftovers(tmp_path) == []
    for path in names[:2]:
        path.write_bytes(b"")
    names[2].mkdir()
    (tmp_path / "done.mp4").write_bytes(b"")  # a finished output is no leftover
    assert leftovers(tmp_path) == sorted(str(p.relative_to(tmp_path)) for p in names)
    # The patterns the compile and export tests used before saw none of them.
    assert not list(tmp_path.glob("*.tmp*")) and not list(tmp_path.glob(".*.tmp"))
