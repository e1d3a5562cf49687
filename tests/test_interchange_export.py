"""Exports: the glTF binary reproduces the compiled motion at every frame and passes the
Khronos validator; cue files are Rhubarb's and Moho's formats and survive a round trip
within 1 ms; the curves are the motion's weights."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import wave
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import lipscript
from lipscript.cli import main
from lipscript.compiler import export, measure, prepare, read_script
from lipscript.errors import LipscriptError
from lipscript.interchange import import_file
from lipscript.interchange.cues import timeline_cues
from lipscript.interchange.gltf import METRES, PBR, face_parts, motion_targets, target_order
from lipscript.interchange.maps import load_arkit_map, load_shape_map
from lipscript.timeline import plan

ROOT = Path(__file__).resolve().parent.parent
DATA = Path(__file__).parent / "data" / "interchange"
TOOLS = Path(__file__).parent / "tools"
VALIDATOR = ROOT / ".ci" / "node_modules"
SCRIPT = '@fps 30\n_(0.1) HH AH0 L OW1 | m AA1 M AH0 | f AY1 v _(0.2)\n'


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    """A script exported as .glb, with its Prepared (plan, face, motion). A sentence's GLB
    of the whole head with every column takes seconds: its tests are slow ones."""
    folder = tmp_path_factory.mktemp("glb")
    script_path = folder / "hello.lips"
    script_path.write_text(SCRIPT)
    result = export(script_path, folder / "hello.glb")
    return result, prepare(script_path), folder / "hello.glb"


def _gltf(path):
    import pygltflib

    gltf = pygltflib.GLTF2().load(str(path))
    blob = gltf.binary_blob()

    def read(index):
        accessor = gltf.accessors[index]
        width = {"SCALAR": 1, "VEC3": 3, "VEC4": 4}[accessor.type]
        dtype = {5126: np.float32, 5123: np.uint16, 5125: np.uint32}[accessor.componentType]
        if accessor.bufferView is None:
            return np.zeros((accessor.count, width), dtype).squeeze()
        view = gltf.bufferViews[accessor.bufferView]
        start = view.byteOffset + (accessor.byteOffset or 0)
        values = np.frombuffer(blob, dtype, accessor.count * width, start)
        return values.reshape(accessor.count, width).squeeze()

    return gltf, read


def validator_report(path) -> dict:
    """The Khronos glTF Validator's report of ``path`` (installed by .ci/run under
    .ci/node_modules)."""
    return _node_tool("gltf-validator", "the Khronos glTF Validator", "validate_gltf.mjs", path)


def three_playback(path, times) -> dict:
    """``path`` played in three.js (GLTFLoader and AnimationMixer, as a web page plays it;
    npm ``three``, installed by .ci/run beside the validator) at ``times`` s: per time, every
    node's rotation (x, y, z, w) and every mesh's morph influences (tests/tools/play_gltf.mjs)."""
    return _node_tool("three", "three.js", "play_gltf.mjs", path,
                      *(repr(float(t)) for t in times))


def _node_tool(package: str, what: str, script: str, *args) -> dict:
    """The JSON that tests/tools/``script`` prints, run by Node.js with the npm ``package``
    of .ci/node_modules on ``args``. Under CI a missing Node.js or package fails the test;
    elsewhere it skips it."""
    node = shutil.which("node")
    if node is None or not (VALIDATOR / package).is_dir():
        message = (f"{what} is not installed: run 'npm ci --prefix .ci' (.ci/run does) "
                   "with Node.js")
        if os.environ.get("CI"):
            pytest.fail(message)
        pytest.skip(message)
    result = subprocess.run([node, str(TOOLS / script), str(VALIDATOR), *map(str, args)],
                            capture_output=True, text=True, timeout=120, check=True)
    return json.loads(result.stdout)


# -- glTF ----------------------------------------------------------------------------------


@pytest.mark.slow
def test_the_animation_reproduces_the_compiled_motion_at_every_frame(exported):
    result, prepared, path = exported
    motion, face = prepared.motion, prepared.face
    gltf, read = _gltf(path)
    order, names, _ = motion_targets(motion)
    # One animation; its first sampler keyed at the frame times, its output the (F, J)
    # weights in the targets' order (the second turns the head:
    # test_the_glb_turns_the_head_as_the_renderer_does).
    (animation,) = gltf.animations
    sampler = animation.samplers[0]
    times = read(sampler.input)
    np.testing.assert_allclose(times, [float(t) for t in motion.times], rtol=0, atol=1e-6)
    weights = read(sampler.output).reshape(motion.frame_count, len(names))
    np.testing.assert_allclose(weights, motion.weights[:, order], rtol=0, atol=1e-6)
    assert sampler.interpolation == "LINEAR" and len(times) == result.timeline.frame_count
    # Every moving mesh: its targets are the columns, named in extras.targetNames; rest plus
    # the weighted targets is the compiled frame's positions, in metres.
    meshes = {m.name: m for m in gltf.meshes}
    moving = {gltf.nodes[c.target.node].name for c in animation.channels if c.target.path == "weights"}
    parts = {p.name: p for p in face_parts(face)}
    assert moving == {name for name, p in parts.items() if p.displacement is not None}
    frames = [0, motion.frame_count // 3, motion.frame_count // 2, motion.frame_count - 1]
    expected = motion.positions()[frames]  # (4, N, 3) cm
    rest_nodes = face.rest_positions()
    for name in moving:
        mesh = meshes[name]
        assert mesh.extras["targetNames"] == names
        primitive = mesh.primitives[0]
        assert len(primitive.targets) == len(names)
        rest = read(primitive.attributes.POSITION)
        targets = np.stack([read(t["POSITION"]) for t in primitive.targets])  # (J, V, 3)
        part = parts[name]
        for k, frame in enumerate(frames):
            ours = rest + np.tensordot(weights[frame], targets, axes=1)
            theirs = part.positions + part.displacement @ (expected[k] - rest_nodes)
            np.testing.assert_allclose(ours, theirs * METRES, rtol=0, atol=2e-7)  # 0.2 µm


def _node_matrix(node) -> np.ndarray:
    """(4, 4) a glTF node's local transform from its translation and rotation (x, y, z, w)."""
    out = np.eye(4)
    if node.rotation:
        x, y, z, w = node.rotation
        out[:3, :3] = [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                       [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                       [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]
    if node.translation:
        out[:3, 3] = node.translation
    return out


@pytest.mark.slow
def test_the_glb_turns_the_head_as_the_renderer_does(exported):
    # The head node's rotation channel holds each frame's head turn; the node tree turns
    # every mesh about the head's pivot: world = p + R (x - p), the renderer's transform.
    from lipscript.motion.head import gaze_direction
    from lipscript.motion.rigid import head_rotation, head_transform

    result, prepared, path = exported
    motion = prepared.motion
    gltf, read = _gltf(path)
    (animation,) = gltf.animations
    (turn,) = [c for c in animation.channels
               if c.target.path == "rotation" and gltf.nodes[c.target.node].name == "head"]
    head = gltf.nodes[turn.target.node]
    assert head.name == "head" and [gltf.nodes[c].name for c in head.children] == ["head.frame"]
    frame_node = gltf.nodes[head.children[0]]
    names = {gltf.nodes[c].name for c in frame_node.children}
    assert {"skin", "tongue", "gaze.left", "gaze.right"} <= names
    quaternions = read(animation.samplers[turn.sampler].output)
    assert quaternions.shape == (motion.frame_count, 4)
    np.testing.assert_allclose(np.linalg.norm(quaternions, axis=1), 1.0, atol=1e-6)
    rigid = motion.rigid
    assert np.abs(rigid[:, :3]).max() > 0.5  # the head does move
    for frame in (0, motion.frame_count // 2, motion.frame_count - 1):
        head.rotation = [float(v) for v in quaternions[frame]]
        world = _node_matrix(head) @ _node_matrix(frame_node)
        np.testing.assert_allclose(world[:3, :3], head_rotation(rigid[frame]), atol=1e-6)
        expected = head_transform(rigid[frame], prepared.motion.rigid_curves.pivot * METRES)
        np.testing.assert_allclose(world, expected, atol=1e-6)
    # The eyes hang from their gaze nodes at the balls' centres, straight ahead at rest; the
    # nodes' rotation channels (one sampler for both) turn them along each frame's gaze.
    gaze = next(gltf.nodes[c] for c in frame_node.children if gltf.nodes[c].name == "gaze.left")
    (eye,) = [gltf.nodes[c] for c in gaze.children]
    assert eye.name == "eye.left" and not gaze.rotation
    np.testing.assert_allclose(np.add(gaze.translation, eye.translation), 0.0, atol=1e-9)
    looks = [c for c in animation.channels if c.target.path == "rotation" and c is not turn]
    assert sorted(gltf.nodes[c.target.node].name for c in looks) == ["gaze.left", "gaze.right"]
    assert len({c.sampler for c in looks}) == 1
    eyes = read(animation.samplers[looks[0].sampler].output)
    assert np.abs(rigid[:, 3:] + rigid[:, [1, 0]]).max() > 0.1  # the gaze model moves them too
    for frame in range(0, motion.frame_count, 7):
        gaze.rotation = [float(v) for v in eyes[frame]]
        np.testing.assert_allclose(_node_matrix(gaze)[:3, 2], gaze_direction(rigid[frame, 3:])[0], atol=1e-6)


@pytest.mark.slow
def test_three_js_plays_the_speech_head_and_eyes_as_compiled(exported):
    # The GLB played by three.js's own loader and mixer: at each frame's time every moving
    # mesh shows that frame's weights, the head node the frame's head turn and the gaze
    # nodes its gaze; half-way between two frames, the linear blend of both.
    from lipscript.motion.head import gaze_direction
    from lipscript.motion.rigid import head_rotation

    _, prepared, path = exported
    motion = prepared.motion
    order, names, _ = motion_targets(motion)
    frames = [0, motion.frame_count // 3, motion.frame_count // 2, motion.frame_count - 1]
    times = [float(motion.times[f]) for f in frames]
    middle = motion.frame_count // 2
    halfway = (float(motion.times[middle]) + float(motion.times[middle + 1])) / 2
    played = three_playback(path, [*times, halfway])
    (clip,) = played["clips"]
    assert clip["duration"] == pytest.approx(times[-1], abs=1e-6)
    expected = [*(motion.weights[f, order] for f in frames),
                (motion.weights[middle, order] + motion.weights[middle + 1, order]) / 2]
    rigid = [*(motion.rigid[f] for f in frames), None]
    for shown, weights, rows in zip(played["frames"], expected, rigid):
        nodes = shown["nodes"]
        moving = [n for n in nodes if "influences" in n]
        assert {n["name"] for n in moving} >= {"skin", "tongue", "teeth.lower", "lids.left"}
        for node in moving:
            assert len(node["influences"]) == len(names)
            np.testing.assert_allclose(node["influences"], weights, rtol=0, atol=1e-6)
        if rows is None:
            continue
        head = next(n for n in nodes if n["name"] == "head" and "influences" not in n)
        np.testing.assert_allclose(_quaternion_matrix(head["rotation"]), head_rotation(rows),
                                   atol=1e-6)
        gaze = next(n for n in nodes if n["name"] == "gaze.left")
        np.testing.assert_allclose(_quaternion_matrix(gaze["rotation"])[:, 2],
                                   gaze_direction(rows[3:])[0], atol=1e-6)
    assert np.abs(motion.rigid[frames, :3]).max() > 0.5  # the head does turn


def _quaternion_matrix(rotation) -> np.ndarray:
    """(3, 3) the rotation of a quaternion (x, y, z, w)."""
    return _node_matrix(type("Node", (), {"rotation": rotation, "translation": None}))[:3, :3]


@pytest.mark.slow
def test_the_named_shapes_come_first_and_the_corrections_under_one_prefix(exported):
    """An animator's shape-key list: the visemes (and plosive states), then the blinks and
    any other named shape, then the speech model's FE corrections as ``fix.*``."""
    _, prepared, path = exported
    gltf, _ = _gltf(path)
    names = gltf.meshes[[m.name for m in gltf.meshes].index("skin")].extras["targetNames"]
    columns = list(prepared.motion.names)
    visemes = [n for n in columns if not n.startswith(("lip.", "tongue.", "blink.", "jaw.",
                                                        "brows."))]
    assert names[:len(visemes)] == visemes and names[:4] == ["sil", "PP", "PP.start", "PP.end"]
    shapes = [n for n in columns if not n.startswith(("lip.", "tongue."))]
    fixes = names[len(shapes):]
    assert names[:len(shapes)] == shapes and "blink.closed" in shapes
    # The corrections some frame uses, in column order; those at weight 0 in every frame
    # are left out (they move nothing).
    weights = prepared.motion.weights
    used = [n for j, n in enumerate(columns) if n.startswith(("lip.", "tongue."))
            and np.abs(weights[:, j]).max() > 0]
    unused = [n for j, n in enumerate(columns) if n.startswith(("lip.", "tongue."))
              and np.abs(weights[:, j]).max() == 0]
    assert all(n.startswith("fix.") for n in fixes)
    assert [n.removeprefix("fix.") for n in fixes] == used and len(used) >= 50 and unused
    assert "fix.lip.y.upper.3" in fixes


@pytest.mark.slow
def test_the_glb_is_in_metres_with_normals_materials_and_every_part(exported):
    _, prepared, path = exported
    gltf, read = _gltf(path)
    face = prepared.face
    meshes = {m.name: m for m in gltf.meshes}
    assert set(meshes) == {"skin", "tongue", *(p.name for p in face.parts)}
    skin = meshes["skin"]
    assert [gltf.materials[p.material].name for p in skin.primitives] == ["skin", "lip"]
    positions = read(skin.primitives[0].attributes.POSITION)
    np.testing.assert_allclose(positions, face.skin.vertices * METRES, atol=1e-7)
    normals = read(skin.primitives[0].attributes.NORMAL)
    np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1, atol=1e-6)
    # Outward: the chin's normal faces the viewer (+Z), the face looks along +Z.
    chin = face.landmarks.get("chin.bottom", face.landmarks.get("outer.8"))
    assert normals[chin][2] > 0.5
    # Both primitives together cover every skin triangle once.
    triangles = sum(read(p.indices).size // 3 for p in skin.primitives)
    assert triangles == len(face.skin.triangles)
    for material in gltf.materials:
        pbr = material.pbrMetallicRoughness
        assert pbr.metallicFactor == 0 and pbr.roughnessFactor == PBR[material.name][0]
    assert gltf.asset.extras["units"] == "metres" and gltf.asset.extras["fps"] == 30.0


@pytest.mark.slow
def test_trimesh_loads_every_mesh(exported):
    import trimesh

    _, prepared, path = exported
    scene = trimesh.load(path, process=False)
    counts = {p.name: len(p.positions) for p in face_parts(prepared.face)}
    loaded = {}
    for name, geometry in scene.geometry.items():
        loaded.setdefault(name.split("_")[0], max(len(geometry.vertices), 0))
    for name, count in counts.items():
        assert loaded[name] == count, name


@pytest.mark.slow
def test_the_khronos_validator_reports_no_error_or_warning(exported):
    _, _, path = exported
    report = validator_report(path)
    issues = report["issues"]
    assert (issues["numErrors"], issues["numWarnings"]) == (0, 0), issues["messages"][:5]
    assert report["info"]["animationCount"] == 1 and report["info"]["hasMorphTargets"]


def test_lipc_face_glb_is_valid_gltf_in_metres(tmp_path):
    out = tmp_path / "face.glb"
    assert main(["face", "-o", str(out), "--resolution", "coarse"]) == 0
    gltf, read = _gltf(out)
    skin = next(m for m in gltf.meshes if m.name == "skin")
    positions = read(skin.primitives[0].attributes.POSITION)
    extent = positions.max(axis=0) - positions.min(axis=0)
    assert 0.05 < extent[0] < 0.3  # a face is some 10-20 cm wide
    assert skin.primitives[0].attributes.NORMAL is not None and not gltf.animations
    report = validator_report(out)
    assert (report["issues"]["numErrors"], report["issues"]["numWarnings"]) == (0, 0)


def test_the_pbr_table_follows_the_renderers_materials():
    from lipscript.render.materials import MATERIAL_EXPOSURE, MATERIAL_SHADING
    from lipscript.render.scene import MATERIALS

    assert set(PBR) == set(MATERIALS)
    for name in MATERIALS:
        strength, shininess = MATERIAL_SHADING[name][:2]
        roughness = 1.0 if strength == 0 else np.sqrt(np.sqrt(2 / (shininess + 2)))
        assert PBR[name] == (pytest.approx(roughness, abs=1e-3),
                             MATERIAL_EXPOSURE.get(name, 1.0))


def test_blender_imports_the_shape_keys_and_the_action(exported):
    blender = shutil.which("blender")
    if blender is None:
        pytest.skip("Blender is not installed (the test runs where it is)")
    result, prepared, path = exported
    # Blender's bundled-or-system Python finds its home by PATH: the Python running the tests
    # (a virtual environment's, pyenv's) must not come first, or Blender loses its modules.
    env = {**os.environ, "PATH": os.pathsep.join([str(Path(blender).parent),
                                                  os.environ.get("PATH", "")])}
    run = subprocess.run([blender, "-b", "--factory-startup", "--python",
                          str(TOOLS / "blender_import.py"), "--", str(path)],
                         capture_output=True, text=True, timeout=300, env=env)
    line = next((l for l in run.stdout.splitlines() if l.startswith("RESULT ")), None)
    assert line is not None, run.stdout[-2000:] + run.stderr[-2000:]
    objects = json.loads(line[len("RESULT "):])["objects"]
    skin = objects["skin"]
    assert skin["shape_keys"] == ["Basis", *motion_targets(prepared.motion)[1]]
    assert skin["keyframes"] == result.timeline.frame_count
    assert objects["eye.left"]["shape_keys"] == []


@pytest.mark.slow
def test_the_audio_goes_beside_the_glb_and_is_named_in_it(tmp_path):
    tone = tmp_path / "voice.wav"
    with wave.open(str(tone), "wb") as file:
        file.setnchannels(1)
        file.setsampwidth(2)
        file.setframerate(16000)
        samples = (8000 * np.sin(np.arange(8000) * 0.1)).astype(np.int16)
        file.writeframes(samples.tobytes())
    script = lipscript.parse("@fps 25\na(0.2) m(0.2) a(0.1)\n", filename=str(tmp_path / "s.lips"))
    result = export(script, tmp_path / "out.glb", audio=tone)
    assert [p.name for p in result.written] == ["out.glb", "out.wav"]
    with wave.open(str(tmp_path / "out.wav")) as file:
        assert (file.getframerate(), file.getnframes()) == (16000, 8000)
    gltf, _ = _gltf(tmp_path / "out.glb")
    assert gltf.asset.extras["audio"] == "out.wav"
    # The script's own @audio, relative to the script, is the default.
    named = tmp_path / "named.lips"
    named.write_text("@fps 25\n@audio voice.wav\na(0.2) m(0.2) a(0.1)\n")
    assert [p.name for p in export(named, tmp_path / "named.glb").written] == \
        ["named.glb", "named.wav"]
    with pytest.raises(LipscriptError) as error:
        export(script, tmp_path / "again.glb", audio=tmp_path / "missing.wav")
    assert str(error.value) == f"{tmp_path / 'missing.wav'}: error: the audio file does not exist"
    assert not (tmp_path / "again.glb").exists()


# -- cues ----------------------------------------------------------------------------------


def _cue_list(path):
    """(start, end, shape) of the cues in a Rhubarb file, read back by the importer and
    exported again from its script."""
    imported = import_file(path)
    cues, end = timeline_cues(plan(imported.script), "rhubarb")
    return [(c.start, c.end, c.label) for c in cues], end


@pytest.mark.parametrize("suffix", [".tsv", ".json", ".xml"])
def test_rhubarb_cues_survive_a_round_trip_within_a_millisecond(tmp_path, suffix):
    # Times off the centisecond grid (1/30 s steps, 45 ms phones) are written with three
    # decimals; a centisecond script with Rhubarb's own two.
    for text, places in (('@fps 30\n_(0.1) HH(0.045) AH0(0.0333) L OW1 | m(0.1) AA1 p(0.07) '
                          'f(0.1) UW1 _(0.25)\n', 3),
                         ("@fps 30\n_(0.1) HH(0.06) AY1(0.2) b(0.1) AA1 _(0.3)\n", 2)):
        script = lipscript.parse(text, filename="x.lips")
        timeline = plan(script)
        original, end = timeline_cues(timeline, "rhubarb")
        out = tmp_path / f"cues{suffix}"
        export(script, out, format="rhubarb")
        first_time = out.read_text().split("0.1", 1)[1][:places - 1]
        assert first_time.isdigit() or places == 2
        again, end_again = _cue_list(out)
        assert [c[2] for c in again] == [c.label for c in original]
        for (start, stop, _), cue in zip(again, original):
            assert abs(start - cue.start) <= Fraction(1, 1000)
            assert abs(stop - cue.end) <= Fraction(1, 1000)
        assert abs(end_again - end) <= Fraction(1, 1000)


_SYMBOLS = "_ p b m f v th t d k g ch sh s z n l r w y AA AE AH AO EH ER IY IH OW UW".split()


@settings(max_examples=40, deadline=None)
@given(st.lists(st.tuples(st.sampled_from(_SYMBOLS), st.integers(41, 400)), min_size=1,
                max_size=14),
       st.sampled_from([".tsv", ".json", ".xml"]), st.booleans())
def test_any_script_survives_the_rhubarb_round_trip(tmp_path_factory, tokens, suffix, hold):
    """import(export(x)) for random scripts: every cue time within 1 ms, every shape kept."""
    text = "@fps 30\n" + " ".join(f"{s}({ms}ms)" for s, ms in tokens[:-1])
    last, ms = tokens[-1]
    text += f" {last}({ms}ms)\n" if hold or len(tokens) == 1 else f" {last}\n"
    script = lipscript.parse(text, filename="x.lips")
    original, end = timeline_cues(plan(script), "rhubarb")
    out = tmp_path_factory.mktemp("cues") / f"cues{suffix}"
    export(script, out, format="rhubarb")
    again, end_again = _cue_list(out)
    assert [c[2] for c in again] == [c.label for c in original]
    for (start, stop, _), cue in zip(again, original):
        assert abs(start - cue.start) <= Fraction(1, 1000) >= abs(stop - cue.end)
    assert abs(end_again - end) <= Fraction(1, 1000)


def test_rhubarb_files_have_rhubarbs_exact_layout(tmp_path):
    script = lipscript.parse("@fps 30\n_(0.05) AA1(0.22) m(0.1) _(0.1)\n", filename="x.lips")
    export(script, tmp_path / "c.tsv")
    assert (tmp_path / "c.tsv").read_text() == (
        "0.00\tX\n0.05\tD\n0.27\tA\n0.33\tB\n0.37\tX\n0.47\tX\n")
    export(script, tmp_path / "c.json", format="rhubarb")
    assert (tmp_path / "c.json").read_text() == (
        '{\n  "metadata": {\n    "soundFile": "",\n    "duration": 0.47\n  },\n'
        '  "mouthCues": [\n'
        '    { "start": 0.00, "end": 0.05, "value": "X" },\n'
        '    { "start": 0.05, "end": 0.27, "value": "D" },\n'
        '    { "start": 0.27, "end": 0.33, "value": "A" },\n'
        '    { "start": 0.33, "end": 0.37, "value": "B" },\n'
        '    { "start": 0.37, "end": 0.47, "value": "X" }\n'
        '  ]\n}\n')
    export(script, tmp_path / "c.xml")
    assert (tmp_path / "c.xml").read_text() == (
        '<?xml version="1.0" encoding="utf-8"?>\n<rhubarbResult>\n  <metadata>\n'
        "    <soundFile></soundFile>\n    <duration>0.47</duration>\n  </metadata>\n"
        "  <mouthCues>\n"
        '    <mouthCue start="0.00" end="0.05">X</mouthCue>\n'
        '    <mouthCue start="0.05" end="0.27">D</mouthCue>\n'
        '    <mouthCue start="0.27" end="0.33">A</mouthCue>\n'
        '    <mouthCue start="0.33" end="0.37">B</mouthCue>\n'
        '    <mouthCue start="0.37" end="0.47">X</mouthCue>\n'
        "  </mouthCues>\n</rhubarbResult>\n")


def test_moho_switch_data_round_trips_on_its_frame_grid(tmp_path):
    script = lipscript.parse("@fps 24\n_(0.125) EH(0.25) l(0.125) OW(0.25) _(0.5)\n",
                             filename="x.lips")
    export(script, tmp_path / "c.dat")
    assert (tmp_path / "c.dat").read_text() == (
        "MohoSwitch1\n1 rest\n4 E\n10 L\n13 O\n19 rest\n31 rest\n")
    back = plan(import_file(tmp_path / "c.dat").script)
    assert [k.time for k in back.keyframes] == [k.time for k in plan(script).keyframes]
    assert back.duration == plan(script).duration == Fraction("1.25")


def test_every_pose_survives_the_shape_round_trip(tmp_path):
    """import(export(x)) keeps each cue's shape for a script using every class."""
    shapes = load_shape_map("rhubarb")
    text = "@fps 100\n_(0.1) " + " ".join(
        f"{s}(0.1)" for s in "p b m f th t k ch s n l r w AA EH IY OW UW".split()) + " _(0.1)\n"
    script = lipscript.parse(text, filename="x.lips")
    original, _ = timeline_cues(plan(script), "rhubarb")
    export(script, tmp_path / "all.tsv")
    again, _ = _cue_list(tmp_path / "all.tsv")
    assert [c[2] for c in again] == [c.label for c in original]
    assert {c.label for c in original} == set(shapes.labels)


# -- curves --------------------------------------------------------------------------------


def test_curves_csv_and_json_are_the_motions_pose_weights(tmp_path):
    script_path = tmp_path / "s.lips"
    script_path.write_text(SCRIPT)
    motion = prepare(script_path).motion
    export(script_path, tmp_path / "w.csv")
    rows = (tmp_path / "w.csv").read_text().splitlines()
    header = rows[0].split(",")
    poses = [n for n in motion.names if not n.startswith(("lip.", "tongue.", "blink.", "jaw."))]  # library poses only
    # The poses' weights, then the jaw channel (degrees).
    assert header == ["frame", "time", *poses, "jaw"] and len(rows) == motion.frame_count + 1
    values = np.array([[float(v) for v in row.split(",")[2:-1]] for row in rows[1:]])
    columns = [motion.names.index(n) for n in poses]
    np.testing.assert_allclose(values, motion.weights[:, columns], atol=5e-7)
    library = [k for k, n in enumerate(poses) if n != "brows.raise"]
    np.testing.assert_allclose(values[:, library].sum(axis=1), 1, atol=1e-5)  # the poses' weights sum to 1
    jaw = np.array([float(row.split(",")[-1]) for row in rows[1:]])
    measured = [f["jaw"] for f in measure(script_path)["frames"]]
    np.testing.assert_allclose(jaw, measured, atol=5e-7)  # as lipc measure reads it
    export(script_path, tmp_path / "w.json", format="curves-json")
    document = json.loads((tmp_path / "w.json").read_text())
    assert document["names"] == [*poses, "jaw"] and document["kind"] == "poses"
    np.testing.assert_allclose(document["curves"]["jaw"], measured, atol=5e-7)
    assert document["frame_count"] == motion.frame_count and document["fps"] == 30.0
    np.testing.assert_allclose(document["curves"]["aa"], motion.weights[:, motion.names.index("aa")],
                               atol=5e-7)


def test_arkit_curves_follow_the_mapping_data(tmp_path):
    script_path = tmp_path / "s.lips"
    script_path.write_text(SCRIPT)
    motion = prepare(script_path).motion
    export(script_path, tmp_path / "a.json", format="arkit-json")
    document = json.loads((tmp_path / "a.json").read_text())
    arkit = load_arkit_map()
    assert document["names"][:len(arkit.names)] == list(arkit.names) and document["kind"] == "arkit"
    assert document["names"][len(arkit.names):] == [
        "browInnerUp", "browOuterUpLeft", "browOuterUpRight",
        *(f"eyeLook{d}{s}" for s in ("Left", "Right") for d in ("Down", "In", "Out", "Up")),
        "HeadYaw", "HeadPitch", "HeadRoll"]
    # The head's columns are the rigid rows in radians; the brows' the raise's weight.
    np.testing.assert_allclose(document["curves"]["HeadPitch"], np.radians(motion.rigid[:, 0]), atol=5e-7)
    np.testing.assert_allclose(document["curves"]["HeadYaw"], np.radians(motion.rigid[:, 1]), atol=5e-7)
    np.testing.assert_allclose(document["curves"]["browInnerUp"],
                               motion.weights[:, motion.names.index("brows.raise")], atol=5e-7)
    # @gaze camera: the eyes turn against the head (look right as the head turns left).
    turned = np.abs(motion.rigid[:, 1]) > 0.3
    inward_left = np.array(document["curves"]["eyeLookInLeft"]) - document["curves"]["eyeLookOutLeft"]
    np.testing.assert_allclose(inward_left[turned], np.clip(motion.rigid[turned, 3] / 30, -1, 1), atol=5e-7)
    poses = [n for n in motion.names if not n.startswith(("lip.", "tongue.", "blink.", "brows.", "jaw."))]  # library poses only
    weights = motion.weights[:, [motion.names.index(n) for n in poses]]
    expected = np.clip(weights @ arkit.matrix(poses), 0, 1)
    for k, name in enumerate(arkit.names):
        if name != "jawOpen":
            np.testing.assert_allclose(document["curves"][name], expected[:, k], atol=5e-7)
    # jawOpen is the measured jaw over the widest viseme's (aa's 7 degrees), 0-1.
    assert arkit.jaw == "jawOpen" and "jawOpen" in arkit.names
    jaw = np.array(document["curves"]["jawOpen"])
    measured = np.array([f["jaw"] for f in measure(script_path)["frames"]])
    np.testing.assert_allclose(jaw, np.clip(measured / 7.0, 0, 1), atol=5e-7)
    assert jaw.max() <= 1.0 and jaw.min() >= 0.0
    # The open vowel opens the jaw more than the bilabial before it (whose jaw, between
    # two vowels, stays partly open: the lips close it).
    times = np.array(document["times"])
    at = lambda t: jaw[np.argmin(abs(times - t))]
    timeline = plan(read_script(script_path))
    vowel = next(k for k in timeline.keyframes if k.phoneme == "AA")
    closure = next(k for k in timeline.keyframes if k.viseme == "PP" and k.state == "start")
    assert at(float(vowel.time + vowel.duration / 2)) > 1.5 * at(float(closure.time + closure.duration / 2))


def test_arkit_jaw_open_of_the_widest_viseme_is_one_and_of_rest_zero(tmp_path):
    script_path = tmp_path / "a.lips"
    script_path.write_text("@interp linear\n_(0.2) AA(0.2) p.start(0.2) _(0.2)\n")
    export(script_path, tmp_path / "a.csv", format="arkit-csv")
    rows = [row.split(",") for row in (tmp_path / "a.csv").read_text().splitlines()]
    column = rows[0].index("jawOpen")
    jaw = {float(row[1]): float(row[column]) for row in rows[1:]}
    close = rows[0].index("mouthClose")
    assert (jaw[0.0], jaw[0.2]) == (0.0, 1.0)  # rest; aa, the widest jaw
    # The bilabial closure: its 2 degrees of 7, cancelled at the lips by mouthClose.
    # (the chin anchors read the solved pose's 2° to within 0.005°.)
    assert jaw[0.4] == pytest.approx(2 / 7, abs=1e-3)
    assert float(rows[1:][[float(r[1]) for r in rows[1:]].index(0.4)][close]) == pytest.approx(
        jaw[0.4], abs=0.005)


# -- the command line ------------------------------------------------------------------------


def test_lipc_export_and_its_usage_errors(tmp_path, capsys):
    grid = DATA / "hello_arpabet.TextGrid"
    assert main(["export", str(grid), "-o", str(tmp_path / "cues.tsv")]) == 0
    assert capsys.readouterr().out == f"{tmp_path / 'cues.tsv'}\n"
    assert (tmp_path / "cues.tsv").read_text().startswith("0.00\tX\n0.25\tB\n0.31\tD\n")
    assert main(["export", str(grid), "-o", str(tmp_path / "cues.json")]) == 1
    assert capsys.readouterr().err == (f"{tmp_path / 'cues.json'}: error: a .json output may be "
                                       "rhubarb, curves-json, arkit-json: choose one with --format\n")
    assert main(["export", str(grid), "-o", str(tmp_path / "cues.tsv"), "--format", "gltf"]) == 1
    assert capsys.readouterr().err == (f"{tmp_path / 'cues.tsv'}: error: --format gltf writes "
                                       ".glb files, not '.tsv'\n")
    copy = tmp_path / "x.tsv"
    copy.write_text((DATA / "hello_rhubarb.tsv").read_text())
    assert main(["export", str(copy), "-o", str(copy)]) == 1
    assert "error: refusing to overwrite the input" in capsys.readouterr().err
    assert copy.read_text() == (DATA / "hello_rhubarb.tsv").read_text()


def test_lipc_compile_reads_a_textgrid_directly(tmp_path, capsys):
    out = tmp_path / "frames"
    assert main(["compile", str(DATA / "hello_arpabet.TextGrid"), "-o", str(out),
                 "--size", "64x48", "--quiet"]) == 0
    assert len(list(out.glob("*.png"))) == 39


def test_an_arkit_map_whose_pose_sets_the_jaw_coefficient_is_an_error(tmp_path, monkeypatch):
    import lipscript.interchange.maps as maps
    from lipscript.errors import VisemeError

    real = (maps.maps_dir() / "arkit.yaml").read_text()
    (tmp_path / "maps").mkdir()
    path = tmp_path / "maps" / "arkit.yaml"
    monkeypatch.setattr(maps, "maps_dir", lambda: tmp_path / "maps")
    cases = {real.replace("aa: {", "aa: {jawOpen: 0.6, "):
             "poses.aa.jawOpen: the face's jaw gives jawOpen (jaw: jawOpen); a pose does not set it",
             real.replace("jaw: jawOpen", "jaw: jawOpn"):
             "jaw: 'jawOpn' is not an ARKit coefficient (did you mean 'jawOpen'?)"}
    try:
        for text, message in cases.items():
            path.write_text(text)
            maps.load_arkit_map.cache_clear()
            with pytest.raises(VisemeError) as error:
                maps.load_arkit_map()
            assert str(error.value) == f"{path}: {message}"
    finally:
        maps.load_arkit_map.cache_clear()
