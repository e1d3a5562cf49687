"""End to end: scripts compile into videos with exactly the planned frames, and the frames at
keyframe times are the solved viseme poses; golden frames of the thesis's three words."""

from fractions import Fraction
from pathlib import Path

import imageio_ffmpeg
import numpy as np
import pytest
from PIL import Image

from lipscript import compile_file, golden
from lipscript.cli import main
from lipscript.compiler import frame_positions, keyframe_images, prepare
from lipscript.errors import LipscriptError
from lipscript.language import load_script
from lipscript.timeline import plan
from lipscript.viseme import cache

ROOT = Path(__file__).resolve().parent.parent
SAMPLES = sorted((ROOT / "samples").glob("*.lips"))
WORDS = [ROOT / "samples" / f"{word}.lips" for word in ("lip", "loop", "lull")]
GOLDEN_DIR = Path(__file__).resolve().parent / "golden" / "words"
GOLDEN_SIZE = (320, 160)
SIZE = (160, 120)
#: The samples whose compile takes seconds (many frames at several seconds of speech).
LONG_SAMPLES = {"hello", "hello-world", "words"}


def _read_video(path):
    reader = imageio_ffmpeg.read_frames(str(path))
    meta = next(reader)
    width, height = meta["size"]
    frames = [np.frombuffer(f, dtype=np.uint8).reshape(height, width, 3) for f in reader]
    return meta, frames


def test_the_samples_exist():
    assert {p.stem for p in SAMPLES} >= {"lip", "loop", "lull"}


@pytest.mark.parametrize("script", [pytest.param(p, marks=pytest.mark.slow) if p.stem in LONG_SAMPLES
                                    else p for p in SAMPLES], ids=lambda p: p.stem)
def test_every_sample_compiles_to_the_planned_frames(script, tmp_path):
    timeline = plan(load_script(script))
    output = tmp_path / f"{script.stem}.mp4"
    result = compile_file(script, output, size=SIZE, quiet=True)
    assert result.frame_count == timeline.frame_count
    meta, frames = _read_video(output)
    assert len(frames) == timeline.frame_count
    assert meta["size"] == SIZE
    assert Fraction(meta["fps"]).limit_denominator(1000) == timeline.frame_rate
    assert [p.name for p in tmp_path.iterdir()] == [output.name]  # no temporary left


def test_frames_at_keyframe_times_are_the_solved_poses():
    prepared = prepare(ROOT / "samples" / "loop.lips")
    solved, motion = prepared.solved, prepared.motion
    keyframes = prepared.timeline.keyframes
    at_keys = motion.positions_at([k.time for k in keyframes])
    assert [k.state for k in keyframes] == [None, "transition", None, "start", "end"]
    # loop: l(0.3) u~(0.2) u p.start p.end; u~ is halfway (ou.yaml: transition.fraction
    # 0.5) from the l pose to the u pose, so its weights are ll 0.5 and ou 0.5.
    halfway = dict(zip(motion.names, motion.keyframe_weights[1]))
    assert {name: w for name, w in halfway.items() if w} == {"ll": 0.5, "ou": 0.5}
    np.testing.assert_allclose(at_keys[1], 0.5 * (solved.positions("ll") + solved.positions("ou")),
                               rtol=0, atol=1e-12)
    for k in (0, 2, 3, 4):
        assert np.array_equal(at_keys[k], solved.positions(keyframes[k].viseme, keyframes[k].state))


def test_a_library_solved_once_serves_later_compiles_unchanged(monkeypatch):
    import lipscript.compiler as compiler
    from types import SimpleNamespace

    first = prepare(ROOT / "samples" / "loop.lips")

    def no_solving(*args, **kwargs):
        raise AssertionError("solved again")

    monkeypatch.setattr(compiler, "solve", no_solving)
    again = prepare(ROOT / "samples" / "lull.lips", face=first.face, solved=first.solved)
    assert again.solved is first.solved
    monkeypatch.undo()
    fresh = prepare(ROOT / "samples" / "lull.lips")
    assert np.array_equal(again.motion.weights, fresh.motion.weights)
    assert np.array_equal(again.motion.positions_at([Fraction(1, 10)]),
                          fresh.motion.positions_at([Fraction(1, 10)]))
    with pytest.raises(LipscriptError, match="solved on another face than the one being "
                                             "compiled"):
        prepare(ROOT / "samples" / "lull.lips", solved=SimpleNamespace(face=object()))
    with pytest.raises(LipscriptError, match="not both"):
        prepare(ROOT / "samples" / "lull.lips", solved=first.solved, method="min-force")


def test_frame_positions_interpolate_by_eq_24_between_keyframes():
    script = ROOT / "samples" / "lip.lips"
    prepared = prepare(script)
    first, second = prepared.motion.keyframe_positions()[:2]
    # lip: l(0.1) i ... at 10 fps; 0.05 s is halfway through the first stage.
    halfway = frame_positions(script, at=0.05)
    np.testing.assert_allclose(halfway, 0.5 * first + 0.5 * second, rtol=0, atol=1e-12)
    assert np.array_equal(frame_positions(script, index=1), second)


