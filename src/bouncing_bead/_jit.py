"""The one place where the numba options of every kernel are set.

``cache=True`` writes the compiled machine code next to the sources (``__pycache__``), so a
second process that imports the package loads it instead of compiling. ``fastmath`` stays off:
it would let LLVM reorder floating-point operations and break the bitwise reproducibility that
the workflow relies on (same seed, same numbers, in every process).
"""

import functools

import numba

jit = functools.partial(numba.njit, cache=True, nogil=True, error_model="numpy")
"""Decorator for serial kernels."""

jit_parallel = functools.partial(
    numba.njit, cache=True, nogil=True, error_model="numpy", parallel=True
)
"""Decorator for the kernels that loop over parameter points with ``numba.prange``."""

jit_step = functools.partial(
    numba.njit, cache=True, nogil=True, error_model="numpy", inline="always"
)
"""Decorator for the steps of the event loop (``sim.steps``, ``sim.repeats``): numba inlines
them into the loop before compiling it, so that the loop runs as one function, as fast as when
it was written as one (without it the same loop ran ~12 % slower on bench_simulate's points)."""
