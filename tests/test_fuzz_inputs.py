"""A deterministic fuzz corpus of the user's text inputs: scripts, lexicons, viseme YAML
and face sidecars, each mutated from valid files (byte flips, truncation, huge numbers,
bad UTF-8, a BOM, NUL, YAML tags, impossible dates, deep nesting, lines lost or doubled).

Every outcome parses, or raises a LipscriptError whose message starts with the file's
name, then its line:col where the format has positions, then ``error:``: never another
exception (a traceback at the command line)."""

from __future__ import annotations

import random
import re
import shutil
from pathlib import Path

import numpy as np
import pytest
import trimesh
import yaml

from lipscript.errors import LipscriptError, ScriptError
from lipscript.face import load_face
from lipscript.language import parse_bytes
from lipscript.speech.lexicon import LexiconError, UserLexicon
from lipscript.viseme.format import load_viseme

ROOT = Path(__file__).resolve().parent.parent
CASES = 300
HUGE = b"1" + b"0" * 5000

#: Values put in place of a YAML value or a script's duration.
_VALUES = [b"2001-02-30", b"2001-13-01", b"x", b".inf{}", b"!!float x", b"!!int 0xZZ",
           b"!!timestamp 2001-02-30", b"!!python/object:os.system", b"!!binary ???",
           b"~", b"[]", b"{}", b"-1", b".nan", b"1e999999", HUGE, b"-" + HUGE, b"&a [*a]",
           b"*nothing", b"[" * 200 + b"]" * 200, b"{a: " * 80 + b"1" + b"}" * 80,
           b"\"unclosed", b"'\xff'", b"\x00", b"true", b"0o777", b"0x1F", b"1_000"]


def _mutate(data: bytes, rnd: random.Random, deep: int = 5000) -> bytes:
    """One deterministic mutation of ``data`` (``deep``: how deep the nesting put before
    it; every bracket is an error of its own in a script)."""
    kind = rnd.randrange(10)
    lines = data.split(b"\n")
    if kind == 0:   # byte flips
        data = bytearray(data)
        for _ in range(rnd.randint(1, 4)):
            i = rnd.randrange(len(data))
            data[i] ^= 1 << rnd.randrange(8)
        return bytes(data)
    if kind == 1:   # truncation
        return data[:rnd.randrange(len(data))]
    if kind == 2:   # a value (after ': ' or in parentheses) replaced
        i = rnd.randrange(len(lines))
        line = lines[i]
        value = rnd.choice(_VALUES)
        if b": " in line:
            lines[i] = line[:line.index(b": ") + 2] + value
        elif b"(" in line:
            lines[i] = line[:line.index(b"(") + 1] + value + b")"
        else:
            lines[i] = line + b" " + value
        return b"\n".join(lines)
    if kind == 3:   # a number made huge
        numbers = list(re.finditer(rb"[0-9]+(?:\.[0-9]+)?", data))
        if numbers:
            m = rnd.choice(numbers)
            return data[:m.start()] + rnd.choice([HUGE, b"1e999999999", b"99999999999999999999",
                                                   b"0.000000000000000000000001"]) + data[m.end():]
        return data + HUGE
    if kind == 4:   # bad UTF-8
        i = rnd.randrange(len(data) + 1)
        return data[:i] + rnd.choice([b"\xff", b"\xc3", b"\xed\xa0\x80", b"\xf8\x88\x80\x80"]) + data[i:]
    if kind == 5:   # a byte-order mark (UTF-8, or UTF-16 which is not UTF-8)
        return rnd.choice([b"\xef\xbb\xbf", b"\xff\xfe", b"\xef\xbb\xbf\xef\xbb\xbf"]) + data
    if kind == 6:   # NUL
        i = rnd.randrange(len(data) + 1)
        return data[:i] + b"\x00" * rnd.randint(1, 3) + data[i:]
    if kind == 7:   # a line lost, doubled or moved
        i = rnd.randrange(len(lines))
        choice = rnd.randrange(3)
        if choice == 0:
            del lines[i]
        elif choice == 1:
            lines.insert(i, lines[i])
        else:
            lines.insert(rnd.randrange(len(lines)), lines.pop(i))
        return b"\n".join(lines)
    if kind == 8:   # deep nesting or a tag at the start
        return rnd.choice([b"[" * deep, b"{" * deep, b"- " * deep + b"x\n",
                           b"!!map\n", b"%YAML 9.9\n---\n", b"--- !!set\n"]) + data
    # an indentation change
    i = rnd.randrange(len(lines))
    lines[i] = rnd.choice([b"  ", b"\t", b""]) + lines[i].lstrip()
    return b"\n".join(lines)


