"""lipc batch manifests: folders, globs, scripts, CSV and JSONL -> jobs; every mistake a
positioned diagnostic before anything runs; the command line's usage errors."""

from __future__ import annotations

import json
from fractions import Fraction
import os
import time

import pytest

from lipscript.batch import Job, JobOptions, ManifestError, read_manifests
from lipscript.batch.digest import engine_digest, job_hash
from lipscript.cli import main


@pytest.fixture
def corpus(tmp_path, monkeypatch):
    """A folder with two scripts and a subfolder with one; the test runs inside tmp_path."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "corpus" / "more").mkdir(parents=True)
    (tmp_path / "corpus" / "a.lips").write_text("l a\n")
    (tmp_path / "corpus" / "b.lips").write_text("u p\n")
    (tmp_path / "corpus" / "more" / "c.lips").write_text("m i\n")
    (tmp_path / "corpus" / "notes.txt").write_text("not a script\n")
    return tmp_path


def _outputs(jobs):
    return [job.output for job in jobs]


def test_a_folder_gives_its_scripts_not_its_subfolders(corpus):
    jobs = read_manifests(["corpus"])
    mp4 = JobOptions(format="mp4")
    assert jobs == [Job(os.path.join("corpus", "a.lips"), "a.mp4", mp4),
                    Job(os.path.join("corpus", "b.lips"), "b.mp4", mp4)]


def test_a_glob_names_outputs_by_their_path_below_the_first_wildcard(corpus):
    jobs = read_manifests(["corpus/**/*.lips"], JobOptions(format="png", size=(160, 120)))
    assert _outputs(jobs) == ["a", "b", "more/c"]
    assert [job.script for job in jobs] == [os.path.join("corpus", "a.lips"),
                                            os.path.join("corpus", "b.lips"),
                                            os.path.join("corpus", "more", "c.lips")]
    assert {job.options for job in jobs} == {JobOptions(format="png", size=(160, 120))}


def test_several_views_give_one_output_each(corpus):
    jobs = read_manifests(["corpus/a.lips"], JobOptions(views=("front", "side"), format="gif"))
    assert [(job.output, job.options.view) for job in jobs] == [("a.front.gif", "front"),
                                                                ("a.side.gif", "side")]


def test_a_csv_row_names_script_output_and_options_relative_to_the_manifest(corpus):
    (corpus / "faces").mkdir()
    (corpus / "lists").mkdir()
    (corpus / "lists" / "corpus.csv").write_text(
        "Script, Output ,view,size,fps,format,face,interp,background,quality,crf,method\n"
        "../corpus/a.lips,a-front.mp4,front,320x240,25,,,linear,#101010,draft,30,Min-Force\n"
        "\n"
        '../corpus/b.lips,b,"front,side",,,png,../faces/f.obj,,,,\n'
        "../corpus/a.lips,,,,,webm,,,,,\n")
    jobs = read_manifests(["lists/corpus.csv"], JobOptions(size=(160, 120), crf=20,
                                                           quality="best"))
    origin = os.path.join("lists", "corpus.csv")
    a, b = os.path.join("corpus", "a.lips"), os.path.join("corpus", "b.lips")
    face = str(corpus / "faces" / "f.obj")
    assert jobs == [
        Job(a, "a-front.mp4", JobOptions(format="mp4", views=("front",), size=(320, 240),
                                         fps="25", interp="linear", background="#101010",
                                         quality="draft", crf=30, method="min-force"),
            f"{origin}:2"),
        Job(b, "b.front", JobOptions(format="png", views=("front",), size=(160, 120),
                                     face=face, quality="best"), f"{origin}:4"),
        Job(b, "b.side", JobOptions(format="png", views=("side",), size=(160, 120), face=face,
                                    quality="best"), f"{origin}:4"),
        # The command's --crf 20 is a default for mp4 and webm rows only.
        Job(a, "a.webm", JobOptions(format="webm", size=(160, 120), quality="best", crf=20),
            f"{origin}:5"),
    ]


def test_a_jsonl_manifest_takes_lists_and_numbers(corpus):
    (corpus / "m.jsonl").write_text(
        json.dumps({"script": "corpus/a.lips", "view": ["front", "both"], "size": [64, 48],
                    "fps": 12.5, "crf": 23.0}) + "\n\n"
        + json.dumps({"script": "corpus/b.lips", "output": "sub/b.gif", "interp": None}) + "\n")
    jobs = read_manifests(["m.jsonl"])
    assert [(j.output, j.options.view, j.options.size, j.options.fps, j.options.crf, j.origin)
            for j in jobs] == [
        ("a.front.mp4", "front", (64, 48), Fraction(25, 2), 23, "m.jsonl:1"),
        ("a.both.mp4", "both", (64, 48), Fraction(25, 2), 23, "m.jsonl:1"),
        ("sub/b.gif", None, None, None, None, "m.jsonl:3")]


def test_every_mistake_of_every_manifest_is_reported_at_its_cell(corpus):
    (corpus / "bad.csv").write_text(
        "script,output,view,size,colour,audio\n"
        "a.lips,a.mp4,fornt,640x480,red,a.wav\n"
        "b.lips,../b.mp4,front,big,,\n"
        ",c.mp4,side,,,\n")
    (corpus / "m.jsonl").write_text(
        '{"script": "a.lips", "view": ["front", "side"]}\n'
        '{"script": "b.lips", "fps": 0}\n'
        '{"script": "b.lips" "x": 1}\n'
        "[1]\n"
        '{"script": "a.lips", "output": "a.front.mp4"}\n'
        '{"script": "a.lips", "output": "x.gif", "format": "mp4", "crf": 5}\n')
    with pytest.raises(ManifestError) as caught:
        read_manifests(["bad.csv", "m.jsonl", "nothere"])
    assert str(caught.value) == (
        "bad.csv:1:25: error: unknown column 'colour'\n"
        "script,output,view,size,colour,audio\n"
        "                        ^~~~~~\n"
        "  hint: the columns are 'script', 'text', 'audio', 'output', 'format', 'view', "
        "'size', 'fps', 'face', 'interp', 'background', 'quality', 'crf' and 'method'\n"
        "bad.csv:2:14: error: unknown view 'fornt': use 'front', 'side', 'both' or "
        "'three-quarter'\n"
        "a.lips,a.mp4,fornt,640x480,red,a.wav\n"
        "             ^~~~~\n"
        "  hint: did you mean 'front'?\n"
        "bad.csv:2:32: error: a script names its sound itself (@audio); 'audio' goes with a "
        "'text' (the words spoken in it)\n"
        "a.lips,a.mp4,fornt,640x480,red,a.wav\n"
        "                               ^~~~~\n"
        "bad.csv:3:8: error: output '../b.mp4' leaves the output folder ('..')\n"
        "b.lips,../b.mp4,front,big,,\n"
        "       ^~~~~~~~\n"
        "bad.csv:3:23: error: frame size 'big' is not of the form WxH (e.g. 640x480)\n"
        "b.lips,../b.mp4,front,big,,\n"
        "                      ^~~\n"
        "bad.csv:4:1: error: the row names no input (a 'script' or a 'text' cell)\n"
        ",c.mp4,side,,,\n"
        "^\n"
        "m.jsonl:2:22: error: invalid frame rate 0: it must be above 0 and at most 1000 "
        "frames per second\n"
        '{"script": "b.lips", "fps": 0}\n'
        "                     ^~~~~\n"
        "m.jsonl:3:21: error: invalid JSON: expected ',' or '}' in an object\n"
        '{"script": "b.lips" "x": 1}\n'
        "                    ^\n"
        "m.jsonl:4:1: error: each line must be a JSON object, e.g. "
        '{"script": "word.lips", "view": "front"}\n'
        "[1]\n"
        "^~~\n"
        "m.jsonl:5:22: error: output 'a.front.mp4' is also the output of m.jsonl:1\n"
        '{"script": "a.lips", "output": "a.front.mp4"}\n'
        "                     ^~~~~~~~\n"
        "  hint: give the row an 'output' name\n"
        "m.jsonl:6:22: error: output 'x.gif' is a .gif file but the row's format is 'mp4'\n"
        '{"script": "a.lips", "output": "x.gif", "format": "mp4", "crf": 5}\n'
        "                     ^~~~~~~~\n"
        "nothere: error: no such file or folder\n"
        "bad.csv, m.jsonl, nothere: 12 errors")


@pytest.mark.parametrize("row, message", [
    ("a.lips,/abs/a.mp4", "output '/abs/a.mp4' must be relative to the output folder"),
    ("a.lips,.hidden.mp4", "output '.hidden.mp4': names starting with '.' are kept for the "
                           "batch's own files"),
    ("a.lips,a.gif,,,,,,,,,10", "a CRF applies only to mp4 and webm outputs, not gif"),
    ("a.lips,a.mp4,,,,,,,,,60", "quality 60 must be a whole CRF value from 0 (best) to 51 "
                                "for .mp4"),
    ("a.lips,a.mp4,,,,,,,,fine", "unknown quality 'fine': use 'draft', 'normal' or 'best'"),
    ("a.lips,a.mp4,,,,bmp", "unknown format 'bmp': use 'mp4', 'webm', 'gif' or 'png'"),
    ("a.lips,a.mp4,\"front,front\"", "view 'front' is listed twice"),
    ("a.lips,a.mp4,,,,,,cubic", "unknown interpolation 'cubic': use 'linear', 'smooth' or "
                                "'speech'"),
    ("a.lips,a.mp4,,,,,,,red", "background colour 'red' is not of the form #rrggbb "
                               "(e.g. #202020)"),
    ("a.lips,a.mp4,,,,,,,,,,min-strain", "unknown solve method 'min-strain': use "
                                         "'min-force' or 'min-energy'"),
])
def test_bad_cells(corpus, row, message):
    (corpus / "m.csv").write_text(
        "script,output,view,size,fps,format,face,interp,background,quality,crf,method\n" + row
        + "\n")
    with pytest.raises(ManifestError) as caught:
        read_manifests(["m.csv"])
    assert len(caught.value.diagnostics) == 1
    assert caught.value.diagnostics[0].message == message
    assert caught.value.diagnostics[0].span.line == 2


def test_a_header_without_a_script_column_and_an_empty_manifest(corpus):
    (corpus / "h.csv").write_text("file,view\na.lips,front\n")
    (corpus / "e.jsonl").write_text("\n\n")
    (corpus / "x.yaml").write_text("a: 1\n")
    (corpus / "empty").mkdir()
    with pytest.raises(ManifestError) as caught:
        read_manifests(["h.csv", "e.jsonl", "x.yaml", "corpus/more/*.txt", "empty"])
    text = str(caught.value)
    assert text.startswith(
        "h.csv:1:1: error: unknown column 'file'\nfile,view\n^~~~\n"
        "  hint: the columns are 'script', 'text', 'audio', 'output', 'format', 'view', "
        "'size', 'fps', 'face', 'interp', 'background', 'quality', 'crf' and 'method'\n"
        "h.csv:1:1: error: the header names no 'script' or 'text' column\nfile,view\n"
        "^~~~~~~~~\n")
    assert ("e.jsonl: error: the manifest is empty\n"
            '  hint: write one JSON object per line, e.g. {"script": "word.lips"}\n') in text
    assert ("x.yaml: error: unknown manifest type '.yaml'\n"
            "  hint: give a folder, a quoted glob, .lips scripts or timing files, or a .csv or "
            ".jsonl manifest\n") in text
    assert "corpus/more/*.txt: error: the pattern matches no files\n" in text
    assert ("empty: error: the folder has no .lips scripts\n"
            f"  hint: a quoted glob such as '{os.path.join('empty', '**', '*.lips')}' "
            "takes its subfolders' scripts\n") in text
    assert text.endswith("h.csv, e.jsonl, x.yaml, corpus/more/*.txt, empty: 6 errors")


def test_a_text_row_says_words_and_needs_an_output_name(corpus, message_of):
    (corpus / "lines.csv").write_text(
        "text,output,view,script\n"
        '"Hello, world.",hello.mp4,front,\n'
        '"How are you?\nFine, thanks.",fine,,\n'
        "Hi,,,\n"
        "Hi,hi.mp4,,corpus/a.lips\n")
    assert message_of(ManifestError, read_manifests, ["lines.csv"]) == (
        "lines.csv:5:1: error: a 'text' row needs an 'output' name\n"
        "Hi,,,\n"
        "^~\n"
        "lines.csv:6:1: error: the row names a script and a text: give one of them\n"
        "Hi,hi.mp4,,corpus/a.lips\n"
        "^~\n"
        "lines.csv: 2 errors")
    (corpus / "lines.csv").write_text(
        "text,output,view\n"
        '"Hello, world.",hello.mp4,front\n'
        '"How are you?\nFine, thanks.",fine,\n')
    jobs = read_manifests(["lines.csv"])
    assert jobs == [
        Job("<text lines.csv:2>", "hello.mp4", JobOptions(format="mp4", views=("front",)),
            "lines.csv:2", "Hello, world."),
        Job("<text lines.csv:3>", "fine.mp4", JobOptions(format="mp4"), "lines.csv:3",
            "How are you?\nFine, thanks.")]


def test_an_audio_row_names_a_recording_and_its_transcript_or_none(corpus):
    (corpus / "rec").mkdir()
    (corpus / "rec" / "lines.csv").write_text(
        "audio,text,view\n"
        "utt1.wav,he was not an ill disposed young man,side\n"
        "utt2.flac,,\n")
    first, second = read_manifests(["rec/lines.csv"])
    assert first == Job(os.path.join("rec", "utt1.wav"), "utt1.mp4",
                        JobOptions(format="mp4", views=("side",)),
                        f"{os.path.join('rec', 'lines.csv')}:2",
                        "he was not an ill disposed young man", str(corpus / "rec" / "utt1.wav"))
    # Without a transcript the worker recognises the words (lipc align without --text).
    assert second == Job(os.path.join("rec", "utt2.flac"), "utt2.mp4", JobOptions(format="mp4"),
                         f"{os.path.join('rec', 'lines.csv')}:3", None,
                         str(corpus / "rec" / "utt2.flac"))


def test_two_scripts_with_one_output_name_are_an_error(corpus):
    (corpus / "other").mkdir()
    (corpus / "other" / "a.lips").write_text("l a\n")
    with pytest.raises(ManifestError) as caught:
        read_manifests(["corpus", "other"])
    assert str(caught.value) == (
        f"{os.path.join('other', 'a.lips')}: error: output 'a.mp4' is also the output of "
        f"{os.path.join('corpus', 'a.lips')}\n"
        "  hint: give the scripts different names, or list them in a manifest with an "
        "'output' column\n"
        f"{os.path.join('other', 'a.lips')}: 1 error")


def test_a_missing_script_is_a_job_not_a_manifest_error(corpus):
    (corpus / "m.csv").write_text("script\nnone.lips\n")
    assert [job.script for job in read_manifests(["m.csv", "gone.lips"])] == ["none.lips",
                                                                           "gone.lips"]


def test_the_content_hash_follows_bytes_and_options_not_paths_or_times(corpus):
    job = Job("corpus/a.lips", "a.mp4", JobOptions(format="mp4"))
    source = b"l a\n"
    base = job_hash(job, source)
    assert job_hash(Job("elsewhere.lips", "z.mp4", JobOptions(format="mp4")), source) == base
    assert job_hash(job, b"l a \n") != base
    assert job_hash(Job("corpus/a.lips", "a.mp4", JobOptions(format="mp4", fps="25")),
                    source) != base
    assert job_hash(job, source, engine="0" * 64) != base
    assert len(engine_digest()) == 64


def test_manifest_errors_exit_1_before_anything_is_written(corpus, capsys):
    (corpus / "m.csv").write_text("script,view\ncorpus/a.lips,fornt\n")
    assert main(["batch", "m.csv", "-o", "out"]) == 1
    captured = capsys.readouterr()
    assert captured.err == ("m.csv:2:15: error: unknown view 'fornt': use 'front', 'side', "
                            "'both' or 'three-quarter'\n"
                            "corpus/a.lips,fornt\n"
                            "              ^~~~~\n"
                            "  hint: did you mean 'front'?\n"
                            "m.csv: 1 error\n")
    assert not (corpus / "out").exists()


@pytest.mark.parametrize("arguments, message", [
    (["--jobs", "2", "--scheduler", "tcp://127.0.0.1:1"],
     "argument --scheduler: not allowed with argument --jobs"),
    (["--jobs", "0"], "argument --jobs: jobs 0 must be from 1 to 256"),
    (["--retries", "x"], "argument --retries: retries 'x' is not a whole number"),
    (["--view", "front,sied"], "argument --view: unknown view 'sied': use 'front', 'side', "
                               "'both' or 'three-quarter' did you mean 'side'?"),
    (["--format", "gif", "--crf", "20"],
     "argument --crf: applies only to mp4 and webm outputs, not --format gif"),
    (["--format", "mp4", "--crf", "60"],
     "argument --crf: quality 60 must be a whole CRF value from 0 (best) to 51 for .mp4"),
    (["--quality", "fine"],
     "argument --quality: invalid choice: 'fine' (choose from 'draft', 'normal', 'best')"),
])
def test_usage_errors_exit_2(corpus, capsys, arguments, message):
    with pytest.raises(SystemExit) as stop:
        main(["batch", "corpus", "-o", "out", *arguments])
    assert stop.value.code == 2
    assert capsys.readouterr().err.splitlines()[-1] == f"lipc batch: error: {message}"
    assert not (corpus / "out").exists()


def test_help_says_that_workers_need_lipscript(capsys):
    with pytest.raises(SystemExit):
        main(["batch", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "lipscript must be installed on every worker" in text
    assert "its workers must have lipscript installed" in text


# -- reaching a scheduler's workers (no cluster needed) ---------------------------------


class _FakeClient:
    """What the driver asks of a Client before sending work: workers, and their lipscript."""

    def __init__(self, versions, workers=True):
        self.versions = versions
        self.workers = workers

    def wait_for_workers(self, count, timeout):
        if not self.workers:
            raise TimeoutError

    def run(self, function, on_error):
        return self.versions


def test_workers_without_lipscript_are_refused_and_other_versions_warned(capsys):
    from lipscript import __version__
    from lipscript.batch.driver import _check_workers
    from lipscript.errors import LipscriptError

    lost = ModuleNotFoundError("No module named 'lipscript'")
    missing = _FakeClient({"tcp://127.0.0.1:2": __version__, "tcp://127.0.0.1:1": lost})
    with pytest.raises(LipscriptError) as caught:
        _check_workers(missing, "tcp://127.0.0.1:8786")
    assert str(caught.value) == ("Dask worker tcp://127.0.0.1:1 cannot run lipscript (No module "
                                 f"named 'lipscript'); install lipscript {__version__} on every "
                                 "worker")
    with pytest.raises(LipscriptError) as caught:
        _check_workers(_FakeClient({}, workers=False), "tcp://127.0.0.1:8786")
    assert str(caught.value) == ("the Dask scheduler at tcp://127.0.0.1:8786 has no workers (none "
                                 "joined within 30 s)\n  hint: start workers with 'dask worker "
                                 "tcp://127.0.0.1:8786'")
    _check_workers(_FakeClient({"tcp://127.0.0.1:3": "0.0.9"}), "tcp://127.0.0.1:8786")
    assert capsys.readouterr().err == (f"lipc: warning: some workers run lipscript 0.0.9, this "
                                       f"client {__version__}; their outputs may differ\n")


def test_an_unreachable_scheduler_is_an_error_that_says_how_to_start_one(corpus, capsys,
                                                                          monkeypatch):
    import socket

    from lipscript.batch import driver

    monkeypatch.setattr(driver, "SCHEDULER_TIMEOUT_S", 1)
    with socket.socket() as probe:  # a port on 127.0.0.1 that nothing listens on
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    started = time.monotonic()
    assert main(["batch", "corpus", "-o", "out", "--scheduler", f"tcp://127.0.0.1:{port}"]) == 1
    assert time.monotonic() - started < 30
    lines = capsys.readouterr().err.splitlines()
    assert lines[0].startswith(f"cannot reach the Dask scheduler at tcp://127.0.0.1:{port}: ")
    assert lines[1] == ("  hint: start one with 'dask scheduler' and workers with 'dask worker "
                        "ADDRESS' (lipscript installed on each)")
    # Nothing ran: the folder and its record exist, every job cancelled, no output.
    record = json.loads((corpus / "out" / "batch.json").read_text())
    assert {e["status"] for e in record["jobs"]} == {"cancelled"}
    assert sorted(p.name for p in (corpus / "out").iterdir()) == [".batch.lock", "batch.json"]
