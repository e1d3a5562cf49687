"""Which pixels of a frame show a given part of the face: an identification pass.

A part is found by drawing the face twice with that part in two identifying colours
(:data:`MARKERS`, every channel different) and everything else as it is: a pixel shows the
part exactly where the two frames differ. The rest of the frame is drawn identically both
times (the renderer is deterministic), so no threshold is guessed from RGB: an enamel-white
lip highlight is never counted as a tooth, and a tooth in the mouth's shadow still is.

    with PartPixels(face, ("teeth.",), size=(640, 480), view="front") as find:
        mask = find(positions)            # (H, W) bool: a tooth shows there
        count = int(mask.sum())

The view may be ``"both"``: the mask then covers both halves of the frame.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..options import DEFAULT_RENDER_QUALITY, DEFAULT_SIZE, DEFAULT_VIEW

#: The two identifying colours (sRGB): every channel differs between them, so a fragment of
#: the part changes every channel whatever its lighting.
MARKERS = (np.array([1.0, 0.0, 1.0]), np.array([0.0, 1.0, 0.0]))


def marked_face(face, prefixes, colour):
    """``face`` with the render parts whose names start with any of ``prefixes`` (and the
    tongue, when ``"tongue"`` is among them) coloured ``colour`` (3,) sRGB."""
    prefixes = tuple(prefixes)
    parts = tuple(replace(p, colors=np.tile(colour, (len(p.vertices), 1))) if p.name.startswith(prefixes) else p
                  for p in face.parts)
    changed = replace(face, parts=parts)
    if "tongue" in prefixes:
        changed = replace(changed, tongue=replace(face.tongue, colors=np.tile(colour, (face.tongue.node_count, 1))))
    return changed


class PartPixels:
    """Find the pixels of posed frames of ``face`` where the parts named by ``prefixes``
    (render part name prefixes, e.g. ``("teeth.",)``; ``"tongue"`` for the tongue) show, at
    ``size`` in ``view`` with the ``quality`` preset. Call it with (N, 3) positions (cm) to get
    an (H, W) bool mask. Holds two renderers: use as a context manager or :meth:`release`."""

    def __init__(self, face, prefixes, size=DEFAULT_SIZE, view=DEFAULT_VIEW, quality=DEFAULT_RENDER_QUALITY):
        from .renderer import Renderer

        self._renderers = []
        try:
            for colour in MARKERS:
                self._renderers.append(Renderer(marked_face(face, prefixes, colour), size=size, view=view,
                                                quality=quality))
        except BaseException:
            self.release()
            raise

    def __call__(self, positions) -> np.ndarray:
        first, second = (r.render(positions) for r in self._renderers)
        return (first != second).any(axis=2)

    def release(self) -> None:
        for renderer in self._renderers:
            renderer.release()
        self._renderers = []

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.release()


def part_pixel_count(face, positions, prefixes=("teeth.",), size=DEFAULT_SIZE, view=DEFAULT_VIEW,
                     quality=DEFAULT_RENDER_QUALITY) -> int:
    """How many pixels of the frame of ``positions`` (N, 3) show the parts ``prefixes``
    (:class:`PartPixels`; for many frames keep one open instead)."""
    with PartPixels(face, prefixes, size=size, view=view, quality=quality) as find:
        return int(find(positions).sum())
