"""The YAML sidecar of a user face mesh: reading, validating, writing.

A face mesh ``face.obj`` (or ``.ply``, ``.glb``) comes with ``face.yaml`` beside it (the
same name, suffix ``.yaml``). Format (see ``docs/face.md``)::

    format: lipscript-face 1
    poisson: 0.3               # optional
    thickness: 0.6             # cm, optional
    young: 100                 # for triangles in no region, optional
    regions:                   # optional: name -> {young, triangles}
      chin: {young: 1000, triangles: [12, 13, 40]}
    landmarks: {outer.0: 17, ..., nose.tip: 3}      # required set, see REQUIRED_LANDMARKS
    chains: {lip.upper_inner: [5, 6, 7], ...}        # optional, known names
    supports:                  # node lists per DOF set ("all", "xyz" or DOF names)
      all: [0, 1, 2]
      w: [30, 31]
    mirror: [0, 5, 4, ...]     # one entry per node (required)
    tongue:                    # optional: a second mesh, its own keys
      mesh: tongue.obj         # relative to the sidecar
      landmarks: {tongue.tip: 0, ...}
      supports: {...}
      mirror: [...]

Every problem is a :class:`~lipscript.errors.FaceError` naming the file and the key.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import yaml

from ..diagnostics import close_matches
from ..errors import FaceError
from ..reading import UnreadableInput, YAMLProblem, load_yaml, marked_loader, position_of, read_bounded
from ..options import DOF_NAMES
from .files import write_atomically

FORMAT = "lipscript-face 1"

REQUIRED_LANDMARKS = (
    tuple(f"outer.{k}" for k in range(11))
    + tuple(f"inner.{k}" for k in range(12))
    + tuple(f"chin.{k}" for k in range(6))
    + tuple(f"jaw.{k}" for k in range(6))
    + ("nose.tip",)
)
OPTIONAL_LANDMARKS = ("eye.left.inner", "eye.left.outer", "eye.right.inner", "eye.right.outer")
KNOWN_CHAINS = (
    "lip.outer", "lip.upper_inner", "lip.lower_inner", "chin.midline", "jaw.outline",
    "face.boundary", "face.midline", "eye.left.rim", "eye.right.rim",
)
TONGUE_LANDMARKS = ("tongue.tip", "tongue.blade", "tongue.dorsum", "tongue.back")
#: Off-midline tongue landmarks a mesh may give (viseme targets on them are skipped without).
TONGUE_OPTIONAL_LANDMARKS = ("tongue.tip_side", "tongue.side")
TONGUE_CHAINS = ("tongue.front", "tongue.rear", "tongue.midline")
#: Midline landmarks: their mirror must be themselves.
MIDLINE_LANDMARKS = ("outer.0", "outer.10", "inner.0", "inner.11") + tuple(f"chin.{k}" for k in range(6))
#: Numbers in a sidecar are below this in magnitude (a larger one is surely a mistake).
MAX_NUMBER = 1e300
#: Relative tolerance of the mirror check, in units of the mesh's size.
MIRROR_TOLERANCE = 1e-6
SKIN_KEYS = ("format", "poisson", "thickness", "young", "regions", "landmarks", "chains", "supports", "mirror", "tongue")
TONGUE_KEYS = ("mesh", "poisson", "thickness", "young", "regions", "landmarks", "chains", "supports", "mirror")


def sidecar_path(mesh_path) -> Path:
    """The sidecar of a mesh: the same path with the suffix ``.yaml``."""
    return Path(mesh_path).with_suffix(".yaml")


class _Mapping(dict):
    """A mapping read from a sidecar; ``positions`` is the whole file's key path ->
    (line, column) table (:func:`lipscript.reading.load_yaml`), shared by every mapping of
    the file, so that a reader of a nested mapping (the tongue's) still has positions."""

    positions: dict = {}


_Loader = marked_loader()


def _construct_mapping(loader, node):
    data = _Mapping()
    data.positions = getattr(loader, "positions", {})
    yield data
    data.update(loader.construct_mapping(node))


_Loader.add_constructor("tag:yaml.org,2002:map", _construct_mapping)


class SidecarReader:
    """Validating accessors over one parsed sidecar mapping; errors name the file, the
    key's line and column, and the key: ``FILE:LINE:COL: error: KEY: message``."""

    def __init__(self, path: Path, data, prefix: str = ""):
        self.path = path
        self.prefix = prefix
        self.positions = getattr(data, "positions", {})
        if not isinstance(data, dict):
            raise FaceError(f"{self._where(prefix.rstrip('.'))}error: "
                            f"{prefix.rstrip('.') or 'the sidecar'} must be a mapping")
        self.data = data

    def _where(self, key: str) -> str:
        """``FILE:LINE:COL: `` of ``key`` (a full key path; the nearest enclosing value with
        a position), or ``FILE: ``."""
        position = position_of(self.positions, key) if self.positions else None
        if position is None:
            return f"{self.path}: "
        return f"{self.path}:{position[0]}:{position[1]}: "

    def error(self, key: str, message: str) -> FaceError:
        full = f"{self.prefix}{key}"
        return FaceError(f"{self._where(full)}error: {full}: {message}")

    def check_keys(self, allowed) -> None:
        for key in self.data:
            if key not in allowed:
                raise self.error(str(key), f"unknown key{close_matches(key, allowed, most=1)}")

    def number(self, key: str, default: float, positive: bool = True) -> float:
        value = self.data.get(key, default)
        # abs() < MAX_NUMBER: also a finite float for an int of any size (float(10**400)
        # would be an OverflowError).
        if isinstance(value, bool) or not isinstance(value, (int, float)) or \
                not abs(value) < MAX_NUMBER:
            raise self.error(key, f"must be a number, got {_shown(value)}")
        if positive and value <= 0:
            raise self.error(key, f"must be positive, got {_shown(value)}")
        return float(value)

    def index(self, key: str, value, count: int, what: str = "node") -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.error(key, f"{what} index must be an integer, got {_shown(value)}")
        if not 0 <= value < count:
            raise self.error(key, f"{what} index {_shown(value)} is out of range (the mesh has "
                             f"{count} {what}s)")
        return int(value)

    def index_list(self, key: str, value, count: int, what: str = "node") -> np.ndarray:
        if not isinstance(value, list):
            raise self.error(key, f"must be a list of {what} indices")
        if not all(type(v) is int for v in value):
            # Name the first offender (bools and floats are not indices).
            i = next(i for i, v in enumerate(value) if type(v) is not int)
            self.index(f"{key}[{i}]", value[i], count, what)
        huge = next((i for i, v in enumerate(value) if not -count <= v < count), None)
        if huge is not None:  # before numpy, which cannot hold an int over 64 bits
            self.index(f"{key}[{huge}]", value[huge], count, what)
        indices = np.array(value, dtype=np.int64).reshape(-1)
        outside = np.flatnonzero((indices < 0) | (indices >= count))
        if outside.size:
            i = int(outside[0])
            self.index(f"{key}[{i}]", int(indices[i]), count, what)
        return indices


def read_sidecar(path: Path) -> dict:
    """The parsed YAML mapping of a sidecar file (its mappings carry the file's key
    positions, for :class:`SidecarReader`'s messages). A missing, unreadable or too large
    file, one that is not UTF-8 or not YAML, or a value YAML cannot build is a
    :class:`FaceError` ``FILE[:LINE:COL]: error: ...``."""
    path = Path(path)
    if not path.exists() and not path.is_symlink():
        raise FaceError(f"{path}: error: the face's sidecar file is missing (it names the landmarks, "
                        "supports and mirror map; see docs/face.md)")
    try:
        raw = read_bounded(path)
    except UnreadableInput as error:
        raise FaceError(f"{path}: error: the sidecar {error}") from None
    try:
        data, _ = load_yaml(raw, _Loader)
    except YAMLProblem as problem:
        where = f":{problem.line}:{problem.column}" if problem.line is not None else ""
        message = problem.message.replace("not valid YAML", "invalid YAML")
        raise FaceError(f"{path}{where}: error: {message}") from None
    return data


def _shown(value) -> str:
    """``value`` for a message: its repr, cut to 40 characters (a 5,000-digit number or a
    long list is not printed whole)."""
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def read_landmarks(reader: SidecarReader, count: int, required, optional) -> dict:
    raw = reader.data.get("landmarks")
    if not isinstance(raw, dict):
        raise reader.error("landmarks", "must be a mapping of landmark name to node index")
    known = tuple(required) + tuple(optional)
    landmarks = {}
    for name, value in raw.items():
        if name not in known:
            raise reader.error(f"landmarks.{name}", f"unknown landmark{close_matches(name, known, most=1)}")
        landmarks[name] = reader.index(f"landmarks.{name}", value, count)
    missing = [name for name in required if name not in landmarks]
    if missing:
        more = f" (and {len(missing) - 1} more)" if len(missing) > 1 else ""
        raise reader.error("landmarks", f"missing required landmark '{missing[0]}'{more}")
    return landmarks


def read_chains(reader: SidecarReader, count: int, known) -> dict:
    raw = reader.data.get("chains", {}) or {}
    if not isinstance(raw, dict):
        raise reader.error("chains", "must be a mapping of chain name to a list of node indices")
    chains = {}
    for name, value in raw.items():
        if name not in known:
            raise reader.error(f"chains.{name}", f"unknown chain{close_matches(name, known, most=1)}")
        chains[name] = tuple(int(i) for i in reader.index_list(f"chains.{name}", value, count))
    return chains


def read_regions(reader: SidecarReader, triangle_count: int, default_young: float) -> tuple[dict, np.ndarray]:
    raw = reader.data.get("regions", {}) or {}
    if not isinstance(raw, dict):
        raise reader.error("regions", "must be a mapping of region name to {young, triangles}")
    owner = np.full(triangle_count, -1)
    young = np.full(triangle_count, default_young)
    regions = {}
    for k, (name, spec) in enumerate(raw.items()):
        key = f"regions.{name}"
        if not isinstance(spec, dict) or "triangles" not in spec:
            raise reader.error(key, "must be a mapping with 'triangles' (and optionally 'young')")
        sub = SidecarReader(reader.path, spec, f"{reader.prefix}{key}.")
        sub.check_keys(("young", "triangles"))
        tris = sub.index_list("triangles", spec["triangles"], triangle_count, "triangle")
        taken = tris[owner[tris] >= 0]
        if taken.size:
            other = list(raw)[owner[taken[0]]]
            raise sub.error("triangles", f"triangle {taken[0]} is already in region '{other}'")
        owner[tris] = k
        young[tris] = sub.number("young", default_young)
        regions[str(name)] = tris
    rest = np.flatnonzero(owner < 0)
    if rest.size:
        if "skin" in regions:
            regions["skin"] = np.sort(np.concatenate([regions["skin"], rest]))
        else:
            regions["skin"] = rest
    return regions, young


def _dof_set(reader: SidecarReader, key: str) -> list[int]:
    if key == "all":
        return list(range(6))
    if key == "xyz":
        return [0, 1, 2]
    names = key.replace(",", " ").split()
    dofs = []
    for name in names:
        if name not in DOF_NAMES:
            raise reader.error(f"supports.{key}", f"unknown DOF '{name}' (use all, xyz or {', '.join(DOF_NAMES)})")
        dofs.append(DOF_NAMES.index(name))
    if not dofs:
        raise reader.error(f"supports.{key}", "names no DOF")
    return dofs


def read_supports(reader: SidecarReader, count: int) -> np.ndarray:
    raw = reader.data.get("supports")
    if not isinstance(raw, dict) or not raw:
        raise reader.error("supports", "must be a mapping of DOF set ('all', 'xyz', 'w', 'u v w', ...) to node lists")
    fixed = np.zeros((count, 6), dtype=bool)
    for key, nodes in raw.items():
        dofs = _dof_set(reader, str(key))
        index = reader.index_list(f"supports.{key}", nodes, count)
        fixed[np.ix_(index, dofs)] = True
    return fixed


def read_mirror(reader: SidecarReader, vertices: np.ndarray, landmarks: dict, midline) -> np.ndarray:
    raw = reader.data.get("mirror")
    count = len(vertices)
    if not isinstance(raw, list):
        raise reader.error("mirror", "must be a list with each node's mirror node (one entry per node)")
    if len(raw) != count:
        raise reader.error("mirror", f"has {len(raw)} entries, the mesh has {count} nodes")
    mirror = reader.index_list("mirror", raw, count)
    wrong = np.flatnonzero(mirror[mirror] != np.arange(count))
    if wrong.size:
        i = int(wrong[0])
        raise reader.error(f"mirror[{i}]", f"asymmetric mirror map: node {i} -> {mirror[i]} but node {mirror[i]} -> {mirror[mirror[i]]}")
    size = float(np.ptp(vertices, axis=0).max()) or 1.0
    reflected = vertices[mirror] * (-1.0, 1.0, 1.0)
    off = np.linalg.norm(reflected - vertices, axis=1)
    bad = np.flatnonzero(off > MIRROR_TOLERANCE * size + 1e-9)
    if bad.size:
        i = int(bad[np.argmax(off[bad])])
        raise reader.error(f"mirror[{i}]", f"node {i} at {np.round(vertices[i], 6).tolist()} is not the mirror image "
                           f"of node {mirror[i]} at {np.round(vertices[mirror[i]], 6).tolist()} about x = 0")
    for name in midline:
        if name in landmarks and mirror[landmarks[name]] != landmarks[name]:
            raise reader.error(f"landmarks.{name}", f"a midline landmark must be its own mirror (node {landmarks[name]} "
                               f"mirrors to {mirror[landmarks[name]]})")
    return mirror


def write_sidecar(path: Path, body_data: dict) -> None:
    """Write a sidecar mapping as YAML (flow-style lists keep it readable)."""

    class _Dumper(yaml.SafeDumper):
        pass

    def _list(dumper, value):
        return dumper.represent_sequence("tag:yaml.org,2002:seq", value, flow_style=True)

    _Dumper.add_representer(list, _list)
    text = yaml.dump(body_data, Dumper=_Dumper, sort_keys=False, width=100)
    write_atomically(path, text.encode("utf-8"))
