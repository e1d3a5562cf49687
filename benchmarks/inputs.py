"""Scaling of checking and planning with the size of a script: linear, not quadratic.

    python benchmarks/inputs.py [--quick]

Two inputs that used to take quadratic time, each at a size N and at 10 N in the same run
(the small size is the baseline): a script of N unknown phonemes on one line (N errors,
each rendered with an excerpt of the line), checked; and N quoted sentences (each a
phrase: the duration model closes a phrase at each full stop), planned. Printed: the
seconds of each and the ratio of the large to the small, which is about 10 for linear work
and about 100 for quadratic. Goals: 10,000 errors on one line in <= 5 s; 12,500 sentences
planned in <= 30 s. ``--quick`` runs a tenth of each size.
"""

from __future__ import annotations

import sys
import time

from lipscript.errors import ScriptError
from lipscript.language import parse
from lipscript.timeline import plan


def errors_on_one_line(count: int) -> float:
    text = "l " + "qq " * count + "\n"
    start = time.perf_counter()
    try:
        parse(text, "many.lips")
    except ScriptError as error:
        assert len(error.diagnostics) == count, len(error.diagnostics)
        str(error)  # rendered, as the command line prints them
    return time.perf_counter() - start


def sentences(count: int) -> float:
    text = "".join('"The cat sat on the mat."\n' for _ in range(count))
    start = time.perf_counter()
    plan(parse(text, "many.lips"))
    return time.perf_counter() - start


def main(argv) -> int:
    scale = 10 if "--quick" in argv else 1
    for name, measure, small in (("errors on one line, checked", errors_on_one_line, 1000),
                                 ("quoted sentences, planned", sentences, 1250)):
        small //= scale
        first = measure(small)
        second = measure(small * 10)
        print(f"{name}: {small:,} in {first:.2f} s, {small * 10:,} in {second:.2f} s "
              f"(ratio {second / first:.1f}; linear is ~10, quadratic ~100)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
