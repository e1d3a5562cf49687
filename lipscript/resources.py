"""Locate the data that ships with lipscript: the grammar, the viseme library, the shaders.

In an installed wheel, the repository's top-level ``grammar/`` and ``visemes/`` folders are
the packages ``lipscript.grammar`` and ``lipscript.visemes``; in a source checkout they are
plain folders beside the ``lipscript`` package. Both layouts resolve to a real directory.
"""

from __future__ import annotations

import importlib.util
from functools import cache
from pathlib import Path

_SOURCE_ROOT = Path(__file__).resolve().parent.parent


@cache
def _data_dir(name: str) -> Path:
    spec = importlib.util.find_spec(f"lipscript.{name}")
    if spec is not None and spec.submodule_search_locations:
        for location in spec.submodule_search_locations:
            if Path(location).is_dir():
                return Path(location)
    fallback = _SOURCE_ROOT / name
    if fallback.is_dir():
        return fallback
    raise FileNotFoundError(f"lipscript's {name}/ data folder is missing from this installation")


def grammar_dir() -> Path:
    """The folder holding ``lipscript.lark``."""
    return _data_dir("grammar")


def visemes_dir() -> Path:
    """The folder holding the built-in viseme YAML files and ``phonemes.yaml``."""
    return _data_dir("visemes")