def test_a_script_starting_at_rest_starts_with_the_undeformed_face():
    prepared = prepare(ROOT / "samples" / "hello.lips")
    assert prepared.timeline.keyframes[0].viseme == "sil"
    assert np.array_equal(prepared.motion.positions(0, 1)[0], prepared.face.rest_positions())


class CountingRenderer:
    """Returns each pose as its 'image', counting the draws."""

    def __init__(self):
        self.calls = 0

    def render(self, positions):
        self.calls += 1
        return positions.copy()


def test_a_hold_is_drawn_once(tmp_path):
    from lipscript.compiler import render

    script = tmp_path / "hold.lips"
    # 50 equal frames (blinks off: a blink would change three of them; a still head and
    # still eyes: the head's sway and the gaze's saccades would change every one)
    script.write_text("@interp linear\n@blink off\n@head still\n@gaze still\n@default 0.1\nl a _(5.0)\n")
    motion = prepare(script).motion
    renderer = CountingRenderer()
    frames = list(render(motion, renderer))
    assert len(frames) == motion.frame_count == 52  # 5.2 s at 10 fps (the end of the hold is no frame)
    assert renderer.calls == 3  # l, a, and the rest pose held across two frame chunks
    expected = motion.positions()
    assert all(np.array_equal(f, e) for f, e in zip(frames, expected))
    # Under the speech model a's carry-over (0.1 s) ends at 0.3 s; from the next frame on
    # every frame is exactly the rest pose, drawn once.
    speech = prepare(script, interpolation="speech").motion
    renderer = CountingRenderer()
    frames = list(render(speech, renderer))
    rest = speech.basis.one_hot("sil")
    assert (speech.weights[4:] == rest).all() and not (speech.weights[2] == rest).all()
    assert renderer.calls == 5


def test_png_frames_at_keyframes_equal_the_keyframe_images(tmp_path):
    script = ROOT / "samples" / "loop.lips"
    timeline = plan(load_script(script))
    folder = tmp_path / "frames"
    compile_file(script, folder, size=SIZE, view="both", quiet=True)
    files = sorted(folder.iterdir())
    assert len(files) == timeline.frame_count
    images = keyframe_images(script, "both", SIZE)
    for keyframe, image in zip(timeline.keyframes, images):
        index = int(keyframe.time * timeline.frame_rate)
        assert np.array_equal(np.asarray(Image.open(files[index]).convert("RGB")), image)


@pytest.mark.slow
def test_compiling_twice_gives_identical_frames(tmp_path, monkeypatch, pictures_agree):
    script = ROOT / "samples" / "loop.lips"
    compile_file(script, tmp_path / "first", size=SIZE, quiet=True)
    cached = prepare(script).solved
    # The second run solves afresh in an empty cache: cached and solved fields agree. The
    # session's entry may come from a lipc child process, so to round-off, not bit for bit.
    monkeypatch.setenv(cache.CACHE_ENV, str(tmp_path / "fresh-cache"))
    result = compile_file(script, tmp_path / "second", size=SIZE, quiet=True)
    assert not result.from_cache
    fresh = prepare(script).solved
    assert fresh.from_cache  # the second run's own solve, kept
    np.testing.assert_allclose(fresh.displacements, cached.displacements, rtol=0,
                               atol=1e-12 * np.abs(cached.displacements).max())
    first = sorted((tmp_path / "first").iterdir())
    second = sorted((tmp_path / "second").iterdir())
    assert len(first) == len(second) == 8
    for a, b in zip(first, second):
        pictures_agree(a, b)


@pytest.mark.parametrize("suffix", [".gif", ".webm"])
def test_other_sinks_hold_the_planned_frames(suffix, tmp_path):
    script = ROOT / "samples" / "lip.lips"
    timeline = plan(load_script(script))
    output = tmp_path / f"lip{suffix}"
    compile_file(script, output, size=SIZE, quiet=True)
    if suffix == ".gif":
        with Image.open(output) as gif:
            delays = []
            for index in range(gif.n_frames):
                gif.seek(index)
                delays.append(gif.info["duration"])
            assert gif.size == SIZE
        # Identical neighbouring frames are merged with their delays added: the total time
        # is the plan's.
        assert sum(delays) == pytest.approx(1000 * timeline.frame_count / timeline.fps, abs=10)
    else:
        meta, frames = _read_video(output)
        assert len(frames) == timeline.frame_count and meta["size"] == SIZE


@pytest.mark.slow
def test_background_and_quality_options_reach_the_output(tmp_path, capsys):
    script = ROOT / "samples" / "lip.lips"
    folder = tmp_path / "frames"
    assert main(["compile", str(script), "-o", str(folder), "--size", "160x120",
                 "--background", "#102030", "--quiet"]) == 0
    assert capsys.readouterr().out == ""  # --quiet: no summary line
    corner = np.asarray(Image.open(sorted(folder.iterdir())[0]).convert("RGB"))[0, 0]
    assert corner.tolist() == [16, 32, 48]
    small, large = tmp_path / "q40.mp4", tmp_path / "q10.mp4"
    compile_file(script, small, size=SIZE, crf=40, quiet=True)
    compile_file(script, large, size=SIZE, crf=10, quiet=True)
    assert small.stat().st_size < large.stat().st_size  # a higher CRF compresses harder


