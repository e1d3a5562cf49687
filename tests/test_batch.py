"""lipc batch on Dask: a local cluster of 2 workers over a mixed manifest, resume by content
hash, one renderer per worker, a real scheduler with a worker killed mid-batch, Ctrl-C.

Every cluster here listens on 127.0.0.1 only; every wait is bounded; every process a test
starts is stopped by that test.
"""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from lipscript.audio import ffmpeg
from lipscript.batch import JobOptions, read_manifests, run_batch
from lipscript.batch.worker import worker_counts
from lipscript.compiler import compile_file
from lipscript.errors import LipscriptError
from lipscript.language import load_script
from lipscript.timeline import plan
from lipscript.video import probe_video

#: Every test here starts worker processes and renders: seconds each.
pytestmark = pytest.mark.slow

#: The longest any one batch here may take, seconds (a cold viseme solve included).
BATCH_TIMEOUT_S = 240

SCRIPTS = {
    "lip": "@interp linear\n@default 0.1\nl i p.start p.end\n",
    "loop": "@interp linear\n@default 0.1\nl(0.3) u~(0.2) u p.start p.end\n",
    "mama": "@fps 25\nm a(0.2) m a\n",
}
BAD = "l shh u\n"


def _frames(path) -> int:
    return plan(load_script(path)).frame_count


def _no_partials(folder: Path) -> list:
    return [str(p) for p in folder.rglob("*") if ".partial" in p.name or p.name.endswith(".old")]


def _record(outdir: Path) -> dict:
    return json.loads((outdir / "batch.json").read_text())


def _write_scripts(folder: Path, names=SCRIPTS) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    for name in names:
        (folder / f"{name}.lips").write_text(SCRIPTS[name])


@pytest.fixture(scope="module")
def client():
    """A LocalCluster of 2 single-threaded worker processes on 127.0.0.1, no dashboard."""
    from distributed import Client

    from lipscript.batch.driver import local_cluster

    cluster = local_cluster(2)
    client = Client(cluster, set_as_default=False, timeout=60)
    try:
        client.wait_for_workers(2, timeout=60)
        yield client
    finally:
        client.close(timeout=30)
        cluster.close(timeout=30)


# -- a mixed manifest through the command line ------------------------------------------


