"""The built default face kept in the cache folder: read back equal, read-only where built
read-only, rebuilt when missing, damaged, planted or foreign (never run), keyed by everything
it is made from; and no cache reader of lipscript can unpickle."""

from __future__ import annotations

import ast
import dataclasses
import os
import pickle
from pathlib import Path

import numpy as np
import pytest
import scipy.sparse as sp

import lipscript.face
from lipscript import face_cache
from lipscript.face.model import Face
from lipscript.viseme import cache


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
    cache.take_notes()  # another test's
    yield cache_dir, builds
    face_cache._cached.cache_clear()


def _arrays(value, prefix="face"):
    """Every array reachable through the face's dataclasses, dicts, lists and tuples."""
    if isinstance(value, np.ndarray):
        yield prefix, value
    elif sp.issparse(value):
        yield f"{prefix}.format", np.array(value.format)
        yield f"{prefix}.shape", np.array(value.shape)
        for name in ("data", "indices", "indptr"):
            yield f"{prefix}.{name}", getattr(value, name)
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
    (written,) = folder.glob("face-*.npz")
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
    assert_same_face(read, built)
    assert written.stat().st_size > 100_000
    assert cache.take_notes() == []


def assert_same_face(read, built):
    """The same classes, fields, scalars, dicts and arrays (dtypes, bytes, read-only flags)."""
    assert type(read) is type(built)
    if isinstance(built, np.ndarray):
        assert read.dtype == built.dtype and read.flags.writeable == built.flags.writeable
        np.testing.assert_array_equal(read, built)
    elif sp.issparse(built):
        assert read.format == built.format and read.shape == built.shape
        for name in ("data", "indices", "indptr"):
            assert_same_face(getattr(read, name), getattr(built, name))
    elif dataclasses.is_dataclass(built):
        for field in dataclasses.fields(built):
            assert_same_face(getattr(read, field.name), getattr(built, field.name))
    elif isinstance(built, dict):
        assert list(read) == list(built)
        for key in built:
            assert type(next(k for k in read if k == key)) is type(key)
            assert_same_face(read[key], built[key])
    elif isinstance(built, (list, tuple)):
        assert len(read) == len(built)
        for one, other in zip(read, built):
            assert_same_face(one, other)
    else:
        assert read == built or (read != read and built != built)  # NaN


def memmap_exploit(target: Path) -> bytes:
    """Issue 28's pickle: ``lipscript.face.model`` + the dotted name ``np.memmap`` (a class,
    so the old unpickler let it through), called to create and zero ``target``."""
    def text(value: str) -> bytes:
        return b"\x8c" + bytes([len(value.encode())]) + value.encode()  # SHORT_BINUNICODE

    return (b"\x80\x04" + text("lipscript.face.model") + text("np.memmap") + b"\x93"
            + b"(" + text(str(target)) + text("uint8") + text("w+") + b"K\x00" + b"K\x10\x85"
            + b"tR.")


def damaged_entries(written: bytes, tmp_path: Path) -> dict:
    """What a shared cache folder may hold in place of a face entry, by name."""
    middle = len(written) // 2
    flipped = bytearray(written)
    flipped[middle:middle + 64] = bytes(b ^ 0xFF for b in flipped[middle:middle + 64])

    class Planted:
        def __reduce__(self):
            return os.system, (f"touch {tmp_path / 'ran'}",)

    return {"planted np.memmap": memmap_exploit(tmp_path / "written-by-the-cache"),
            "planted os.system": pickle.dumps(Planted()),
            "bytes flipped in the middle": bytes(flipped),
            "truncated": written[: middle],
            "not an entry": b"not a pickle",
            "a pickle of data": pickle.dumps({"a": 1})}


