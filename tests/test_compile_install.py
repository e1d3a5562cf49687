"""The README's first command works from a plain install: ``pip install . && lipc compile
samples/loop.lips -o loop.mp4`` — the wheel must carry everything compiling needs (the
grammar, the viseme library, the shaders), not just what planning needs.

As in test_install.py, the package goes into a fresh virtual environment that borrows the
running environment's dependencies (a ``.pth`` naming its site-packages, then
``--no-deps --no-build-isolation``), from a copy of the checkout that is deleted before the
command runs.
"""

import os
import shutil
import site
import subprocess
import sys
import sysconfig
from pathlib import Path

import imageio_ffmpeg
import pytest

ROOT = Path(__file__).resolve().parent.parent
_SKIP_COPY = shutil.ignore_patterns(".git", "__pycache__", ".hypothesis", ".pytest_cache",
                                    "build", "dist", "*.egg-info", "out", "*.mp4", "*.gif",
                                    "golden")


@pytest.fixture(scope="module")
def lipc(tmp_path_factory):
    base = tmp_path_factory.mktemp("compile-install")
    source = base / "source"
    shutil.copytree(ROOT, source, ignore=_SKIP_COPY)
    venv = base / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    bindir = venv / ("Scripts" if os.name == "nt" else "bin")
    purelib = subprocess.run(
        [str(bindir / "python"), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
        check=True, capture_output=True, text=True).stdout.strip()
    parents = {*site.getsitepackages(), sysconfig.get_paths()["purelib"]}
    Path(purelib, "_parent_environment.pth").write_text("\n".join(sorted(parents)) + "\n")
    subprocess.run([str(bindir / "python"), "-m", "pip", "install", "-q", "--no-deps",
                    "--no-build-isolation", "--disable-pip-version-check", str(source)],
                   check=True, capture_output=True)
    shutil.rmtree(source)
    return bindir / "lipc"


def test_installed_lipc_compiles_the_readme_sample(lipc, tmp_path):
    shutil.copy(ROOT / "samples" / "loop.lips", tmp_path / "loop.lips")
    env = dict(os.environ, LIPSCRIPT_CACHE_DIR=str(tmp_path / "cache"))
    result = subprocess.run([str(lipc), "compile", "loop.lips", "-o", "loop.mp4",
                             "--size", "160x120"], cwd=tmp_path, env=env,
                            capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert result.stdout == "loop.mp4: 8 frames, 160x120, 10 fps, front view\n"
    reader = imageio_ffmpeg.read_frames(str(tmp_path / "loop.mp4"))
    meta = next(reader)
    assert meta["size"] == (160, 120) and sum(1 for _ in reader) == 8
    assert list((tmp_path / "cache").glob("visemes-*.npz"))  # the solve was cached