def test_a_mixed_manifest_renders_the_good_jobs_and_records_every_one(tmp_path, lipc, pictures_agree):
    _write_scripts(tmp_path / "corpus")
    (tmp_path / "corpus" / "bad.lips").write_text(BAD)
    (tmp_path / "corpus.csv").write_text(
        "script,output,view,format\n"
        "corpus/lip.lips,,,\n"
        "corpus/loop.lips,loop-both,both,png\n"
        "corpus/bad.lips,,,\n"
        "corpus/gone.lips,,,\n"
        "corpus/mama.lips,mama.gif,side,\n")
    done = lipc("batch", "corpus.csv", "-o", "out", "--jobs", "2", "--size", "96x72",
                cwd=tmp_path, timeout=BATCH_TIMEOUT_S)
    assert done.returncode == 1, done.stderr
    out = tmp_path / "out"
    bad = os.path.join("corpus", "bad.lips")
    gone = os.path.join("corpus", "gone.lips")
    bad_error = (f"{bad}:1:3: error: unknown phoneme 'shh'\n"
                 "l shh u\n"
                 "  ^~~\n"
                 "  hint: did you mean 'sh' or 'HH'?")
    gone_error = f"{gone}: error: cannot read the file: No such file or directory"
    # The failure found while planning, then the bar's plain lines (stderr is a pipe) over
    # the 4 jobs sent, the worker's failure between them when it comes.
    assert done.stderr.startswith(f"{gone_error}\nrendering jobs\n"), done.stderr
    assert done.stderr.count(bad_error) == 1
    assert re.fullmatch(re.escape(f"{gone_error}\nrendering jobs\n")
                        + "".join(rf"rendering jobs: {k}/4, \d+ fps\n" for k in range(1, 5)),
                        done.stderr.replace(f"{bad_error}\n", "")), done.stderr
    assert re.fullmatch(r"out: 5 jobs: 3 done, 0 unchanged, 2 failed; (\d+) frames in "
                        r"[0-9.]+ s \(\d+ frames/s on 2 workers\)\n", done.stdout), done.stdout
    frames = {name: _frames(tmp_path / "corpus" / f"{name}.lips") for name in SCRIPTS}
    assert f"; {sum(frames.values())} frames in " in done.stdout

    assert sorted(p.name for p in out.iterdir()) == [".batch.lock", "batch.json", "lip.mp4",
                                                     "loop-both", "mama.gif"]
    assert _no_partials(out) == []
    assert probe_video(out / "lip.mp4").frame_count == frames["lip"]
    assert probe_video(out / "lip.mp4").size == (96, 72)
    assert probe_video(out / "mama.gif").frame_count == frames["mama"]
    assert probe_video(out / "loop-both").frame_count == frames["loop"]

    record = _record(out)
    assert record["format"] == 1 and record["finished"]
    assert record["summary"] == {"jobs": 5, "done": 3, "unchanged": 0, "failed": 2,
                                 "cancelled": 0, "frames": sum(frames.values()),
                                 "seconds": record["summary"]["seconds"]}
    entries = record["jobs"]
    assert [(e["output"], e["input"], e["origin"], e["status"], e["error"]) for e in entries] == [
        ("lip.mp4", os.path.join("corpus", "lip.lips"), "corpus.csv:2", "done", None),
        ("loop-both", os.path.join("corpus", "loop.lips"), "corpus.csv:3", "done", None),
        ("bad.mp4", bad, "corpus.csv:4", "failed", bad_error),
        ("gone.mp4", gone, "corpus.csv:5", "failed", gone_error),
        ("mama.gif", os.path.join("corpus", "mama.lips"), "corpus.csv:6", "done", None)]
    for entry, name, view in ((entries[0], "lip", "front"), (entries[1], "loop", "both"),
                              (entries[4], "mama", "side")):
        assert entry["frames"] == frames[name]
        assert entry["size"] == [96, 72] and entry["view"] == view
        assert entry["seconds"] > 0
        assert re.fullmatch(r"tcp://127\.0\.0\.1:\d+", entry["worker"])
        assert re.fullmatch(r"[0-9a-f]{64}", entry["hash"])
        assert entry["input_files"] == {}
    assert entries[0]["bytes"] == (out / "lip.mp4").stat().st_size
    assert entries[0]["fps"] == "10" and entries[4]["fps"] == "25"
    assert entries[2]["worker"].startswith("tcp://127.0.0.1:")  # it ran, and failed there
    assert entries[3]["worker"] is None  # it never left the client

    # A job is a pure function of its inputs: the PNG frames are lipc compile's (made in
    # this process, the batch's on its workers: the same within the frames' tolerance).
    reference = tmp_path / "reference"
    compile_file(tmp_path / "corpus" / "loop.lips", reference, size=(96, 72), view="both",
                 quiet=True)
    batch_frames = sorted((out / "loop-both").iterdir())
    assert [p.name for p in batch_frames] == sorted(p.name for p in reference.iterdir())
    for frame in batch_frames:
        pictures_agree(frame, reference / frame.name)


# -- resume ------------------------------------------------------------------------------


def _vowel_scripts(folder: Path, count: int, fps: int, first: float, step: float,
                   name: str = "s{}", tail: str = "p") -> None:
    """``count`` scripts ``m a(first + step * i) tail`` at ``fps`` in ``folder`` (made),
    named ``name.format(i)``: jobs that take longer one by one."""
    folder.mkdir(parents=True, exist_ok=True)
    for index in range(count):
        (folder / f"{name.format(index)}.lips").write_text(
            f"@fps {fps}\nm a({first + step * index:.2f}) {tail}\n")


def _run(jobs, outdir, client, **kwargs):
    return run_batch(jobs, outdir, client=client, quiet=True, timeout=BATCH_TIMEOUT_S,
                     **kwargs)


def test_a_batch_that_outlasts_its_timeout_is_an_error_that_says_so(tmp_path, client,
                                                                   monkeypatch):
    monkeypatch.chdir(tmp_path)
    _vowel_scripts(tmp_path / "slow", 4, fps=50, first=3.0, step=0.1)
    with pytest.raises(LipscriptError) as caught:
        run_batch(read_manifests(["slow"], JobOptions(size=(96, 72))), tmp_path / "out",
                  client=client, quiet=True, timeout=0.5)
    assert str(caught.value) == ("error: the batch did not finish within 0.5 s; the "
                                 "unfinished jobs are cancelled")


def _statuses(report):
    return {entry["output"]: entry["status"] for entry in report.entries}


