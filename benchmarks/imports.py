"""How fast a long Praat TextGrid imports, against the reading that counted lines from the
file's start for every value (the baseline, run in the same process).

    python benchmarks/imports.py [--sizes 5000,20000] [--no-baseline]

For each size N: a TextGrid (long text form, as the Montreal Forced Aligner writes it) of
N phone intervals and a words tier of N/4 words, read by ``lipscript.interchange.textgrid``
with the line-start index (``located.span_of`` bisects it) and, unless ``--no-baseline``,
with ``span_of`` replaced by the old one (newlines counted from the file's start per call:
O(n) per value, O(n^2) per file). Printed: wall-clock and CPU seconds of each, and the
ratio of CPU times. Goal: 20,000 intervals in <= 5 s (it took 25-51 s), and time growing
about linearly with N. (The baseline keeps the other fixes: the words found by bisection.)
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from lipscript.diagnostics import Span  # noqa: E402
from lipscript.interchange import located, textgrid  # noqa: E402

PHONES = ("HH", "AH0", "L", "OW1", "W", "ER1", "L", "D")


def long_textgrid(intervals: int, step: float = 0.05) -> str:
    """A long-form TextGrid of ``intervals`` phones (``step`` s each, cycling through
    :data:`PHONES`) and a words tier of one word per four phones."""
    end = intervals * step

    def tier(name, items):
        lines = ['    item [%d]:' % (1 if name == "words" else 2), '        class = "IntervalTier"',
                 f'        name = "{name}"', '        xmin = 0', f'        xmax = {end:.2f}',
                 f'        intervals: size = {len(items)}']
        for k, (start, stop, label) in enumerate(items, 1):
            lines += [f'        intervals [{k}]:', f'            xmin = {start:.2f}',
                      f'            xmax = {stop:.2f}', f'            text = "{label}"']
        return lines

    phones = [(k * step, (k + 1) * step, PHONES[k % len(PHONES)]) for k in range(intervals)]
    words = [(k * step, min(k + 4, intervals) * step, f"word{k // 4}")
             for k in range(0, intervals, 4)]
    lines = ['File type = "ooTextFile"', 'Object class = "TextGrid"', '', 'xmin = 0',
             f'xmax = {end:.2f}', 'tiers? <exists>', 'size = 2', 'item []:',
             *tier("words", words), *tier("phones", phones)]
    return "\n".join(lines) + "\n"


def counting_span_of(text: str, start: int, end: int) -> Span:
    """The baseline: lines counted from the text's start on every call."""
    line = text.count("\n", 0, start) + 1
    column = start - (text.rfind("\n", 0, start) + 1) + 1
    end_line = text.count("\n", 0, end) + 1
    end_column = end - (text.rfind("\n", 0, end) + 1) + 1
    return Span(line, column, end_line, end_column)


def timed_read(path: Path) -> tuple:
    """(wall clock s, CPU s of this process) of reading ``path``: the machine may be
    shared, so the CPU time is the figure to compare."""
    began, cpu = time.perf_counter(), time.process_time()
    timing = textgrid.read(path)
    elapsed = time.perf_counter() - began, time.process_time() - cpu
    assert len(timing.segments) > 0
    return elapsed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="5000,20000")
    parser.add_argument("--no-baseline", action="store_true")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        print(f"{'intervals':>9} {'indexed s (cpu)':>16} {'baseline s (cpu)':>17} "
              f"{'ratio (cpu)':>11}")
        for size in map(int, args.sizes.split(",")):
            path = Path(folder) / f"long{size}.TextGrid"
            path.write_text(long_textgrid(size))
            indexed = timed_read(path)
            baseline = None
            if not args.no_baseline:
                saved = located.span_of, textgrid.span_of
                located.span_of = textgrid.span_of = counting_span_of
                try:
                    baseline = timed_read(path)
                finally:
                    located.span_of, textgrid.span_of = saved
            shown = "-" if baseline is None else f"{baseline[0]:.2f} ({baseline[1]:.2f})"
            ratio = "-" if baseline is None else f"{baseline[1] / indexed[1]:.1f}x"
            print(f"{size:>9} {f'{indexed[0]:.2f} ({indexed[1]:.2f})':>16} {shown:>17} "
                  f"{ratio:>11}")


if __name__ == "__main__":
    main()
