"""The mapping data between other tools' mouth-shape sets and lipscript's poses.

Each set is a YAML file in ``visemes/maps/`` (documented there with its sources):

- a **shape set** (``rhubarb``, ``preston_blair``, ``azure``, ``polly``): ``labels``, the
  token each of the set's labels imports as, and optionally ``from_poses``, the label each
  lipscript pose (viseme class or plosive state) exports as;
- ``ipa``: IPA phone symbols -> ARPAbet phonemes (:class:`IpaMap`);
- ``arkit``: ARKit blend-shape coefficients of each pose (:class:`ArkitMap`).

Every file is checked against the phoneme table when it is loaded: a bad entry is a
:class:`~lipscript.errors.VisemeError` naming the file and the key.
"""

from __future__ import annotations

import re
import unicodedata
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import yaml

from ..diagnostics import close_matches
from ..errors import VisemeError
from ..language import PhonemeTable, load_table
from ..resources import visemes_dir

#: A token as the maps write it: a phoneme symbol and optionally a plosive state.
_TOKEN = re.compile(r"^(?P<symbol>[A-Za-z_][A-Za-z0-9_]*)(?:\.(?P<state>start|end))?$")


#: ARPAbet's phonemes (the CMU dictionary's 39, and MITalk's AX).
ARPABET = frozenset("AA AE AH AO AW AX AY B CH D DH EH ER EY F G HH IH IY JH K L M N NG OW "
                    "OY P R S SH T TH UH UW V W Y Z ZH".split())


def is_arpabet(label: str) -> bool:
    """Whether ``label`` is an ARPAbet phoneme (any case; a stress digit may follow)."""
    base = label.upper()
    if base[-1:] in ("0", "1", "2"):
        base = base[:-1]
    return base in ARPABET


def arpabet_token(label: str, table: PhonemeTable) -> str:
    """The token of an ARPAbet label: itself, upper case, without a stress digit where the
    table allows none (a consonant)."""
    token = label.upper()
    return token if table.get(token) is not None else token[:-1]


def maps_dir() -> Path:
    """The folder of the mapping files (``visemes/maps``)."""
    return visemes_dir() / "maps"


def pose_names(table: PhonemeTable) -> tuple:
    """Every pose a motion's library columns are named by: each viseme class, and each
    plosive class's ``.start`` and ``.end`` state (``PP.start``), in table order."""
    plosive_classes = {table.lookup(s).viseme for s in table.plosives()}
    names = []
    for name in table.viseme_classes():
        names.append(name)
        if name in plosive_classes:
            names.extend((f"{name}.start", f"{name}.end"))
    return tuple(names)


def token_pose(token: str, table: PhonemeTable) -> str:
    """The pose a map's token shows: ``p.start`` -> ``PP.start``, ``AA`` -> ``aa``."""
    match = _TOKEN.match(token)
    viseme = table.lookup(match.group("symbol")).viseme
    return viseme if match.group("state") is None else f"{viseme}.{match.group('state')}"


def _read(name: str) -> tuple:
    """(path, contents) of the map ``visemes/maps/<name>.yaml``, a mapping (else a
    VisemeError naming the file)."""
    path = maps_dir() / f"{name}.yaml"
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except OSError as error:
        raise VisemeError(f"{path}: cannot read the file: {error.strerror or error}") from None
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        where = f":{mark.line + 1}:{mark.column + 1}" if mark is not None else ""
        raise VisemeError(f"{path}{where}: invalid YAML: {getattr(error, 'problem', error)}") \
            from None
    if not isinstance(data, dict):
        raise VisemeError(f"{path}: must be a mapping with 'name' and its tables")
    return path, data


def _table_of(path: Path, data: dict, key: str) -> dict:
    value = data.get(key)
    if not isinstance(value, dict) or not value:
        raise VisemeError(f"{path}: {key}: must be a non-empty mapping")
    return value


