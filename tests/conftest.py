"""Shared test fixtures: a private viseme cache, the default face and its solved library, a
small synthetic face, the ``lipc`` command in a child process, the finder of leftover
temporary files, the Hypothesis profile, and GL_RENDERER in the report header."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import scipy.sparse as sp
import trimesh
from hypothesis import settings

from lipscript.face.model import Body, Face, RenderPart
from lipscript.viseme.cache import CACHE_ENV
from lipscript.viseme.secret import SECRET_ENV

# CI runs are reproducible: property tests draw the same examples every time there (a
# failure found locally with a random seed is replayed from Hypothesis's database). The
# profile is the one HYPOTHESIS_PROFILE names (.ci/run sets "ci"); without it, "ci" when the
# CI variable is set, else Hypothesis's default.
settings.register_profile("ci", derandomize=True, deadline=None, database=None)
_PROFILE = os.environ.get("HYPOTHESIS_PROFILE") or ("ci" if os.environ.get("CI") else None)
if _PROFILE:
    settings.load_profile(_PROFILE)  # an unknown name is an error, not a silent default

SKIN_TONE = (0.86, 0.66, 0.55)
LIP_TONE = (0.72, 0.33, 0.33)


def pytest_addoption(parser):
    parser.addoption("--update-golden", action="store_true",
                     help="re-record the control images in tests/golden/ instead of comparing")
    parser.addoption("--cpu-durations", type=int, default=None, metavar="N",
                     help="list the N tests that took the most CPU time (0: all), set-up and "
                          "teardown included, and every file's total: a test's own cost on a "
                          "shared machine, where its wall time swings with the load")


def _cpu_seconds() -> float:
    """The CPU seconds this process and the children it waited for have used
    (:func:`os.times`: a ``lipc`` child counts once it has ended)."""
    times = os.times()
    return times.user + times.system + times.children_user + times.children_system


#: Where a test's set-up found :func:`_cpu_seconds`; test id -> CPU seconds, gathered from
#: the reports (in the controller under xdist).
_CPU_STARTED = pytest.StashKey[float]()
_cpu_taken: dict = {}


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    """With ``--cpu-durations``, the teardown's report carries the test's CPU seconds from
    its set-up on (``cpu_seconds`` in its ``user_properties``, which xdist's workers send)."""
    outcome = yield
    if item.config.getoption("cpu_durations") is None:
        return
    if call.when == "setup":
        item.stash[_CPU_STARTED] = _cpu_seconds()
    elif call.when == "teardown" and _CPU_STARTED in item.stash:
        outcome.get_result().user_properties.append(
            ("cpu_seconds", _cpu_seconds() - item.stash[_CPU_STARTED]))


def pytest_runtest_logreport(report):
    """Keep a teardown's ``cpu_seconds`` for the summary."""
    if report.when == "teardown":
        for name, value in report.user_properties:
            if name == "cpu_seconds":
                _cpu_taken[report.nodeid] = value


def pytest_terminal_summary(terminalreporter, config):
    """With ``--cpu-durations N``, the N tests and files that took the most CPU time."""
    count = config.getoption("cpu_durations")
    if count is None or not _cpu_taken:
        return
    ranked = sorted(_cpu_taken.items(), key=lambda pair: -pair[1])
    write = terminalreporter.write_line
    terminalreporter.section(f"CPU time: {sum(_cpu_taken.values()):.1f} s over "
                             f"{len(_cpu_taken)} tests")
    for nodeid, seconds in ranked[:count or None]:
        write(f"{seconds:8.2f}s {nodeid}")
    files: dict = {}
    for nodeid, seconds in ranked:
        name = nodeid.split("::")[0]
        files[name] = files.get(name, 0.0) + seconds
    write("per file:")
    for name, seconds in sorted(files.items(), key=lambda pair: -pair[1])[:count or None]:
        write(f"{seconds:8.2f}s {name}")


def pytest_report_header(config):
    try:
        from lipscript.render.context import probe_gl

        info = probe_gl()
    except Exception as error:  # the header must never break the run
        return f"GL_RENDERER: unavailable ({error})"
    return (f"GL_RENDERER: {info['GL_RENDERER']} | GL_VENDOR: {info['GL_VENDOR']} | "
            f"GL_VERSION: {info['GL_VERSION']}")


#: A folder named by this variable holds the session's solves from one run to the next.
TEST_CACHE_ENV = "LIPSCRIPT_TEST_CACHE_DIR"


@pytest.fixture(scope="session", autouse=True)
def _session_viseme_cache(tmp_path_factory):
    """Every test solves into the session's viseme cache, never the user's ~/.cache/lipscript.

    One folder serves the whole session, and every module uses it: solving the default
    face's library and blinks cold takes about a minute, and many tests (and the ``lipc``
    subprocesses they start, which inherit the variable) need them; a fresh folder per
    test made the suite some 45 % slower, and modules with folders of their own paid the
    solves again. A test that inspects or damages cache entries takes the ``cache_dir``
    fixture (or a copy of the entry in a folder of its own) instead.

    The folder is a fresh temporary one, so a run starts cold, unless ``LIPSCRIPT_TEST_CACHE_DIR``
    names a folder to keep between runs (entries are keyed by the solver's sources and the
    inputs' contents, so a changed solver or face is solved afresh): for quick repeated runs.

    The entries are signed with a fixed test secret (``LIPSCRIPT_CACHE_SECRET``), so no test
    nor ``lipc`` subprocess reads or creates the key file in the user's config folder, and a
    kept folder stays valid from one run to the next.
    """
    kept = os.environ.get(TEST_CACHE_ENV)
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv(SECRET_ENV, "lipscript-tests")
        if kept:
            folder = Path(kept)
            folder.mkdir(parents=True, exist_ok=True)
        else:
            # Each xdist worker has a base folder of its own under the run's: one cache
            # beside them serves every worker, so what one solves the others read (the
            # entries are written atomically and keyed by their contents).
            base = tmp_path_factory.getbasetemp()
            root = base.parent if os.environ.get("PYTEST_XDIST_WORKER") else base
            folder = root / "viseme-cache"
            folder.mkdir(exist_ok=True)
        patch.setenv(CACHE_ENV, str(folder))
        yield folder


@pytest.fixture(scope="session")
def face():
    """The built-in default face (a module that tests another face defines its own)."""
    from lipscript.face import default_face

    return default_face()


@pytest.fixture(scope="session")
def solved():
    """The built-in viseme library solved on the built-in default face (once a session)."""
    from lipscript.face import default_face
    from lipscript.viseme import load_library, solve_library

    return solve_library(default_face(), load_library())


@pytest.fixture(scope="session")
def benchmark_module():
    """A function: ``benchmark_module("blink")`` is the module of ``benchmarks/blink.py`` (the
    benchmarks are scripts, not a package), loaded once a session, so tests check the
    measures the benchmarks print."""
    import importlib.util
    from pathlib import Path

    loaded = {}

    def load(name: str):
        if name not in loaded:
            path = Path(__file__).resolve().parent.parent / "benchmarks" / f"{name}.py"
            spec = importlib.util.spec_from_file_location(f"{name}_benchmark", path)
            module = importlib.util.module_from_spec(spec)
            spec.loader.exec_module(module)
            loaded[name] = module
        return loaded[name]

    return load


class Lipc:
    """The command line in a child process, as a user runs it (the child inherits the
    session's viseme cache through the environment)."""

    #: The command that starts ``lipc`` with this interpreter (the test venv's).
    command = (sys.executable, "-m", "lipscript.cli")

    def __call__(self, *args, cwd=None, timeout=300, **kwargs) -> subprocess.CompletedProcess:
        """Run ``lipc *args`` to its end; text output captured."""
        return subprocess.run([*self.command, *map(str, args)], cwd=cwd, capture_output=True,
                              text=True, timeout=timeout, **kwargs)

    def start(self, *args, **kwargs) -> subprocess.Popen:
        """Start ``lipc *args`` and return at once (``kwargs`` go to Popen)."""
        return subprocess.Popen([*self.command, *map(str, args)], **kwargs)


@pytest.fixture(scope="session")
def lipc():
    """``lipc("plan", path, cwd=...)``: the CompletedProcess of the command line run in a
    child process; ``lipc.start(...)`` for a Popen; ``lipc.command`` to build one."""
    return Lipc()


def leftover_temporaries(folder) -> list[str]:
    """The atomic writers' temporaries under ``folder`` (lipscript/atomic.py names them
    ``.<name>.<random>.partial<suffix>``, files or folders, and a replaced folder's
    ``.<name>.<random>.old``), as sorted paths relative to ``folder``: what a write that
    was interrupted or failed must not leave behind."""
    from lipscript.atomic import PARTIAL

    folder = Path(folder)
    found = [path for path in folder.rglob(".*")
             if PARTIAL in path.name or path.name.endswith(".old")]
    return sorted(str(path.relative_to(folder)) for path in found)


@pytest.fixture(scope="session")
def leftovers():
    """The function :func:`leftover_temporaries`: ``assert leftovers(tmp_path) == []``."""
    return leftover_temporaries


def assert_pictures_agree(first, second) -> None:
    """Two pictures of one scene, (H, W, 3) uint8 arrays or PNG paths, made apart (in other
    processes, from fields solved elsewhere) agree within the golden frames' tolerance: the
    rasteriser (llvmpipe here, a GPU elsewhere) and the solver's round-off may flip a few
    edge pixels, so bytes are compared only within one process."""
    from lipscript import golden
    from lipscript.images import read_png

    first, second = (read_png(p) if isinstance(p, (str, Path)) else np.asarray(p)
                     for p in (first, second))
    assert first.shape == second.shape
    tolerance = golden.Tolerance()
    share, largest, _ = golden.compare_images(first, second, tolerance)
    assert share <= tolerance.share, (f"{100 * share:.2f}% of pixels differ by more than "
                                      f"{tolerance.channel} (largest difference {largest})")


@pytest.fixture(scope="session")
def pictures_agree():
    """The function :func:`assert_pictures_agree`."""
    return assert_pictures_agree


@pytest.fixture
def cache_dir(tmp_path_factory, monkeypatch):
    """A fresh, empty viseme cache folder of this test's own (not yet created)."""
    folder = tmp_path_factory.mktemp("own-cache") / "cache"
    monkeypatch.setenv(CACHE_ENV, str(folder))
    return folder


def _grid_body(columns, rows, width, height, depth, center_z, color, lip_box=None):
    """A dome-shaped grid shell (columns × rows nodes) facing +Z, cm."""
    xs = np.linspace(-width / 2, width / 2, columns)
    ys = np.linspace(-height / 2, height / 2, rows)
    x, y = np.meshgrid(xs, ys)
    r2 = (x / (0.6 * width)) ** 2 + (y / (0.6 * height)) ** 2
    z = center_z + depth * np.sqrt(np.clip(1 - r2, 0, None))
    vertices = np.column_stack([x.ravel(), y.ravel(), z.ravel()])
    index = np.arange(columns * rows).reshape(rows, columns)
    a, b = index[:-1, :-1].ravel(), index[:-1, 1:].ravel()
    c, d = index[1:, :-1].ravel(), index[1:, 1:].ravel()
    triangles = np.concatenate([np.column_stack([a, b, d]), np.column_stack([a, d, c])])
    n, m = len(vertices), len(triangles)
    colors = np.tile(color, (n, 1))
    regions = {"face": np.arange(m)}
    if lip_box is not None:
        centroid = vertices[triangles].mean(axis=1)
        (x0, x1), (y0, y1) = lip_box
        lip = (centroid[:, 0] > x0) & (centroid[:, 0] < x1) & (centroid[:, 1] > y0) & (
            centroid[:, 1] < y1)
        regions = {"face": np.flatnonzero(~lip), "lips": np.flatnonzero(lip)}
        colors[np.unique(triangles[lip])] = LIP_TONE
    mirror = index[:, ::-1].ravel()
    return Body(vertices=vertices, triangles=triangles, young=np.full(m, 100.0), poisson=0.3,
                thickness=0.3, fixed=np.zeros((n, 6), bool), landmarks={"nose.tip": 0},
                chains={}, regions=regions, colors=colors, mirror=mirror)


def make_synthetic_face(columns=25, rows=31):
    """A face-like test object: a dome skin with red lips, a tongue patch, eyes, teeth, cavity.

    Lower teeth follow skin node ``chin_node`` (returned as ``face.conformation``).
    """
    skin = _grid_body(columns, rows, 12.0, 16.0, 4.0, 0.0, SKIN_TONE,
                      lip_box=((-2.4, 2.4), (-4.4, -2.6)))
    tongue = _grid_body(5, 4, 2.4, 1.6, 0.3, 1.5, (0.75, 0.38, 0.40))
    tongue_vertices = tongue.vertices[:, [0, 2, 1]] * [1, 1, -1] + [0, -3.6, 2.2]
    tongue = Body(**{**tongue.__dict__, "vertices": tongue_vertices})
    node_count = skin.node_count + tongue.node_count
    chin_node = int(np.argmin(np.linalg.norm(skin.vertices - [0, -6, 4], axis=1)))

    def part(name, mesh, color, material, bound_to=None):
        k = len(mesh.vertices)
        binding = None
        if bound_to is not None:
            binding = sp.csr_matrix((np.ones(k), (np.arange(k), np.full(k, bound_to))),
                                    shape=(k, node_count))
        return RenderPart(name, np.asarray(mesh.vertices, float), np.asarray(mesh.faces),
                          np.tile(color, (k, 1)), material, binding)

    eye = trimesh.creation.icosphere(subdivisions=2, radius=1.0)
    parts = (
        part("eye.left", eye.copy().apply_translation([-2.5, 2.5, 3.2]), (0.95, 0.95, 0.93), "eye"),
        part("eye.right", eye.copy().apply_translation([2.5, 2.5, 3.2]), (0.95, 0.95, 0.93), "eye"),
        part("teeth.upper", trimesh.creation.box((2.8, 0.5, 0.4)).apply_translation([0, -3.3, 3.2]),
             (0.93, 0.91, 0.85), "teeth"),
        part("teeth.lower", trimesh.creation.box((2.6, 0.5, 0.4)).apply_translation([0, -3.9, 3.1]),
             (0.93, 0.91, 0.85), "teeth", bound_to=chin_node),
        part("mouth.cavity", trimesh.creation.box((4.0, 2.5, 0.4)).apply_translation([0, -3.6, 1.0]),
             (0.12, 0.04, 0.05), "cavity"),
    )
    return Face(skin=skin, tongue=tongue, parts=parts, conformation={"chin_node": chin_node},
                source="synthetic")


@pytest.fixture(scope="session")
def synthetic_face():
    return make_synthetic_face()


@pytest.fixture(scope="session")
def message_of():
    """``message_of(error, function, *args, **keywords)``: the message (``str``) of the
    ``error`` that calling ``function`` must raise (the tests of an exact diagnostic)."""

    def call(error, function, *args, **keywords) -> str:
        with pytest.raises(error) as caught:
            function(*args, **keywords)
        return str(caught.value)

    return call


@pytest.fixture(scope="session")
def import_text():
    """``import_text(path, text, **options)``: write ``text`` to ``path`` and import it
    (:func:`lipscript.interchange.import_file`, returning its ``Imported``)."""
    from lipscript.interchange import import_file

    def written_and_imported(path, text: str, **options):
        path.write_text(text)
        return import_file(path, **options)

    return written_and_imported


def traced_peak_of(function, *args):
    """``(function(*args), peak)``: the call's result and the peak bytes Python allocated
    while it ran (:mod:`tracemalloc`, started just before the call and stopped after it,
    so the peak is the call's own)."""
    import tracemalloc

    tracemalloc.start()
    try:
        result = function(*args)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    return result, peak


@pytest.fixture(scope="session")
def traced_peak():
    """The function :func:`traced_peak_of`: ``result, peak = traced_peak(load, "k1")``."""
    return traced_peak_of


@pytest.fixture
def check_error(capsys):
    """``check_error(path, "2:8: error: message", source, caret, *hints)``: ``lipc check
    path`` fails (exit 1) and its whole standard error is that one diagnostic: the position
    and message after ``path:``, the source line, its caret line, each hint as
    ``  hint: …``, then ``path: 1 error``."""
    from lipscript.cli import main

    def check(path, message: str, source: str, caret: str, *hints: str) -> None:
        assert main(["check", str(path)]) == 1
        lines = [f"{path}:{message}", source, caret, *(f"  hint: {hint}" for hint in hints),
                 f"{path}: 1 error"]
        assert capsys.readouterr().err == "".join(f"{line}\n" for line in lines)

    return check
