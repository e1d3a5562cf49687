"""The default face from the cache folder: a warm start against a cold one, and what the
read of the entry costs.

    python benchmarks/face_cache.py [--repeat 5]

Starts fresh processes that call :func:`lipscript.face_cache.default_face`, interleaved:
cold (an empty cache folder: the face is built and written) and warm (the entry is read
and checked), and prints the best wall and CPU seconds of each (imports included) and
warm / cold, the baseline of the same run. Then, in this process, the best CPU
milliseconds of reading the entry: ``np.load`` of its members, the keyed checksum over them
(HMAC-SHA256, against the plain SHA-256 of cache format 2 as the baseline), and
rebuilding the face from the JSON structure. Goal: a warm start well under half a cold
one; the entry's check a few milliseconds (the pickle the entry replaced took 2 ms to
read, a whole warm start about 0.39 s of CPU on the project's machine).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

_CHILD = """
import json, time
start = time.perf_counter()
from lipscript.face_cache import default_face
default_face()
print(json.dumps({"wall": time.perf_counter() - start, "cpu": time.process_time()}))
"""


def _start(folder: Path) -> dict:
    environment = {**os.environ, "LIPSCRIPT_CACHE_DIR": str(folder), "PYTHONPATH": str(ROOT)}
    result = subprocess.run([sys.executable, "-c", _CHILD], env=environment, check=True,
                            capture_output=True, text=True)
    return json.loads(result.stdout)


def _plain_sha256(arrays: dict, header_text: str) -> str:
    """The unkeyed checksum of cache format 2, the baseline of the keyed one."""
    import hashlib

    from lipscript.viseme import cache

    return cache.feed_content(hashlib.sha256(b"lipscript-cache-entry"), arrays,
                              header_text).hexdigest()


def _best_ms(call, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        start = time.process_time()
        call()
        best = min(best, time.process_time() - start)
    return 1000 * best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5, help="best of N runs")
    args = parser.parse_args()
    # A secret of the benchmark's own (the children inherit it): no key file is made.
    os.environ.setdefault("LIPSCRIPT_CACHE_SECRET", "benchmark")
    with tempfile.TemporaryDirectory() as scratch:
        warm_folder = Path(scratch) / "warm"
        _start(warm_folder)  # writes the entry
        cold, warm = [], []
        for run in range(args.repeat):
            cold.append(_start(Path(scratch) / f"cold-{run}"))
            warm.append(_start(warm_folder))
        print(f"{'start':>6} {'wall s':>8} {'CPU s':>8}")
        for name, runs in (("cold", cold), ("warm", warm)):
            print(f"{name:>6} {min(r['wall'] for r in runs):>8.3f} {min(r['cpu'] for r in runs):>8.3f}")
        print(f"warm / cold: {min(r['wall'] for r in warm) / min(r['wall'] for r in cold):.2f} wall, "
              f"{min(r['cpu'] for r in warm) / min(r['cpu'] for r in cold):.2f} CPU")

        os.environ["LIPSCRIPT_CACHE_DIR"] = str(warm_folder)
        import numpy as np

        from lipscript import face_cache
        from lipscript.viseme import cache

        key = face_cache.face_key("default", "root", {})
        path = face_cache.face_path(key)

        def members():
            with np.load(path, allow_pickle=False) as data:
                return {name: data[name] for name in data.files}

        loaded = members()
        header_text = str(loaded.pop("__header__")[()])
        loaded.pop("__hmac__")
        _, header = cache.read_entry(path, {"key": key})
        classes = face_cache._classes()
        parts = {
            "np.load of the members": lambda: members(),
            "HMAC-SHA256 over them": lambda: cache.content_digest(loaded, header_text),
            "plain SHA-256 (format 2)": lambda: _plain_sha256(loaded, header_text),
            "the face rebuilt": lambda: face_cache._Decoder(classes, loaded, header["arrays"])
            .decode(header["face"]),
            "all of it (_load)": lambda: face_cache._load(path, key),
        }
        size = path.stat().st_size / 1e6
        print(f"reading the entry ({size:.1f} MB, {len(header['arrays'])} arrays), best CPU ms:")
        for name, call in parts.items():
            print(f"  {name:<24} {_best_ms(call, 3 * args.repeat):6.1f}")


if __name__ == "__main__":
    main()