def test_a_rerun_does_no_work_and_a_changed_script_reruns_that_job_only(tmp_path, client,
                                                                        monkeypatch):
    monkeypatch.chdir(tmp_path)
    _write_scripts(tmp_path / "corpus")
    (tmp_path / "corpus" / "bad.lips").write_text(BAD)
    options = JobOptions(size=(64, 48))
    jobs = read_manifests(["corpus"], options)
    out = tmp_path / "out"
    first = _run(jobs, out, client)
    assert _statuses(first) == {"bad.mp4": "failed", "lip.mp4": "done", "loop.mp4": "done",
                                "mama.mp4": "done"}
    stamps = {p.name: p.stat().st_mtime_ns for p in out.glob("*.mp4")}

    # The failed job is tried again; the others are up to date.
    (tmp_path / "corpus" / "bad.lips").unlink()
    jobs = read_manifests(["corpus"], options)
    before = sum(c.get("jobs", 0) for c in client.run(worker_counts).values())
    second = _run(jobs, out, client)
    after = sum(c.get("jobs", 0) for c in client.run(worker_counts).values())
    assert _statuses(second) == {"lip.mp4": "unchanged", "loop.mp4": "unchanged",
                                 "mama.mp4": "unchanged"}
    assert second.workers == 0 and after == before  # no job was sent
    assert {p.name: p.stat().st_mtime_ns for p in out.glob("*.mp4")} == stamps
    record = _record(out)
    # The record keeps the entry of an output this run no longer names.
    assert [(e["output"], e["status"]) for e in record["jobs"]] == [
        ("lip.mp4", "unchanged"), ("loop.mp4", "unchanged"), ("mama.mp4", "unchanged"),
        ("bad.mp4", "failed")]
    assert record["jobs"][0]["frames"] == first.entries[1]["frames"]

    # Touching a script (its time, not its bytes) changes nothing; editing one reruns it.
    os.utime(tmp_path / "corpus" / "lip.lips", ns=(time.time_ns(), time.time_ns()))
    (tmp_path / "corpus" / "mama.lips").write_text(SCRIPTS["mama"] + "m\n")
    third = _run(jobs, out, client)
    assert _statuses(third) == {"lip.mp4": "unchanged", "loop.mp4": "unchanged",
                                "mama.mp4": "done"}
    assert third.entries[2]["frames"] == _frames(tmp_path / "corpus" / "mama.lips")
    assert probe_video(out / "mama.mp4").frame_count == third.entries[2]["frames"]

    # An output that is gone, or changed size, is made again; other options are other jobs.
    (out / "lip.mp4").unlink()
    with open(out / "loop.mp4", "ab") as stream:
        stream.write(b"\0")
    fourth = _run(jobs, out, client)
    assert _statuses(fourth) == {"lip.mp4": "done", "loop.mp4": "done", "mama.mp4": "unchanged"}
    wider = _run(read_manifests(["corpus"], JobOptions(size=(80, 60))), out, client)
    assert set(_statuses(wider).values()) == {"done"}
    forced = _run(read_manifests(["corpus"], JobOptions(size=(80, 60))), out, client,
                  force=True)
    assert set(_statuses(forced).values()) == {"done"}
    assert _no_partials(out) == []


def _tone(path: Path, seconds: float, hertz: float = 440.0) -> None:
    import wave

    import numpy as np

    rate = 16000
    samples = (8000 * np.sin(2 * np.pi * hertz * np.arange(int(rate * seconds)) / rate))
    with wave.open(str(path), "wb") as stream:
        stream.setnchannels(1)
        stream.setsampwidth(2)
        stream.setframerate(rate)
        stream.writeframes(samples.astype("<i2").tobytes())


def test_an_audio_track_is_muxed_and_its_file_is_an_input(tmp_path, client, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "voice").mkdir()
    _tone(tmp_path / "voice" / "tone.wav", 0.5)
    (tmp_path / "voice" / "a.lips").write_text("@audio tone.wav\n@fps 25\nm a p\n")
    jobs = read_manifests(["voice"], JobOptions(size=(64, 48)))
    (entry,) = _run(jobs, tmp_path / "out", client).entries
    wav = str((tmp_path / "voice" / "tone.wav").resolve())
    assert entry["status"] == "done" and list(entry["input_files"]) == [wav]
    probe = subprocess.run([ffmpeg(), "-hide_banner", "-i",
                            str(tmp_path / "out" / "a.mp4")], capture_output=True, text=True,
                           timeout=60)
    assert "Audio: aac" in probe.stderr
    assert _run(jobs, tmp_path / "out", client).entries[0]["status"] == "unchanged"
    _tone(tmp_path / "voice" / "tone.wav", 0.5, hertz=330.0)  # the same script, a new sound
    assert _run(jobs, tmp_path / "out", client).entries[0]["status"] == "done"


