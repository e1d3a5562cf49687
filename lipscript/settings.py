"""One settings value for a run: every rendering and motion option resolved once.

Every command and the Python API resolve their options in one place,
:meth:`Settings.resolve`: the caller's value (a command-line option, a keyword argument,
a batch row's cell), else the script's ``@`` directive, else the default of
:mod:`lipscript.options`. Each field has one validator (:data:`_CHECKS`), so ``--fps 29.97``,
``@fps 29.97``, a manifest's ``fps: 29.97`` and ``fps=29.97`` in Python give the same
Fraction, within the same bound. No stage after the resolution reads a directive again:
the planner gets ``fps``, the motion ``interpolation``, ``blink``, ``head``, ``gaze`` and ``brows``, the renderer ``size``,
``view``, ``background`` and ``quality``, the encoder ``crf``.

Like :mod:`lipscript.options` this module loads only the standard library (the base
layer): a Script is read by its ``directives`` and ``filename`` attributes.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from fractions import Fraction
from pathlib import Path

from .errors import LipscriptError
from .options import (BLINKS, BROWS, DEFAULT_BACKGROUND, DEFAULT_BLINK, DEFAULT_BROWS,
                      DEFAULT_GAZE, DEFAULT_HEAD, DEFAULT_INTERPOLATION, GAZES, HEADS,
                      DEFAULT_RENDER_QUALITY, DEFAULT_SIZE, DEFAULT_VIEW, INTERPOLATIONS,
                      RENDER_QUALITIES, SOLVE_METHODS, check_crf, check_fps, check_size,
                      check_view, parse_color, parse_size)

__all__ = ["Settings", "OVERRIDES"]


def _choice(what, choices):
    def check(value):
        if value not in choices:
            raise LipscriptError(f"unknown {what} {value!r}; use one of {', '.join(choices)}")
        return value

    return check


def _size(value) -> tuple:
    return parse_size(value) if isinstance(value, str) else check_size(value)


def _background(value) -> tuple:
    return parse_color(value)


def _path_or_object(value):
    # A face may be a path or a Face object already loaded (a batch worker keeps one).
    return Path(value) if isinstance(value, str) else value


def _audio(value):
    return False if value is False else Path(value)


def _flag(value) -> bool:
    return bool(value)


#: field -> its one validator (value as a caller gives it -> the field's typed value).
_CHECKS = {
    "size": _size,
    "view": check_view,
    "fps": check_fps,
    "quality": _choice("render quality", RENDER_QUALITIES),
    "crf": check_crf,
    "interpolation": _choice("interpolation", INTERPOLATIONS),
    "method": _choice("solve method", SOLVE_METHODS),
    "face": _path_or_object,
    "background": _background,
    "audio": _audio,
    "blink": _choice("blink setting", BLINKS),
    "head": _choice("head setting", HEADS),
    "gaze": _choice("gaze setting", GAZES),
    "brows": _choice("brows setting", BROWS),
    "quiet": _flag,
}

#: The keyword names :meth:`Settings.resolve` takes (the Python API's own names).
OVERRIDES = tuple(_CHECKS)


@dataclass(frozen=True)
class Settings:
    """The options of one compile, frame, measure, export or batch job, resolved.

    ``size`` (width, height) pixels; ``view`` a camera view; ``fps`` a fixed frame rate
    (an exact Fraction, frames per second) or None for the script's exact GCD period;
    ``quality`` the renderer's anti-aliasing preset (``draft``, ``normal``, ``best``);
    ``crf`` the encoder's constant rate factor (None: the format's default);
    ``interpolation`` the motion model; ``method`` the visemes' solve method (None: each
    viseme file's); ``face`` a mesh path or a Face object (None: the built-in face);
    ``background`` (r, g, b) floats in [0, 1]; ``audio`` the sound file (None: none);
    ``blink`` ``on`` or ``off``; ``head`` ``natural`` or ``still``, ``gaze`` ``camera`` or
    ``still``, ``brows`` ``on`` or ``off`` (the rigid channels and the brows, docs/motion.md
    "Head, brows and gaze"); ``quiet`` no progress bar and no notes.
    """

    size: tuple = DEFAULT_SIZE
    view: str = DEFAULT_VIEW
    fps: Fraction | None = None
    quality: str = DEFAULT_RENDER_QUALITY
    crf: int | None = None
    interpolation: str = DEFAULT_INTERPOLATION
    method: str | None = None
    face: object = None
    background: tuple = parse_color(DEFAULT_BACKGROUND)
    audio: Path | None = None
    blink: str = DEFAULT_BLINK
    head: str = DEFAULT_HEAD
    gaze: str = DEFAULT_GAZE
    brows: str = DEFAULT_BROWS
    quiet: bool = False

    @classmethod
    def resolve(cls, script=None, **overrides) -> "Settings":
        """The settings of ``script`` (its directives; None: the defaults alone) under
        ``overrides`` (keyword arguments named as the fields; None leaves a field to the
        script, then the default). ``audio=False`` leaves out the script's ``@audio``.
        A value out of bounds raises LipscriptError (a directive's own error, with its
        position, is the parser's)."""
        unknown = sorted(set(overrides) - set(_CHECKS))
        if unknown:
            raise TypeError(f"Settings.resolve() got unknown options: {', '.join(unknown)}")
        chosen = {**_from_script(script),
                  **{name: value for name, value in overrides.items() if value is not None}}
        values = {name: _CHECKS[name](value) for name, value in chosen.items()}
        if values.get("audio") is False:
            values["audio"] = None
        return cls(**values)

    def updated(self, **overrides) -> "Settings":
        """These settings with ``overrides`` (None: unchanged) checked and put in."""
        given = {name: value for name, value in overrides.items() if value is not None}
        unknown = sorted(set(given) - set(_CHECKS))
        if unknown:
            raise TypeError(f"Settings.updated() got unknown options: {', '.join(unknown)}")
        values = {name: _CHECKS[name](value) for name, value in given.items()}
        if values.get("audio") is False:
            values["audio"] = None
        return replace(self, **values)

    def to_json(self) -> dict:
        """The settings as JSON values (the face and audio as paths, or null)."""
        out = {}
        for item in fields(self):
            value = getattr(self, item.name)
            if isinstance(value, Fraction):
                value = str(value)
            elif isinstance(value, tuple):
                value = list(value)
            elif isinstance(value, Path):
                value = str(value)
            elif item.name == "face" and value is not None:
                value = str(getattr(value, "name", value))
            out[item.name] = value
        return out


def _from_script(script) -> dict:
    """The fields a script's directives set: paths (``@face``, ``@audio``) made relative
    to the script's folder, the rest as written (the parser checked them)."""
    if script is None:
        return {}
    directives = script.directives
    folder = Path(getattr(script, "filename", "") or ".").parent
    found = {"size": directives.size, "view": directives.view, "fps": directives.fps,
             "interpolation": directives.interp, "blink": getattr(directives, "blink", None)}
    for name in ("head", "gaze", "brows"):
        found[name] = getattr(directives, name, None)
    if directives.face:
        found["face"] = folder / directives.face
    if getattr(directives, "audio", None):
        found["audio"] = folder / directives.audio
    return {name: value for name, value in found.items() if value is not None}
