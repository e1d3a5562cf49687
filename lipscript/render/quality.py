"""Render quality presets: how edges are anti-aliased (``--quality draft|normal|best``).

=========  ============================================================================
``draft``  one sample per pixel, no anti-aliasing: the fastest, edges stair-step
``normal`` one sample per pixel, then a post-process edge filter (:file:`fxaa.frag`, after
           FXAA 3.11) over the face's part of the frame: smooth edges for the cost of one
           cheap full-frame pass (docs/render.md has the measured quality and cost)
``best``   the scene drawn at twice the width and height with 4x multisampling, resolved
           and box-filtered down: 16 coverage and 4 shading samples per pixel
=========  ============================================================================

The names are :data:`lipscript.options.RENDER_QUALITIES`.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import RenderError
from ..options import RENDER_QUALITIES


@dataclass(frozen=True)
class QualitySettings:
    """How one preset draws a frame.

    samples : int
        Multisampling of the scene framebuffer (0: none).
    supersample : int
        The scene is drawn this many times larger in each direction, then box-filtered.
    post_filter : bool
        Whether the FXAA-style pass runs on the drawn frame.
    """

    name: str
    samples: int
    supersample: int
    post_filter: bool


QUALITY_SETTINGS = {
    "draft": QualitySettings("draft", samples=0, supersample=1, post_filter=False),
    "normal": QualitySettings("normal", samples=0, supersample=1, post_filter=True),
    "best": QualitySettings("best", samples=4, supersample=2, post_filter=False),
}
assert tuple(QUALITY_SETTINGS) == RENDER_QUALITIES


def quality_settings(quality) -> QualitySettings:
    """The :class:`QualitySettings` of a preset name; RenderError for any other value."""
    if isinstance(quality, QualitySettings):
        return quality
    if quality not in QUALITY_SETTINGS:
        raise RenderError(f"render quality {quality!r} must be one of "
                          f"{', '.join(RENDER_QUALITIES)}")
    return QUALITY_SETTINGS[quality]
