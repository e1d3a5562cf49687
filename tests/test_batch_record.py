"""lipc batch without a cluster: batch.json (what a rerun may skip, a damaged record), the
worker's face cache and its files' digests, writing outputs into OUTDIR."""

from __future__ import annotations

import json

import numpy as np
import pytest

from lipscript.batch.digest import file_digest
from lipscript.batch.outputs import write_output
from lipscript.batch.record import Record, is_current, load_record
from lipscript.batch.worker import WorkerState
from lipscript.errors import LipscriptError


def _entry(tmp_path, **changes):
    (tmp_path / "out").mkdir(exist_ok=True)
    (tmp_path / "out" / "a.mp4").write_bytes(b"12345")
    face = tmp_path / "face.obj"
    face.write_text("v 0 0 0\n")
    entry = {"output": "a.mp4", "status": "done", "hash": "h", "bytes": 5,
             "input_files": {str(face): file_digest(face)}}
    entry.update(changes)
    return entry, face


def test_an_output_is_current_while_its_hash_input_files_and_size_hold(tmp_path):
    out = tmp_path / "out"
    entry, face = _entry(tmp_path)
    assert is_current(entry, "h", out)
    assert is_current({**entry, "status": "unchanged"}, "h", out)
    assert not is_current(entry, "other", out)
    for status in ("failed", "cancelled"):
        assert not is_current({**entry, "status": status}, "h", out)
    assert not is_current(None, "h", out)
    (out / "a.mp4").write_bytes(b"1234")  # changed size
    assert not is_current(entry, "h", out)
    (out / "a.mp4").write_bytes(b"12345")
    face.write_text("v 0 0 1\n")  # the face changed: its digest does not match
    assert not is_current(entry, "h", out)
    face.unlink()
    assert not is_current(entry, "h", out)
    (out / "a.mp4").unlink()
    assert not is_current({**entry, "input_files": {}}, "h", out)


def test_face_digests_are_read_once_per_run(tmp_path):
    entry, face = _entry(tmp_path)
    digests = {}
    assert is_current(entry, "h", tmp_path / "out", digests)
    face.write_text("changed\n")  # within one run the digest already read stands
    assert is_current(entry, "h", tmp_path / "out", digests)
    assert not is_current(entry, "h", tmp_path / "out", {})


def test_the_record_keeps_earlier_entries_and_sums_this_runs(tmp_path):
    path = tmp_path / "batch.json"
    record = Record(path, {"old.mp4": {"output": "old.mp4", "status": "done"}}, "t0")
    record.save([{"output": "a.mp4", "status": "done", "frames": 8, "seconds": 0.5},
                 {"output": "b.mp4", "status": "failed", "frames": None, "seconds": 0.1},
                 {"output": "old.mp4", "status": "unchanged", "frames": 3, "seconds": 9}],
                "t1")
    data = json.loads(path.read_text())
    assert data["summary"] == {"jobs": 3, "done": 1, "unchanged": 1, "failed": 1,
                               "cancelled": 0, "frames": 8, "seconds": 0.5}
    assert [e["output"] for e in data["jobs"]] == ["a.mp4", "b.mp4", "old.mp4"]
    assert (data["started"], data["finished"]) == ("t0", "t1")
    assert load_record(path)["b.mp4"]["status"] == "failed"
    assert load_record(tmp_path / "none.json") == {}


def test_a_damaged_record_is_an_error_at_its_position_never_replaced(tmp_path, message_of):
    path = tmp_path / "batch.json"
    path.write_text('{"format": 1,\n "jobs": [}\n')
    assert message_of(LipscriptError, load_record, path) == (
        f"{path}:2:11: error: the batch record is not valid JSON: Expecting value\n"
        ' "jobs": [}\n'
        "          ^\n"
        f"  hint: remove {path} to render every job again")
    path.write_text('{"format": 1, "jobs": [{"name": "x"}]}')
    with pytest.raises(LipscriptError, match="not a lipc batch record"):
        load_record(path)
    path.write_text('{"format": 7, "jobs": []}')
    with pytest.raises(LipscriptError, match="batch record format 7; this lipscript reads "
                                             "format 1"):
        load_record(path)