def test_a_damaged_planted_or_truncated_file_is_rebuilt_with_one_note_and_never_run(fresh, tmp_path):
    folder, builds = fresh
    clean = face_cache.default_face()
    (written,) = folder.glob("face-*.npz")
    entries = damaged_entries(written.read_bytes(), tmp_path)
    for name, content in entries.items():
        written.write_bytes(content)
        face_cache._cached.cache_clear()
        face = face_cache.default_face()
        assert_same_face(face, clean)
        assert list(tmp_path.iterdir()) == [], name  # nothing ran, nothing was written
        notes = cache.take_notes()
        assert len(notes) == 1 and notes[0].startswith(f"cache file {written} was refused: "), name
        assert notes[0].endswith("; it is recomputed and replaced")
        assert written.stat().st_size > 100_000, name  # replaced whole
        face_cache._cached.cache_clear()
        face_cache.default_face()  # and read back without a note
        assert cache.take_notes() == []
    assert len(builds) == 1 + len(entries)
    # The reasons, in words:
    written.write_bytes(entries["bytes flipped in the middle"])
    face_cache._cached.cache_clear()
    face_cache.default_face()
    (note,) = cache.take_notes()
    assert ("checksum does not match" in note or "damaged, truncated or not an .npz" in note), note
    written.write_bytes(entries["planted np.memmap"])
    face_cache._cached.cache_clear()
    face_cache.default_face()
    assert cache.take_notes() == [f"cache file {written} was refused: it holds pickled "
                                  "objects, which are never loaded; it is recomputed and replaced"]


def test_an_old_pickle_beside_the_entry_is_never_read(fresh, tmp_path):
    folder, builds = fresh
    key = face_cache.face_key("default", "root", {})
    folder.mkdir(parents=True)
    old = folder / f"face-{key}.pickle"
    old.write_bytes(memmap_exploit(tmp_path / "written-by-the-cache"))
    assert isinstance(face_cache.default_face(), Face)
    assert list(tmp_path.iterdir()) == [] and len(builds) == 1 and cache.take_notes() == []


def test_a_foreign_entry_with_a_good_checksum_is_refused(fresh):
    """Another key's face (or another kind of entry) renamed to this key's name."""
    folder, builds = fresh
    face_cache.default_face()
    (written,) = folder.glob("face-*.npz")
    other = folder / "other.npz"
    cache.write_entry(other, {"a": np.zeros(3)},
                      {"entry": "face", "format": face_cache.FACE_CACHE_FORMAT, "key": "0" * 64})
    other.replace(written)
    face_cache._cached.cache_clear()
    assert isinstance(face_cache.default_face(), Face) and len(builds) == 2
    assert cache.take_notes() == [f"cache file {written} was refused: it is an entry of "
                                  f"another key ('{'0' * 64}'); it is recomputed and replaced"]
    # A well-formed entry of this key whose structure names a class it may not, or gives
    # arrays that are not there, or a sparse matrix whose indices point outside it:
    key = written.name[len("face-"):-len(".npz")]
    out_of_range = {"sparse": "csr_matrix", "shape": [2, 2], "parts": {"tuple": [
        {"array": 0}, {"array": 1}, {"array": 2}]}}
    arrays = {"p0": np.ones(1), "p1": np.array([0, 7, 0, 1, 1], dtype=np.int32)}
    rows = [["p0", 0, [1], False], ["p1", 0, [1], False], ["p1", 1, [3], False]]
    for structure, table in (({"object": "Path", "fields": {}}, []),
                             ({"object": "Face", "fields": {"x": 1}}, []),
                             ({"sparse": "Jaw", "shape": [1, 1], "parts": None}, []),
                             ({"object": "csr_matrix", "fields": {}}, []),
                             ({"eval": "1"}, []), ({"array": 0}, [["p0", 0, [9], False]]),
                             ({"array": 0}, [["p0", -1, [1], False]]),
                             ({"array": 0}, [["p0", 0, [2**64, 2**64, 0], False]]),
                             (out_of_range, rows)):
        cache.write_entry(written, arrays, {"entry": "face", "format": face_cache.FACE_CACHE_FORMAT,
                                            "key": key, "face": structure, "arrays": table})
        face_cache._cached.cache_clear()
        assert isinstance(face_cache.default_face(), Face)
        (note,) = cache.take_notes()
        assert "its structure is not a face" in note, structure
    # JSON nested deeper than Python recurses (written by hand: json.dumps cannot write it).
    header = '{"entry": "face", "format": %d, "key": "%s", "face": %s, "arrays": []}' % (
        face_cache.FACE_CACHE_FORMAT, key, "[" * 100_000 + "]" * 100_000)
    np.savez(written, __header__=np.array(header),
             __hmac__=np.array(cache.content_digest({}, header)))
    face_cache._cached.cache_clear()
    assert isinstance(face_cache.default_face(), Face)
    assert cache.take_notes() == [f"cache file {written} was refused: its header is not JSON; "
                                  "it is recomputed and replaced"]


