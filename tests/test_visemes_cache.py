"""The solve cache: location, atomic entries, unreadable entries, key framing."""

import numpy as np

from lipscript.viseme import cache


def test_the_environment_variable_moves_the_cache(tmp_path, monkeypatch):
    monkeypatch.setenv(cache.CACHE_ENV, str(tmp_path / "here"))
    assert cache.cache_dir() == tmp_path / "here"
    assert cache.entry_path("abc") == tmp_path / "here" / "visemes-abc.npz"


def test_store_then_load_round_trips_and_leaves_no_temporary(tmp_path, monkeypatch):
    monkeypatch.setenv(cache.CACHE_ENV, str(tmp_path))
    arrays = {"labels": np.array(["sil", "PP.start"]), "displacements": np.arange(12.0)}
    path = cache.store("k1", arrays)
    assert path == tmp_path / "visemes-k1.npz"
    assert [p.name for p in tmp_path.iterdir()] == ["visemes-k1.npz"]
    loaded = cache.load("k1")
    assert loaded["labels"].tolist() == ["sil", "PP.start"]
    assert np.array_equal(loaded["displacements"], arrays["displacements"])


def test_missing_and_unreadable_entries_load_as_none(tmp_path, monkeypatch):
    monkeypatch.setenv(cache.CACHE_ENV, str(tmp_path))
    assert cache.load("absent") is None
    cache.entry_path("broken").write_bytes(b"PK\x03\x04 not really a zip")
    assert cache.load("broken") is None
    cache.entry_path("empty").write_bytes(b"")
    assert cache.load("empty") is None


def test_an_unwritable_cache_folder_is_not_an_error(tmp_path, monkeypatch):
    blocker = tmp_path / "file"
    blocker.write_text("a file where the folder should be")
    monkeypatch.setenv(cache.CACHE_ENV, str(blocker / "cache"))
    assert cache.store("k", {"a": np.zeros(1)}) is None


def test_key_framing_separates_inputs_that_concatenate_alike():
    def key(*parts):
        hasher = cache.KeyHasher()
        for part in parts:
            hasher.text(part)
        return hasher.hexdigest()

    assert key("ab", "c") != key("a", "bc")
    one, other = cache.KeyHasher(), cache.KeyHasher()
    one.array(np.zeros((2, 3)))
    other.array(np.zeros((3, 2)))
    assert one.hexdigest() != other.hexdigest()
