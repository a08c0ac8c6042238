"""The one place where the numba options of every kernel are set.

``cache=True`` writes the compiled machine code to disk, so a second process that imports the
package loads it instead of compiling. ``fastmath`` stays off: it would let LLVM reorder
floating-point operations and break the bitwise reproducibility that the workflow relies on
(same seed, same numbers, in every process).

Where the cache lives. Numba keys a function's cache on its own source file only, but the
kernel is split over several modules (``sim/``) whose functions are compiled into each other:
an edit to ``sim/steps.py`` would leave ``sim/loop.py``'s cached loop, with the old steps
inlined, in use. So the cache directory is named by a hash of every module that holds jitted
code and of the package's modules they import from, whose constants they compile in
(``kernel_sources``): any edit to any of them starts a fresh cache, and every kernel is
compiled anew once. The directory is under the package's ``__pycache__/numba`` (or under
``$NUMBA_CACHE_DIR`` if set, or ``~/.cache/bouncing_bead`` where the package is not writable).
"""

import functools
import hashlib
import os
import re
from pathlib import Path

import numba

PACKAGE = Path(__file__).resolve().parent


_RELATIVE_IMPORT = re.compile(r"^from (\.+)([\w.]*) import \(?([\w, ]*)", re.MULTILINE)


def _imported_modules(path):
    """The files of the package that the module at ``path`` imports from (its relative
    imports: ``from .x import a``, ``from .. import x``)."""
    out = set()
    for dots, name, names in _RELATIVE_IMPORT.findall(path.read_text()):
        base = path.parent
        for _ in range(len(dots) - 1):
            base = base.parent
        target = base.joinpath(*name.split(".")) if name else base
        candidates = [target.with_suffix(".py"), target / "__init__.py"]
        if not name:  # from . import a, b: each a submodule (or a name of the package)
            candidates = [base / f"{n.strip().split(' ')[0]}.py" for n in names.split(",")
                          if n.strip()] + [base / "__init__.py"]
        out.update(c for c in candidates if c.is_file())
    return out


def kernel_sources():
    """The package's modules that hold jitted code (they import this module's decorators), and
    every module of the package that those import from, and so on: the kernels compile in the
    constants and record layouts of ``sim.records`` and of the modules of the models' inputs
    (``sim.restitution``), so an edit of those must start a fresh cache too. The search adds
    each file at most once, so it ends after at most as many steps as the package has files."""
    found = {p for p in PACKAGE.rglob("*.py")
             if p.name == "_jit.py" or "from .._jit import" in p.read_text()}
    todo = sorted(found)
    while todo:
        for path in _imported_modules(todo.pop()) - found:
            found.add(path)
            todo.append(path)
    return sorted(found)


def kernel_cache_dir():
    """The numba cache directory of this package's kernels as their sources are now."""
    digest = hashlib.sha256()
    for path in kernel_sources():
        digest.update(path.relative_to(PACKAGE).as_posix().encode() + b"\0")
        digest.update(path.read_bytes() + b"\0")
    name = f"kernels-{digest.hexdigest()[:16]}"
    base = os.environ.get("NUMBA_CACHE_DIR")
    if not base:
        base = PACKAGE / "__pycache__" / "numba"
        try:
            base.mkdir(parents=True, exist_ok=True)
            writable = os.access(base, os.W_OK)
        except OSError:
            writable = False
        if not writable:
            base = Path.home() / ".cache" / "bouncing_bead"
    return Path(base) / name


numba.config.CACHE_DIR = str(kernel_cache_dir())

jit = functools.partial(numba.njit, cache=True, nogil=True, error_model="numpy")
"""Decorator for serial kernels."""

jit_parallel = functools.partial(
    numba.njit, cache=True, nogil=True, error_model="numpy", parallel=True
)
"""Decorator for the kernels that loop over parameter points with ``numba.prange``."""

jit_step = functools.partial(
    numba.njit, cache=True, nogil=True, error_model="numpy", inline="always"
)
"""Decorator for the steps of the event loop (``sim.steps``, ``sim.repeats``) and the small
functions each event calls (the random stream, the phase's reduction, the sinusoid's contact
search, the renewal's draw, the batches, ``sim.motion``): numba inlines them into the loop
before compiling it, so that the loop runs as one function. A call that LLVM does not inline
costs a few ns, and a renewal makes about ten: inlining them took a renewal from ~110 to ~50 ns
(bench_simulate), for ~10 s more of compile time, once per cache."""
