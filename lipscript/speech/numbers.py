"""Numbers, abbreviations and symbols in text -> the words a reader says.

``42`` -> forty two, ``1,000`` -> one thousand, ``3.14`` -> three point one four, ``1st``
-> first, ``1990`` -> nineteen ninety (a four-digit number from 1100 to 1999 or 2010 to
2099 is read as a year), ``$5.50`` -> five dollars fifty, ``50%`` -> fifty percent,
``-3`` -> minus three, ``7:30`` -> seven thirty, ``3/14/2024`` -> March fourteenth twenty
twenty four (US month/day/year); abbreviations and symbols from ``data/abbreviations.yaml``
(``Dr.`` -> doctor, ``&`` -> and).
"""

from __future__ import annotations

import re
from functools import lru_cache
from pathlib import Path

import yaml

from ..errors import LipscriptError

DATA_FILE = Path(__file__).resolve().parent / "data" / "abbreviations.yaml"

_ONES = ("zero one two three four five six seven eight nine ten eleven twelve thirteen "
         "fourteen fifteen sixteen seventeen eighteen nineteen").split()
_TENS = "_ _ twenty thirty forty fifty sixty seventy eighty ninety".split()
_SCALES = ((10**12, "trillion"), (10**9, "billion"), (10**6, "million"), (1000, "thousand"))
_ORDINAL_IRREGULAR = {"one": "first", "two": "second", "three": "third", "five": "fifth",
                      "eight": "eighth", "nine": "ninth", "twelve": "twelfth"}
#: The largest number spelled out.
LARGEST = 10**15 - 1
#: The most decimals read out (each is a word: "three point one four ...").
MAX_DECIMALS = 15

#: A number as written: optional sign or currency, digits (with thousands commas), an
#: optional decimal part, then an optional ordinal suffix or percent sign.
NUMBER = re.compile(
    r"^(?P<sign>[-+])?(?P<currency>[$£€])?"
    r"(?P<integer>[0-9]{1,3}(?:,[0-9]{3})+|[0-9]+)?(?:\.(?P<fraction>[0-9]+))?"
    r"(?P<suffix>st|nd|rd|th|%)?$", re.IGNORECASE)


#: A clock time, ``7:30`` or ``14:05`` (hours 0 to 23, two-digit minutes).
CLOCK = re.compile(r"(?P<hour>[01]?[0-9]|2[0-3]):(?P<minute>[0-5][0-9])")
#: A US date, ``3/14/2024`` or ``12/25/99``: month/day/year.
DATE = re.compile(r"(?P<month>0?[1-9]|1[0-2])/(?P<day>0?[1-9]|[12][0-9]|3[01])/"
                  r"(?P<year>[0-9]{4}|[0-9]{2})")
_MONTHS = ("January February March April May June July August September October November "
           "December").split()
_DAYS_IN_MONTH = (31, 29, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31)


def clock_words(hour: int, minute: int) -> list[str]:
    """7:30 -> seven thirty, 7:05 -> seven oh five, 7:00 -> seven o'clock (as a clock is
    read aloud, not "seven, thirty")."""
    words = integer_words(hour)
    if minute == 0:
        return words + ["o'clock"]
    if minute < 10:
        return words + ["oh", _ONES[minute]]
    return words + integer_words(minute)


def date_words(month: int, day: int, year_text: str) -> list[str]:
    """3/14/2024 -> March fourteenth twenty twenty four (the US order, month/day/year; a
    year as :func:`year_words` reads one, 2000 to 2009 as two thousand...); a day the
    month does not have is a :class:`NumberError`."""
    if day > _DAYS_IN_MONTH[month - 1] or (month == 2 and day == 29 and len(year_text) == 4
                                           and not _leap(int(year_text))):
        raise NumberError(f"'{month}/{day}/{year_text}': {_MONTHS[month - 1]} has no day {day}")
    year = int(year_text)
    if len(year_text) == 2:
        spoken_year = ["oh", _ONES[year]] if year < 10 else integer_words(year)
    elif _is_year(year, year_text) or (year % 100 >= 10 and 1000 <= year < 2000):
        spoken_year = year_words(year)
    else:
        spoken_year = integer_words(year)
    return [_MONTHS[month - 1].lower()] + ordinal_words(day) + spoken_year


def _leap(year: int) -> bool:
    return year % 4 == 0 and (year % 100 != 0 or year % 400 == 0)


class NumberError(LipscriptError):
    """Text that looks like a number but cannot be read as one; the message says why."""


