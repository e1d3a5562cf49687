"""The lipscript language: parse and check ``.lips`` scripts.

- :func:`parse` (text -> :class:`Script`), :func:`parse_bytes`, :func:`load_script` (a file);
  all raise :class:`~lipscript.errors.ScriptError` carrying every diagnostic in source order.
- :mod:`.phonemes`: the phoneme table; :mod:`.ast`: the script's dataclasses.
- :mod:`.words`: quoted words -> timed phone tokens (through :mod:`lipscript.speech`);
  :mod:`.writer`: a script's tokens as editable text (``lipc text``).
"""

from __future__ import annotations

from .ast import Directives, PoseToken, Script, Token, WordBoundary
from .loader import load_script, parse, parse_bytes, script_inputs
from .phonemes import Phoneme, PhonemeTable, load_table

__all__ = [
    "Directives",
    "Phoneme",
    "PhonemeTable",
    "PoseToken",
    "Script",
    "Token",
    "WordBoundary",
    "load_script",
    "load_table",
    "parse",
    "parse_bytes",
    "script_inputs",
]