def test_the_key_follows_the_arguments_and_the_sources(fresh, monkeypatch):
    key = face_cache.face_key("default", "root", {})
    assert face_cache.face_key("default", "root", {}) == key
    assert face_cache.face_key("coarse", "root", {}) != key
    assert face_cache.face_key("default", "thesis", {}) != key
    assert face_cache.face_key("default", "root", {"face_width": 13.0}) != key
    monkeypatch.setattr(face_cache, "_source_digest", lambda: "0" * 64)
    assert face_cache.face_key("default", "root", {}) != key


def test_an_unwritable_cache_folder_still_gives_the_face_with_one_note(fresh):
    folder, builds = fresh
    folder.write_text("a file where the folder should be")
    assert isinstance(face_cache.default_face(), Face)
    face_cache._cached.cache_clear()
    face_cache.default_face()
    assert len(builds) == 2
    assert cache.take_notes() == [
        f"cannot write the cache folder {folder}: solves will be repeated on every run; "
        "set LIPSCRIPT_CACHE_DIR to a writable folder (File exists)"]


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


def _sources():
    package = Path(lipscript.face.__file__).resolve().parent.parent
    return sorted(package.rglob("*.py"))


def test_no_module_of_lipscript_can_unpickle():
    """No import of pickle (or its relatives), and every ``np.load`` refuses pickled data."""
    unsafe = {"pickle", "_pickle", "cPickle", "dill", "cloudpickle", "shelve", "marshal", "joblib"}
    found, loads = [], 0
    for path in _sources():
        text = path.read_text(encoding="utf-8")
        if not any(word in text for word in (*unsafe, "allow_pickle", "load(")):
            continue  # (parsing every module is slow; these could not offend)
        tree = ast.parse(text)
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                found += [(path.name, a.name) for a in node.names if a.name.split(".")[0] in unsafe]
            elif isinstance(node, ast.ImportFrom) and (node.module or "").split(".")[0] in unsafe:
                found.append((path.name, node.module))
            elif (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
                  and node.func.attr == "load" and isinstance(node.func.value, ast.Name)
                  and node.func.value.id in ("np", "numpy")):
                loads += 1
                keywords = {k.arg: k.value for k in node.keywords}
                refuse = keywords.get("allow_pickle")
                if not (isinstance(refuse, ast.Constant) and refuse.value is False):
                    found.append((path.name, f"np.load line {node.lineno}"))
            elif isinstance(node, ast.keyword) and node.arg == "allow_pickle" and not (
                    isinstance(node.value, ast.Constant) and node.value.value is False):
                found.append((path.name, f"allow_pickle line {node.value.lineno}"))
    assert found == []
    assert loads >= 2  # the cache entries' reader and the shipped meshes' (the walk works)


class PoseRecorder:
    """A renderer that draws nothing and keeps every pose it is given."""

    size = (8, 6)

    def __init__(self):
        self.poses = []

    def render(self, positions):
        self.poses.append(np.array(positions))
        return np.zeros((6, 8, 3), dtype=np.uint8)


def _compile_poses(script):
    """The poses and frames of compiling ``script`` in a process that starts afresh (no
    face remembered), over the session's cache folder (its solves warm)."""
    from lipscript.compiler import compile_script
    from lipscript.video import MemorySink

    face_cache._cached.cache_clear()
    renderer = PoseRecorder()
    sink = MemorySink(10, PoseRecorder.size)
    compile_script(script, sink=sink, renderer=renderer, quiet=True)
    return renderer.poses, sink.frames


