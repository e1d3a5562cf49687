"""Cache entries nobody else can forge: their checksum is an HMAC keyed by a secret kept
outside the cache folder (issue 28: "a planted entry can never change a frame")."""

from __future__ import annotations

import hashlib
import os
import stat
import subprocess
import sys
import threading

import numpy as np
import pytest

from lipscript.viseme import cache, secret

ARRAYS = {"labels": np.array(["sil", "PP.start"]), "displacements": np.arange(4000.0)}
FORGED = ("its checksum does not match its content (damaged, forged, or signed with another "
          "cache secret)")


def _refusal(path, reason):
    return f"cache file {path} was refused: {reason}; it is recomputed and replaced"


@pytest.fixture
def folder(cache_dir, monkeypatch):
    """A cache folder of the test's own, under the secret "one"."""
    monkeypatch.setenv(secret.SECRET_ENV, "one")
    cache.take_notes()  # another test's
    return cache_dir


@pytest.fixture
def key_folder(tmp_path, monkeypatch, cache_dir):
    """No secret in the environment, and a config folder of the test's own: the key file
    is ``key_folder / "cache-secret"``."""
    import platformdirs

    config = tmp_path / "config"
    monkeypatch.delenv(secret.SECRET_ENV, raising=False)
    monkeypatch.setattr(platformdirs, "user_config_dir", lambda name: str(config / name))
    monkeypatch.setattr(secret, "_loaded", {})
    cache._noted.discard(("secret",))
    cache.take_notes()
    yield config / "lipscript"
    cache._noted.discard(("secret",))


def _members(path) -> dict:
    with np.load(path, allow_pickle=False) as data:
        return {name: data[name] for name in data.files}


def _plain_sha256(arrays: dict, header_text: str) -> str:
    """The unkeyed checksum of format 2: what anyone can compute without the secret."""
    return cache.feed_content(hashlib.sha256(b"lipscript-cache-entry"), arrays,
                              header_text).hexdigest()