def _corpus(sources: list[bytes], seed: int, deep: int = 5000) -> list[bytes]:
    rnd = random.Random(seed)
    cases = []
    while len(cases) < CASES:
        data = rnd.choice(sources)
        for _ in range(rnd.choice([1, 1, 2])):
            data = _mutate(data, rnd, deep) if data else data
        cases.append(data)
    return cases


def _located(message: str, path: Path) -> bool:
    """Whether ``message`` starts ``PATH[:LINE:COL]: error: ``."""
    return re.match(rf"{re.escape(str(path))}(?::\d+:\d+)?: error: ", message) is not None


# -- scripts ------------------------------------------------------------------------------


def test_mutated_scripts_parse_or_give_diagnostics(tmp_path, monkeypatch):
    # Unknown words are errors here, not guessed by espeak-ng (a process per word).
    monkeypatch.setattr("lipscript.language.words.letter_to_sound", lambda: None)
    sources = [p.read_bytes() for p in sorted((ROOT / "samples").glob("*.lips"))]
    shutil.copy(ROOT / "samples" / "names.dict", tmp_path / "names.dict")
    outcomes = {"parsed": 0, "errors": 0}
    for index, data in enumerate(_corpus(sources, 1, deep=100)):
        name = f"case{index}.lips"
        try:
            parse_bytes(data, name, folder=tmp_path)
            outcomes["parsed"] += 1
        except ScriptError as error:
            outcomes["errors"] += 1
            for diagnostic in error.diagnostics:
                assert re.match(rf"{name}(:\d+:\d+)?: error: ", diagnostic.render()), \
                    (data[:200], diagnostic.render())
    assert outcomes["errors"] > 100 and sum(outcomes.values()) == CASES


# -- lexicons -----------------------------------------------------------------------------


def test_mutated_lexicons_load_or_give_diagnostics(tmp_path):
    sources = [(ROOT / "samples" / "names.dict").read_bytes(),
               b";;; a comment\nlipscript L IH1 P S K R IH2 P T\ntomato(2) T AH0 M AA1 T OW2\n"]
    errors = 0
    for index, data in enumerate(_corpus(sources, 2)):
        path = tmp_path / f"case{index}.dict"
        path.write_bytes(data)
        try:
            UserLexicon.load(path)
        except LexiconError as error:
            errors += 1
            for diagnostic in error.diagnostics:
                assert _located(diagnostic.render(), path), diagnostic.render()
    assert errors > 100


# -- viseme files -------------------------------------------------------------------------


def test_mutated_viseme_files_load_or_give_located_errors(tmp_path):
    sources = [p.read_bytes() for p in sorted((ROOT / "visemes").glob("*.yaml"))
               if p.stem not in ("phonemes", "coarticulation")]
    errors = 0
    for index, data in enumerate(_corpus(sources, 3)):
        folder = tmp_path / f"case{index}"
        folder.mkdir()
        # The file is named by its own 'name' when it still has one (else a name mismatch).
        match = re.search(rb"^name: *([A-Za-z]+) *$", data, re.M)
        path = folder / f"{(match.group(1).decode() if match else 'xx')}.yaml"
        path.write_bytes(data)
        try:
            load_viseme(path)
        except LipscriptError as error:
            errors += 1
            assert re.match(rf"{re.escape(str(path))}:\d+:\d+: error: ", str(error)), str(error)
    assert errors > 100


