"""The checked syntax tree of a script: frozen dataclasses carrying their source spans."""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import Union

from ..diagnostics import Span
from .phonemes import Phoneme


@dataclass(frozen=True)
class PoseToken:
    """One pose token, e.g. ``u~(0.2)``, ``p.start``, ``_(300ms)``.

    ``text`` is the token as written; ``symbol`` the phoneme symbol as written and
    ``phoneme`` its table entry; ``transition`` is true for ``X~`` (a keyframe between the
    previous keyframe and X); ``state`` is ``"start"``, ``"end"`` or None; ``duration`` the
    written duration in seconds (None: the default applies); ``word`` the word the pose
    belongs to, as written (a phone of a quoted word, or given by an importer or an
    aligner), None for a phoneme written by hand or a pause. A quoted word's phones carry
    the word's span.
    """

    text: str
    symbol: str
    phoneme: Phoneme
    transition: bool
    state: str | None
    duration: Fraction | None
    span: Span
    word: str | None = None

    @property
    def is_bare_plosive(self) -> bool:
        """A plosive written without a state: it expands into its start and end states."""
        return self.phoneme.plosive and self.state is None and not self.transition


@dataclass(frozen=True)
class WordBoundary:
    """A ``|``: marks the end of a word; no effect on timing."""

    span: Span


Token = Union[PoseToken, WordBoundary]


@dataclass(frozen=True)
class Directives:
    """The script's ``@`` directives; None where not given.

    ``fps`` frames per second for fixed-rate sampling; ``default`` the duration (s) of
    every token written without one; ``view`` the camera; ``size`` (width, height) in
    pixels; ``face`` a face mesh path as written (relative to the script's folder);
    ``interp`` the interpolation name as written (the animator validates it); ``rate`` the
    speaking rate of quoted words (a factor, or ``(words_per_minute, "wpm")``); ``lexicons``
    the ``@lexicon`` paths as written; ``prons`` the ``@pron`` entries, (word, phonemes);
    ``audio`` the ``@audio`` sound file as written (relative to the script's folder);
    ``blink`` ``on`` or ``off`` (``@blink``: whether the eyes blink); ``head`` ``natural``
    or ``still``, ``gaze`` ``camera`` or ``still``, ``brows`` ``on`` or ``off`` (``@head``,
    ``@gaze``, ``@brows``: the head's motion, the eyes' aim and the brows' raises);
    ``lang`` the language of quoted words (``@lang fr``: espeak-ng's rules for it; None:
    English, the CMU dictionary).
    """

    fps: Fraction | None = None
    default: Fraction | None = None
    view: str | None = None
    size: tuple[int, int] | None = None
    face: str | None = None
    interp: str | None = None
    rate: object = None
    lexicons: tuple[str, ...] = ()
    prons: tuple[tuple[str, str], ...] = ()
    audio: str | None = None
    blink: str | None = None
    head: str | None = None
    gaze: str | None = None
    brows: str | None = None
    lang: str | None = None


@dataclass(frozen=True)
class Script:
    """A parsed and checked script: ``tokens`` in order (quoted words already expanded
    into their phones' :class:`PoseToken`, each word followed by a :class:`WordBoundary`);
    ``warnings`` the diagnostics that are not errors (a guessed pronunciation).

    An importer builds one directly, e.g. the word "hi" at 0 s for 0.25 s::

        table = load_table()
        tokens = (PoseToken("HH", "HH", table.lookup("HH"), False, None, Fraction(1, 10),
                            span, word="hi"),
                  PoseToken("AY1", "AY1", table.lookup("AY1"), False, None, Fraction(3, 20),
                            span, word="hi"),
                  WordBoundary(span))
        Script(tokens, Directives(fps=Fraction(30)), "hi.TextGrid", source_text)

    or writes script text with quoted words and calls :func:`lipscript.language.parse`.
    """

    tokens: tuple[Token, ...]
    directives: Directives
    filename: str
    source: str
    warnings: tuple = ()

    @property
    def poses(self) -> tuple[PoseToken, ...]:
        """The pose tokens only, in order."""
        return tuple(t for t in self.tokens if isinstance(t, PoseToken))
