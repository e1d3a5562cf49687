"""A fuzz corpus for every importer and both manifest kinds: mutations of valid files
(byte flips, truncations, huge numbers, deep nesting, bad UTF-8, byte-order marks, NULs,
lines duplicated or removed, lone surrogates), made deterministically from fixed seeds.

Every outcome must be a parsed script that plans (or, for a manifest, its jobs) or a
LipscriptError whose diagnostics name the file and, where they are positioned, a line the
file has — never another exception, never a hang (each case runs under an alarm), and the
largest cases within a bounded memory (tracemalloc).
"""

from __future__ import annotations

import random
import signal
import tracemalloc
from contextlib import contextmanager
from pathlib import Path

import pytest

from lipscript.batch.manifest import read_manifests
from lipscript.errors import LipscriptError
from lipscript.interchange import import_file
from lipscript.timeline import plan

DATA = Path(__file__).parent / "data" / "interchange"
#: Cases per file kind (each importer's formats and both manifests).
CASES = 300
#: A case that runs this long has hung (it is no timing goal: a case takes milliseconds).
HANG_S = 20

#: (kind, import format or None for a manifest, file name, valid content).
SEEDS = {
    "textgrid": ("textgrid", "f.TextGrid", (DATA / "hello_arpabet.TextGrid").read_bytes()),
    "gentle": ("gentle", "f.json", (DATA / "hello_gentle.json").read_bytes()),
    "rhubarb-tsv": ("rhubarb", "f.tsv", (DATA / "hello_rhubarb.tsv").read_bytes()),
    "rhubarb-json": ("rhubarb", "f.json", (DATA / "hello_rhubarb.json").read_bytes()),
    "rhubarb-xml": ("rhubarb", "f.xml", (DATA / "hello_rhubarb.xml").read_bytes()),
    "azure": ("azure", "f.json", (DATA / "hello_azure.json").read_bytes()),
    "polly": ("polly", "f.marks", (DATA / "mary_polly.marks").read_bytes()),
    "papagayo": ("papagayo", "f.pgo", (DATA / "hello.pgo").read_bytes()),
    "moho": ("moho", "f.dat", (DATA / "hello.dat").read_bytes()),
    "manifest-csv": (None, "m.csv", b"script,output,view,fps,size,crf,format\n"
                     b"a.lips,a.mp4,front,30,640x480,20,mp4\n"
                     b"b.lips,,\"front,side\",29.97,,,\n"
                     b"c.lips,c,side,,320x240,,gif\n"),
    "manifest-jsonl": (None, "m.jsonl", b'{"script": "a.lips", "output": "a.mp4", "fps": 30}\n'
                       b'{"script": "b.lips", "view": ["front", "side"], "size": [640, 480]}\n'
                       b'{"text": "hello there", "output": "hi.mp4", "crf": 23}\n'),
}

HUGE = [b"1e200000000", b"-1e-200000000", b"9" * 5000, b"1" + b"0" * 400, b"1e308",
        b"1E+99999", b"0." + b"0" * 200 + b"1", b"1e-7", b"1000001"]
WORDS = [b"\x00", b"\xff", b"\xc3", b"\xed\xa0\x80", b"\\ud800", b"\\udfff\\ud800", b'"',
         b"\\", b"<", b"&amp;", b"]]>", b"{", b"[", b"}", b"]", b",", b":", b"\t", b"\n",
         b"\r\n", b"<exists>", b'""', b"-", b"nan", b"Infinity", b"../../etc/passwd",
         b"/dev/zero", b"\xe2\x80\xa8", b"\xef\xbb\xbf", b"%s", b"\xd9\xa3", b"\\u0000",
         b"\\n", b"\\u2028"]


def _number_spans(data: bytes) -> list:
    """(start, end) of each run of digits (with a sign, point or exponent) in ``data``."""
    import re

    return [m.span() for m in re.finditer(rb"-?[0-9]+(?:\.[0-9]+)?(?:[eE][-+]?[0-9]+)?", data)]


def mutate(data: bytes, rng: random.Random, heavy: bool = False) -> bytes:
    """One to three random mutations of ``data``; ``heavy``: with repeats that make files
    of tens of kilobytes and nesting thousands deep (the slow corpus)."""
    for _ in range(rng.choice((1, 1, 2, 3))):
        data = _mutation(data, rng, heavy)
    return data