def test_outputs_are_written_whole_and_never_over_inputs_or_strangers(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    assert write_output(out, "sub/a.mp4", [("", b"video")]) == 5
    assert (out / "sub" / "a.mp4").read_bytes() == b"video"
    frames = [("frame_000000.png", b"p0"), ("frame_000001.png", b"p1")]
    write_output(out, "frames", frames)
    write_output(out, "frames", frames[:1])  # a folder of frames only is replaced
    assert sorted(p.name for p in (out / "frames").iterdir()) == ["frame_000000.png"]
    (out / "frames" / "notes.txt").write_text("mine")
    with pytest.raises(LipscriptError, match="holds files that are not lipscript frames "
                                             r"\(notes.txt\); it is not replaced"):
        write_output(out, "frames", frames)
    script = out / "b.mp4"
    script.write_bytes(b"input")
    with pytest.raises(LipscriptError, match="refusing to overwrite the input"):
        write_output(out, "b.mp4", [("", b"video")], protect=[script])
    assert script.read_bytes() == b"input"
    assert [p.name for p in out.rglob("*") if ".partial" in p.name] == []


@pytest.mark.slow
def test_the_worker_loads_a_face_once_and_again_when_its_files_change(tmp_path):
    from lipscript.face import default_face, export_face

    written = export_face(default_face(), tmp_path / "mine.obj", sidecar=True)
    state = WorkerState()
    face, digests = state.face(tmp_path / "mine.obj")
    assert digests == {str(p.resolve()): file_digest(p) for p in written}
    again, _ = state.face(str(tmp_path / "mine.obj"))
    assert again is face and state.counts["faces"] == 1
    with open(tmp_path / "mine.obj", "a") as stream:
        stream.write("# edited\n")
    edited, digests = state.face(tmp_path / "mine.obj")
    assert edited is not face and state.counts["faces"] == 2
    assert digests[str((tmp_path / "mine.obj").resolve())] == file_digest(tmp_path / "mine.obj")
    default, none = state.face(None)
    assert none == {} and state.face(None)[0] is default


def test_unexpected_failures_are_said_in_words():
    from lipscript.batch.driver import _failure_text
    from lipscript.batch.manifest import Job, JobOptions

    job = Job("corpus/a.lips", "a.mp4", JobOptions(format="mp4"))

    class KilledWorker(Exception):  # distributed's name for a job whose workers all died
        pass

    assert _failure_text(job, KilledWorker("x"), 2) == (
        "corpus/a.lips: error: the worker running this job died, and so did the ones that ran "
        "it again (out of memory, or killed)")
    assert _failure_text(job, RuntimeError("GL context lost\nmore"), 2) == (
        "corpus/a.lips: error: the job failed 3 times: RuntimeError: GL context lost")
    assert _failure_text(job, ValueError(), 0) == (
        "corpus/a.lips: error: the job failed 1 time: ValueError: ValueError")


@pytest.mark.slow
def test_the_worker_solves_the_library_once_per_face_and_method():
    from lipscript.compiler import solve

    state = WorkerState()
    face, _ = state.face(None)
    solved = state.solved(face)
    assert state.solved(face) is solved and state.counts["solves"] == 1
    forced = state.solved(face, "min-force")
    assert forced is not solved and state.counts["solves"] == 2
    assert state.solved(face, "min-force") is forced and state.counts["solves"] == 2
    # The same poses a fresh solve gives: min-force differs from the files' min-energy.
    assert np.array_equal(forced.displacements, solve(face, method="min-force").displacements)
    assert not np.allclose(forced.displacements, solved.displacements)
