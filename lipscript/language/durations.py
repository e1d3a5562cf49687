"""Duration text -> exact seconds: ``0.3``, ``0.3s``, ``300ms`` (never via floats)."""

from __future__ import annotations

import re
from fractions import Fraction

from ..errors import LipscriptError

_DURATION = re.compile(r"^(?P<number>[0-9]+(?:\.[0-9]+)?|\.[0-9]+)\s*(?P<unit>ms|s)?$", re.I)
_NEGATIVE = re.compile(r"^-\s*([0-9]+(?:\.[0-9]+)?|\.[0-9]+)\s*(ms|s)?$", re.I)

DURATION_HINT = (
    "a duration is a positive number of seconds, (0.3), or of milliseconds, (300ms)"
)


class DurationError(LipscriptError):
    """Duration text that is not a positive duration; the message says why."""


def parse_duration(text: str) -> Fraction:
    """Seconds, exactly, for duration text without parentheses (``"0.3"``, ``"300ms"``).

    Raises :class:`DurationError` for empty, unreadable, zero or negative durations.
    """
    stripped = text.strip()
    if not stripped:
        raise DurationError("empty duration")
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
