"""Read and validate one viseme YAML file (the format is documented in docs/visemes.md).

A viseme file gives displacement targets, in cm, for named landmarks of the face, grouped in
the thesis's ordered stages (Liu 2005, §4: outer contour, inner contour, chin, face shape,
then the tongue of §4.6). This module knows the format only; which landmark is which node,
and whether a degree of freedom may move, is decided against a face in
:mod:`lipscript.viseme.constraints`.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass
from pathlib import Path

import yaml

from ..diagnostics import close_matches
from ..errors import VisemeError
from ..options import SOLVE_METHODS
from ..reading import UnreadableInput, YAMLProblem, load_yaml, marked_loader, position_of, read_bounded

#: Stage names in the thesis's order, with the landmark-name prefixes each one may hold.
#: ``face`` holds the remaining skin landmarks (the thesis's face-shape stage uses the
#: lower-face outline ``jaw.*``); ``tongue`` holds the tongue body's landmarks.
STAGES = ("outer", "inner", "chin", "face", "tongue")
STAGE_PREFIXES = {"outer": ("outer.",), "inner": ("inner.",), "chin": ("chin.",),
                  "face": None, "tongue": ("tongue.",)}
AXES = ("x", "y", "z")
METHODS = SOLVE_METHODS
STATE_NAMES = ("start", "end")
TOP_LEVEL_KEYS = ("name", "phonemes", "description", "source", "mirror", "method",
                  "jaw", "stages", "states", "transition")
JAW_KEYS = ("angle", "opening", "glide")
REQUIRED_KEYS = ("name", "phonemes", "description", "source", "stages")
DEFAULT_TRANSITION_FRACTION = 0.5


@dataclass(frozen=True)
class Target:
    """A displacement target for one landmark: any subset of its x, y, z translations.

    ``values`` holds cm or ``None`` (that axis is free); ``key`` is the YAML key path used
    in messages, e.g. ``stages.outer.outer.3``.
    """

    landmark: str
    stage: str
    values: tuple
    key: str

    def given(self):
        """(axis index, value) pairs of the constrained axes."""
        return [(axis, value) for axis, value in enumerate(self.values) if value is not None]


@dataclass(frozen=True)
class JawSpec:
    """A pose's jaw: its rotation as an ``angle`` (degrees, opening) or as the lower
    incisors' ``opening`` (cm), exactly one of them, and a forward ``glide`` (cm). ``key``
    is the YAML key path (``jaw``, ``states.end.jaw``) for messages."""

    angle: float | None
    opening: float | None
    glide: float
    key: str


@dataclass(frozen=True)
class PoseSpec:
    """The constraints of one solvable pose: a viseme's base shape or one of its states.

    ``label`` is ``NAME`` or ``NAME.STATE`` (``PP.start``); ``targets`` in stage order;
    ``jaw`` the pose's :class:`JawSpec` (``None``: the jaw stays closed and the targets are
    absolute).
    """

    label: str
    targets: tuple
    jaw: JawSpec | None = None


@dataclass(frozen=True)
class Viseme:
    """One parsed viseme file.

    ``poses`` maps ``None`` (the base shape) and each state name to its :class:`PoseSpec`;
    ``transition_fraction`` places an ``X~`` keyframe between the previous keyframe (0) and
    this viseme (1). ``digest`` is the SHA-256 of the file's bytes (for the solve cache).
    """

    name: str
    phonemes: tuple
    description: str
    source: str
    mirror: bool
    method: str
    poses: dict
    transition_fraction: float
    path: Path
    digest: str

    @property
    def states(self) -> tuple:
        """The state names this viseme defines, e.g. ``("start", "end")``."""
        return tuple(name for name in self.poses if name is not None)

    def pose(self, state=None) -> PoseSpec:
        return self.poses[state]


#: libyaml's parser when PyYAML was built with it (ten times faster: start-up matters).
_BaseLoader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


class _UniqueKeyLoader(marked_loader(_BaseLoader)):
    """A safe loader that rejects a mapping key given twice (PyYAML keeps the last one
    silently, which would hide a conflicting constraint); dates stay text and a value that
    cannot be built is a YAML error at its position (:func:`lipscript.reading.marked_loader`)."""


def _construct_unique_mapping(loader, node, deep=False):
    seen = {}
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        try:
            hash(key)
        except TypeError:  # PyYAML itself reports an unhashable key (a YAMLError)
            continue
        if key in seen:
            mark = key_node.start_mark
            raise _DuplicateKey(key, mark.line + 1, seen[key], mark.column + 1)
        seen[key] = key_node.start_mark.line + 1
    return _BaseLoader.construct_mapping(loader, node, deep=deep)


class _DuplicateKey(Exception):
    def __init__(self, key, line, first_line, column=1):
        self.key, self.line, self.first_line, self.column = key, line, first_line, column


_UniqueKeyLoader.add_constructor(
    yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_unique_mapping
)


class Reader:
    """Validates one file's parsed YAML, raising ``VisemeError('FILE:LINE:COL: error: KEY:
    message')``: the line and column of the key's value (or of the nearest enclosing one)
    from ``positions`` (:func:`lipscript.reading.load_yaml`)."""

    def __init__(self, path: Path, positions: dict | None = None):
        self.path = path
        self.positions = positions or {}

    def fail(self, key: str, message: str, position=None):
        if position is None and self.positions:
            position = position_of(self.positions, key)
        where = f"{self.path}:{position[0]}:{position[1]}: " if position else f"{self.path}: "
        raise VisemeError(f"{where}error: " + (f"{key}: " if key else "") + message)

    def mapping(self, value, key: str) -> dict:
        if not isinstance(value, dict):
            self.fail(key, f"expected a mapping, got {_describe(value)}")
        for name in value:
            if not isinstance(name, str):
                self.fail(key, f"keys must be names, got {_describe(name)}")
        return value

    def text(self, value, key: str) -> str:
        if not isinstance(value, str) or not value.strip():
            self.fail(key, f"expected a non-empty text, got {_describe(value)}")
        return value.strip()

    def number(self, value, key: str):
        if value is None:
            return None
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.fail(key, f"expected a number (cm) or ~ (free), got {_describe(value)}")
        if not math.isfinite(value):
            self.fail(key, f"expected a finite number (cm), got {value}")
        return float(value)

    def unknown_keys(self, mapping: dict, allowed, key: str, what: str):
        for name in mapping:
            if name not in allowed:
                prefix = f"{key}.{name}" if key else name
                self.fail(prefix, f"unknown {what} '{name}'{close_matches(name, allowed)}; "
                                  f"expected one of {', '.join(allowed)}")


def _describe(value) -> str:
    if value is None:
        return "nothing (~)"
    if isinstance(value, bool):
        return f"a boolean ({str(value).lower()})"
    if isinstance(value, str):
        return f"the text '{value}'"
    if isinstance(value, (list, tuple)):
        return f"a list of {len(value)}"
    if isinstance(value, dict):
        return "a mapping"
    return f"{type(value).__name__} {value!r}"


def read_yaml_file(path, what: str):
    """(document, raw bytes, reader) of the YAML file at ``path`` (a ``what``, named in the
    error): duplicate keys, bad UTF-8 and YAML syntax are VisemeErrors naming the file and
    line. ``reader`` validates values with ``FILE: KEY: message`` errors."""
    path = Path(path)
    try:
        raw = read_bounded(path)
    except UnreadableInput as error:
        reason = str(error).replace("cannot read the file", f"cannot read the {what}")
        raise VisemeError(f"{path}: error: {reason}") from None
    reader = Reader(path)
    try:
        document, positions = load_yaml(raw, _UniqueKeyLoader)
    except _DuplicateKey as dup:
        reader.fail("", f"key '{dup.key}' is given twice (first on line {dup.first_line})",
                    (dup.line, dup.column))
    except YAMLProblem as problem:
        reader.fail("", problem.message,
                    None if problem.line is None else (problem.line, problem.column))
    reader.positions = positions or {"": (1, 1)}   # an empty file: its start
    return ({} if document is None else document), raw, reader


def load_viseme(path) -> Viseme:
    """Parse and validate the viseme file at ``path`` (format: docs/visemes.md).

    Raises :class:`VisemeError` naming the file and the key path for every problem the file
    shows on its own; landmark names are checked against a face later
    (:func:`lipscript.viseme.constraints.pose_constraints`).
    """
    path = Path(path)
    document, raw, reader = read_yaml_file(path, "viseme file")
    document = reader.mapping(document, "")
    reader.unknown_keys(document, TOP_LEVEL_KEYS, "", "key")
    for name in REQUIRED_KEYS:
        if name not in document:
            reader.fail(name, "missing (every viseme file gives "
                              + ", ".join(REQUIRED_KEYS) + ")")

    name = reader.text(document["name"], "name")
    if name != path.stem:
        reader.fail("name", f"'{name}' differs from the file name '{path.stem}'")
    phonemes = document["phonemes"]
    if not isinstance(phonemes, list):
        reader.fail("phonemes", f"expected a list of phoneme symbols, got {_describe(phonemes)}")
    phonemes = tuple(reader.text(p, f"phonemes[{i}]") for i, p in enumerate(phonemes))
    for i, symbol in enumerate(phonemes):
        if symbol in phonemes[:i]:
            reader.fail(f"phonemes[{i}]", f"phoneme '{symbol}' is listed twice")
    description = reader.text(document["description"], "description")
    source = reader.text(document["source"], "source")
    mirror = document.get("mirror", True)
    if not isinstance(mirror, bool):
        reader.fail("mirror", f"expected true or false, got {_describe(mirror)}")
    method = document.get("method", "min-force")
    if method not in METHODS:
        reader.fail("method", f"unknown method {_describe(method)}"
                              f"{close_matches(method, METHODS)}; expected one of "
                              + ", ".join(METHODS))

    base = _read_stages(reader, document["stages"], "stages", inherited=None)
    base_jaw = _read_jaw(reader, document["jaw"], "jaw") if document.get("jaw") is not None else None
    poses = {None: PoseSpec(name, tuple(base.values()), base_jaw)}
    states = document.get("states")
    if states is not None:
        states = reader.mapping(states, "states")
        reader.unknown_keys(states, STATE_NAMES, "states", "state")
        for state, body in states.items():
            key = f"states.{state}"
            body = reader.mapping(body, key)
            reader.unknown_keys(body, ("stages", "description", "jaw"), key, "key")
            if "stages" not in body:
                reader.fail(f"{key}.stages", "missing (a state overrides the base stages)")
            if "description" in body:
                reader.text(body["description"], f"{key}.description")
            merged = _read_stages(reader, body["stages"], f"{key}.stages", inherited=base)
            # A state's jaw replaces the base's as a whole; without one it inherits it.
            jaw = _read_jaw(reader, body["jaw"], f"{key}.jaw") if body.get("jaw") is not None else base_jaw
            poses[state] = PoseSpec(f"{name}.{state}", tuple(merged.values()), jaw)

    fraction = DEFAULT_TRANSITION_FRACTION
    transition = document.get("transition")
    if transition is not None:
        transition = reader.mapping(transition, "transition")
        reader.unknown_keys(transition, ("fraction",), "transition", "key")
        if "fraction" not in transition:
            reader.fail("transition.fraction", "missing")
        fraction = reader.number(transition["fraction"], "transition.fraction")
        if fraction is None or not 0.0 < fraction < 1.0:
            reader.fail("transition.fraction",
                        f"must lie strictly between 0 and 1, got {transition['fraction']}")

    return Viseme(
        name=name, phonemes=phonemes, description=description, source=source,
        mirror=mirror, method=method, poses=poses, transition_fraction=float(fraction),
        path=path, digest=hashlib.sha256(raw).hexdigest(),
    )


def _read_stages(reader: Reader, stages, key: str, inherited):
    """landmark -> Target for one pose, in stage order.

    With ``inherited`` (a state), the base pose's targets are the starting point and each
    landmark the state names replaces the base's target for that landmark as a whole; a
    landmark given as ``~`` drops the inherited target.
    """
    if stages is None:
        stages = {}
    stages = reader.mapping(stages, key)
    reader.unknown_keys(stages, STAGES, key, "stage")
    targets = dict(inherited) if inherited is not None else {}
    for stage in STAGES:
        entries = stages.get(stage)
        if entries is None:
            continue
        stage_key = f"{key}.{stage}"
        entries = reader.mapping(entries, stage_key)
        for landmark, entry in entries.items():
            entry_key = f"{stage_key}.{landmark}"
            _check_stage_of(reader, stage, landmark, entry_key)
            if entry is None:
                if inherited is None or landmark not in inherited:
                    reader.fail(entry_key, "gives no displacement; give [x, y, z] "
                                           "(any of them ~) or remove the line")
                del targets[landmark]
                continue
            values = _read_vector(reader, entry, entry_key)
            targets.pop(landmark, None)
            targets[landmark] = Target(landmark, stage, values, entry_key)
    return dict(sorted(targets.items(), key=lambda kv: STAGES.index(kv[1].stage)))


def _read_jaw(reader: Reader, entry, key: str) -> JawSpec:
    """The ``jaw`` mapping: ``angle`` (degrees) or ``opening`` (cm), and ``glide`` (cm)."""
    from ..options import JAW_ANGLE_RANGE, JAW_GLIDE_RANGE, JAW_OPENING_RANGE

    entry = reader.mapping(entry, key)
    reader.unknown_keys(entry, JAW_KEYS, key, "jaw key")
    given = [name for name in ("angle", "opening") if entry.get(name) is not None]
    if len(given) != 1:
        reader.fail(key, "give the jaw's rotation as exactly one of 'angle' (degrees) or "
                         "'opening' (cm of lower-incisor drop)"
                    + (", not both" if len(given) == 2 else ""))
    values = {}
    for name, (low, high), unit in (("angle", JAW_ANGLE_RANGE, "degrees"),
                                    ("opening", JAW_OPENING_RANGE, "cm"),
                                    ("glide", JAW_GLIDE_RANGE, "cm")):
        value = reader.number(entry.get(name), f"{key}.{name}")
        if value is not None and not low <= value <= high:
            reader.fail(f"{key}.{name}", f"{value:g} {unit} is out of range [{low:g}, {high:g}]")
        values[name] = value
    return JawSpec(values["angle"], values["opening"], values["glide"] or 0.0, key)


def _check_stage_of(reader: Reader, stage: str, landmark: str, key: str):
    prefixes = STAGE_PREFIXES[stage]
    if prefixes is None:
        owner = next((s for s, p in STAGE_PREFIXES.items()
                      if p is not None and landmark.startswith(p)), None)
        if owner is not None:
            reader.fail(key, f"landmark '{landmark}' belongs in stage '{owner}'")
    elif not landmark.startswith(prefixes):
        owner = next((s for s, p in STAGE_PREFIXES.items()
                      if p is not None and landmark.startswith(p)), "face")
        reader.fail(key, f"landmark '{landmark}' belongs in stage '{owner}', not '{stage}'")


def _read_vector(reader: Reader, entry, key: str) -> tuple:
    if isinstance(entry, list):
        if len(entry) != 3:
            reader.fail(key, f"expected [x, y, z] (3 values, ~ for a free axis), "
                             f"got {len(entry)} values")
        for index, axis in enumerate(AXES):  # stages...outer.0.y is the list's [1]
            if f"{key}[{index}]" in reader.positions:
                reader.positions.setdefault(f"{key}.{axis}", reader.positions[f"{key}[{index}]"])
        values = tuple(reader.number(v, f"{key}.{axis}") for axis, v in zip(AXES, entry))
    elif isinstance(entry, dict):
        reader.unknown_keys(entry, AXES, key, "axis")
        values = tuple(reader.number(entry.get(axis), f"{key}.{axis}") for axis in AXES)
    else:
        reader.fail(key, f"expected [x, y, z] or {{x: .., y: .., z: ..}}, got {_describe(entry)}")
    if all(v is None for v in values):
        reader.fail(key, "gives no displacement; give at least one of x, y, z")
    return values
