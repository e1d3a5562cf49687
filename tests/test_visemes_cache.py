"""The solve cache: location, atomic entries, unreadable entries, key framing."""

import numpy as np
import pytest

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


# -- entries are data with a checksum (issue 28) -------------------------------------------


def _entry(tmp_path, monkeypatch):
    monkeypatch.setenv(cache.CACHE_ENV, str(tmp_path))
    cache.take_notes()  # another test's
    arrays = {"labels": np.array(["sil", "PP.start"]), "displacements": np.arange(4000.0)}
    path = cache.store("k1", arrays)
    return path, arrays


def _refusal(path, reason):
    return f"cache file {path} was refused: {reason}; it is recomputed and replaced"


def test_a_damaged_truncated_or_planted_entry_is_refused_with_one_note(tmp_path, monkeypatch):
    import pickle

    path, arrays = _entry(tmp_path, monkeypatch)
    written = path.read_bytes()
    middle = len(written) // 2
    flipped = bytearray(written)
    flipped[middle:middle + 64] = bytes(b ^ 0xFF for b in flipped[middle:middle + 64])
    for content in (bytes(flipped), written[:middle], pickle.dumps({"displacements": 1}), b""):
        path.write_bytes(content)
        assert cache.load("k1") is None
        assert cache.load("k1") is None  # read again in the same run: still one note
        (note,) = cache.take_notes()
        assert note.startswith(f"cache file {path} was refused: it ")
        assert cache.store("k1", arrays) == path  # recomputed and replaced
        assert np.array_equal(cache.load("k1")["displacements"], arrays["displacements"])
        assert cache.take_notes() == []
    path.write_bytes(pickle.dumps({"displacements": 1}))
    assert cache.load("k1") is None
    assert cache.take_notes() == [_refusal(path, "it holds pickled objects, which are never loaded")]


def test_the_checksum_catches_what_the_zip_format_does_not(tmp_path, monkeypatch):
    """A whole, well-formed .npz whose arrays were changed (their zip CRCs made anew) but
    not its checksum; an .npz without header; an entry of another key under this name."""
    path, arrays = _entry(tmp_path, monkeypatch)
    with np.load(path, allow_pickle=False) as data:
        members = {name: data[name] for name in data.files}
    damaged = ("its checksum does not match its content (damaged, forged, or signed with "
               "another cache secret)")
    for changed in (members["displacements"] + 1e-9,
                    members["displacements"].reshape(40, 100),  # the same bytes
                    members["displacements"].astype(np.float32).view(np.int64)):
        np.savez(path, **{**members, "displacements": changed})
        assert cache.load("k1") is None
        assert cache.take_notes() == [_refusal(path, damaged)]
        cache.store("k1", arrays)
    np.savez(path, **arrays)  # another program's, or an entry of the layout before
    assert cache.load("k1") is None
    assert cache.take_notes() == [_refusal(path, "not a lipscript cache entry (no header or checksum)")]
    cache.store("k1", arrays)  # replaced: a new refusal is noted again
    cache.store("k2", arrays).replace(path)
    assert cache.load("k1") is None
    assert cache.take_notes() == [_refusal(path, "it is an entry of another key ('k2')")]


def test_entries_hold_plain_arrays_only(tmp_path, monkeypatch):
    monkeypatch.setenv(cache.CACHE_ENV, str(tmp_path))
    with pytest.raises(ValueError, match="plain arrays"):
        cache.store("objects", {"a": np.array([{"x": 1}], dtype=object)})
    with pytest.raises(ValueError, match="may not start"):
        cache.store("named", {"__header__": np.zeros(1)})
    assert list(tmp_path.iterdir()) == []


def test_an_unwritable_cache_folder_is_noted_once(tmp_path, monkeypatch):
    blocker = tmp_path / "file"
    blocker.write_text("a file where the folder should be")
    monkeypatch.setenv(cache.CACHE_ENV, str(blocker / "cache"))
    cache.take_notes()
    assert cache.store("k", {"a": np.zeros(1)}) is None
    assert cache.store("k2", {"a": np.zeros(1)}) is None
    assert cache.take_notes() == [
        f"cannot write the cache folder {blocker / 'cache'}: solves will be repeated on every "
        "run; set LIPSCRIPT_CACHE_DIR to a writable folder (Not a directory)"]