def integer_words(n: int) -> list[str]:
    """``n`` (0 to :data:`LARGEST`) in words: 1234 -> one thousand two hundred thirty four."""
    if n < 0 or n > LARGEST:
        raise NumberError(f"{n} is too large to spell out (the largest is {LARGEST:,})")
    if n < 20:
        return [_ONES[n]]
    if n < 100:
        return [_TENS[n // 10]] + ([_ONES[n % 10]] if n % 10 else [])
    if n < 1000:
        return [_ONES[n // 100], "hundred"] + (integer_words(n % 100) if n % 100 else [])
    for scale, name in _SCALES:
        if n >= scale:
            rest = n % scale
            return integer_words(n // scale) + [name] + (integer_words(rest) if rest else [])
    raise AssertionError(n)


def year_words(n: int) -> list[str]:
    """1990 -> nineteen ninety, 1905 -> nineteen oh five, 1900 -> nineteen hundred,
    2024 -> twenty twenty four."""
    century, rest = divmod(n, 100)
    if rest == 0:
        return integer_words(century) + ["hundred"]
    if rest < 10:
        return integer_words(century) + ["oh", _ONES[rest]]
    return integer_words(century) + integer_words(rest)


def ordinal_words(n: int) -> list[str]:
    """3 -> third, 21 -> twenty first, 100 -> one hundredth."""
    words = integer_words(n)
    last = words[-1]
    if last in _ORDINAL_IRREGULAR:
        words[-1] = _ORDINAL_IRREGULAR[last]
    elif last.endswith("y"):
        words[-1] = last[:-1] + "ieth"
    else:
        words[-1] = last + "th"
    return words


def _is_year(n: int, digits: str) -> bool:
    return len(digits) == 4 and (1100 <= n <= 1999 or 2010 <= n <= 2099)


def number_words(text: str) -> list[str] | None:
    """The words for number text (``42``, ``1,000``, ``3.5``, ``2nd``, ``$5``, ``50%``),
    None when ``text`` is no number at all; :class:`NumberError` when it looks like one
    but is not readable (``1st`` on a decimal, a wrong ordinal suffix, too large)."""
    clock = CLOCK.fullmatch(text)
    if clock:
        return clock_words(int(clock.group("hour")), int(clock.group("minute")))
    date = DATE.fullmatch(text)
    if date:
        return date_words(int(date.group("month")), int(date.group("day")), date.group("year"))
    match = NUMBER.match(text)
    if not match or (match.group("integer") is None and match.group("fraction") is None):
        return None
    integer_text = (match.group("integer") or "").replace(",", "")
    fraction = match.group("fraction")
    # Before int(): a number past LARGEST is not spelled out, and int() of over 4,300
    # digits is a ValueError; decimals are read digit by digit, so they are bounded too.
    shown = text if len(text) <= 24 else text[:12] + "..."
    if len(integer_text.lstrip("0")) > len(str(LARGEST)):
        raise NumberError(f"'{shown}' is too large to spell out (the largest is {LARGEST:,})")
    if fraction is not None and len(fraction) > MAX_DECIMALS:
        raise NumberError(f"'{shown}' has too many decimals to read ({len(fraction):,}; at "
                          f"most {MAX_DECIMALS})")
    suffix = (match.group("suffix") or "").lower()
    currency = match.group("currency")
    value = int(integer_text) if integer_text else 0
    words: list[str] = []
    if match.group("sign") == "-":
        words.append("minus")
    if suffix in ("st", "nd", "rd", "th"):
        if fraction is not None or currency:
            raise NumberError(f"'{text}': an ordinal suffix needs a whole number")
        expected = _ordinal_suffix(value)
        if suffix != expected:
            raise NumberError(f"'{text}': the ordinal of {value} is written {value}{expected}")
        return words + ordinal_words(value)
    if currency:
        unit = {"$": ("dollar", "dollars", "cents"), "£": ("pound", "pounds", "pence"),
                "€": ("euro", "euros", "cents")}[currency]
        words += integer_words(value) + [unit[0] if value == 1 else unit[1]]
        if fraction is not None and len(fraction) == 2 and int(fraction):
            words += integer_words(int(fraction))
        elif fraction is not None and int(fraction):
            raise NumberError(f"'{text}': an amount of money has two decimals")
        return words + (["percent"] if suffix == "%" else [])
    if fraction is None and "," not in (match.group("integer") or "") and \
            _is_year(value, integer_text) and not words and suffix != "%":
        return year_words(value)
    words += integer_words(value)
    if fraction is not None:
        words.append("point")
        words += [_ONES[int(d)] for d in fraction]
    if suffix == "%":
        words.append("percent")
    return words


def _ordinal_suffix(n: int) -> str:
    if n % 100 in (11, 12, 13):
        return "th"
    return {1: "st", 2: "nd", 3: "rd"}.get(n % 10, "th")


@lru_cache(maxsize=1)
def _table() -> dict:
    try:
        data = yaml.safe_load(DATA_FILE.read_text(encoding="utf-8"))
    except (OSError, yaml.YAMLError) as error:
        raise LipscriptError(f"{DATA_FILE}: error: cannot read the abbreviations: {error}")
    for key in ("abbreviations", "symbols"):
        if not isinstance(data, dict) or not isinstance(data.get(key), dict):
            raise LipscriptError(f"{DATA_FILE}: error: {key}: a mapping of text to words is "
                                 "needed")
        for name, words in data[key].items():
            if not isinstance(words, str) or not words.split():
                raise LipscriptError(f"{DATA_FILE}: error: {key}.{name}: the words spoken are "
                                     "needed")
    return {key: {str(name).lower(): words.split() for name, words in data[key].items()}
            for key in ("abbreviations", "symbols")}


def abbreviation_words(text: str) -> list[str] | None:
    """The words of an abbreviation (``Dr.`` -> doctor), or None."""
    return _table()["abbreviations"].get(text.lower())


def symbol_words(text: str) -> list[str] | None:
    """The words of a symbol standing alone (``&`` -> and), or None."""
    return _table()["symbols"].get(text)


def abbreviations() -> tuple[str, ...]:
    """Every abbreviation spelled out (lower case, with its period)."""
    return tuple(_table()["abbreviations"])


def symbols() -> tuple[str, ...]:
    return tuple(_table()["symbols"])
