"""Child processes on every way out: after Ctrl-C or SIGTERM, ``lipc compile`` and ``lipc
batch`` leave no child behind, alive or zombie, and no partial output.

A zombie is only visible to its parent, and once ``lipc`` has exited its children belong to
whoever adopts orphans. So each command runs under a small harness that makes itself a
child subreaper (Linux's ``PR_SET_CHILD_SUBREAPER``): whatever ``lipc`` leaves, running or
unreaped, becomes the harness's child, where it is counted (then killed and reaped).
"""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"),
                                reason="child subreapers are Linux's")

LIPC = [sys.executable, "-m", "lipscript.cli"]

#: The harness: runs ``command`` in its own session, records its descendants while it
#: runs, sends ``signal`` (to the session, as a terminal's Ctrl-C does, or to the process)
#: once a descendant whose name holds ``trigger`` has lived ``settle`` s, and reports what
#: is left once the command has ended.
HARNESS = textwrap.dedent("""
    import ctypes, json, os, signal, subprocess, sys, time
    import psutil

    config = json.loads(sys.argv[1])
    PR_SET_CHILD_SUBREAPER = 36
    if ctypes.CDLL(None, use_errno=True).prctl(PR_SET_CHILD_SUBREAPER, 1, 0, 0, 0) != 0:
        sys.exit("prctl failed")
    with open(config["stderr"], "wb") as err:
        process = subprocess.Popen(config["command"], cwd=config["cwd"], stdout=err,
                                   stderr=err, start_new_session=True)
    seen, first = {}, None
    signalled = False
    deadline = time.monotonic() + config["timeout"]
    while process.poll() is None and time.monotonic() < deadline:
        try:
            for child in psutil.Process(process.pid).children(recursive=True):
                name = " ".join(child.cmdline()) or child.name()
                seen[child.pid] = name
                if first is None and config["trigger"] in name:
                    first = time.monotonic()
        except psutil.Error:
            pass
        if (not signalled and first is not None
                and time.monotonic() - first >= config["settle"]):
            number = getattr(signal, config["signal"])
            if config["group"]:
                os.killpg(process.pid, number)
            else:
                os.kill(process.pid, number)
            signalled = True
        time.sleep(0.01)
    if process.poll() is None:
        os.killpg(process.pid, signal.SIGKILL)
    returncode = process.wait()
    time.sleep(0.5)  # for a child that was told to stop and is still on its way out
    left = []
    for child in psutil.Process().children(recursive=True):
        try:
            name = seen.get(child.pid, child.name())
            # multiprocessing's resource tracker ends when the process it serves has
            # ended (it waits for that to clean up): adopted then by design, not left.
            if "resource_tracker" not in name:
                left.append([child.pid, child.status(), name[:120]])
            child.kill()
        except psutil.Error:
            pass
    for child in psutil.Process().children():
        try:
            child.wait(timeout=30)
        except psutil.Error:
            pass
    print(json.dumps({"returncode": returncode, "signalled": signalled,
                      "seen": sorted(seen.values()), "left": left}))
""")


def _run_harness(tmp_path: Path, command, trigger: str, signame: str, *, group: bool,
                 settle: float = 0.3, timeout: float = 240) -> dict:
    config = {"command": command, "cwd": str(tmp_path), "trigger": trigger,
              "signal": signame, "group": group, "settle": settle, "timeout": timeout,
              "stderr": str(tmp_path / "lipc.log")}
    done = subprocess.run([sys.executable, "-c", HARNESS, json.dumps(config)],
                          capture_output=True, text=True, timeout=timeout + 120)
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    report["log"] = (tmp_path / "lipc.log").read_text()
    return report


#: Four seconds of video: long enough that ffmpeg is encoding when the signal comes.
LONG_SCRIPT = "@fps 25\nm a(3.6) p\n"