def _child(code: str, env: dict) -> str:
    """Run ``code`` in a fresh Python with ``env`` added to this one's; its stdout."""
    done = subprocess.run([sys.executable, "-c", code], env={**os.environ, **env},
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_a_changed_entry_re_signed_without_the_secret_is_refused_and_recomputed(folder):
    path = cache.store("k1", ARRAYS)
    clean = cache.load("k1")
    members = _members(path)
    header_text = str(members.pop("__header__")[()])
    members.pop("__hmac__")
    changed = {**members, "displacements": members["displacements"] + 1.0}
    for signature in (_plain_sha256(changed, header_text),
                      cache.content_digest(changed, header_text, key=b"another key"),
                      cache.content_digest(changed, header_text, key=b"on")):  # nearly
        np.savez(path, **changed, __header__=np.array(header_text),
                 __hmac__=np.array(signature))
        assert cache.load("k1") is None
        assert cache.load("k1") is None  # read again: still one note
        assert cache.take_notes() == [_refusal(path, FORGED)]
        assert cache.store("k1", ARRAYS) == path  # what the solver does: recompute, replace
        again = cache.load("k1")
        assert again.keys() == clean.keys()
        assert all(np.array_equal(again[name], clean[name]) for name in clean)
        assert cache.take_notes() == []
    # The same entry signed with the secret itself is read: the key is what is checked.
    np.savez(path, **changed, __header__=np.array(header_text),
             __hmac__=np.array(cache.content_digest(changed, header_text, key=b"one")))
    assert np.array_equal(cache.load("k1")["displacements"], changed["displacements"])
    # An entry of format 2 (a plain SHA-256 under its old name) is not an entry any more.
    np.savez(path, **members, __header__=np.array(header_text),
             __sha256__=np.array(_plain_sha256(members, header_text)))
    assert cache.load("k1") is None
    assert cache.take_notes() == [_refusal(path, "not a lipscript cache entry (no header or "
                                                 "checksum)")]


def test_processes_with_the_same_secret_share_entries(folder):
    cache.store("parent", ARRAYS)
    out = _child(
        "import numpy as np\n"
        "from lipscript.viseme import cache\n"
        "found = cache.load('parent')\n"
        "print(found is not None and np.array_equal(found['displacements'], np.arange(4000.0)))\n"
        "cache.store('child', {'x': np.arange(7)})\n"
        "print(cache.take_notes())\n",
        {cache.CACHE_ENV: str(folder), secret.SECRET_ENV: "one"})
    assert out.splitlines() == ["True", "[]"]
    assert cache.load("child")["x"].tolist() == list(range(7))
    assert cache.take_notes() == []


def test_processes_with_different_secrets_recompute(folder, monkeypatch):
    path = cache.store("parent", ARRAYS)
    out = _child(
        "import numpy as np\n"
        "from lipscript.viseme import cache\n"
        "print(cache.load('parent'))\n"
        "print(cache.take_notes())\n"
        "cache.store('parent', {'x': np.arange(7)})\n",  # recomputed and replaced
        {cache.CACHE_ENV: str(folder), secret.SECRET_ENV: "two"})
    assert out.splitlines() == ["None", repr([_refusal(path, FORGED)])]
    assert cache.load("parent") is None  # the child's entry, under "two"
    assert cache.take_notes() == [_refusal(path, FORGED)]
    monkeypatch.setenv(secret.SECRET_ENV, "two")
    assert cache.load("parent")["x"].tolist() == list(range(7))


def test_the_secret_is_hex_or_text():
    assert secret.parse_secret("00ff10") == b"\x00\xff\x10"
    assert secret.parse_secret(" 00FF10\n") == b"\x00\xff\x10"
    assert secret.parse_secret("correct horse") == b"correct horse"
    assert secret.parse_secret("abc") == b"abc"  # odd-length: text


def test_the_key_file_is_created_private_and_reused(key_folder, monkeypatch):
    path = cache.store("k1", ARRAYS)
    key_file = key_folder / secret.KEY_FILE
    text = key_file.read_text()
    assert len(text) == 65 and text.endswith("\n") and bytes.fromhex(text)
    if os.name == "posix":
        assert stat.S_IMODE(key_file.stat().st_mode) == 0o600
    assert [p.name for p in key_folder.iterdir()] == [secret.KEY_FILE]
    monkeypatch.setattr(secret, "_loaded", {})  # as a new process would: read it again
    assert cache.load("k1") is not None
    assert key_file.read_text() == text and cache.take_notes() == []
    # Its text as the environment's secret gives the same key (for a cluster to share).
    monkeypatch.setenv(secret.SECRET_ENV, text.strip())
    assert cache.load("k1") is not None
    monkeypatch.delenv(secret.SECRET_ENV)
    key_file.unlink()  # a new key: the old entries are refused
    monkeypatch.setattr(secret, "_loaded", {})
    assert cache.load("k1") is None
    assert cache.take_notes() == [_refusal(path, FORGED)]


def test_racing_threads_and_processes_end_with_one_key(tmp_path):
    key_file = tmp_path / "config" / secret.KEY_FILE
    barrier = threading.Barrier(8)
    keys = []

    def create():
        barrier.wait()
        keys.append(secret._read_or_create(key_file))

    threads = [threading.Thread(target=create) for _ in range(8)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert len(keys) == 8 and len(set(keys)) == 1
    assert keys[0] == bytes.fromhex(key_file.read_text())
    # Processes, each the first to find no file: they load the module alone (not the
    # package, which imports NumPy), so that they start within the wait and race.
    key_file = tmp_path / "other" / secret.KEY_FILE
    code = ("import importlib.util, sys, time\nfrom pathlib import Path\n"
            "spec = importlib.util.spec_from_file_location('secret', sys.argv[3])\n"
            "secret = importlib.util.module_from_spec(spec)\nspec.loader.exec_module(secret)\n"
            "while time.time() < float(sys.argv[2]): pass\n"
            "print(secret._read_or_create(Path(sys.argv[1])).hex())\n")
    import time

    start = str(time.time() + 0.5)
    children = [subprocess.Popen([sys.executable, "-c", code, str(key_file), start,
                                  secret.__file__], stdout=subprocess.PIPE, text=True)
                for _ in range(4)]
    printed = {child.communicate(timeout=60)[0].strip() for child in children}
    assert printed == {key_file.read_text().strip()}
    assert [p.name for p in key_file.parent.iterdir()] == [secret.KEY_FILE]


def test_without_a_usable_key_file_a_run_has_its_own_key_and_one_warning(key_folder):
    key_folder.parent.write_text("a file where the config folder should be")
    assert cache.store("k1", ARRAYS) is not None
    assert cache.store("k2", ARRAYS) is not None
    assert cache.load("k1") is not None and cache.load("k2") is not None  # within the run
    key_file = key_folder / secret.KEY_FILE
    assert cache.take_notes() == [
        f"cannot read or create the key file {key_file} (Not a directory): cache entries are "
        "signed with a key of this run only and cannot be reused across runs; set "
        "LIPSCRIPT_CACHE_SECRET to keep them"]


def test_a_damaged_key_file_is_not_used(key_folder):
    key_folder.mkdir(parents=True)
    key_file = key_folder / secret.KEY_FILE
    key_file.write_text("00" * 8)
    assert cache.store("k1", ARRAYS) is not None
    assert key_file.read_text() == "00" * 8  # never replaced behind the user's back
    assert cache.take_notes() == [
        f"cannot read or create the key file {key_file} (it does not hold 64 hex digits; "
        "delete it for a new key): cache entries are signed with a key of this run only and "
        "cannot be reused across runs; set LIPSCRIPT_CACHE_SECRET to keep them"]


@pytest.mark.slow
def test_the_face_cache_shares_by_secret_and_refuses_a_forged_face(folder, monkeypatch):
    """The real cache nearest at hand: the built default face (a build takes seconds)."""
    import lipscript.face
    from lipscript import face_cache
    from test_face_cache import _arrays

    _child("from lipscript.face_cache import default_face\ndefault_face()\n",
           {cache.CACHE_ENV: str(folder), secret.SECRET_ENV: "one"})
    (path,) = folder.glob("face-*.npz")
    builds = []
    build = lipscript.face.default_face
    monkeypatch.setattr(lipscript.face, "default_face",
                        lambda *a, **k: builds.append(1) or build(*a, **k))
    face_cache._cached.cache_clear()
    clean = dict(_arrays(face_cache.default_face()))
    assert builds == [] and cache.take_notes() == []  # the child's face, read
    # Its arrays changed and signed with the plain SHA-256 anyone can compute:
    members = _members(path)
    header_text = str(members.pop("__header__")[()])
    members.pop("__hmac__")
    name = next(n for n in sorted(members) if members[n].dtype.kind == "f")
    members[name] = members[name] + 0.5
    np.savez(path, **members, __header__=np.array(header_text),
             __hmac__=np.array(_plain_sha256(members, header_text)))
    face_cache._cached.cache_clear()
    rebuilt = dict(_arrays(face_cache.default_face()))
    assert builds == [1] and cache.take_notes() == [_refusal(path, FORGED)]
    assert rebuilt.keys() == clean.keys()
    for k in clean:  # built here and in the child: the same numbers, to rounding
        if clean[k].dtype.kind == "f":
            assert np.allclose(rebuilt[k], clean[k], rtol=1e-12, atol=1e-12), k
        else:
            assert np.array_equal(rebuilt[k], clean[k]), k
    # Under another secret the (rewritten) entry is refused and the face built again.
    monkeypatch.setenv(secret.SECRET_ENV, "two")
    face_cache._cached.cache_clear()
    face_cache.default_face()
    assert builds == [1, 1] and cache.take_notes() == [_refusal(path, FORGED)]
    face_cache._cached.cache_clear()
