"""The brow raise: one FE-solved pose column, ``brows.raise``, driven by a weight curve.

The frontalis lifts the brows and gathers the forehead skin above them; the hairline stays.
The column is the skin's least-strain-energy response (the FE shell, as the visemes and
blinks are solved) to the brow nodes (:func:`lipscript.motion.blink.brow_nodes`: the skin
above the upper lids' crease, within the eyes' reach in x, up to the top of the face)
moved up: the brow band itself by :data:`RAISE_CM`, the forehead above it less and less to
nothing at the face's top edge. The nodes keep their skull support across the skin (they
slide up it, as the brow does over the frontal bone); the lids, the temples and the rest
follow as the FE model says. At weight w every brow node sits w × its column displacement
above rest, so the weight curve of :class:`.head.BrowCurve` (0.55-0.75 at a raise) lifts
the brows 1.6-2.3 mm: the 1-3 mm of a speaker's accent raise (Graf et al. 2002 report
brow movements of a few millimetres on pitch accents).

It is an ordinary weight column: rendered, exported to glTF as a morph target and to the
curves as a column like any other. Solved once per face and cached beside the visemes.
"""

from __future__ import annotations

import numpy as np

#: The column's name.
NAME = "brows.raise"
#: How far the brow band rises at weight 1, cm.
RAISE_CM = 0.3
#: The brow band: skin up to this far above the upper lid's margin (at its x) rises by the
#: whole :data:`RAISE_CM`; above it the share eases to 0 at the face's top edge, cm.
BAND_HEIGHT = 1.8
#: Bump when the meaning of the cached column changes.
_BASIS_VERSION = "brows-1"

#: The columns solved in this process, by key (the last few).
_SOLVED: dict = {}


def _margin_height(face, nodes: np.ndarray) -> np.ndarray:
    """(k,) each node's height above its eye's upper lid margin at its x, cm."""
    from .blink import _lids

    skin = face.skin
    v = np.asarray(skin.vertices, dtype=float)
    height = np.full(len(nodes), np.inf)
    for side in ("left", "right"):
        if not skin.chains.get(f"eye.{side}.rim"):
            continue
        upper, _ = _lids(skin, side)
        order = np.argsort(v[upper, 0])
        mine = np.sign(v[nodes, 0]) == np.sign(v[upper, 0].mean())
        margin = np.interp(v[nodes, 0], v[upper, 0][order], v[upper, 1][order])
        height = np.where(mine, v[nodes, 1] - margin, height)
    return height


def brow_band(face) -> np.ndarray:
    """(k,) the skin nodes of the brow band: brow nodes within :data:`BAND_HEIGHT` of the
    lid margin (what ``lipc measure``'s brow height averages)."""
    from .blink import brow_nodes

    nodes = brow_nodes(face)
    return nodes[_margin_height(face, nodes) <= BAND_HEIGHT]


def brow_targets(face) -> tuple:
    """(nodes (k,), displacements (k, 3)) cm: the brow nodes raised (the module docstring)."""
    from .blink import brow_nodes, _smoothstep

    nodes = brow_nodes(face)
    if not len(nodes):
        return nodes, np.zeros((0, 3))
    v = np.asarray(face.skin.vertices, dtype=float)
    height = _margin_height(face, nodes)
    top = v[:, 1].max()
    above = height - BAND_HEIGHT
    reach = np.maximum(top - (v[nodes, 1] - above), 1e-6)  # from the band's top to the edge
    share = 1.0 - _smoothstep(np.clip(above, 0.0, None) / reach)
    moves = np.zeros((len(nodes), 3))
    moves[:, 1] = RAISE_CM * share
    return nodes, moves


def _solve_column(face) -> np.ndarray:
    """(1, N, 3) the column (the module docstring): one Dirichlet solve of the skin with
    the brow nodes' x and y held at their targets (z keeps its skull support)."""
    from ..fe import ShellModel
    from ..viseme.fields import BodyFields

    skin = face.skin
    column = np.zeros((1, face.node_count, 3))
    nodes, moves = brow_targets(face)
    if not len(nodes):
        return column
    model = ShellModel(skin.vertices, skin.triangles, skin.thickness, skin.young, skin.poisson)
    held = np.array(skin.fixed, dtype=bool)
    held[nodes, :2] = True
    flat = (nodes[:, None] * 6 + np.arange(2)).ravel()
    fields = BodyFields(model, held).lift(flat, moves[:, :2].reshape(1, -1))
    column[0, : skin.node_count] = fields[0, :, :3]
    return column


def _key(face) -> str:
    from pathlib import Path

    from ..viseme import cache
    from ..viseme.solve import engine_sources

    hasher = cache.KeyHasher()
    hasher.text(_BASIS_VERSION)
    for path in engine_sources() + [Path(__file__), Path(__file__).with_name("blink.py")]:
        hasher.text(path.name)
        hasher.bytes(path.read_bytes())
    skin = face.skin
    for array in (skin.vertices, skin.triangles, skin.young, skin.fixed):
        hasher.array(np.asarray(array))
    hasher.text(repr((float(skin.poisson), float(skin.thickness), face.node_count,
                      sorted((k, tuple(v)) for k, v in skin.chains.items() if k.startswith("eye.")))))
    return hasher.hexdigest()


def brow_basis(face) -> np.ndarray:
    """(1, N, 3) the ``brows.raise`` column of ``face``, cm (zero on the tongue; zero for a
    face without eye rims); solved once per face and cached with the visemes' solves."""
    from ..viseme import cache

    key = _key(face)
    if key in _SOLVED:
        return _SOLVED[key].copy()
    stored = cache.load(key)
    if (stored is not None and "columns" in stored and stored["columns"].shape == (1, face.node_count, 3)
            and np.isfinite(stored["columns"]).all()):
        return stored["columns"]
    from ..progress import stage

    default = str(getattr(face, "source", "")).startswith("default")
    with stage(f"solving {'the default face' if default else 'the face'}'s brows "
               f"({'first run only' if default else 'first run with this face'})", 1) as running:
        column = _solve_column(face)
        running.advance()
    cache.store(key, {"columns": column})
    _SOLVED[key] = column.copy()
    while len(_SOLVED) > 4:
        _SOLVED.pop(next(iter(_SOLVED)))
    return column


def brow_height(face, positions: np.ndarray) -> np.ndarray:
    """(F,) the brows' height above rest, cm: the mean rise (y) of the brow band's nodes
    (:func:`brow_band`) in the head's frame, for (F, N, 3) node positions (or (N, 3))."""
    positions = np.asarray(positions, dtype=float)
    single = positions.ndim == 2
    positions = positions[None] if single else positions
    band = brow_band(face)
    if not len(band):
        return np.zeros(len(positions)) if not single else np.zeros(1)
    rest = np.asarray(face.skin.vertices, dtype=float)[band, 1]
    return positions[:, band, 1].mean(axis=1) - rest.mean()