@pytest.mark.parametrize("signame, group, status, last", [
    ("SIGINT", True, 130, "lipc: interrupted"),
    ("SIGTERM", False, 143, "lipc: terminated"),
])
@pytest.mark.slow
def test_a_compile_stopped_mid_encode_leaves_no_child_and_no_partial_output(
        tmp_path, signame, group, status, last):
    (tmp_path / "long.lips").write_text(LONG_SCRIPT)
    report = _run_harness(tmp_path, [*LIPC, "compile", "long.lips", "-o", "long.mp4",
                                     "--size", "96x72"], "ffmpeg", signame, group=group)
    assert report["signalled"], report
    assert any("ffmpeg" in name for name in report["seen"]), report
    assert report["returncode"] == status, report["log"]
    assert report["log"].splitlines()[-1] == last
    assert "Traceback" not in report["log"]
    assert report["left"] == []
    assert sorted(p.name for p in tmp_path.iterdir()) == ["lipc.log", "long.lips"]


@pytest.mark.slow
@pytest.mark.parametrize("signame, group, status, last", [
    ("SIGINT", True, 130, "lipc: interrupted"),
    ("SIGTERM", False, 143, "lipc: terminated"),
])
def test_a_batch_stopped_mid_encode_leaves_no_child_and_no_partial_output(
        tmp_path, signame, group, status, last):
    corpus = tmp_path / "corpus"
    corpus.mkdir()
    for index in range(6):
        (corpus / f"s{index}.lips").write_text(f"@fps 25\nm a({2 + 0.1 * index:.1f}) p\n")
    report = _run_harness(tmp_path, [*LIPC, "batch", "corpus", "-o", "out", "--jobs", "2",
                                     "--size", "64x48"], "ffmpeg", signame, group=group,
                          settle=0.2, timeout=900)
    assert report["signalled"], report
    assert report["returncode"] == status, report["log"]
    assert report["log"].splitlines()[-1] == last
    assert "Traceback" not in report["log"]
    assert report["left"] == []
    out = tmp_path / "out"
    assert [p.name for p in out.rglob("*") if ".partial" in p.name] == []


# -- Ctrl-C during start-up ---------------------------------------------------------------


def _console_script() -> str:
    """The ``lipc`` console script as pip writes it for the declared entry point."""
    from importlib.metadata import entry_points

    (point,) = entry_points(group="console_scripts", name="lipc")
    return textwrap.dedent(f"""\
        import re
        import sys
        from {point.module} import {point.attr}
        if __name__ == '__main__':
            sys.argv[0] = re.sub(r'(-script\\.pyw|\\.exe)?$', '', sys.argv[0])
            sys.exit({point.attr}())
        """)


@pytest.mark.slow
def test_ctrl_c_at_any_moment_of_start_up_is_exit_130_without_a_traceback(tmp_path):
    import os
    import time

    script = tmp_path / "lipc"
    script.write_text(_console_script())
    (tmp_path / "word.lips").write_text("m a p\n")
    # -S: the interpreter's own start-up (site and the .pth files of an installation) runs
    # before any of lipscript's code, and Python reports an interruption there itself; the
    # paths it would have added are given instead.
    import lipscript

    home = str(Path(lipscript.__file__).resolve().parents[1])
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([home, *(p for p in sys.path if p)])}
    statuses = []
    for attempt in range(36):
        process = subprocess.Popen([sys.executable, "-S", str(script), "check", "word.lips"],
                                   cwd=tmp_path, env=env, stdout=subprocess.PIPE,
                                   stderr=subprocess.PIPE)
        time.sleep(attempt * 0.01)  # 0 to 350 ms: from before Python to the work
        process.send_signal(signal.SIGINT)
        err = process.communicate(timeout=60)[1].decode()
        if "Traceback" in err and f'File "{home}' not in err:
            # Before the first line of lipscript ran: in the interpreter's initialisation or
            # in the console script's own lines (pip's: ``import re``, finding the package),
            # which Python reports itself.
            statuses.append("before")
            continue
        assert "Traceback" not in err, err
        # 130: lipc's own report; -2: the signal came before Python had a handler; 0: the
        # command finished first.
        assert process.returncode in (130, -signal.SIGINT, 0), err
        assert process.returncode != 0 or err == ""
        if process.returncode == 130:
            assert err.splitlines()[-1] == "lipc: interrupted"
        statuses.append(process.returncode)
    assert statuses.count(130) >= 6, statuses  # most signals land while lipc starts
