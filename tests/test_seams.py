"""The compiler's seams: stages that take objects, an injectable renderer and sink, and an
import graph with no circle and no edge from a lower layer to a higher one."""

from __future__ import annotations

import ast
import subprocess
import sys
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest

import lipscript
from lipscript.compiler import compile_script, plan, pose, solve, resolve_face
from lipscript.video import MemorySink

PACKAGE = Path(lipscript.__file__).resolve().parent

#: Layers, lowest first: a module may import from its own layer and the layers below.
LAYERS = [
    {"errors", "resources", "options", "settings", "diagnostics", "atomic", "images", "progress", "audio", "reading"},
    {"speech"},
    {"language"},
    {"timeline"},
    {"fe"},
    {"face", "interchange"},
    {"viseme", "measure", "face_cache"},
    {"motion"},
    {"render", "video"},
    {"compiler"},
    {"golden", "doctor", "batch", "talk"},
    {"preview"},
    {"commands", "cli", "entry"},
]


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def import_graph() -> dict:
    """lipscript module -> the lipscript modules it imports (anywhere in its body)."""
    modules = {_module_name(p): p for p in PACKAGE.rglob("*.py")}
    graph = {}
    for name, path in modules.items():
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        targets = set()
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                found = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base = package.split(".")
                    base = base[: len(base) - node.level + 1]
                    stem = ".".join(base + ([node.module] if node.module else []))
                else:
                    stem = node.module or ""
                found = [stem] + [f"{stem}.{alias.name}" for alias in node.names]
            else:
                continue
            for target in found:
                if target in modules and target != name:
                    targets.add(target)
        graph[name] = targets
    return graph


def _layer(module: str) -> int:
    top = module.split(".")[1] if "." in module else ""
    for index, names in enumerate(LAYERS):
        if top in names:
            return index
    raise AssertionError(f"module {module} is in no layer; add it to LAYERS")


def test_the_import_graph_has_no_circle():
    graph = import_graph()
    # The package root's lazy facade (lipscript.parse, ...) is outside the graph.
    graph = {m: {t for t in ts if t != "lipscript"} for m, ts in graph.items() if m != "lipscript"}
    state, stack, cycles = {}, [], []

    def visit(node):
        state[node] = "open"
        stack.append(node)
        for target in sorted(graph[node]):
            # A package importing its own submodules (its __init__ re-exports) is no circle.
            if target.startswith(node + "."):
                continue
            if state.get(target) == "open":
                cycles.append(stack[stack.index(target):] + [target])
            elif target not in state:
                visit(target)
        stack.pop()
        state[node] = "done"

    for node in sorted(graph):
        if node not in state:
            visit(node)
    assert cycles == []


def test_no_module_imports_from_a_higher_layer():
    back_edges = sorted(
        f"{module} -> {target}"
        for module, targets in import_graph().items() if module != "lipscript"
        for target in targets if target != "lipscript" and _layer(target) > _layer(module)
    )
    assert back_edges == []


def test_importing_the_video_sinks_loads_no_renderer():
    code = ("import sys, lipscript.video; "
            "print(sorted(m for m in sys.modules if m == 'moderngl' or m.startswith('lipscript.render')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         timeout=60).stdout
    assert out.strip() == "[]"


class StampRenderer:
    """A renderer that draws nothing: each 'image' encodes the call number and the pose."""

    size = (8, 6)

    def __init__(self):
        self.poses = []

    def render(self, positions):
        self.poses.append(np.array(positions))
        image = np.zeros((6, 8, 3), dtype=np.uint8)
        image[0, 0, 0] = len(self.poses)
        return image


def test_a_script_from_text_compiles_into_a_memory_sink_with_an_injected_renderer():
    script = lipscript.parse("@interp linear\n@default 0.1\n@head still\nl a p.start p.end _(0.2)\n",
                             filename="<memory>")
    timeline = plan(script)
    renderer = StampRenderer()
    sink = MemorySink(timeline.frame_rate, StampRenderer.size)
    result = compile_script(script, sink=sink, renderer=renderer, quiet=True)
    # Keyframes at 0, 0.1, 0.2, 0.3 and 0.4 s, then the rest pose held 0.2 s: 0.6 s at
    # 10 fps, 6 frames (0 ... 0.5 s; the hold's end instant is no frame).
    assert (result.frame_count, result.frame_rate, result.output) == (6, Fraction(10), None)
    assert len(sink.frames) == 6
    # The last two frames are the held rest pose: drawn once, the image reused.
    assert [int(f[0, 0, 0]) for f in sink.frames] == [1, 2, 3, 4, 5, 5]
    assert len(renderer.poses) == 5
    face = resolve_face(None, script)
    motion = pose(timeline, solve(face))  # the script says @interp linear
    expected = motion.positions()
    for drawn, index in zip(renderer.poses, range(5)):
        assert np.array_equal(drawn, expected[index])
    assert np.array_equal(renderer.poses[-1], face.rest_positions())


def test_a_failing_renderer_aborts_the_injected_sink():
    class Broken(StampRenderer):
        def render(self, positions):
            if self.poses:
                raise RuntimeError("driver lost")
            return super().render(positions)

    script = lipscript.parse("@default 0.1\nl a l\n", filename="<memory>")
    sink = MemorySink(10, StampRenderer.size)
    with pytest.raises(RuntimeError, match="driver lost"):
        compile_script(script, sink=sink, renderer=Broken(), quiet=True)
    assert sink.frames == []
