"""Where a word's pronunciations come from (``lipc lexicon``): each one with its source."""

from __future__ import annotations

from dataclasses import dataclass

from .arpabet import phones_text
from .lexicon import Lexicon
from .lts import INSTALL_HINT, GuessError, letter_to_sound
from .numbers import NumberError, abbreviation_words, number_words, symbol_words


@dataclass(frozen=True)
class Entry:
    """One pronunciation of a word: ``variant`` (1-based), ``phonemes`` (ARPAbet text),
    ``source`` (``@pron``, ``user lexicon``, ``dictionary``, ``guessed``, ``number``,
    ``abbreviation``), ``origin`` (file:line, the guesser, the words spoken) or None."""

    word: str
    variant: int
    phonemes: str
    source: str
    origin: str | None

    def to_json(self) -> dict:
        return {"word": self.word, "variant": self.variant, "phonemes": self.phonemes,
                "source": self.source, "origin": self.origin}


class UnknownWord(Exception):
    """No source has the word; the message says what to do."""


def explain(word: str, lexicon: Lexicon, guesser="default", lang: str | None = None
            ) -> list[Entry]:
    """Every pronunciation of ``word`` from the first source that has one; a number or an
    abbreviation is spelled out first. With ``lang`` (not English) a word the lexicon's
    ``@pron`` entries lack is espeak-ng's letter to sound for that language.
    :class:`UnknownWord` when there is none."""
    from .ipa import is_english

    if lang is not None and not is_english(lang):
        pinned = lexicon.prons.get(word.lower())
        if pinned is not None:
            return [Entry(word, 1, pinned.text, pinned.source, pinned.origin)]
        return [_foreign(word, lang, guesser)]
    try:
        spoken = number_words(word)
    except NumberError as error:
        raise UnknownWord(str(error)) from None
    kind = "number"
    if spoken is None:
        spoken, kind = abbreviation_words(word) or symbol_words(word), "abbreviation"
    if spoken is not None:
        phones = []
        for part in spoken:
            found = lexicon.variants(part)
            if not found:
                raise UnknownWord(f"'{word}' is spoken '{' '.join(spoken)}', but '{part}' has "
                                  "no pronunciation")
            phones.extend(found[0].phones)
        return [Entry(word, 1, phones_text(phones), kind, " ".join(spoken))]
    found = lexicon.variants(word)
    if found:
        return [Entry(word, index, p.text, p.source, p.origin)
                for index, p in enumerate(found, 1)]
    guesser = letter_to_sound() if guesser == "default" else guesser
    if guesser is None:
        near = lexicon.dictionary.near(word)
        also = f"; did you mean {', '.join(near)}?" if near else ""
        raise UnknownWord(f"'{word}' is not in the pronouncing dictionary{also} (to guess it: "
                          f"{INSTALL_HINT})")
    try:
        phones = guesser.guess(word)
    except GuessError as error:
        raise UnknownWord(f"cannot pronounce '{word}': {error}") from None
    return [Entry(word, 1, phones_text(phones), "guessed", guesser.name)]


def _foreign(word: str, lang: str, guesser) -> Entry:
    """espeak-ng's letter to sound for ``word`` in ``lang``, as script phones."""
    from .ipa import IpaError, phones_from_espeak, unreadable

    found = unreadable(word, lang)
    if found is not None:
        also = f" (--lang {found.reader} reads it)" if found.reader else ""
        raise UnknownWord(f"'{found.word}' is written in {found.writing}, which {lang} cannot "
                          f"read{also}")
    guesser = letter_to_sound() if guesser == "default" else guesser
    if guesser is None or not hasattr(guesser, "ipa"):
        raise UnknownWord(f"'{word}': --lang {lang} needs espeak-ng ({INSTALL_HINT})")
    try:
        phones = phones_from_espeak(guesser.ipa(word, voice=lang), lang)
    except (GuessError, IpaError) as error:
        raise UnknownWord(f"'{word}': {error}") from None
    return Entry(word, 1, phones_text(phones), "espeak-ng", f"{lang} letter to sound")
