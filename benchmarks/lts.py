"""How well the letter-to-sound fallback guesses: espeak-ng's guesses for dictionary words
it was not given, against the CMU Pronouncing Dictionary.

    python benchmarks/lts.py [--every N] [--set held-out|tuning] [--show K]

The words are those of the shipped dictionary (letters and apostrophes only) whose CRC-32
is 1 modulo N (the held-out set, N = 10 by default: about 12,400 words); the IPA -> ARPAbet
table was tuned on those whose CRC-32 is 0 modulo 50 (``--set tuning``), a disjoint set
for any N dividing 50. A guess is scored against the dictionary variant it is closest to. Printed: the
phoneme error rate (Levenshtein edits over reference phones, stress ignored) and the
viseme-class error rate (the same on the phoneme table's viseme classes). Goals: phoneme
error <= 10 %, viseme-class error <= 7 %. Needs the speech extra (espeak-ng).
"""

from __future__ import annotations

import argparse
import re
import sys
import time
import zlib

from lipscript.language import load_table
from lipscript.speech.lexicon import cmudict
from lipscript.speech.lts import GuessError, letter_to_sound

_WORD = re.compile(r"^[a-z][a-z']*$")


def edit_distance(a, b) -> int:
    previous = list(range(len(b) + 1))
    for i, x in enumerate(a, 1):
        current = [i]
        for j, y in enumerate(b, 1):
            current.append(min(previous[j] + 1, current[j - 1] + 1, previous[j - 1] + (x != y)))
        previous = current
    return previous[-1]


def words(residue: int, every: int) -> list[str]:
    data = cmudict()._data.decode("utf-8")
    chosen = []
    for line in data.splitlines()[1:]:
        word = line.split("\t", 1)[0]
        if _WORD.match(word) and len(word) > 1 and \
                zlib.crc32(word.encode()) % every == residue:
            chosen.append(word)
    return chosen


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--every", type=int, default=10)
    parser.add_argument("--set", choices=("held-out", "tuning"), default="held-out")
    parser.add_argument("--show", type=int, default=0, help="print the K worst guesses")
    args = parser.parse_args(argv)
    guesser = letter_to_sound()
    if guesser is None:
        print("espeak-ng is not installed (pip install 'lipscript[speech]')", file=sys.stderr)
        return 1
    table = load_table()
    viseme = {p.symbol.upper(): p.viseme for p in table.phonemes()}
    viseme.update({p.like.upper(): p.viseme for p in table.phonemes() if p.like})
    dictionary = cmudict()
    chosen = words(1, args.every) if args.set == "held-out" else words(0, 50)
    phone_edits = phone_total = class_edits = class_total = failures = 0
    worst = []
    started = time.perf_counter()
    for word in chosen:
        references = [[p.symbol for p in v] for v in dictionary.variants(word)]
        try:
            guess = [p.symbol for p in guesser.guess(word)]
        except GuessError:
            failures += 1
            guess = []
        best = min(references, key=lambda r: edit_distance(guess, r) / len(r))
        edits = edit_distance(guess, best)
        phone_edits += edits
        phone_total += len(best)
        class_edits += edit_distance([viseme[s] for s in guess], [viseme[s] for s in best])
        class_total += len(best)
        worst.append((edits / len(best), word, " ".join(guess), " ".join(best)))
    elapsed = time.perf_counter() - started
    per = phone_edits / phone_total
    ver = class_edits / class_total
    print(f"{len(chosen)} {args.set} words ({1000 * elapsed / len(chosen):.2f} ms a guess), "
          f"{failures} without a usable guess")
    print(f"phoneme error     {100 * per:5.2f} %   (goal <= 10 %)  {'met' if per <= 0.10 else 'NOT MET'}")
    print(f"viseme-class error {100 * ver:5.2f} %   (goal <= 7 %)   {'met' if ver <= 0.07 else 'NOT MET'}")
    for score, word, guess, reference in sorted(worst, reverse=True)[:args.show]:
        print(f"  {word:20s} {guess:30s} dictionary: {reference}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
