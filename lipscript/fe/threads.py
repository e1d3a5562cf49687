"""Single-threaded BLAS for the engine's dense algebra.

The engine's dense products (PPᵀ of a few hundred columns, the fields of a library) take
milliseconds on one thread; OpenBLAS's worker threads add nothing there, and on a machine
busy with other work they spin and wait, slowing the same product twentyfold (measured: a
21,600 x 141 Gram matrix in 0.5 s with two threads under load, 0.025 s with one).
"""

from __future__ import annotations

import functools

from threadpoolctl import ThreadpoolController


def single_threaded_blas(function):
    """Run ``function`` with every BLAS library limited to one thread, then restore it."""

    @functools.wraps(function)
    def wrapper(*args, **kwargs):
        with ThreadpoolController().limit(limits=1, user_api="blas"):
            return function(*args, **kwargs)

    return wrapper