def test_a_recording_and_its_transcript_are_aligned_on_the_worker(tmp_path, client,
                                                                   monkeypatch):
    import shutil

    pytest.importorskip("pocketsphinx", reason="the speech extra aligns recordings")
    monkeypatch.chdir(tmp_path)
    (tmp_path / "rec").mkdir()
    shutil.copy(Path(__file__).parent / "data" / "speech" / "librivox-0880.flac",
                tmp_path / "rec" / "utt.flac")
    (tmp_path / "rec" / "lines.csv").write_text(
        "audio,text,output\n"
        "utt.flac,he was not an ill disposed young man,\n"
        "gone.flac,he was not an ill disposed young man,\n"
        "utt.flac,,heard.mp4\n")
    report = _run(read_manifests(["rec/lines.csv"], JobOptions(size=(64, 48), fps="25")),
                  tmp_path / "out", client)
    good, gone, heard = report.entries
    # A row without a transcript: the worker recognised the words; the same recording and
    # length of video as with its transcript.
    assert (heard["status"], heard["input"], heard["text"]) == (
        "done", os.path.join("rec", "utt.flac"), None)
    assert probe_video(tmp_path / "out" / "heard.mp4").frame_count == heard["frames"]
    assert abs(heard["frames"] - good["frames"]) <= 3
    flac = str((tmp_path / "rec" / "utt.flac").resolve())
    assert (good["output"], good["status"], good["input"], good["audio"]) == (
        "utt.mp4", "done", os.path.join("rec", "utt.flac"), flac)
    assert list(good["input_files"]) == [flac]
    # The video lasts as long as the recording (2.99 s at 25 fps), with it as its sound, or
    # to the lead-out at rest after its last word (lipscript.talk.LEAD_OUT, 0.3 s).
    info = probe_video(tmp_path / "out" / "utt.mp4")
    assert info.frame_count == good["frames"] and 2.89 < info.duration < 2.99 + 0.3 + 0.1
    probe = subprocess.run([ffmpeg(), "-hide_banner", "-i",
                            str(tmp_path / "out" / "utt.mp4")], capture_output=True, text=True,
                           timeout=60)
    assert "Audio: aac" in probe.stderr
    # A recording that is not there fails its job alone, on the worker that looked for it.
    missing = str((tmp_path / "rec" / "gone.flac").resolve())
    assert (gone["status"], gone["input"], gone["audio"]) == (
        "failed", os.path.join("rec", "gone.flac"), missing)
    assert gone["error"].startswith(f"{missing}: error: the sound file does not exist")
    assert gone["worker"].startswith("tcp://127.0.0.1:")


def test_each_worker_opens_one_renderer_and_loads_and_solves_the_face_once(tmp_path, client,
                                                                            monkeypatch):
    monkeypatch.chdir(tmp_path)
    _vowel_scripts(tmp_path / "many", 6, fps=25, first=0.1, step=0.02, name="w{}")
    before = client.run(worker_counts)
    report = _run(read_manifests(["many"], JobOptions(size=(72, 54))), tmp_path / "out", client)
    after = client.run(worker_counts)
    assert report.count("done") == 6
    delta = {w: {k: after[w].get(k, 0) - before[w].get(k, 0) for k in after[w]} for w in after}
    assert sum(d.get("jobs", 0) for d in delta.values()) == 6
    used = [w for w, d in delta.items() if d.get("jobs", 0)]
    # One renderer (GL context) per worker for this size and view, whatever the job count.
    assert [delta[w].get("renderers", 0) for w in used] == [1] * len(used)
    # The face, the library's files and the library solved on the face: once per worker
    # (none when an earlier test's jobs ran there), never once per job.
    assert all(delta[w].get(k, 0) <= 1 for w in used for k in ("faces", "libraries", "solves"))
    assert {e["worker"] for e in report.entries} == set(used)