def test_a_fixed_rate_resamples_the_same_timeline(tmp_path):
    script = ROOT / "samples" / "lull.lips"
    output = tmp_path / "lull.mp4"
    result = compile_file(script, output, fps=25, size=SIZE, quiet=True)
    timeline = plan(load_script(script), fps=25)
    assert result.frame_count == timeline.frame_count == int(timeline.duration * 25) + 1
    meta, frames = _read_video(output)
    assert len(frames) == timeline.frame_count and meta["fps"] == 25


def test_smooth_interpolation_passes_through_the_keyframes(tmp_path):
    linear_script = ROOT / "samples" / "lip.lips"
    smooth_script = tmp_path / "lip_smooth.lips"
    smooth_script.write_text(linear_script.read_text().replace("@interp linear", "@interp smooth"))
    linear = prepare(linear_script).motion
    smooth = prepare(smooth_script).motion
    times = [k.time for k in prepare(linear_script).timeline.keyframes]
    assert np.array_equal(smooth.positions_at(times), linear.positions_at(times))
    between = [Fraction(1, 20), Fraction(3, 20)]
    assert not np.allclose(smooth.positions_at(between), linear.positions_at(between))
    with_option = prepare(linear_script, interpolation="smooth").motion
    assert np.array_equal(with_option.positions_at(between), smooth.positions_at(between))


@pytest.mark.slow
def test_a_face_mesh_from_the_script_folder_is_animated(tmp_path):
    from lipscript.face import default_face, export_face

    # A file's face is solved afresh: the coarse face (its node count tells it apart), and
    # no blinks (their solve, the longest, is not what this test is about).
    exported = default_face("coarse")
    export_face(exported, tmp_path / "mine.obj", sidecar=True)
    script = tmp_path / "word.lips"
    script.write_text("@face mine.obj\n@blink off\n@default 0.1\nl a l(0.1)\n")
    scripted = prepare(script)
    assert scripted.face.source != default_face().source  # the file's face, not the default
    assert scripted.face.node_count == exported.node_count != default_face().node_count
    result = compile_file(script, tmp_path / "word.mp4", size=SIZE, quiet=True)
    assert result.frame_count == plan(load_script(script)).frame_count
    mesh = (tmp_path / "mine.obj").read_bytes()
    with pytest.raises(LipscriptError, match="refusing to overwrite the input"):
        compile_file(script, tmp_path / "mine.obj", size=SIZE, quiet=True)
    assert (tmp_path / "mine.obj").read_bytes() == mesh  # the face's mesh is an input


def test_an_unknown_interpolation_is_a_user_error(tmp_path, message_of):
    from lipscript.diagnostics import quote_choices
    from lipscript.options import INTERPOLATIONS

    script = tmp_path / "bad.lips"
    script.write_text("@interp cubic\nl i p\n")
    assert message_of(LipscriptError, prepare, script) == (
        f"{script}:1:9: error: unknown interpolation 'cubic': the interpolations are "
        f"{quote_choices(INTERPOLATIONS)}\n@interp cubic\n        ^~~~~\n"
        f"  hint: write @interp {'|'.join(INTERPOLATIONS)}")


def test_lipc_compile_reports_and_refuses_bad_outputs(tmp_path, capsys, leftovers):
    script = ROOT / "samples" / "lip.lips"
    output = tmp_path / "lip.mp4"
    assert main(["compile", str(script), "-o", str(output), "--size", "160x120"]) == 0
    assert capsys.readouterr().out == f"{output}: 4 frames, 160x120, 10 fps, front view\n"
    assert main(["compile", str(script), "-o", str(tmp_path / "lip.avi")]) == 1
    assert "unknown output type '.avi'" in capsys.readouterr().err
    assert main(["compile", str(script), "-o", str(script)]) == 1
    assert "refusing to overwrite the input" in capsys.readouterr().err
    assert script.read_text().startswith("#")  # the input is intact
    assert main(["compile", str(tmp_path / "missing.lips"), "-o", str(output)]) == 1
    assert leftovers(tmp_path) == []


@pytest.mark.slow
def test_the_three_words_match_their_golden_frames(request, tmp_path):
    def images(script, view, size):
        return keyframe_images(script, view, size)

    frames = golden.script_frames(WORDS, view="both", size=GOLDEN_SIZE, images_for=images)
    assert len(frames) == 4 + 5 + 3  # lip, loop, lull: the thesis's keyframes (§5.2)
    if request.config.getoption("--update-golden"):
        golden.update_frames(frames, GOLDEN_DIR)
    # Raises GoldenMismatch naming every differing frame and its diff image.
    results = golden.check_frames(frames, GOLDEN_DIR, diff_dir=tmp_path)
    assert len(results) == len(frames) and all(r.ok for r in results)