def check_token(path: Path, key: str, token, table: PhonemeTable) -> str:
    """``token`` if it is a phoneme symbol (with a state only on a plosive); else an error
    naming the file and key."""
    match = _TOKEN.match(str(token)) if isinstance(token, str) else None
    if match is None:
        raise VisemeError(f"{path}: {key}: {token!r} is not a token (a phoneme symbol, "
                          "optionally with .start or .end)")
    phoneme = table.get(match.group("symbol"))
    if phoneme is None:
        raise VisemeError(f"{path}: {key}: unknown phoneme '{match.group('symbol')}'"
                          f"{close_matches(match.group('symbol'), table.symbols())}")
    if match.group("state") and not phoneme.plosive:
        raise VisemeError(f"{path}: {key}: '{token}': only plosives "
                          f"({', '.join(table.plosives())}) have .start and .end")
    return token


@dataclass(frozen=True)
class ShapeMap:
    """One mouth-shape set and its correspondence with lipscript's poses.

    labels : label -> the token it imports as (``p.start``, ``AA``, ``_``).
    from_poses : pose (``PP.start``, ``aa``) -> the label it exports as; empty for sets
        lipscript only reads.
    """

    name: str
    path: Path
    case_sensitive: bool
    labels: dict
    from_poses: dict

    def token(self, label: str) -> str | None:
        """The token of ``label`` (None if the set has no such label)."""
        if label in self.labels:
            return self.labels[label]
        if not self.case_sensitive:
            folded = {key.lower(): value for key, value in self.labels.items()}
            return folded.get(label.lower())
        return None

    def label_of(self, pose: str) -> str:
        """The label a lipscript pose exports as."""
        return self.from_poses[pose]

    def suggestions(self, label: str) -> str:
        """`` (did you mean ...?)`` for an unknown label, or '' (a label that differs only
        in case comes first: Polly's letters are case-sensitive)."""
        same = [key for key in self.labels if key.lower() == label.lower()]
        if same:
            return " (did you mean " + ", ".join(f"'{key}'" for key in same) + "?)"
        return close_matches(label, self.labels)


@cache
def load_shape_map(name: str) -> ShapeMap:
    """The shape set ``visemes/maps/<name>.yaml``, checked against the phoneme table."""
    path, data = _read(name)
    table = load_table()
    labels = {str(label): check_token(path, f"labels.{label}", token, table)
              for label, token in _table_of(path, data, "labels").items()}
    from_poses = {}
    if "from_poses" in data:
        poses = pose_names(table)
        given = _table_of(path, data, "from_poses")
        for pose, label in given.items():
            if pose not in poses:
                raise VisemeError(f"{path}: from_poses.{pose}: unknown pose{close_matches(pose, poses)}")
            if str(label) not in labels:
                raise VisemeError(f"{path}: from_poses.{pose}: label {label!r} is not one of "
                                  "the set's labels")
            from_poses[pose] = str(label)
        missing = [p for p in poses if p not in from_poses]
        if missing:
            raise VisemeError(f"{path}: from_poses: no label for {', '.join(missing)}")
    return ShapeMap(str(data.get("name", name)), path, bool(data.get("case_sensitive", True)),
                    labels, from_poses)


# -- IPA ---------------------------------------------------------------------------------

#: Modifier letters of secondary articulation that do not change the lips' pose.
_MODIFIERS = set("ʰʲʷˠˤ̚ːˑˈˌ")


def normalise_ipa(label: str, keep=frozenset()) -> str:
    """An IPA label without length, stress, diacritics and secondary-articulation letters
    (``tʰ`` -> ``t``, ``t͡ʃ`` -> ``tʃ``, ``iː`` -> ``i``, ``ẽ`` -> ``e``). Characters in
    ``keep`` stay whole even when Unicode decomposes them (``ç`` is no ``c`` with a
    diacritic to a phonetician)."""
    kept = []
    for char in unicodedata.normalize("NFC", label.strip()):
        if unicodedata.combining(char) or char in _MODIFIERS:
            continue
        if char not in keep:
            char = unicodedata.normalize("NFD", char)[0]
        kept.append(char)
    return "".join(kept)


