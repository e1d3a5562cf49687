"""Golden-frame comparison: tolerance, diff images, missing controls, re-recording."""

from __future__ import annotations

import numpy as np
import pytest

from lipscript import golden
from lipscript.errors import LipscriptError
from lipscript.golden import GoldenMismatch, Tolerance
from lipscript.images import read_png


def _image(seed=0, size=(40, 30)):
    return np.random.default_rng(seed).integers(0, 256, (size[1], size[0], 3), dtype=np.uint8)


def test_recorded_frames_match_themselves(tmp_path):
    frames = {"a": _image(0), "b": _image(1)}
    paths = golden.update_frames(frames, tmp_path)
    assert [p.name for p in paths] == ["a.png", "b.png"]
    results = golden.check_frames(frames, tmp_path)
    assert [(r.name, r.ok, r.differing_share, r.max_difference) for r in results] == [
        ("a", True, 0.0, 0), ("b", True, 0.0, 0)]


def test_differences_within_tolerance_pass(tmp_path):
    base = np.full((30, 40, 3), 100, np.uint8)
    golden.update_frames({"flat": base}, tmp_path)
    shifted = base + 16  # every channel off by exactly the threshold
    assert golden.check_frames({"flat": shifted}, tmp_path, Tolerance(channel=16))[0].ok
    few = base.copy()
    few[0, :2] = 255  # 2 of 1200 pixels = 0.167% <= 0.2%
    result = golden.check_frames({"flat": few}, tmp_path, Tolerance(channel=16, share=0.002))[0]
    assert result.ok and result.max_difference == 155


def test_failure_writes_a_diff_image_and_names_it(tmp_path):
    base = np.full((30, 40, 3), 100, np.uint8)
    golden.update_frames({"flat": base, "same": base}, tmp_path)
    changed = base.copy()
    changed[10:13, 20:24, 1] = 160  # 12 pixels of 1200 = 1.00%, difference 60
    with pytest.raises(GoldenMismatch) as error:
        golden.check_frames({"flat": changed, "same": base}, tmp_path)
    diff_path = tmp_path / "flat.diff.png"
    assert str(error.value) == (
        "golden frames: 1 of 2 failed\n"
        f"  flat: 1.00% of pixels differ by more than 16 (allowed 0.20%, largest difference 60); "
        f"diff image {diff_path}"
    )
    diff = read_png(diff_path)
    marked = (diff[:, :, 0] > 128) & (diff[:, :, 1] == 0)
    assert np.array_equal(np.argwhere(marked), np.argwhere(np.abs(changed.astype(int) - base)
                                                            .max(axis=2) > 16))
    assert {r.name: r.ok for r in error.value.results} == {"flat": False, "same": True}
    # Re-recording clears the stale diff image.
    golden.update_frames({"flat": changed}, tmp_path)
    assert not diff_path.exists()
    assert golden.check_frames({"flat": changed}, tmp_path)[0].ok


def test_missing_control_is_a_failure(tmp_path):
    with pytest.raises(GoldenMismatch) as error:
        golden.check_frames({"new": _image()}, tmp_path)
    assert str(error.value) == (
        "golden frames: 1 of 1 failed\n"
        f"  new: no control image {tmp_path / 'new.png'}; run 'lipc golden update' to record it"
    )


def test_size_mismatch_is_a_failure(tmp_path):
    golden.update_frames({"a": _image(size=(40, 30))}, tmp_path)
    with pytest.raises(GoldenMismatch, match=r"a: frame is 20x10 but control .*a\.png is 40x30"):
        golden.check_frames({"a": _image(size=(20, 10))}, tmp_path)


def test_diff_dir_keeps_the_control_folder_clean(tmp_path):
    controls, diffs = tmp_path / "controls", tmp_path / "diffs"
    golden.update_frames({"a": _image(0)}, controls)
    with pytest.raises(GoldenMismatch):
        golden.check_frames({"a": _image(1)}, controls, diff_dir=diffs)
    assert sorted(p.name for p in controls.iterdir()) == ["a.png"]
    assert sorted(p.name for p in diffs.iterdir()) == ["a.diff.png"]


def test_nothing_to_compare_and_bad_tolerance(tmp_path):
    with pytest.raises(LipscriptError, match="golden frames: nothing to compare"):
        golden.check_frames({}, tmp_path)
    with pytest.raises(LipscriptError, match="golden tolerance: channel 300 must be 0 to 255"):
        Tolerance(channel=300)
    with pytest.raises(LipscriptError, match="golden tolerance: share 2 must be 0 to 1"):
        Tolerance(share=2)


def test_script_frames_are_named_by_script_view_and_keyframe(tmp_path):
    calls = []

    def images_for(script, view, size):
        calls.append((str(script), view, size))
        return [np.full((size[1], size[0], 3), k, np.uint8) for k in range(3)]

    script = tmp_path / "lip.lips"
    frames = golden.script_frames([script], view="side", size=(8, 6), images_for=images_for)
    assert sorted(frames) == ["lip.side.00", "lip.side.01", "lip.side.02"]
    assert calls == [(str(script), "side", (8, 6))]
    golden.update([script], tmp_path, view="side", size=(8, 6), images_for=images_for)
    assert len(golden.check([script], tmp_path, view="side", size=(8, 6),
                            images_for=images_for)) == 3