# -- face sidecars ------------------------------------------------------------------------


def _small_face(folder: Path) -> tuple[Path, bytes]:
    """A hand-made symmetric 9 x 7 grid face and its sidecar's bytes."""
    columns, rows = 9, 7
    xx, yy = np.meshgrid(np.linspace(-4.0, 4.0, columns), np.linspace(-3.0, 3.0, rows))
    vertices = np.column_stack([xx.ravel(), yy.ravel(), -0.05 * xx.ravel() ** 2])
    index = np.arange(columns * rows).reshape(rows, columns)
    a, b, c, d = index[:-1, :-1], index[:-1, 1:], index[1:, 1:], index[1:, :-1]
    tris = []
    for r in range(rows - 1):
        for k in range(columns - 1):
            if k < (columns - 1) // 2:
                tris += [[a[r, k], b[r, k], d[r, k]], [b[r, k], c[r, k], d[r, k]]]
            else:
                tris += [[a[r, k], b[r, k], c[r, k]], [a[r, k], c[r, k], d[r, k]]]
    trimesh.Trimesh(vertices, np.array(tris), process=False).export(folder / "small.obj")
    node = lambda r, k: int(index[r, columns // 2 + k])
    landmarks = {f"outer.{k}": node(4, min(k, 10 - k, 4)) for k in range(11)}
    landmarks.update({f"inner.{k}": node(3, min(k, 11 - k, 4)) for k in range(12)})
    landmarks.update({f"chin.{k}": node(2 - k // 3, 0) for k in range(6)})
    landmarks.update({f"jaw.{k}": node(k % 3, 4) for k in range(6)})
    landmarks["nose.tip"] = node(5, 0)
    sidecar = {"format": "lipscript-face 1", "poisson": 0.3, "thickness": 0.5, "young": 100,
               "regions": {"chin": {"young": 1000, "triangles": [0, 1, 2, 3]}},
               "landmarks": landmarks, "chains": {"chin.midline": [node(0, 0), node(1, 0)]},
               "supports": {"all": index[-1].tolist(), "w": index[0].tolist()},
               "mirror": index[:, ::-1].ravel().tolist()}
    text = yaml.safe_dump(sidecar, sort_keys=False, default_flow_style=None)
    return folder / "small.obj", text.encode()


def _sidecar_errors(tmp_path, load) -> int:
    mesh, valid = _small_face(tmp_path)
    sidecar = mesh.with_suffix(".yaml")
    sidecar.write_bytes(valid)
    load(mesh)   # the unmutated sidecar loads
    errors = 0
    for data in _corpus([valid], 4):
        sidecar.write_bytes(data)
        try:
            load(mesh)
        except LipscriptError as error:
            errors += 1
            assert re.match(rf"{re.escape(str(sidecar))}(:\d+:\d+)?: error: ", str(error)), \
                (data[:300], str(error))
    return errors


def test_mutated_sidecars_are_read_or_give_located_errors(tmp_path, monkeypatch):
    """Every sidecar key read and validated (the skin's body), the mesh read once."""
    from lipscript.face import importer
    from lipscript.face import sidecar as S

    meshes = {}
    real = importer.load_mesh
    monkeypatch.setattr(importer, "load_mesh",
                        lambda path: meshes.setdefault(str(path), real(path)))

    def read(mesh):
        path = S.sidecar_path(mesh)
        reader = S.SidecarReader(path, S.read_sidecar(path))
        reader.check_keys(S.SKIN_KEYS)
        importer._read_body(reader, mesh, (S.REQUIRED_LANDMARKS, S.OPTIONAL_LANDMARKS),
                            S.KNOWN_CHAINS, S.MIDLINE_LANDMARKS)

    assert _sidecar_errors(tmp_path, read) > 100


@pytest.mark.slow
def test_mutated_sidecars_load_whole_faces_or_give_located_errors(tmp_path):
    assert _sidecar_errors(tmp_path, load_face) > 100