@pytest.mark.slow
@pytest.mark.parametrize("damage", ["planted np.memmap", "bytes flipped in the middle", "truncated"])
def test_a_compile_over_a_bad_face_entry_notes_it_once_and_poses_the_same_face(damage, tmp_path):
    import lipscript

    # A still head looking ahead, the brows off: the frames of the hold are then one pose,
    # drawn once (a nodding head changes each frame's rigid row, the lids follow eyes kept
    # on the camera, the brows follow the prosody), so the poses are the face's own.
    script = lipscript.parse("@head still\n@gaze still\n@brows off\n"
                             "@default 0.1\n@interp linear\nl a p.start p.end _(0.2)\n",
                             filename="<memory>")
    clean, clean_frames = _compile_poses(script)
    cache.take_notes()
    path = face_cache.face_path(face_cache.face_key("default", "root", {}))
    bad = damaged_entries(path.read_bytes(), tmp_path)[damage]
    path.write_bytes(bad)
    poses, frames = _compile_poses(script)
    assert list(tmp_path.iterdir()) == []  # the planted call never ran
    (note,) = cache.take_notes()
    assert note.startswith(f"cache file {path} was refused: ")
    assert len(poses) == len(clean) == 5 and len(frames) == len(clean_frames)
    for pose, expected in zip(poses, clean):
        np.testing.assert_allclose(pose, expected, rtol=0, atol=1e-12)
    assert path.read_bytes() != bad  # replaced by a good entry, read without a note
    face_cache._cached.cache_clear()
    face_cache.default_face()
    assert cache.take_notes() == []


@pytest.mark.slow
def test_lipc_compile_over_a_planted_face_entry_warns_once_unless_quiet(tmp_path, capsys):
    from lipscript.cli import main

    script = tmp_path / "s.lips"
    script.write_text("@default 0.1\nl a\n")
    planted = tmp_path / "planted"
    planted.mkdir()
    path = face_cache.face_path(face_cache.face_key("default", "root", {}))
    for quiet in (False, True):
        face_cache._cached.cache_clear()
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(memmap_exploit(planted / "written-by-the-cache"))
        capsys.readouterr()
        assert main(["compile", str(script), "-o", str(tmp_path / "s.gif"), "--size", "64x48",
                     "--quality", "draft", *(["--quiet"] if quiet else [])]) == 0
        warnings = [line for line in capsys.readouterr().err.splitlines()
                    if line.startswith("lipc: warning:")]
        assert warnings == ([] if quiet else [
            f"lipc: warning: cache file {path} was refused: it holds pickled objects, which "
            "are never loaded; it is recomputed and replaced"])
        assert list(planted.iterdir()) == []


def forged_bomb(written: bytes, declared: int = 2 << 30) -> bytes:
    """The entry ``written`` with one member more: 1 MiB of zeros deflated to about 1 KB,
    its zip sizes (local header and central directory) and array header rewritten to declare
    ``declared`` bytes — what a zip bomb shows a reader before it decompresses anything."""
    import io
    import struct
    import zipfile

    buffer = io.BytesIO(written)
    with zipfile.ZipFile(buffer, "a", zipfile.ZIP_DEFLATED) as archive:
        header = io.BytesIO()
        np.lib.format.write_array_header_1_0(
            header, {"descr": "<f8", "fortran_order": False, "shape": (declared // 8,)})
        archive.writestr("zeros.npy", header.getvalue() + bytes(1 << 20))
        offset = archive.getinfo("zeros.npy").header_offset
    data = bytearray(buffer.getvalue())
    data[offset + 22:offset + 26] = struct.pack("<I", declared)  # local header
    directory = data.rindex(b"PK\x01\x02")  # the last member's central directory record
    data[directory + 24:directory + 28] = struct.pack("<I", declared)
    return bytes(data)


@pytest.mark.slow
def test_a_zip_bomb_in_place_of_the_face_is_refused_before_it_is_decompressed(fresh,
                                                                                 traced_peak):
    """A few KB more than the real entry, declaring 2 GiB: refused from its zip directory
    (the reader's traced peak under 4 MB), rebuilt with one note."""
    folder, builds = fresh
    clean = face_cache.default_face()
    (written,) = folder.glob("face-*.npz")
    bomb = forged_bomb(written.read_bytes())
    assert len(bomb) < written.stat().st_size + 8192
    written.write_bytes(bomb)
    read, peak = traced_peak(cache.read_entry, written, {"entry": "face"})
    assert read is None
    assert peak < 4 << 20
    (note,) = cache.take_notes()
    assert note.startswith(f"cache file {written} was refused: its members declare ")
    assert note.endswith(": a zip bomb, or damaged; it is recomputed and replaced")
    face_cache._cached.cache_clear()
    assert_same_face(face_cache.default_face(), clean)  # rebuilt, the same face
    assert len(builds) == 2 and cache.take_notes() == []  # one note, and the bomb replaced
    assert cache.read_entry(written, {"entry": "face"}) is not None
