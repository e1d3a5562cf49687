"""Golden frames: compare rendered frames with recorded PNG control images.

For users' CI and for lipscript's own tests (``tests/golden/``). A frame has a name; its
control image is ``<control_dir>/<name>.png``. A frame *matches* when the share of pixels
whose largest per-channel absolute difference exceeds ``Tolerance.channel`` is at most
``Tolerance.share``. A failing frame gets a diff image ``<name>.diff.png`` (beside the
control image unless ``diff_dir`` is given) that the error names: the control in grey,
differing pixels in red, brighter the larger the difference; a frame that matches has its
old diff image removed. A missing control image is a failure, never a silent pass; so is a
*stale* one, a control image of a group the check covers (``<stem>.<view>``, for scripts)
that no frame has any more (a script that lost keyframes). :func:`update` (``lipc golden
update``) re-records, and removes the stale control images of the groups it records.

The frames of a script are its keyframes, rendered by ``images_for(script_path, view,
size)`` (default: :func:`default_keyframe_images`), named ``<stem>.<view>.<k>``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Mapping

import numpy as np

from .errors import LipscriptError
from .images import read_png, write_png

GOLDEN_SIZE = (160, 120)


class GoldenMismatch(LipscriptError):
    """One or more frames differ from (or lack) their control images."""

    def __init__(self, results):
        self.results = tuple(results)
        failures = [r for r in self.results if not r.ok]
        lines = [f"golden frames: {len(failures)} of {len(self.results)} failed"]
        lines += [f"  {r.message}" for r in failures]
        super().__init__("\n".join(lines))


@dataclass(frozen=True)
class Tolerance:
    """A pixel differs when any channel differs by more than ``channel`` (0–255); a frame
    fails when more than ``share`` (0–1) of its pixels differ."""

    channel: int = 16
    share: float = 0.002

    def __post_init__(self):
        if not 0 <= self.channel <= 255:
            raise LipscriptError(f"golden tolerance: channel {self.channel} must be 0 to 255")
        if not 0.0 <= self.share <= 1.0:
            raise LipscriptError(f"golden tolerance: share {self.share} must be 0 to 1")


@dataclass(frozen=True)
class FrameResult:
    """The outcome for one named frame."""

    name: str
    ok: bool
    message: str
    differing_share: float | None = None
    max_difference: int | None = None
    diff_path: Path | None = None


def compare_images(image: np.ndarray, control: np.ndarray, tolerance: Tolerance):
    """(differing share, largest channel difference, (H, W) per-pixel max difference)."""
    difference = np.abs(image.astype(np.int16) - control.astype(np.int16)).max(axis=2)
    return float((difference > tolerance.channel).mean()), int(difference.max()), difference


def diff_image(control: np.ndarray, difference: np.ndarray, tolerance: Tolerance) -> np.ndarray:
    """(H, W, 3) uint8: the control dimmed to grey, pixels over tolerance in red."""
    grey = (control.astype(np.float32) @ np.array([0.299, 0.587, 0.114], np.float32)) * 0.4
    out = np.repeat(grey[:, :, None], 3, axis=2)
    over = difference > tolerance.channel
    out[over] = 0
    out[over, 0] = 128 + 127 * (difference[over] / 255.0)
    return out.astype(np.uint8)


def check_frames(frames: Mapping[str, np.ndarray], control_dir, tolerance: Tolerance = Tolerance(),
                 diff_dir=None, groups=()) -> list:
    """Compare ``frames`` ({name: (H, W, 3) uint8}) with ``control_dir``; raise on failure.

    ``groups`` are name prefixes (``lip.front``) whose frames are all given: a control image
    ``<group>.<anything>.png`` without a frame is stale, a failure. Returns the
    :class:`FrameResult` list when every frame matches (their old diff images removed);
    otherwise raises :class:`GoldenMismatch` (whose ``.results`` holds them all) after
    writing diff images.
    """
    control_dir = Path(control_dir)
    diff_dir = control_dir if diff_dir is None else Path(diff_dir)
    results = [_check_one(name, np.asarray(image), control_dir, diff_dir, tolerance)
               for name, image in sorted(frames.items())]
    for name, path in stale_controls(frames, control_dir, groups):
        results.append(FrameResult(name, False, f"{name}: control image {path} has no frame any "
                                                "more (the script has fewer keyframes); run "
                                                "'lipc golden update' to re-record"))
    if not results:
        raise LipscriptError("golden frames: nothing to compare")
    if not all(r.ok for r in results):
        raise GoldenMismatch(results)
    return results


def _check_one(name, image, control_dir, diff_dir, tolerance) -> FrameResult:
    control_path = control_dir / f"{name}.png"
    if not control_path.is_file():
        return FrameResult(name, False, f"{name}: no control image {control_path}; run "
                                        "'lipc golden update' to record it")
    control = read_png(control_path)
    if control.shape != image.shape:
        return FrameResult(name, False, f"{name}: frame is {image.shape[1]}x{image.shape[0]} but "
                                        f"control {control_path} is "
                                        f"{control.shape[1]}x{control.shape[0]}")
    share, largest, difference = compare_images(image, control, tolerance)
    if share <= tolerance.share:
        (diff_dir / f"{name}.diff.png").unlink(missing_ok=True)  # from an earlier failure
        return FrameResult(name, True, f"{name}: ok", share, largest)
    diff_dir.mkdir(parents=True, exist_ok=True)
    diff_path = write_png(diff_dir / f"{name}.diff.png", diff_image(control, difference, tolerance))
    return FrameResult(
        name, False,
        f"{name}: {100 * share:.2f}% of pixels differ by more than {tolerance.channel} "
        f"(allowed {100 * tolerance.share:.2f}%, largest difference {largest}); "
        f"diff image {diff_path}",
        share, largest, diff_path,
    )


def update_frames(frames: Mapping[str, np.ndarray], control_dir, groups=()) -> list:
    """Record ``frames`` as the control images in ``control_dir``; returns the paths. The
    stale control images of ``groups`` (see :func:`check_frames`) are removed."""
    control_dir = Path(control_dir)
    control_dir.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, image in sorted(frames.items()):
        paths.append(write_png(control_dir / f"{name}.png", image))
        (control_dir / f"{name}.diff.png").unlink(missing_ok=True)
    for name, path in stale_controls(frames, control_dir, groups):
        path.unlink(missing_ok=True)
        (control_dir / f"{name}.diff.png").unlink(missing_ok=True)
    return paths


def stale_controls(frames: Mapping, control_dir, groups) -> list:
    """(name, path) of the control images in ``control_dir`` named ``<group>.<k>.png`` for
    one of ``groups`` whose name is not among ``frames``, sorted."""
    control_dir = Path(control_dir)
    if not groups or not control_dir.is_dir():
        return []
    prefixes = tuple(f"{group}." for group in groups)
    stale = []
    for path in sorted(control_dir.glob("*.png")):
        name = path.name[: -len(".png")]
        if name.endswith(".diff") or name in frames:
            continue
        if name.startswith(prefixes) and "." not in name[len(_group_of(name, prefixes)):]:
            stale.append((name, path))
    return stale


def _group_of(name: str, prefixes) -> str:
    return max((p for p in prefixes if name.startswith(p)), key=len)


# -- scripts -----------------------------------------------------------------------------


def default_keyframe_images(script_path, view, size) -> list:
    """One image per keyframe of the script: its solved poses on its face
    (:func:`lipscript.compiler.keyframe_images`)."""
    from .compiler import keyframe_images

    return list(keyframe_images(script_path, view, size))


def script_frames(scripts, view="front", size=GOLDEN_SIZE,
                  images_for: Callable | None = None) -> dict:
    """{``<stem>.<view>.<k>``: image} for the keyframes of every script in ``scripts``."""
    images_for = images_for or default_keyframe_images
    frames = {}
    for script in scripts:
        stem = Path(script).stem
        for k, image in enumerate(images_for(script, view, tuple(size))):
            frames[f"{stem}.{view}.{k:02d}"] = np.asarray(image)
    return frames


def script_groups(scripts, view) -> list:
    """The frame groups of ``scripts`` at ``view``: ``<stem>.<view>`` each."""
    return [f"{Path(script).stem}.{view}" for script in scripts]


def check(scripts, control_dir, tolerance: Tolerance = Tolerance(), view="front",
          size=GOLDEN_SIZE, images_for=None, diff_dir=None) -> list:
    """:func:`check_frames` on the keyframes of ``scripts``; a control image of a keyframe
    the script no longer has is a failure."""
    return check_frames(script_frames(scripts, view, size, images_for), control_dir, tolerance,
                        diff_dir, groups=script_groups(scripts, view))


def update(scripts, control_dir, view="front", size=GOLDEN_SIZE, images_for=None) -> list:
    """:func:`update_frames` with the keyframes of ``scripts`` (their stale control images
    removed)."""
    return update_frames(script_frames(scripts, view, size, images_for), control_dir,
                         groups=script_groups(scripts, view))
