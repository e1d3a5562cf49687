"""Moved to :mod:`lipscript.progress` (kept for an importer not yet updated)."""

from ..progress import progress

__all__ = ["progress"]
