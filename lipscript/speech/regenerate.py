"""Rebuild the shipped dictionary, ``data/cmudict.gz``, from a CMU Pronouncing Dictionary
text: ``python -m lipscript.speech.regenerate SOURCE [--note TEXT]``.

A development step, run when the dictionary is updated. SOURCE is either the dictionary in
its own format (``cmudict.dict`` of the cmusphinx/cmudict repository: ``word PH PH ...``,
variants as ``word(2)``, ``#`` comments) or the same data as a JavaScript object (the
``index.js`` of the npm package ``cmu-pronouncing-dictionary``: ``"word": "PH PH ..."``).
The copy shipped was built from ``cmu-pronouncing-dictionary`` 3.0.0 (ISC; its data is the
cmusphinx dictionary, BSD-2-Clause, see ``data/cmudict-LICENSE.txt``). The pocketsphinx
wheel's ``cmudict-en-us.dict`` is the same word list but without stress digits, which the
duration model needs.

The compact form (read by :mod:`lipscript.speech.lexicon`): a gzip stream of one header
line and then one line per word, ``word<TAB>PRON<TAB>PRON...``, the word lower case, the
pronunciations in the dictionary's variant order, the lines sorted by the bytes of
``word<TAB>`` so that a lookup is a binary search over the bytes, with no index to build.
"""

from __future__ import annotations

import argparse
import gzip
import re
import sys
from pathlib import Path

from .arpabet import parse_phones, phones_text

#: The shipped dictionary.
DATA_FILE = Path(__file__).resolve().parent / "data" / "cmudict.gz"

_JS_ENTRY = re.compile(r'^\s*"(?P<word>[^"]+)":\s*"(?P<pron>[^"]*)",?\s*$')
_VARIANT = re.compile(r"^(?P<word>.+?)\((?P<index>[0-9]+)\)$")


def read_entries(path: Path) -> dict[str, list[tuple[int, str]]]:
    """word -> [(variant index, pronunciation text)] from either source format."""
    entries: dict[str, list[tuple[int, str]]] = {}
    for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
        match = _JS_ENTRY.match(line)
        if match:
            word, pron = match.group("word"), match.group("pron")
        elif path.suffix == ".js" or not line.strip() or line.startswith((";;;", "#")):
            continue
        else:
            word, _, pron = line.strip().partition(" ")
        pron = pron.partition("#")[0].split()
        if not pron:
            continue
        try:
            phones = parse_phones(pron, default_stress=None)
        except ValueError as error:
            raise SystemExit(f"{path}:{number}: {error}") from None
        variant = _VARIANT.match(word)
        index = 1
        if variant:
            word, index = variant.group("word"), int(variant.group("index"))
        entries.setdefault(word.lower(), []).append((index, phones_text(phones)))
    return entries


def build(entries: dict[str, list[tuple[int, str]]], note: str) -> bytes:
    """The compact form's bytes (before compression)."""
    lines = [f"# {note}\n".encode("utf-8")]
    for word in sorted(entries, key=lambda w: w.encode("utf-8") + b"\t"):
        if "\t" in word or "\n" in word:
            continue
        prons = [pron for _, pron in sorted(entries[word])]
        lines.append("\t".join([word, *prons]).encode("utf-8") + b"\n")
    return b"".join(lines)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("source", type=Path)
    parser.add_argument("--note", default="CMU Pronouncing Dictionary (cmusphinx), "
                        "BSD-2-Clause; from cmu-pronouncing-dictionary 3.0.0")
    parser.add_argument("-o", "--output", type=Path, default=DATA_FILE)
    args = parser.parse_args(argv)
    entries = read_entries(args.source)
    data = build(entries, args.note)
    # mtime=0: the same source gives the same bytes.
    args.output.write_bytes(gzip.compress(data, compresslevel=9, mtime=0))
    print(f"{args.output}: {len(entries)} words, {len(data)} bytes, "
          f"{args.output.stat().st_size} compressed", file=sys.stderr)


if __name__ == "__main__":
    main()
