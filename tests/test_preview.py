"""lipc preview without a browser: the retiming of one phone's duration, the server's
token and folder rules, its loopback default and its diagnostics (the browser's tests are
tests/test_preview_browser.py)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import urllib.error
import urllib.request
from pathlib import Path

import pytest

from lipscript.commands import check_files
from lipscript.preview.retime import RetimeError, duration_text, retime_file, retimed_text
from lipscript.preview.server import Preview, PreviewServer

SAMPLES = Path(__file__).resolve().parent.parent / "samples"
#: A script with an error: its version is built without solving anything (fast).
BROKEN = "# a broken script\n@view front\nHH AH0 L OWX(0.2) |\n"


@pytest.mark.parametrize("line, column, token, seconds, new", [
    (8, 4, "AH0", 0.2, "AH0(0.2)"),             # no duration written: one is added
    (9, 9, "D(100ms)", 0.123, "D(120ms)"),      # milliseconds stay milliseconds
    (7, 1, "_(0.3)", 0.351, "_(0.35)"),         # rounded to the 10 ms grid
])
def test_a_retime_changes_only_that_tokens_duration(line, column, token, seconds, new):
    source = (SAMPLES / "hello.lips").read_text()
    lines = source.splitlines(keepends=True)
    text = lines[line - 1]
    assert text[column - 1:].startswith(token)
    lines[line - 1] = text[:column - 1] + new + text[column - 1 + len(token):]
    assert retimed_text(source, line, column, token, seconds) == "".join(lines)


def test_duration_text_keeps_the_unit_and_the_grid():
    from fractions import Fraction

    assert duration_text(Fraction(12, 100), "(100ms)") == "(120ms)"
    assert duration_text(Fraction(1, 5), None) == "(0.2)"
    assert duration_text(Fraction(1, 5), "(0.3s)") == "(0.2)"


def test_a_retimed_file_checks_and_keeps_every_other_byte(tmp_path, capsys):
    script = tmp_path / "hello.lips"
    original = (SAMPLES / "hello.lips").read_bytes()
    script.write_bytes(original)
    retime_file(script, 8, 10, "OW1", 0.3)
    data = script.read_bytes()
    assert data.replace(b"OW1(0.3)", b"OW1", 1) == original
    assert check_files([str(script)], out=sys.stdout, err=sys.stderr) == 0
    assert list(tmp_path.iterdir()) == [script]  # the atomic write left no temporary


def test_a_stale_or_refused_retime_writes_nothing(tmp_path):
    script = tmp_path / "hello.lips"
    script.write_bytes((SAMPLES / "hello.lips").read_bytes())
    with pytest.raises(RetimeError, match="no longer holds 'AA1'"):
        retime_file(script, 8, 4, "AA1", 0.2)
    plosive = tmp_path / "p.lips"
    plosive.write_text("_(0.2) p(0.1) AA1\n")
    with pytest.raises(RetimeError, match="error"):
        retime_file(plosive, 1, 8, "p(0.1)", 0.01)  # too short for a plosive's two states
    assert plosive.read_text() == "_(0.2) p(0.1) AA1\n"


@pytest.fixture
def served(tmp_path):
    """A preview server of a broken script in ``tmp_path/show`` (nothing is solved), with a
    file beside it and one outside the folder."""
    folder = tmp_path / "show"
    folder.mkdir()
    (folder / "a.lips").write_text(BROKEN)
    (folder / "note.txt").write_text("inside")
    (tmp_path / "secret.txt").write_text("outside")
    (folder / "link.txt").symlink_to(tmp_path / "secret.txt")
    preview = Preview(folder / "a.lips")
    server = PreviewServer(preview)
    thread = threading.Thread(target=server.serve_forever, kwargs={"poll_interval": 0.05}, daemon=True)
    thread.start()
    yield server
    server.shutdown()
    server.close()
    thread.join(timeout=5)


def _get(server, path: str, token: bool = True) -> tuple:
    host, port = server.server_address[:2]
    separator = "&" if "?" in path else "?"
    url = f"http://{host}:{port}{path}" + (f"{separator}token={server.preview.token}" if token else "")
    try:
        with urllib.request.urlopen(url, timeout=10) as response:
            return response.status, response.read()
    except urllib.error.HTTPError as error:
        return error.code, error.read()


def test_the_server_binds_loopback_and_refuses_requests_without_the_token(served):
    assert served.server_address[0] == "127.0.0.1"
    for path in ("/", "/api/version", "/files/note.txt", "/static/app.js"):
        assert _get(served, path, token=False)[0] == 403
        assert _get(served, path + "?token=wrong", token=False)[0] == 403
    assert _get(served, "/files/note.txt") == (200, b"inside")
    assert _get(served, "/static/three/VERSION")[0] == 200


@pytest.mark.parametrize("path", [
    "/files/../secret.txt", "/files/%2e%2e/secret.txt", "/files/link.txt",
    "/files//etc/passwd", "/static/../server.py", "/static/%2e%2e/%2e%2e/atomic.py",
])
def test_nothing_outside_the_folder_is_served(served, path):
    assert _get(served, path)[0] == 403


def test_a_broken_script_shows_the_compilers_diagnostics_exactly(served, capsys):
    status, body = _get(served, "/api/version")
    state = json.loads(body)
    assert status == 200 and state["good"] is None
    check_files([str(served.preview.path)], out=sys.stdout, err=sys.stderr)
    printed = capsys.readouterr().err
    assert printed == state["diagnostics"] + "\n" + f"{served.preview.path}: 1 error\n"
    assert "3:10: error: " in state["diagnostics"] and "^" in state["diagnostics"]


@pytest.mark.slow
def test_lipc_preview_warns_off_loopback_and_stops_on_sigterm_and_ctrl_c(tmp_path):
    script = tmp_path / "a.lips"
    script.write_text(BROKEN)
    for host, signum, status, said in (("0.0.0.0", signal.SIGTERM, 128 + signal.SIGTERM, "terminated"),
                                       ("127.0.0.1", signal.SIGINT, 130, "interrupted")):
        child = subprocess.Popen([sys.executable, "-m", "lipscript.cli", "preview", str(script),
                                  "--no-browser", "--host", host], stdout=subprocess.PIPE,
                                 stderr=subprocess.PIPE, text=True,
                                 env={**os.environ, "LIPSCRIPT_CACHE_SECRET": "lipscript-tests"})
        try:
            line = child.stdout.readline()
            assert line.startswith("lipc preview: a.lips at http://") and "?token=" in line
            child.send_signal(signum)
            out, err = child.communicate(timeout=30)
        finally:
            if child.poll() is None:
                child.kill()
                child.wait()
        assert child.returncode == status
        warned = "warning: serving on 0.0.0.0, not the loopback address" in err
        assert warned == (host == "0.0.0.0")
        assert err.strip().endswith(f"lipc: {said}")
        assert sorted(p.name for p in tmp_path.iterdir()) == ["a.lips"]


def _post(server, path: str, body: dict) -> tuple:
    host, port = server.server_address[:2]
    request = urllib.request.Request(f"http://{host}:{port}{path}?token={server.preview.token}",
                                     data=json.dumps(body).encode(), method="POST")
    try:
        with urllib.request.urlopen(request, timeout=60) as response:
            return response.status, json.loads(response.read())
    except urllib.error.HTTPError as error:
        return error.code, json.loads(error.read())


def test_an_export_request_is_checked_before_anything_runs(served):
    assert _post(served, "/api/export", {"kind": "film"}) == (
        409, {"error": "an export is of kind 'still' or 'video'"})
    assert _post(served, "/api/export", {"kind": "still", "view": "top"})[0] == 409
    assert _post(served, "/api/retime", {"line": 3})[0] == 409


@pytest.mark.slow
def test_an_export_of_a_broken_script_says_the_compilers_error(served):
    status, answer = _post(served, "/api/export", {"kind": "still", "time": 0.1})
    assert status == 200 and answer["ok"] is False and answer["output"] is None
    assert "error: unknown phoneme 'OWX'" in answer["message"]
    assert sorted(p.name for p in served.preview.folder.iterdir()) == ["a.lips", "link.txt", "note.txt"]


def test_the_page_ships_the_pinned_three_js():
    import lipscript.preview.server as server

    root = Path(__file__).resolve().parent.parent
    pinned = json.loads((root / ".ci" / "package.json").read_text())["dependencies"]["three"]
    static = server.STATIC / "three"
    assert (static / "VERSION").read_text().strip() == pinned
    header = (static / "three.core.js").read_text()[:200]
    assert "Copyright 2010-" in header and "MIT" in header
    # No URL the page would fetch from outside: every import is relative or mapped.
    for page in (server.STATIC / "index.html", server.STATIC / "app.js"):
        assert "http://" not in page.read_text() and "https://" not in page.read_text()


def test_a_missing_script_or_a_taken_port_is_one_error_line(tmp_path, capsys):
    import socket

    from lipscript.cli import main

    assert main(["preview", str(tmp_path / "nope.lips"), "--no-browser"]) == 1
    assert capsys.readouterr().err == f"{tmp_path / 'nope.lips'}: error: no such script file\n"
    script = tmp_path / "a.lips"
    script.write_text(BROKEN)
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        assert main(["preview", str(script), "--no-browser", "--port", str(port)]) == 1
    assert capsys.readouterr().err == (f"lipc preview: error: cannot listen on 127.0.0.1:{port}: "
                                       "Address already in use\n")


def _words(text: str) -> list:
    from lipscript.language.loader import parse
    from lipscript.preview.build import phones_and_words
    from lipscript.timeline import plan

    script = parse(text, "w.lips")
    return [(w["text"], round(w["start"], 3), round(w["end"], 3))
            for w in phones_and_words(plan(script).to_json(), script)[1]]


def test_a_hand_written_scripts_words_are_its_boundaries_groups():
    # hello.lips: each word's phones on a line of their own, the word in the comment after them.
    words = _words((SAMPLES / "hello.lips").read_text())
    assert [w for w, _, _ in words] == ["hello", "world", "how", "are", "you", "nice", "to", "meet", "you"]
    assert words[0][1:] == (0.3, 0.82) and words[1][1] == 0.82  # from its first phone to its last's end
    # Two groups on one line, a comment that is a remark, a word label, a quoted word, and
    # no boundary at all: the tokens, the label, the word; no words.
    text = ('_(0.2) HH AH0 | L OW1 |  # two words here\nM IY1 T |  # this is a longer remark than a word\n'
            '"hi": HH AY1 | "bob" |\n')
    assert [w for w, _, _ in _words(text)] == ["HH AH0", "L OW1", "M IY1 T", "hi", "bob"]
    assert _words("HH AH0 L OW1  # hello\n") == []


@pytest.mark.slow
def test_a_version_carries_the_renderers_draw_order_and_closed_surfaces(tmp_path):
    """The page draws the meshes in the renderer's order (the skin first, so what it hides
    fails the depth test unshaded) and its closed surfaces without back faces, by the
    ``.glb``'s mesh names."""
    import struct

    script = tmp_path / "hello.lips"
    script.write_text((SAMPLES / "hello.lips").read_text())
    preview = Preview(script)
    preview.rebuild()
    good = preview.state()["good"]
    blocks = dict(good["blocks"])
    assert good["blocks"][0] == ["skin", False]
    assert {name for name, culled in blocks.items() if culled} == {
        "eye.left", "eye.right", "teeth.upper", "teeth.lower", "head"}
    glb = preview.glb(good["glb"])
    length = struct.unpack_from("<I", glb, 12)[0]
    meshes = {mesh["name"] for mesh in json.loads(glb[20:20 + length])["meshes"]}
    assert set(blocks) == meshes


def test_a_save_in_place_is_read_once_it_is_over(monkeypatch):
    """A save in place truncates the file and then writes it: the watcher waits until the
    file's stamp holds still, so a rebuild never reads the empty file between the two."""
    from lipscript.preview import watch

    stamps = iter([(1, 100), (2, 0)] + [(3, 120)] * 50)   # seen, truncated, written
    last = [(3, 120)]

    def stamp(paths):
        last[0] = next(stamps, last[0])
        return last[0]

    monkeypatch.setattr(watch, "stamp", stamp)
    monkeypatch.setattr(watch, "SETTLE_SECONDS", 0.001)
    seen, done = [], threading.Event()
    watcher = watch.Watcher(lambda: ["talk.lips"], lambda: (seen.append(last[0]), done.set()),
                            poll=0.001).start()
    try:
        assert done.wait(10)
        threading.Event().wait(0.05)   # later looks see the same stamp: no second call
    finally:
        watcher.stop()
    assert seen == [(3, 120)]
