"""Duration text -> exact seconds: ``0.3``, ``0.3s``, ``300ms`` (never via floats)."""

from __future__ import annotations

import re
from fractions import Fraction

from ..errors import LipscriptError
from ..options import MAX_NUMBER_TEXT as OPTION_NUMBER_TEXT

_DURATION = re.compile(r"^(?P<number>[0-9]+(?:\.[0-9]+)?|\.[0-9]+)\s*(?P<unit>ms|s)?$", re.I)
_NEGATIVE = re.compile(r"^-\s*([0-9]+(?:\.[0-9]+)?|\.[0-9]+)\s*(ms|s)?$", re.I)

#: The longest duration a script may give (one pose, string or word, or ``@default``):
#: a day, seconds, the longest a whole script may last (:data:`lipscript.timeline.MAX_DURATION`).
#: Longer is surely a typo, and would make a timeline of billions of frames (or overflow a
#: float).
MAX_DURATION = Fraction(24 * 3600)
#: The longest number a duration may be written with, characters
#: (:data:`lipscript.options.MAX_NUMBER_TEXT`): digits past it are a mistake, and
#: ``int()`` refuses over 4,300 of them anyway.
MAX_NUMBER_TEXT = OPTION_NUMBER_TEXT

DURATION_HINT = (
    "a duration is a positive number of seconds, (0.3), or of milliseconds, (300ms)"
)


class DurationError(LipscriptError):
    """Duration text that is not a positive duration; the message says why."""


def parse_duration(text: str) -> Fraction:
    """Seconds, exactly, for duration text without parentheses (``"0.3"``, ``"300ms"``).

    Raises :class:`DurationError` for empty, unreadable, zero or negative durations, and
    for one over :data:`MAX_DURATION` or written with more than :data:`MAX_NUMBER_TEXT`
    characters (checked before the number is converted, so a 5,000-digit or exponent-laden
    number costs nothing).
    """
    stripped = text.strip()
    if not stripped:
        raise DurationError("empty duration")
    if len(stripped) > MAX_NUMBER_TEXT:
        shown = stripped[:12] + "..."
        raise DurationError(f"the duration '{shown}' is too long a number ({len(stripped):,} "
                            f"characters; at most {MAX_NUMBER_TEXT})")
    match = _DURATION.match(stripped)
    if match is None:
        if _NEGATIVE.match(stripped):
            raise DurationError(f"negative duration '{stripped}'")
        raise DurationError(f"cannot read the duration '{stripped}'")
    seconds = Fraction(match.group("number"))
    if (match.group("unit") or "s").lower() == "ms":
        seconds /= 1000
    if seconds == 0:
        raise DurationError(f"zero duration '{stripped}'")
    if seconds > MAX_DURATION:
        raise DurationError(f"the duration '{stripped}' is over the limit of "
                            f"{MAX_DURATION} s (24 h)")
    return seconds


def decimal_text(value: Fraction) -> str:
    """``value`` as a plain decimal when it has a finite one (``Fraction(3, 40)`` ->
    ``0.075``), else as ``p/q``."""
    denominator = value.denominator
    digits = 0
    while denominator % 10 == 0 or denominator % 2 == 0 or denominator % 5 == 0:
        if denominator % 10 == 0:
            denominator //= 10
        elif denominator % 2 == 0:
            denominator //= 2
        else:
            denominator //= 5
        digits += 1
    if denominator != 1:
        return f"{value.numerator}/{value.denominator}"
    scaled = value * 10**digits
    sign = "-" if scaled < 0 else ""
    integer = str(abs(scaled.numerator))
    if digits == 0:
        return sign + integer
    integer = integer.rjust(digits + 1, "0")
    text = f"{integer[:-digits]}.{integer[-digits:]}".rstrip("0").rstrip(".")
    return sign + text