def _mutation(data: bytes, rng: random.Random, heavy: bool) -> bytes:
    kind = rng.randrange(12)
    at = rng.randrange(len(data) + 1)
    if kind == 0 and data:  # byte flips
        data = bytearray(data)
        for _ in range(rng.randint(1, 4)):
            data[rng.randrange(len(data))] = rng.randrange(256)
        return bytes(data)
    if kind == 1:  # truncation
        return data[:at]
    if kind == 2:  # a huge or odd number in place of one
        spans = _number_spans(data)
        if spans:
            start, end = rng.choice(spans)
            return data[:start] + rng.choice(HUGE) + data[end:]
        return data[:at] + rng.choice(HUGE) + data[at:]
    if kind == 3:  # deep nesting
        depth = rng.choice((63, 64, 65, 200, 1000, 5000) if heavy else (63, 64, 65, 1000))
        opener, closer = rng.choice(((b"[", b"]"), (b"{\"a\":", b"}"), (b"<a>", b"</a>")))
        return data[:at] + opener * depth + (closer * depth if rng.random() < 0.7 else b"") \
            + data[at:]
    if kind == 4:  # a byte-order mark
        return rng.choice((b"\xef\xbb\xbf", b"\xff\xfe", b"\xfe\xff")) + data
    if kind == 5:  # text re-encoded as UTF-16
        try:
            return data.decode("utf-8").encode(rng.choice(("utf-16", "utf-16-le")))
        except UnicodeDecodeError:
            return data
    if kind in (6, 7):  # a line duplicated or removed
        lines = data.split(b"\n")
        index = rng.randrange(len(lines))
        if kind == 6:
            lines.insert(index, lines[index] * rng.choice((1, 1, 50 if heavy else 5)))
        else:
            del lines[index]
        return b"\n".join(lines)
    if kind == 8:  # a key or an element's name duplicated, or renamed
        import re

        keys = [m.span() for m in re.finditer(rb'"[A-Za-z]+"\s*:\s*[^,}\]]+|<[A-Za-z]+', data)]
        if keys:
            start, end = rng.choice(keys)
            if rng.random() < 0.5:
                return data[:end] + b", " + data[start:end] + data[end:]
            return data[:start + 1] + b"x" + data[start + 1:]
        return data
    if kind == 9:  # a word of trouble inserted
        return data[:at] + rng.choice(WORDS) + data[at:]
    if kind == 10:  # a span of the file repeated many times
        end = min(len(data), at + rng.randint(1, 40))
        times = rng.choice((2, 100, 2000) if heavy else (2, 3, 20))
        return data[:end] + data[at:end] * times + data[end:]
    # splice with another seed
    other = rng.choice(list(SEEDS.values()))[2]
    cut = rng.randrange(len(other) + 1)
    return data[:at] + other[cut:]


@contextmanager
def alarm(seconds: int, what: str):
    """Fail the case (rather than hang the run) when it takes ``seconds``."""
    def expired(signum, frame):
        raise TimeoutError(f"{what} ran {seconds} s: a hang")

    previous = signal.signal(signal.SIGALRM, expired)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


def check_outcome(path: Path, data: bytes, fmt) -> str:
    """Import or read ``path`` (holding ``data``); 'ok' or 'error', or an AssertionError
    naming the case when the outcome is not a script or a diagnostic naming the file."""
    line_count = data.count(b"\n") + 1
    try:
        with alarm(HANG_S, path.name):
            if fmt is None:
                read_manifests([str(path)])
            else:
                imported = import_file(path, fmt)
                for warning in imported.script.warnings:
                    assert warning.filename == str(path), warning.render()
                # What lipc check does next: an import the planner refuses would be an
                # error at a line of a script the user never saw.
                plan(imported.script)
        return "ok"
    except LipscriptError as error:
        diagnostics = getattr(error, "diagnostics", None)
        if diagnostics is None:  # a plain LipscriptError: its message names the file
            assert str(error).startswith(str(path)), str(error)
            return "error"
        for diagnostic in diagnostics:
            assert diagnostic.filename == str(path), diagnostic.render()
            if diagnostic.span is not None:
                assert 1 <= diagnostic.span.line <= line_count, diagnostic.render()
                assert diagnostic.span.column >= 1, diagnostic.render()
            assert "Traceback" not in diagnostic.render()
        return "error"


def corpus(kind: str, heavy: bool = False):
    """The :data:`CASES` mutated files of ``kind`` (the valid seed first), deterministic."""
    rng = random.Random(f"lipscript-fuzz-{kind}{'-heavy' if heavy else ''}")
    seed = SEEDS[kind][2]
    yield seed
    for _ in range(CASES - 1):
        yield mutate(seed, rng, heavy)


@pytest.mark.parametrize("kind", sorted(SEEDS))
def test_every_mutation_is_a_script_or_a_diagnostic_naming_the_file(kind, tmp_path):
    run_corpus(kind, tmp_path, heavy=False)


@pytest.mark.slow
@pytest.mark.parametrize("kind", sorted(SEEDS))
def test_every_heavy_mutation_is_a_script_or_a_diagnostic_naming_the_file(kind, tmp_path):
    """Files of tens of kilobytes, thousands of repeated rows, nesting 5,000 deep."""
    run_corpus(kind, tmp_path, heavy=True)


def run_corpus(kind: str, tmp_path: Path, heavy: bool) -> None:
    fmt, name, _ = SEEDS[kind]
    folder = tmp_path / "in"
    folder.mkdir()
    path = folder / name
    outcomes = {"ok": 0, "error": 0}
    for number, data in enumerate(corpus(kind, heavy)):
        path.write_bytes(data)
        try:
            outcomes[check_outcome(path, data, fmt)] += 1
        except Exception as failure:  # name the case so it can be made again
            raise AssertionError(f"{kind} case {number}: {type(failure).__name__}: "
                                 f"{failure}\n{data[:300]!r}") from failure
    assert sum(outcomes.values()) == CASES
    assert outcomes["ok"] >= 1 and outcomes["error"] >= CASES // 3, outcomes


@pytest.mark.parametrize("kind", ["gentle", "polly", "manifest-jsonl",
                                  pytest.param("textgrid", marks=pytest.mark.slow)])
def test_the_largest_cases_stay_within_bounded_memory(kind, tmp_path):
    """Deep nesting and long numbers, repeated through the file: peak well under 1 GB."""
    fmt, name, seed = SEEDS[kind]
    path = tmp_path / name
    cases = [b"[" * 100_000 + seed, seed.replace(b"0", b"9" * 5000),
             seed.replace(b"\n", b"\n" + b"1e200000000 " * 1000 + b"\n")]
    tracemalloc.start()
    try:
        for data in cases:
            path.write_bytes(data)
            check_outcome(path, data, fmt)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 1 << 30
