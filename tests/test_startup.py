"""``lipc``'s start-up: what each command imports, and the caches that keep a warm compile
from computing (and importing SciPy's spatial modules for) what it computed before.
Start-up times are measured by ``benchmarks/startup.py``, not here."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np

#: Libraries no light command needs: the GL, SciPy, image and video, speech and batch ones.
HEAVY = ("moderngl", "glcontext", "scipy", "PIL", "imageio_ffmpeg", "threadpoolctl",
         "librosa", "numba", "pocketsphinx", "praatio", "espeakng_loader", "dask",
         "distributed", "psutil")

_RUN = """
import contextlib, io, json, sys
from lipscript import cli
with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
    for argv in json.loads(sys.argv[1]):
        try:
            status = cli.main(argv)
        except SystemExit as stop:  # --help, --version
            status = stop.code
        assert status == 0, (argv, status)
print(json.dumps(sorted(sys.modules)))
"""


def imported_by(*commands) -> set:
    """The top-level packages a fresh interpreter holds after running ``commands`` (each a
    ``lipc`` argument list) through :func:`lipscript.cli.main`."""
    done = subprocess.run([sys.executable, "-c", _RUN, json.dumps(commands)],
                          capture_output=True, text=True, check=True)
    return {name.partition(".")[0] for name in json.loads(done.stdout)}


def test_help_and_version_import_neither_the_language_nor_numpy():
    modules = imported_by(["--help"], ["--version"], ["compile", "--help"])
    assert not modules & {*HEAVY, "numpy", "lark", "yaml"}


def test_check_and_plan_import_no_numpy_gl_scipy_or_speech_library(tmp_path):
    script = tmp_path / "half.lips"
    script.write_text("m(0.1) a(0.2) p(0.1) a(0.1)\n")
    modules = imported_by(["check", str(script)], ["plan", str(script)],
                          ["plan", "--json", str(script)])
    assert "lark" in modules and "yaml" in modules  # they did parse the script
    assert not modules & {*HEAVY, "numpy"}


def test_the_built_in_phoneme_table_reads_alike_with_either_yaml_parser():
    import yaml

    from lipscript.language.phonemes import _parse_yaml, default_table_path

    text = default_table_path().read_text(encoding="utf-8")
    assert _parse_yaml(text, built_in=True) == yaml.safe_load(text)


def _same_solids(first, second) -> bool:
    return len(first) == len(second) and all(
        a.planes.tobytes() == b.planes.tobytes() and a.low.tobytes() == b.low.tobytes()
        and a.high.tobytes() == b.high.tobytes() and a.lower is b.lower
        for a, b in zip(first, second))


def test_tooth_solids_are_read_back_from_the_cache_as_computed(synthetic_face, cache_dir,
                                                               monkeypatch):
    from lipscript.face import contact
    from lipscript.motion.tongue_contact import cached_tooth_solids

    parts = {part.name: part for part in synthetic_face.parts}
    computed = (contact.tooth_solids(parts["teeth.upper"], False)
                + contact.tooth_solids(parts["teeth.lower"], True))
    assert _same_solids(cached_tooth_solids(synthetic_face), computed)
    assert len(list(cache_dir.glob("visemes-*.npz"))) == 1

    def refuse(*_):
        raise AssertionError("computed again")

    monkeypatch.setattr(contact, "tooth_solids", refuse)
    assert _same_solids(cached_tooth_solids(synthetic_face), computed)


def test_a_damaged_tooth_solids_entry_is_computed_again(synthetic_face, cache_dir):
    from lipscript.motion.tongue_contact import cached_tooth_solids
    from lipscript.viseme import cache

    first = cached_tooth_solids(synthetic_face)
    (entry,) = cache_dir.glob("visemes-*.npz")
    key = entry.stem.removeprefix("visemes-")
    cache.store(key, {"planes": np.zeros((3, 4)), "faces": np.array([5]),
                      "low": np.zeros((1, 3)), "high": np.zeros((1, 3)),
                      "lower": np.array([True])})  # well signed, inconsistent
    assert _same_solids(cached_tooth_solids(synthetic_face), first)


def test_framing_hulls_are_read_back_from_the_cache(cache_dir, monkeypatch):
    import scipy.spatial

    from lipscript.render import camera

    points = np.random.default_rng(7).normal(size=(500, 3)) * [3.0, 4.0, 2.0]
    first = camera.framing_points(points)
    assert 8 <= len(first) < 8 * len(points)

    def refuse(*_):
        raise AssertionError("computed again")

    monkeypatch.setattr(scipy.spatial, "ConvexHull", refuse)
    assert np.array_equal(camera.framing_points(points), first)