# -- a planted zip bomb is refused from its declared sizes (issue 28) ----------------------


def _bomb(path, members: dict, size: int, name="displacements.npy", shape=None,
          compression=None):
    """Write ``members`` (the real entry's) plus ``name``: an .npy of ``size`` bytes of
    zeros (declared ``shape`` float64) deflated to a few KB, streamed so that making it
    needs no memory either."""
    import io
    import zipfile
    import zlib

    header = io.BytesIO()
    shape = (size // 8,) if shape is None else shape
    np.lib.format.write_array_header_1_0(header, {"descr": "<f8", "fortran_order": False,
                                                  "shape": shape})
    compression = zipfile.ZIP_DEFLATED if compression is None else compression
    with zipfile.ZipFile(path, "w", compression) as archive:
        for member, array in members.items():
            if member + ".npy" != name:
                with archive.open(member + ".npy", "w") as stream:
                    np.lib.format.write_array(stream, np.asarray(array))
        with archive.open(name, "w", force_zip64=True) as stream:
            if compression == zipfile.ZIP_DEFLATED and hasattr(stream, "_compressor"):
                # Deflate's run-length strategy: the same stream of 2 MB for 2 GiB of zeros
                # in a quarter of the default strategy's 10 s (still plain deflate: any
                # reader inflates it alike). zipfile offers no strategy, hence its writer's.
                stream._compressor = zlib.compressobj(9, zlib.DEFLATED, -15, 8, zlib.Z_RLE)
            stream.write(header.getvalue())
            zeros = bytes(min(size, 1 << 20))
            for _ in range(size // len(zeros)):
                stream.write(zeros)


@pytest.mark.slow
def test_a_zip_bomb_is_refused_without_decompressing_it(tmp_path, monkeypatch, traced_peak):
    """A member of 2 GiB of zeros (about 2 MB deflated) in a well-formed entry: refused from
    its declared size, like a damaged entry, and the reader's peak memory stays small."""
    path, arrays = _entry(tmp_path, monkeypatch)
    with np.load(path, allow_pickle=False) as data:
        members = {name: data[name] for name in data.files}
    _bomb(path, members, 2 << 30)
    assert path.stat().st_size < 4 << 20
    loaded, peak = traced_peak(cache.load, "k1")
    assert loaded is None
    assert peak < 16 << 20
    (note,) = cache.take_notes()
    assert note.startswith(f"cache file {path} was refused: its members declare ")
    assert note.endswith(": a zip bomb, or damaged; it is recomputed and replaced")
    assert cache.store("k1", arrays) == path  # recomputed and replaced
    assert np.array_equal(cache.load("k1")["displacements"], arrays["displacements"])


def test_a_member_declaring_more_than_its_kind_allows_is_refused(tmp_path, monkeypatch,
                                                                   traced_peak):
    """The same refusal at a small scale: the limit of an entry's kind, and an array header
    declaring more elements than its member holds (NumPy would allocate them first)."""
    path, arrays = _entry(tmp_path, monkeypatch)
    with np.load(path, allow_pickle=False) as data:
        members = {name: data[name] for name in data.files}
    import zipfile

    monkeypatch.setitem(cache.ENTRY_LIMITS, "arrays", 1 << 20)
    _bomb(path, members, 2 << 20, compression=zipfile.ZIP_STORED)  # not compressed
    assert cache.load("k1") is None
    (note,) = cache.take_notes()
    assert f"more than an entry of {path.stat().st_size} bytes may hold ({1 << 20})" in note
    cache.store("k1", arrays)
    _bomb(path, members, 1 << 16, shape=(1 << 40,), compression=zipfile.ZIP_STORED)  # 8 TiB
    loaded, peak = traced_peak(cache.load, "k1")
    assert loaded is None
    assert peak < 16 << 20
    assert cache.take_notes() == [_refusal(
        path, f"its member displacements.npy declares an array of {8 << 40} bytes in "
              f"{(1 << 16) + 128}: damaged")]
