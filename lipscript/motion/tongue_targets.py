"""Tongue targets that hold in running speech: th's tip at the upper incisal edge, l's on
the ridge.

A blend of a th or an l with its vowels carries the tongue's tip as far as the phone's
weight goes (TH reaches about half its weight between two vowels): the tip stays below and
behind the upper teeth and the phone reads as an open vowel. Over every phone of a targeted
class (:data:`TARGET_CLASSES`) the speech model therefore brings the front of the tongue (its
nodes within :data:`FRONT_REACH` of the tip) to where that class's own pose puts it, as the
labiodental contact does for the lower lip:

- **Columns.** One per controlled coordinate (``tongue.target.{x,y,z}.k``, k a tongue node):
  the tongue's minimum-strain-energy response, root clamped, to moving that coordinate by
  1 cm while every other controlled coordinate stays put. They act on the controlled
  coordinates as the identity, so a correction is exact, and the rest of the tongue follows
  as its FE model says. Solved once per face and library and cached.
- **Targets.** The controlled coordinates of the class's own pose: near the tip relative to
  the skull (the upper teeth are fixed to it, so the tip goes to them wherever the blend's
  jaw is; the jaw only moves the root, which the columns hold), farther back relative to the
  jaw (the lower teeth), so the tongue's sides keep their place behind the lower teeth;
  smoothstep between (:data:`SKULL_REACH`).
- **Activation.** Per targeted class, the speech model's activation of its phones: 1 over
  each interval (widened to a frame where shorter than a frame period), smoothstep ramps
  before and after (:data:`RAMPS`), so the correction is C¹; where two classes' ramps
  overlap, the target is their activation-weighted mean, so it never jumps from one to the
  other. The tip rises before it advances (:data:`ADVANCE_LAG`).

The correction is applied to the blend before the tongue–teeth contact is resolved
(:mod:`.tongue_contact`), which pushes whatever the targets bring into a tooth back out.
"""

from __future__ import annotations

import numpy as np

from .basis import PoseBasis

#: Bump when the meaning of the cached columns changes.
_VERSION = "tongue-targets-1"
#: The classes whose tongue the speech model holds to the class's own pose.
TARGET_CLASSES = ("TH", "ll")
#: Tongue landmarks whose position is controlled (those a targeted class's file sets; a
#: landmark the face lacks is skipped). Off the midline, the node and its mirror image.
CONTROLLED = ("tongue.tip", "tongue.blade", "tongue.side")
#: Every tongue node this close to the tip (cm, at rest) is controlled: the front of the
#: tongue. Dragged along by the tip alone, the tongue's sides would cut the lower teeth's
#: lingual faces.
FRONT_REACH = 1.7
#: Within the first distance of the tip (cm, at rest) a controlled node goes to where the
#: class's pose puts it relative to the skull (the upper teeth), beyond the second relative
#: to the jaw (the lower teeth), and to a smoothstep mix between: ridden up by a closing jaw
#: under a held tip, the tip's front edge would cut the upper incisors, and the sides held
#: to the skull under an opening or closing jaw would cut the lower teeth.
SKULL_REACH = (0.45, 0.9)
#: (ramp in, ramp out), s: the tip travels about 1 cm to the teeth from a vowel's position,
#: in 100 ms at most (about 15 cm/s, a fast but ordinary tongue-tip gesture).
RAMPS = (0.1, 0.08)
#: The forward (z) corrections of the nodes held to the skull follow the activation a as
#: a ** ADVANCE_LAG (x and y as a): the tip rises over the lower incisors' edge before it
#: comes forward (C¹, as a is).
ADVANCE_LAG = 3
#: Activations at which the tongue–teeth contact looks for the nodes the targets bring to
#: the teeth (:meth:`TongueTargets.probe_moves`).
PROBE_LEVELS = (0.2, 0.4, 0.6, 0.8, 1.0)


