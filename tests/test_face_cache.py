"""The built default face kept in the cache folder: read back equal, read-only where built
read-only, rebuilt when missing, damaged or foreign, keyed by everything it is made from."""

from __future__ import annotations

import dataclasses
import os
import pickle

import numpy as np
import pytest

import lipscript.face
from lipscript import face_cache
from lipscript.face.model import Face


@pytest.fixture
def fresh(cache_dir, monkeypatch):
    """An empty cache folder, no face remembered in this process, and a count of builds."""
    face_cache._cached.cache_clear()
    builds = []
    build = lipscript.face.default_face

    def counted(*args, **kwargs):
        builds.append((args, kwargs))
        return build(*args, **kwargs)

    monkeypatch.setattr(lipscript.face, "default_face", counted)
    yield cache_dir, builds
    face_cache._cached.cache_clear()


def _arrays(value, prefix="face"):
    """Every array reachable through the face's dataclasses, dicts, lists and tuples."""
    if isinstance(value, np.ndarray):
        yield prefix, value
    elif dataclasses.is_dataclass(value):
        for field in dataclasses.fields(value):
            yield from _arrays(getattr(value, field.name), f"{prefix}.{field.name}")
    elif isinstance(value, dict):
        for key, item in value.items():
            yield from _arrays(item, f"{prefix}[{key!r}]")
    elif isinstance(value, (list, tuple)):
        for index, item in enumerate(value):
            yield from _arrays(item, f"{prefix}[{index}]")


def test_a_second_process_reads_the_face_instead_of_building_it(fresh):
    folder, builds = fresh
    built = face_cache.default_face()
    assert len(builds) == 1
    (written,) = folder.glob("face-*.pickle")
    face_cache._cached.cache_clear()  # as a new process would start
    read = face_cache.default_face()
    assert len(builds) == 1 and isinstance(read, Face) and read is not built
    assert face_cache.default_face() is read  # once per process
    built_arrays, read_arrays = dict(_arrays(built)), dict(_arrays(read))
    assert built_arrays.keys() == read_arrays.keys() and len(built_arrays) > 20
    for name, array in built_arrays.items():
        np.testing.assert_array_equal(read_arrays[name], array, err_msg=name)
        assert read_arrays[name].flags.writeable == array.flags.writeable, name
    assert not read.skin.vertices.flags.writeable
    np.testing.assert_array_equal(read.rest_positions(), built.rest_positions())
    assert read.parts[0].binding is None or (read.parts[0].binding != built.parts[0].binding).nnz == 0
    assert written.stat().st_size > 100_000


def test_a_damaged_or_foreign_file_is_rebuilt_and_never_run(fresh, tmp_path):
    folder, builds = fresh
    face_cache.default_face()
    (written,) = folder.glob("face-*.pickle")
    marker = tmp_path / "ran"

    class Planted:
        def __reduce__(self):
            return os.system, (f"touch {marker}",)

    for content in (b"not a pickle", written.read_bytes()[:1000], pickle.dumps(Planted()),
                    pickle.dumps({"a": 1})):
        written.write_bytes(content)
        face_cache._cached.cache_clear()
        assert isinstance(face_cache.default_face(), Face)
        assert not marker.exists()
        assert written.stat().st_size > 100_000  # rewritten whole
    assert len(builds) == 5


def test_the_key_follows_the_arguments_and_the_sources(fresh, monkeypatch):
    key = face_cache.face_key("default", "root", {})
    assert face_cache.face_key("default", "root", {}) == key
    assert face_cache.face_key("coarse", "root", {}) != key
    assert face_cache.face_key("default", "thesis", {}) != key
    assert face_cache.face_key("default", "root", {"face_width": 13.0}) != key
    monkeypatch.setattr(face_cache, "_source_digest", lambda: "0" * 64)
    assert face_cache.face_key("default", "root", {}) != key


def test_an_unwritable_cache_folder_still_gives_the_face(fresh):
    folder, builds = fresh
    folder.write_text("a file where the folder should be")
    assert isinstance(face_cache.default_face(), Face)
    face_cache._cached.cache_clear()
    face_cache.default_face()
    assert len(builds) == 2


def test_the_key_covers_every_module_a_face_may_import():
    from test_seams import LAYERS, import_graph

    face_layer = next(i for i, names in enumerate(LAYERS) if "face" in names)
    allowed = set().union(*LAYERS[: face_layer + 1])
    assert set(face_cache.FACE_DEPENDENCIES) == allowed
    # And the face really imports nothing else (the layers test's own graph).
    graph = import_graph()
    reached = {t.split(".")[1] for m, ts in graph.items()
               if m == "lipscript.face" or m.startswith("lipscript.face.")
               for t in ts if t.startswith("lipscript.") and t != "lipscript"}
    assert reached <= allowed
