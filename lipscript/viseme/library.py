"""The viseme library: one file ``visemes/<class>.yaml`` per class of the phoneme table.

The phoneme table (``visemes/phonemes.yaml``, :mod:`lipscript.language.phonemes`) is the
source of truth for which phoneme uses which class; the viseme files' ``phonemes`` lists are
informational and must agree with it. A plosive's class has ``start`` and ``end`` states.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path

from ..diagnostics import close_matches
from ..errors import VisemeError
from .format import load_viseme

#: The rest class: the ``_`` token, no constraints, the undeformed face.
REST_CLASS = "sil"
#: The YAML files of a library folder that are not viseme files: the phoneme table and the
#: speech model's parameters (:mod:`lipscript.motion.speech`).
NOT_VISEME_FILES = ("phonemes.yaml", "coarticulation.yaml")


@dataclass(frozen=True)
class Library:
    """All viseme files of one folder, checked against the phoneme table.

    ``visemes`` maps class name -> :class:`Viseme` in the table's class order; ``table`` is
    the :class:`~lipscript.language.phonemes.PhonemeTable`; ``digest`` a SHA-256 over every
    file's bytes (viseme files and table), for the solve cache.
    """

    directory: Path
    visemes: dict
    table: object
    digest: str

    def pose_keys(self) -> list:
        """Every solvable pose as (class, state or None), in class order: each viseme's
        base shape, then its states."""
        keys = []
        for name, viseme in self.visemes.items():
            keys.append((name, None))
            keys.extend((name, state) for state in viseme.states)
        return keys

    def resolve(self, name: str, state=None):
        """(Viseme, state) for a class name or any phoneme symbol of the table, with an
        optional state (``"p"``, ``"PP"``, ``"AA1"``, ``"p.start"``).

        Raises VisemeError with close matches for an unknown name or state.
        """
        if state is None and "." in name:
            name, state = name.split(".", 1)
        viseme = self.visemes.get(name)
        if viseme is None:
            phoneme = self.table.get(name)
            if phoneme is None:
                candidates = list(self.visemes) + list(self.table.symbols())
                raise VisemeError(f"unknown viseme or phoneme '{name}'"
                                  f"{close_matches(name, candidates)}")
            viseme = self.visemes[phoneme.viseme]
        if state is not None and state not in viseme.states:
            available = ", ".join(viseme.states) if viseme.states else "none"
            raise VisemeError(f"viseme '{viseme.name}' has no state '{state}' "
                              f"(its states: {available})")
        return viseme, state


def load_library(directory=None, table=None) -> Library:
    """Load and cross-check the viseme files of ``directory`` (default: the built-in library).

    ``table`` defaults to the directory's ``phonemes.yaml``. Raises VisemeError naming both
    files when the table uses a class that has no file, a file's class is used by no phoneme,
    a file lists a phoneme the table maps elsewhere (or does not know, or twice), or a
    plosive's class lacks its ``start`` / ``end`` states.
    """
    from ..language.phonemes import load_table
    from ..resources import visemes_dir

    directory = Path(directory) if directory is not None else visemes_dir()
    if table is None:
        table = load_table(directory / "phonemes.yaml")
    table_path = Path(table.path) if table.path is not None else directory / "phonemes.yaml"
    files = {path.stem: path for path in sorted(directory.glob("*.yaml"))
             if path.name not in NOT_VISEME_FILES}
    classes = table.viseme_classes()
    for name in classes:
        if name not in files:
            raise VisemeError(f"{table_path}: viseme class '{name}' has no file "
                              f"{directory / (name + '.yaml')}")
    used = {p.viseme for p in table.phonemes()} | {REST_CLASS}
    for name, path in files.items():
        if name not in classes or name not in used:
            raise VisemeError(f"{path}: viseme class '{name}' is not used by any phoneme of "
                              f"{table_path}{close_matches(name, classes)}")

    visemes = {name: load_viseme(files[name]) for name in classes}
    _check_phoneme_lists(visemes, table, table_path)
    _check_states(visemes, table, table_path)

    digest = hashlib.sha256()
    for name in classes:
        digest.update(f"{name}\0{visemes[name].digest}\0".encode())
    try:
        digest.update(table_path.read_bytes())
    except OSError:
        digest.update(repr(table.symbols()).encode())
    return Library(directory, visemes, table, digest.hexdigest())


def _check_phoneme_lists(visemes: dict, table, table_path: Path):
    """Each listed phoneme must be in the table and mapped to this file's class (so no
    phoneme can be claimed by two files), and listed once (symbols ignore case)."""
    for name, viseme in visemes.items():
        listed = {}
        for index, symbol in enumerate(viseme.phonemes):
            key = f"{viseme.path}: phonemes[{index}]"
            phoneme = table.get(symbol)
            if phoneme is None:
                raise VisemeError(f"{key}: phoneme '{symbol}' is not in {table_path}"
                                  f"{close_matches(symbol, table.symbols())}")
            if phoneme.viseme != name:
                raise VisemeError(f"{key}: phoneme '{symbol}' is listed here, but {table_path} "
                                  f"maps it to viseme class '{phoneme.viseme}'")
            if phoneme.symbol in listed:
                raise VisemeError(f"{key}: phoneme '{symbol}' is listed twice "
                                  f"(as '{listed[phoneme.symbol]}' too)")
            listed[phoneme.symbol] = symbol


def _check_states(visemes: dict, table, table_path: Path):
    plosive_classes = {}
    for phoneme in table.phonemes():
        if phoneme.plosive:
            plosive_classes.setdefault(phoneme.viseme, phoneme.symbol)
    for name, viseme in visemes.items():
        if name in plosive_classes:
            missing = [s for s in ("start", "end") if s not in viseme.states]
            if missing:
                raise VisemeError(
                    f"{viseme.path}: states: the plosive '{plosive_classes[name]}' of "
                    f"{table_path} uses this class, so it needs the state(s) "
                    + ", ".join(f"'{s}'" for s in missing)
                )
        elif viseme.states:
            raise VisemeError(
                f"{viseme.path}: states: no plosive of {table_path} uses this class, so its "
                f"states ({', '.join(viseme.states)}) could never be used; remove them"
            )