def test_timing_files_are_inputs_too_imported_where_they_are(tmp_path, client, monkeypatch):
    import shutil

    from lipscript.interchange import import_file

    monkeypatch.chdir(tmp_path)
    data = Path(__file__).parent / "data" / "interchange"
    (tmp_path / "aligned").mkdir()
    shutil.copy(data / "hello_arpabet.TextGrid", tmp_path / "aligned" / "hello.TextGrid")
    (tmp_path / "aligned" / "broken.TextGrid").write_text('File type = "ooTextFile"\nnonsense\n')
    report = _run(read_manifests(["aligned/*.TextGrid"], JobOptions(size=(64, 48))),
                  tmp_path / "out", client)
    broken, hello = report.entries
    assert (hello["output"], hello["status"]) == ("hello.mp4", "done")
    expected = plan(import_file(tmp_path / "aligned" / "hello.TextGrid").script).frame_count
    assert hello["frames"] == expected == probe_video(tmp_path / "out" / "hello.mp4").frame_count
    assert (broken["output"], broken["status"], broken["worker"]) == ("broken.mp4", "failed", None)
    assert broken["error"].startswith(os.path.join("aligned", "broken.TextGrid"))


def test_a_text_row_is_said_as_the_language_says_quoted_words(tmp_path, client, monkeypatch):
    from lipscript.language import parse

    monkeypatch.chdir(tmp_path)
    (tmp_path / "lines.jsonl").write_text(
        json.dumps({"text": "Hello, world.\nHow are you?", "output": "hello.mp4",
                    "fps": 25}) + "\n")
    report = _run(read_manifests(["lines.jsonl"], JobOptions(size=(64, 48))),
                  tmp_path / "out", client)
    (entry,) = report.entries
    # From rest: the row's script starts with a pause of 0.3 s (options.SPEECH_REST).
    expected = plan(parse('_(0.3)\n"Hello, world."\n"How are you?"\n'), fps=25).frame_count
    assert (entry["status"], entry["input"], entry["text"]) == (
        "done", "<text lines.jsonl:1>", "Hello, world.\nHow are you?")
    assert entry["frames"] == expected == probe_video(tmp_path / "out" / "hello.mp4").frame_count
    assert _run(read_manifests(["lines.jsonl"], JobOptions(size=(64, 48))), tmp_path / "out",
                client).entries[0]["status"] == "unchanged"


# -- a real scheduler, two workers, one killed mid-batch ---------------------------------


def _start(command, log: Path, **kwargs):
    return subprocess.Popen(command, stdout=log.open("wb"), stderr=subprocess.STDOUT,
                            start_new_session=True, **kwargs)


def _stop(process) -> None:
    if process.poll() is None:
        os.killpg(process.pid, signal.SIGKILL)
    process.wait(timeout=30)


def _wait_for(condition, timeout: float, what: str):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = condition()
        if value:
            return value
        time.sleep(0.05)
    raise AssertionError(f"timed out after {timeout} s waiting for {what}")


def test_a_worker_killed_mid_batch_has_its_jobs_rerun_and_every_job_completes_once(tmp_path, lipc):
    from distributed import Client

    folder = tmp_path / "corpus"
    count = 8
    # About a second of rendering each, so that the kill lands inside a job.
    _vowel_scripts(folder, count, fps=50, first=0.4, step=0.02, tail="p u")
    processes = []
    try:
        address = _scheduler_and_workers(tmp_path, ["a", "b"], processes)
        assert address.startswith("tcp://127.0.0.1:")
        with Client(address, timeout=60, set_as_default=False) as watcher:
            workers = {info["name"]: addr
                       for addr, info in watcher.scheduler_info()["workers"].items()}
            victim, survivor = workers["a"], workers["b"]
            pid = watcher.run(os.getpid, workers=[victim])[victim]
            batch = _start([*lipc.command, "batch", "corpus", "-o", "out", "--scheduler", address,
                            "--size", "128x96", "--format", "png"], tmp_path / "batch.log",
                           cwd=tmp_path)
            processes.append(batch)

            def victim_is_rendering():
                return watcher.run(worker_counts, workers=[victim])[victim].get("running")

            # Killed inside its first job (it is loading the face, then rendering).
            _wait_for(victim_is_rendering, 120, "a job running on worker a")
            lost = [key for key in watcher.processing().get(victim, ())
                    if str(key).startswith("lipc-batch ")]
            finished_before = {p.name for p in (tmp_path / "out").glob("s*")}
            os.kill(pid, signal.SIGKILL)
            batch.wait(timeout=BATCH_TIMEOUT_S)
        log = (tmp_path / "batch.log").read_text()
        assert batch.returncode == 0, log
    finally:
        for process in reversed(processes):
            _stop(process)
    out = tmp_path / "out"
    assert re.search(rf"out: {count} jobs: {count} done, 0 unchanged, 0 failed; ", log), log
    entries = _record(out)["jobs"]
    assert sorted(e["output"] for e in entries) == [f"s{i}" for i in range(count)]
    assert {e["status"] for e in entries} == {"done"}
    by_output = {e["output"]: e for e in entries}
    lost_outputs = {str(key).split(" ")[1] for key in lost}
    assert lost_outputs and not lost_outputs & finished_before
    # The jobs the victim held, and every job not finished before the kill, were finished
    # by the survivor, each once.
    assert {e["output"] for e in entries if e["worker"] == survivor} >= (
        lost_outputs | ({f"s{i}" for i in range(count)} - finished_before))
    for index in range(count):
        frames = _frames(folder / f"s{index}.lips")
        assert by_output[f"s{index}"]["frames"] == frames
        assert probe_video(out / f"s{index}").frame_count == frames
    assert _no_partials(out) == []


