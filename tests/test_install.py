"""A plain (non-editable) ``pip install .`` ships grammar/ and visemes/ inside the package.

The install goes into a fresh virtual environment that borrows the running environment's
already-installed dependencies (a ``.pth`` file naming its site-packages, then
``--no-deps --no-build-isolation``) so the test needs no network and takes seconds; it
then runs ``lipc plan`` from another folder, and the README's first command, ``lipc compile
samples/loop.lips -o loop.mp4``: the wheel must carry everything compiling needs (the
grammar, the viseme library, the shaders), not just what planning needs.
"""

import fnmatch
import functools
import json
import os
import shutil
import site
import subprocess
import sysconfig
import sys
from pathlib import Path

import imageio_ffmpeg
import pytest

from lipscript.language import load_table

ROOT = Path(__file__).resolve().parent.parent
# Outside a git checkout, everything but these is copied; inside one, only the files git
# knows (tracked, or new and not ignored), minus these all the same.
_SKIP = (".git", ".venv", "venv", "env", "build", "dist", "*.egg-info", "node_modules",
         "__pycache__", ".pytest_cache", ".hypothesis", ".tox", ".nox", ".mypy_cache", "out",
         "*.mp4", "*.webm", "*.gif", "golden")


def _skipped(relative: Path) -> bool:
    return any(fnmatch.fnmatch(part, pattern) for part in relative.parts for pattern in _SKIP)


def _is_venv(folder: Path) -> bool:
    return (folder / "pyvenv.cfg").is_file()


def _source_files(root: Path) -> list:
    """The files of the checkout a build needs, relative to ``root``: never a virtual
    environment or build output that happens to live in the tree (one in-tree venv once made
    this copy 818 MB)."""
    listed = None
    if (root / ".git").exists() and shutil.which("git"):
        result = subprocess.run(["git", "ls-files", "-z", "--cached", "--others",
                                 "--exclude-standard"], cwd=root, capture_output=True)
        if result.returncode == 0:
            listed = [Path(name) for name in result.stdout.decode().split("\0") if name]
    if listed is None:
        listed = []
        for folder, subfolders, files in os.walk(root):
            here = Path(folder)
            subfolders[:] = [name for name in subfolders if not _is_venv(here / name)
                             and not _skipped(Path(name))]
            listed += [(here / name).relative_to(root) for name in files]
    venv = functools.lru_cache(maxsize=None)(_is_venv)
    return [relative for relative in listed
            if not _skipped(relative)
            and (root / relative).is_file()  # not a tracked file deleted in the tree
            and not any(venv(root / parent) for parent in relative.parents)]


def _copy_source(root: Path, destination: Path):
    for relative in _source_files(root):
        target = destination / relative
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(root / relative, target)


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    base = tmp_path_factory.mktemp("install")
    # Build from a copy so the build leaves nothing behind in the checkout.
    source = base / "source"
    _copy_source(ROOT, source)
    venv = base / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    bindir = venv / ("Scripts" if os.name == "nt" else "bin")
    python = bindir / "python"
    # The running environment may itself be a virtual environment (as in CI), whose
    # packages --system-site-packages would not see: name its folders in a .pth instead.
    # Folders named there come after the new environment's own site-packages, and their
    # .pth files (an editable install's finder, say) are not run.
    purelib = subprocess.run(
        [str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
        check=True, capture_output=True, text=True).stdout.strip()
    parents = {*site.getsitepackages(), sysconfig.get_paths()["purelib"]}
    Path(purelib, "_parent_environment.pth").write_text("\n".join(sorted(parents)) + "\n")
    subprocess.run([str(python), "-m", "pip", "install", "-q", "--no-deps",
                    "--no-build-isolation", "--disable-pip-version-check", str(source)],
                   check=True, capture_output=True)
    shutil.rmtree(source)  # the installed package must not need its source tree
    return bindir, base


@pytest.mark.slow
def test_installed_package_finds_its_data(installed):
    bindir, base = installed
    probe = (
        "import json, lipscript, lipscript.resources as r;"
        "from lipscript.language import load_table;"
        "print(json.dumps([lipscript.__file__, str(r.grammar_dir()), str(r.visemes_dir()),"
        " len(load_table().symbols())]))"
    )
    result = subprocess.run([str(bindir / "python"), "-c", probe], cwd=base,
                            capture_output=True, text=True, check=True)
    package, grammar, visemes, symbols = json.loads(result.stdout)
    venv = str(base / "venv")
    assert package.startswith(venv) and grammar.startswith(venv) and visemes.startswith(venv)
    assert (Path(grammar) / "lipscript.lark").is_file()
    assert (Path(visemes) / "phonemes.yaml").is_file()
    assert symbols == len(load_table().symbols())


@pytest.mark.slow
def test_installed_lipc_plans_a_script_from_another_folder(installed, tmp_path):
    bindir, _ = installed
    (tmp_path / "word.lips").write_text("l(1.0) i(0.3) p.start(0.5) p.end\n", encoding="utf-8")
    result = subprocess.run([str(bindir / "lipc"), "plan", "word.lips", "--json"],
                            cwd=tmp_path, capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    document = json.loads(result.stdout)
    assert (document["frame_period"], document["frame_count"]) == ("1/10", 19)


@pytest.mark.slow
def test_installed_lipc_compiles_the_readme_sample(installed, tmp_path):
    lipc = installed[0] / "lipc"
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


def test_the_source_copy_leaves_out_environments_and_build_output(tmp_path):
    tree = tmp_path / "tree"
    for name in ("pyproject.toml", "lipscript/__init__.py", "docs/fe.md",
                 ".venv/lib/site.py", "venv/bin/python", "my-env/lib/big.so", "build/lib/x.py",
                 "dist/x.whl", "lipscript.egg-info/PKG-INFO", "node_modules/x.js",
                 "lipscript/__pycache__/x.pyc", ".pytest_cache/x", ".hypothesis/x"):
        (tree / name).parent.mkdir(parents=True, exist_ok=True)
        (tree / name).write_text("x")
    for name in (".venv", "venv", "my-env"):  # a venv under any name is recognised
        (tree / name / "pyvenv.cfg").write_text("home = /usr/bin\n")
    expected = {Path("pyproject.toml"), Path("lipscript/__init__.py"), Path("docs/fe.md")}
    assert set(_source_files(tree)) == expected  # not a git checkout: the ignore list
    if shutil.which("git"):
        subprocess.run(["git", "init", "-q", str(tree)], check=True)
        subprocess.run(["git", "-C", str(tree), "add", "pyproject.toml", "lipscript/__init__.py"],
                       check=True)
        # Tracked and new files are copied; the venv under an unignored name is still not.
        assert set(_source_files(tree)) == expected