def controlled_dofs(tongue) -> tuple:
    """((d,) tongue nodes, (d,) axes) of the controlled coordinates: of every node within
    :data:`FRONT_REACH` of the tip and of each landmark of :data:`CONTROLLED` (with its mirror
    image), y and z on the midline, x, y and z off it."""
    vertices = np.asarray(tongue.vertices)
    tip = vertices[tongue.landmarks["tongue.tip"]]
    chosen = set(np.flatnonzero(np.linalg.norm(vertices - tip, axis=1) <= FRONT_REACH).tolist())
    for name in CONTROLLED:
        if name in tongue.landmarks:
            node = int(tongue.landmarks[name])
            chosen |= {node, int(tongue.mirror[node])}
    nodes, axes = [], []
    for node in sorted(chosen):
        midline = int(tongue.mirror[node]) == node
        for axis in ((1, 2) if midline else (0, 1, 2)):
            nodes.append(node)
            axes.append(axis)
    return np.array(nodes, dtype=np.int64), np.array(axes, dtype=np.int64)


def solve_target_columns(face, nodes: np.ndarray, axes: np.ndarray) -> np.ndarray:
    """(d, N, 3): per controlled coordinate, the tongue's min-energy field (root clamped)
    moving it by 1 cm and every other controlled coordinate by 0 (zero on the skin)."""
    from ..fe import ShellModel

    tongue = face.tongue
    model = ShellModel(tongue.vertices, tongue.triangles, tongue.thickness, tongue.young,
                       tongue.poisson)
    sets = []
    for k in range(len(nodes)):
        values = np.zeros(len(nodes))
        values[k] = 1.0
        sets.append((nodes, axes, values))
    results = model.control_many(sets, np.asarray(tongue.fixed, dtype=bool), method="min-energy")
    columns = np.zeros((len(nodes), face.node_count, 3))
    for k, result in enumerate(results):
        columns[k, face.skin.node_count:] = np.asarray(result.displacement)[:, :3]
    return columns