def _scheduler_and_workers(tmp_path, names, processes) -> str:
    """Start a scheduler and one ``--no-nanny`` worker per name on 127.0.0.1 (appended to
    ``processes``); returns the scheduler's address once every worker has joined."""
    from distributed import Client

    scheduler_file = tmp_path / "scheduler.json"
    processes.append(_start([sys.executable, "-m", "dask", "scheduler", "--host",
                             "127.0.0.1", "--port", "0", "--no-dashboard",
                             "--scheduler-file", str(scheduler_file)],
                            tmp_path / "scheduler.log"))
    _wait_for(lambda: scheduler_file.exists() and scheduler_file.stat().st_size, 60,
              "the scheduler file")
    address = json.loads(scheduler_file.read_text())["address"]
    for name in names:
        processes.append(_start([sys.executable, "-m", "dask", "worker", address,
                                 "--host", "127.0.0.1", "--nthreads", "1", "--nworkers", "1",
                                 "--no-nanny", "--no-dashboard", "--name", name,
                                 "--local-directory", str(tmp_path / f"worker-{name}")],
                                tmp_path / f"worker-{name}.log"))
    with Client(address, timeout=60, set_as_default=False) as watcher:
        watcher.wait_for_workers(len(names), timeout=60)
    return address


def test_a_batch_whose_last_worker_dies_fails_the_jobs_not_run_and_says_so(tmp_path,
                                                                          monkeypatch):
    import io
    import threading

    monkeypatch.chdir(tmp_path)
    count = 6
    _vowel_scripts(tmp_path / "corpus", count, fps=50, first=0.4, step=0.02, tail="p u")
    out = tmp_path / "out"
    processes = []
    try:
        address = _scheduler_and_workers(tmp_path, ["only"], processes)
        worker = processes[-1]

        def kill_after_the_first_output():
            _wait_for(lambda: any(out.glob("s*.mp4")), BATCH_TIMEOUT_S, "a first output")
            os.killpg(worker.pid, signal.SIGKILL)

        killer = threading.Thread(target=kill_after_the_first_output, daemon=True)
        killer.start()
        err = io.StringIO()
        # Bounded: a batch that still waited for the dead worker would end in the timeout.
        report = run_batch(read_manifests(["corpus"], JobOptions(size=(64, 48))), out,
                           scheduler=address, quiet=True, err=err, timeout=BATCH_TIMEOUT_S,
                           lost_after=2.0)
        killer.join(timeout=30)
    finally:
        for process in reversed(processes):
            _stop(process)
    done = [e["output"] for e in report.entries if e["status"] == "done"]
    failed = [e for e in report.entries if e["status"] == "failed"]
    assert done and failed and len(done) + len(failed) == count
    assert report.failed == len(failed)  # so lipc batch exits 1
    assert sorted(p.name for p in out.glob("s*.mp4")) == sorted(done)
    match = re.fullmatch(r"error: no Dask worker is left \(the last one left at "
                         r"(\d\d:\d\d:\d\d) UTC\): (\d+) jobs? not run; start workers "
                         r"\('dask worker (\S+)'\) and run the batch again \(the finished "
                         r"outputs are kept\)\n", err.getvalue())
    assert match, err.getvalue()
    assert int(match[2]) == len(failed) and match[3] == address
    for entry in failed:
        assert entry["error"] == (f"{entry['input']}: error: not run: no Dask worker is left "
                                  f"(the last one left at {match[1]} UTC)")
    record = _record(out)
    assert record["finished"] and record["summary"]["failed"] == len(failed)
    assert [(e["output"], e["status"], e["error"]) for e in record["jobs"]] == [
        (e["output"], e["status"], e["error"]) for e in report.entries]
    assert _no_partials(out) == []