@dataclass(frozen=True)
class IpaMap:
    """IPA symbol -> ARPAbet symbol (``visemes/maps/ipa.yaml``)."""

    path: Path
    symbols: dict

    @property
    def characters(self) -> frozenset:
        """Every character the symbols use."""
        return frozenset("".join(self.symbols))

    def phonemes(self, label: str) -> list | None:
        """The ARPAbet symbols of an IPA label (a diphthong or affricate is one symbol;
        a label of several sounds gives several), or None if a piece is unknown."""
        text = normalise_ipa(label, self.characters)
        if not text:
            return None
        if text in self.symbols:
            return [self.symbols[text]]
        longest = max(len(s) for s in self.symbols)
        found, position = [], 0
        while position < len(text):
            for size in range(min(longest, len(text) - position), 0, -1):
                piece = text[position:position + size]
                if piece in self.symbols:
                    found.append(self.symbols[piece])
                    position += size
                    break
            else:
                return None
        return found


@cache
def load_ipa_map() -> IpaMap:
    path, data = _read("ipa")
    table = load_table()
    symbols = {}
    for symbol, arpabet in _table_of(path, data, "symbols").items():
        check_token(path, f"symbols.{symbol}", arpabet, table)
        symbols[unicodedata.normalize("NFC", str(symbol))] = arpabet
    return IpaMap(path, symbols)


# -- ARKit -------------------------------------------------------------------------------


@dataclass(frozen=True)
class ArkitMap:
    """ARKit coefficients per pose (``visemes/maps/arkit.yaml``).

    names : the coefficients some pose uses, and the jaw's, in Apple's order.
    poses : pose -> {coefficient: value in [0, 1]}.
    jaw : the coefficient the face's jaw gives (the map's ``jaw``: its angle over the
        widest viseme's, lipscript.interchange.curves), which no pose sets; or None.
    """

    path: Path
    names: tuple
    poses: dict
    jaw: str | None = None

    def matrix(self, pose_order):
        """(J, K) the coefficients of each pose in ``pose_order`` (0 for a pose the map
        does not list, e.g. a lip-contact column), K = ``len(names)``."""
        import numpy as np

        matrix = np.zeros((len(pose_order), len(self.names)))
        column = {name: k for k, name in enumerate(self.names)}
        for j, pose in enumerate(pose_order):
            for name, value in self.poses.get(pose, {}).items():
                matrix[j, column[name]] = value
        return matrix


@cache
def load_arkit_map() -> ArkitMap:
    path, data = _read("arkit")
    table = load_table()
    known = data.get("names")
    if not isinstance(known, list) or not all(isinstance(n, str) for n in known):
        raise VisemeError(f"{path}: names: must be a list of ARKit coefficient names")
    poses = pose_names(table)
    given = _table_of(path, data, "poses")
    jaw = data.get("jaw")
    if jaw is not None and jaw not in known:
        raise VisemeError(f"{path}: jaw: {jaw!r} is not an ARKit coefficient"
                          f"{close_matches(str(jaw), known)}")
    values = {}
    for pose, coefficients in given.items():
        if pose not in poses:
            raise VisemeError(f"{path}: poses.{pose}: unknown pose{close_matches(pose, poses)}")
        coefficients = coefficients or {}
        if not isinstance(coefficients, dict):
            raise VisemeError(f"{path}: poses.{pose}: must map coefficient names to values")
        for name, value in coefficients.items():
            if name not in known:
                raise VisemeError(f"{path}: poses.{pose}.{name}: not an ARKit coefficient"
                                  f"{close_matches(name, known)}")
            if name == jaw:
                raise VisemeError(f"{path}: poses.{pose}.{name}: the face's jaw gives "
                                  f"{name} (jaw: {name}); a pose does not set it")
            if isinstance(value, bool) or not isinstance(value, (int, float)) \
                    or not 0 <= value <= 1:
                raise VisemeError(f"{path}: poses.{pose}.{name}: must be a number from 0 to 1, "
                                  f"found {value!r}")
        values[pose] = {name: float(v) for name, v in coefficients.items()}
    missing = [p for p in poses if p not in values]
    if missing:
        raise VisemeError(f"{path}: poses: no entry for {', '.join(missing)}")
    used = {name for coefficients in values.values() for name in coefficients} | {jaw}
    return ArkitMap(path, tuple(n for n in known if n in used), values, jaw)