class TongueTargets:
    """The tongue-target correction of one face over a library basis.

    ``names`` and ``columns`` (d, N, 3) are its pose columns; :meth:`weights` gives their
    weights from each targeted class's activation (the speech model's C¹ ramps over the
    phones of :meth:`phone_masks`, :data:`RAMPS`) and the frames' library weights.

    Parameters
    ----------
    face : the face (its tongue, for the columns; its teeth and jaw, for the frames).
    library_basis : the library's J0 columns (the classes' own poses are read on them).
    frames_basis : the columns the frames' weights are over (default: the library's; the
        speech model's jaw channel gives its lips-only and jaw columns).
    """

    def __init__(self, face, library_basis: PoseBasis, frames_basis: PoseBasis | None = None):
        tongue = face.tongue
        self._skin_count = face.skin.node_count
        self._picked = None  # (nodes, their columns) of the last :meth:`moves`
        if tongue.node_count:
            self.nodes, self.axes = controlled_dofs(tongue)
        else:
            self.nodes = self.axes = np.zeros(0, dtype=np.int64)
        self.columns = _columns(face, library_basis, self.nodes, self.axes)
        self.names = tuple(f"tongue.target.{'xyz'[a]}.{n}" for n, a in zip(self.nodes, self.axes))
        self._prepare_targets(face, library_basis)
        self._views = {"library": self._view(library_basis),
                       "frames": self._view(frames_basis if frames_basis is not None
                                            else library_basis)}

    def phone_masks(self, classes) -> list:
        """Per targeted class (in :attr:`class_targets`' order), (S,) which of the phones
        of ``classes`` (S,) (their class names) are of it."""
        classes = np.asarray(list(classes), dtype=object)
        return [classes == name for name in self.class_targets]

    def _prepare_targets(self, face, library_basis: PoseBasis) -> None:
        """Each targeted class's controlled nodes as its own pose puts them: in the skull's
        frame near the tip, in the jaw's (its lower teeth's rest frame) elsewhere."""
        from .tongue_contact import Teeth

        self._unique, self._pick = np.unique(self.nodes, return_inverse=True)
        vertices = np.asarray(face.tongue.vertices)
        if len(self._unique):
            tip = vertices[face.tongue.landmarks["tongue.tip"]]
            # 1 near the tip, 0 beyond SKULL_REACH, smoothstep between (no kink in the
            # target shape where the skull's frame hands over to the jaw's).
            reach = np.linalg.norm(vertices[self._unique] - tip, axis=1)
            share = np.clip((SKULL_REACH[1] - reach) / (SKULL_REACH[1] - SKULL_REACH[0]), 0, 1)
            self._skull = share * share * (3.0 - 2.0 * share)
        else:
            self._skull = np.zeros(0)
        self._teeth = Teeth(face)
        view = self._view(library_basis)
        #: class -> (skull-frame positions (u, 3), jaw-frame positions (u, 3)).
        self.class_targets = {}
        for name in TARGET_CLASSES:
            if name not in library_basis.names or not len(self.nodes):
                continue
            weights = library_basis.one_hot(name)[None]
            placed = self._positions(weights, view)[0]
            linear, shift = self._jaw(weights, view)
            local = (placed - shift[0]) @ np.linalg.inv(linear[0]).T
            self.class_targets[name] = (placed, local)

    def _view(self, basis: PoseBasis) -> tuple:
        """(rest (u, 3), columns (J, 3u), reference rest, reference columns (J, 3r) or
        None): what :meth:`_positions` and :meth:`_jaw` read of weights over ``basis``."""
        flat = self._skin_count + self._unique
        rest, columns = basis.rest[flat], basis.columns[:, flat].reshape(basis.column_count, -1)
        if self._teeth.reference is None:
            return rest, columns, None, None
        return (rest, columns, basis.rest[self._teeth.reference],
                basis.columns[:, self._teeth.reference].reshape(basis.column_count, -1))

    def _positions(self, library: np.ndarray, view: tuple) -> np.ndarray:
        """(F, u, 3) the controlled nodes in frames of (F, J) weights over ``view``'s basis."""
        rest, columns = view[0], view[1]
        return rest + (library @ columns).reshape(len(library), *rest.shape)

    def _jaw(self, library: np.ndarray, view: tuple) -> tuple:
        """(L (F, 3, 3), t (F, 3)): the lower teeth's motion in each frame (identity
        without a jaw)."""
        if view[2] is None:
            return np.broadcast_to(np.eye(3), (len(library), 3, 3)), np.zeros((len(library), 3))
        reference = view[2] + (library @ view[3]).reshape(len(library), *view[2].shape)
        return self._teeth.lower_frames(reference)

    def _targets_in(self, library: np.ndarray, view: tuple) -> np.ndarray:
        """(C, F, d) each class's targets of the controlled coordinates in frames of
        (F, J0) library weights: its skull-fixed nodes where its pose put them, the
        others carried by the frame's jaw from where its pose's jaw put them."""
        linear, shift = self._jaw(library, view)
        out = []
        for placed, local in self.class_targets.values():
            carried = np.einsum("fij,uj->fui", linear, local) + shift[:, None, :]
            skull = self._skull[None, :, None]
            target = skull * placed[None] + (1.0 - skull) * carried
            out.append(target[:, self._pick, self.axes])
        return np.array(out).reshape(len(out), len(library), len(self.nodes))

    def weights(self, levels: np.ndarray, library: np.ndarray, over: str = "frames") -> np.ndarray:
        """(F, d) the columns' weights in F frames: ``levels`` (C, F) each targeted class's
        activation (in [0, 1], C¹; :meth:`phone_masks`' order), ``library`` (F, J0) the
        frames' weights (over the frames' basis, or the library's with ``over="library"``).
        The controlled coordinates go from the blend toward the
        classes' targets mixed by their levels, by the combined activation
        1 − Π(1 − level)."""
        levels = np.asarray(levels, dtype=float).reshape(len(self.class_targets), len(library))
        out = np.zeros((len(library), len(self.nodes)))
        active = levels.sum(axis=0) > 0
        if not active.any():
            return out
        library = np.asarray(library, dtype=float)[active]
        out[active] = self._toward(levels[:, active], *self._targets_and_blend(library, over))
        return out

    def _targets_and_blend(self, library: np.ndarray, over: str) -> tuple:
        """((C, F, d) each class's targets, (F, d) the blend's controlled coordinates) in
        frames of (F, J) weights ``library`` over the ``over`` basis."""
        view = self._views[over]
        return (self._targets_in(library, view),
                self._positions(library, view)[:, self._pick, self.axes])

    def _toward(self, levels: np.ndarray, targets: np.ndarray, blend: np.ndarray) -> np.ndarray:
        """(F, d) :meth:`weights` of frames whose levels (C, F) are all active (summing
        above 0), from their :meth:`_targets_and_blend`."""
        share = levels.sum(axis=0)
        target = np.einsum("cf,cfd->fd", levels, targets) / share[:, None]
        level = 1.0 - np.prod(1.0 - levels, axis=0)
        # The tip rises before it advances: from behind the lower incisors (a vowel's
        # rest) a straight path to the upper edge would cut the lower incisors' edge. The
        # nodes carried by the jaw keep a straight path (all axes together): lagging their
        # z alone would bring the sides forward into the lower incisors.
        power = np.where(self.axes == 2, 1.0 + (ADVANCE_LAG - 1.0) * self._skull[self._pick], 1.0)
        return level[:, None] ** power[None, :] * (target - blend)

    def probe_moves(self, library: np.ndarray) -> list:
        """Per targeted class and activation of :data:`PROBE_LEVELS`, (F, T, 3): how far
        the correction toward that class moves every tongue node (T) in frames of (F, J0)
        library weights, cm — where the tongue–teeth contact looks for the nodes it must
        be able to push (on the ramps too: the tip rises before it advances)."""
        library = np.asarray(library, dtype=float)
        tongue = self.columns[:, self._skin_count:].reshape(len(self.columns), -1)
        # The same weights as weights(levels, library, over="library") gives, the frames'
        # targets found once for every class and level (half a new face's candidate search).
        targets_and_blend = self._targets_and_blend(library, "library") if len(library) else None
        out = []
        for c in range(len(self.class_targets)):
            for level in PROBE_LEVELS:
                levels = np.zeros((len(self.class_targets), len(library)))
                levels[c] = level
                weights = (self._toward(levels, *targets_and_blend) if level > 0 and len(library)
                           else np.zeros((len(library), len(self.nodes))))
                out.append((weights @ tongue).reshape(len(library), -1, 3))
        return out

    def probe_key(self) -> np.ndarray:
        """The numbers that decide where :meth:`probe_moves` looks (for cache keys)."""
        return np.array([*PROBE_LEVELS, ADVANCE_LAG, *SKULL_REACH, *RAMPS])

    def moves(self, weights: np.ndarray, nodes: np.ndarray) -> np.ndarray:
        """(F, k, 3) how far the correction of ``weights`` (F, d) moves tongue ``nodes``
        (k,) (tongue numbering), cm."""
        nodes = np.asarray(nodes, dtype=np.int64)
        if self._picked is None or not np.array_equal(self._picked[0], nodes):
            self._picked = (nodes, self.columns[:, self._skin_count + nodes].reshape(
                len(self.columns), -1))
        return (weights @ self._picked[1]).reshape(len(weights), len(nodes), 3)


def _columns(face, library_basis: PoseBasis, nodes: np.ndarray, axes: np.ndarray) -> np.ndarray:
    """The target columns (d, N, 3), from the cache or solved (and cached)."""
    from ..viseme import cache
    from .tongue_contact import _key

    if not len(nodes):
        return np.zeros((0, face.node_count, 3))
    key = _key(face, library_basis, version=_VERSION, extra=(nodes, axes))
    stored = cache.load(key)
    if (stored is not None and "columns" in stored
            and stored["columns"].shape == (len(nodes), face.node_count, 3)
            and np.isfinite(stored["columns"]).all()):
        return stored["columns"]
    columns = solve_target_columns(face, nodes, axes)
    cache.store(key, {"columns": columns})
    return columns