def _new_children(before: set) -> list:
    """This process's descendants not in ``before``, alive or zombie, as (pid, status,
    command): multiprocessing's resource tracker left out (one per process, started by the
    first spawned child and kept until the process ends: not one batch's)."""
    import psutil

    found = []
    for child in psutil.Process().children(recursive=True):
        try:
            command = " ".join(child.cmdline())
            if child.pid not in before and "resource_tracker" not in command:
                found.append((child.pid, child.status(), command))
        except psutil.NoSuchProcess:
            pass
    return found


def test_a_batch_that_stops_on_an_unwritable_record_leaves_no_process_behind(tmp_path,
                                                                              monkeypatch):
    import threading

    import psutil

    monkeypatch.chdir(tmp_path)
    _vowel_scripts(tmp_path / "corpus", 4, fps=25, first=0.3, step=0.05)
    out = tmp_path / "out"
    before = {child.pid for child in psutil.Process().children(recursive=True)}

    def spoil_the_record():
        # Once the batch has written its record (before the cluster starts), the record's
        # name becomes a folder that holds a file: no rename can replace it.
        _wait_for(lambda: (out / "batch.json").is_file(), BATCH_TIMEOUT_S, "the record")
        (out / "batch.json").unlink()
        (out / "batch.json").mkdir()
        (out / "batch.json" / "in-the-way").write_text("")

    spoiler = threading.Thread(target=spoil_the_record, daemon=True)
    spoiler.start()
    with pytest.raises(LipscriptError) as caught:
        run_batch(read_manifests(["corpus"], JobOptions(size=(64, 48))), out, workers=2,
                  quiet=True, timeout=BATCH_TIMEOUT_S)
    spoiler.join(timeout=30)
    assert str(caught.value).startswith(f"{out / 'batch.json'}: error: cannot write: ")
    deadline = time.monotonic() + 30
    while _new_children(before) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert _new_children(before) == []
    assert _no_partials(out) == []


# -- Ctrl-C ------------------------------------------------------------------------------


def test_ctrl_c_cancels_cleanly_records_what_finished_and_stops_the_workers(tmp_path, lipc):
    import psutil

    folder = tmp_path / "corpus"
    _vowel_scripts(folder, 12, fps=50, first=0.6, step=0.02, name="c{:02d}")
    batch = _start([*lipc.command, "batch", "corpus", "-o", "out", "--jobs", "2", "--size", "96x72"],
                   tmp_path / "batch.log", cwd=tmp_path)
    try:
        out = tmp_path / "out"
        _wait_for(lambda: any(out.glob("c*.mp4")), 120, "a first finished job")
        children = psutil.Process(batch.pid).children(recursive=True)
        assert len(children) >= 2
        os.killpg(batch.pid, signal.SIGINT)  # as a terminal's Ctrl-C: the whole group
        batch.wait(timeout=120)
    finally:
        _stop(batch)
    log = (tmp_path / "batch.log").read_text()
    assert batch.returncode == 130, log
    assert log.splitlines()[-1] == "lipc: interrupted"
    assert re.search(r"interrupted: out: 12 jobs: \d+ done, 0 unchanged, 0 failed, "
                     r"\d+ cancelled", log), log
    assert "Traceback" not in log
    gone, alive = psutil.wait_procs(children, timeout=30)
    assert alive == []
    entries = _record(out)["jobs"]
    done = [e["output"] for e in entries if e["status"] == "done"]
    cancelled = [e for e in entries if e["status"] == "cancelled"]
    assert done and cancelled and len(done) + len(cancelled) == 12
    assert sorted(p.name for p in out.glob("*.mp4")) == sorted(done)
    for name in done:
        script = folder / name.replace(".mp4", ".lips")
        assert probe_video(out / name).frame_count == _frames(script)
    assert {e["error"] for e in cancelled} == {"not run: the batch stopped first"}
    assert _no_partials(out) == []
