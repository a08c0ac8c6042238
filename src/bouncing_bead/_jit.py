"""The one place where the numba options of every kernel are set.

``cache=True`` writes the compiled machine code to disk, so a second process that imports the
package loads it instead of compiling. ``fastmath`` stays off: it would let LLVM reorder
floating-point operations and break the bitwise reproducibility that the workflow relies on
(same seed, same numbers, in every process).

Where the cache lives. Numba keys a function's cache on its own source file only, but the
kernel spans the modules of ``KERNEL_MODULES``, whose functions are compiled into each other: an
edit to ``sim/plate.py`` would leave ``sim/loop.py``'s cached loop, with the old plate inlined,
in use. So the cache directory is named by a hash of those modules: any edit to any of them
starts a fresh cache, and every kernel is compiled anew once. The list is written out below;
``tests/sim/test_kernel_cache.py`` checks it against the package (every module that compiles
code, or whose constants compiled code reads, is on it). The directory is under the package's
``__pycache__/numba`` (or under ``$NUMBA_CACHE_DIR`` if set, or ``~/.cache/bouncing_bead``
where the package is not writable).
"""

import copy
import functools
import hashlib
import os
import threading
import time
import warnings
from pathlib import Path

import numba
import numba.core.event
import numba.extending
from numba.core import cgutils

PACKAGE = Path(__file__).resolve().parent


KERNEL_MODULES = (
    "_jit.py",
    "sim/records.py",
    "sim/restitution.py",
    "sim/rng.py",
    "sim/plate.py",
    "sim/sinusoid.py",
    "sim/series.py",
    "sim/renewal.py",
    "sim/tally.py",
    "sim/impact_stats.py",
    "sim/attractors.py",
    "sim/loop.py",
    "analysis/flux_map.py",
)
"""The package's modules that the kernels are compiled from (paths under the package): those
with jitted code, and those whose constants, records or plain functions jitted code reads
(``sim.records``; ``sim.restitution``, whose law the loop compiles)."""


def kernel_sources():
    """The files of ``KERNEL_MODULES``."""
    return [PACKAGE / name for name in KERNEL_MODULES]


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

# The plate's operations are inlined into the loop through ``numba.extending.overload``
# (``sim.plate``). On Python 3.11 numba's check of the inlined IR then warns that branch-local
# variables of the inlined functions are "not in scope" (numba issue 9489, open: a pedantic
# check of its SSA pass, the compiled code unaffected). The tables of a full run are the same,
# bit for bit, as those of the code before the interface (tools/compare_results.py), so this
# one warning of that one pass is silenced.
warnings.filterwarnings("ignore", message=r"variable '.*' is not in scope",
                        category=numba.core.errors.NumbaIRAssumptionWarning)


class _NoCopyOfFreshIR:
    """The ``copy`` module as numba's inliner sees it, but for the callee's blocks while
    ``InlineWorker.inline_function`` inlines a callee's IR that it has just made.

    ``inline_ir`` deep-copies the callee's IR twice, block by block, to keep the caller's IR
    from being mutated and to return an unmutated original; and as each block is copied on
    its own, each copy copies the function's whole scope (all its variables) again. Inlining
    the loop's nested steps (``jit_step``) spent about 40 % of each plate loop's compile there
    (numba issues 8989 and 9204). The IR that ``inline_function`` passes was made for this one
    call site (``run_untyped_passes``) and its only caller, the ``inline_inlinables`` pass,
    discards the original, so neither copy is needed: while it runs, a block is its own copy.
    Every other copy, the typed inlining of the plate's overloads (which inlines IR it keeps)
    included, is numba's own. The machine code is the same: ``tests/sim/test_jit.py`` compiles
    a nested step both ways and compares their LLVM IR."""

    def __init__(self):
        self._local = threading.local()

    def __getattr__(self, name):
        return getattr(copy, name)

    def deepcopy(self, x, memo=None):
        if getattr(self._local, "fresh", 0) and isinstance(x, numba.core.ir.Block):
            return x
        return copy.deepcopy(x, memo)

    def inline_function(self, original):
        """``InlineWorker.inline_function`` with the copies of its own fresh IR skipped."""

        @functools.wraps(original)
        def inline_function(worker, caller_ir, block, i, function, arg_typs=None):
            callee_ir = worker.run_untyped_passes(function)
            self._local.fresh = getattr(self._local, "fresh", 0) + 1
            try:
                return worker.inline_ir(caller_ir, block, i, callee_ir,
                                        function.__code__.co_freevars, arg_typs=arg_typs)
            finally:
                self._local.fresh -= 1

        inline_function.skips_fresh_copies = True
        return inline_function


def _skip_fresh_ir_copies():
    """Install ``_NoCopyOfFreshIR`` in numba's inliner, once (a no-op if already there)."""
    from numba.core import inline_closurecall as icc

    worker = icc.InlineWorker
    if getattr(worker.inline_function, "skips_fresh_copies", False):
        return
    shim = _NoCopyOfFreshIR()
    icc.copy = shim
    worker.inline_function = shim.inline_function(worker.inline_function)


_skip_fresh_ir_copies()


class _CompileClock(numba.core.event.Listener):
    """CPU seconds that numba spent compiling, by thread (a compile nests the compiles of the
    functions it calls: only the outermost is timed). A load from the cache is no compile and
    fires no event."""

    def __init__(self):
        self.seconds = {}
        self._local = threading.local()

    def on_start(self, event):
        depth = getattr(self._local, "depth", 0)
        if depth == 0:
            self._local.t0 = time.thread_time()
        self._local.depth = depth + 1

    def on_end(self, event):
        self._local.depth -= 1
        if self._local.depth == 0:
            tid = threading.get_ident()
            self.seconds[tid] = (self.seconds.get(tid, 0.0)
                                 + time.thread_time() - self._local.t0)


COMPILE_CLOCK = _CompileClock()
numba.core.event.register("numba:compile", COMPILE_CLOCK)


KERNEL_OPT = 2
"""LLVM's optimisation level for the package's kernels; numba's default, for every other
function, is 3. At 2 the kernels compile in less time and run as fast (CHANGELOG.md, 0.10.2,
has the measurements); fastmath being off, LLVM keeps every floating-point operation at
either level, so the results are the same bits. A ``NUMBA_OPT`` set in the environment is the
user's choice and is left to apply to the kernels too."""


class _KernelOptLevel(numba.core.event.Listener):
    """Sets numba's ``config.OPT`` to KERNEL_OPT while it compiles a function of this package
    (and what that compile compiles with it), and back after it. numba compiles one function
    at a time, under its global compiler lock, and reads ``config.OPT`` as it builds LLVM's
    passes for each library: a user's own function, compiled outside, keeps its level."""

    def __init__(self, level):
        self.level = type(numba.core.config.OPT)(level)
        self._depth = 0
        self._saved = None

    def on_start(self, event):
        if self._depth == 0:
            py_func = getattr(event.data["dispatcher"], "py_func", None)
            module = getattr(py_func, "__module__", None) or ""
            if not (module == __package__ or module.startswith(__package__ + ".")):
                return
            self._saved = numba.core.config.OPT
            numba.core.config.OPT = self.level
        self._depth += 1

    def on_end(self, event):
        if self._depth == 0:
            return
        self._depth -= 1
        if self._depth == 0:
            numba.core.config.OPT = self._saved


if "NUMBA_OPT" not in os.environ:
    numba.core.event.register("numba:compile", _KernelOptLevel(KERNEL_OPT))


def compile_seconds(thread=None):
    """CPU seconds this process has spent compiling kernels: in the thread ``thread``
    (``threading.get_ident()``), or in all of them."""
    if thread is None:
        return sum(COMPILE_CLOCK.seconds.values())
    return COMPILE_CLOCK.seconds.get(thread, 0.0)

jit = functools.partial(numba.njit, cache=True, nogil=True, error_model="numpy")
"""Decorator for serial kernels."""

jit_step = functools.partial(
    numba.njit, cache=True, nogil=True, error_model="numpy", inline="always"
)
"""Decorator for the steps of the event loop (``sim.loop``, ``sim.attractors``) and the small
functions each event calls (the random stream, the phase's reduction, the sinusoid's contact
search, the renewal's draw, the tally): numba inlines them into the loop
before compiling it, so that the loop runs as one function. A call that LLVM does not inline
costs a few ns, and a renewal makes about ten: inlining them took a renewal from ~110 to ~50 ns
(bench_simulate), for ~10 s more of compile time, once per cache."""


@numba.extending.intrinsic
def borrowed(typingctx, array):
    """A view of ``array`` (a numba array) that holds no reference to its memory: the same
    data, shape and strides, with no owner (a null meminfo).

    Numba counts the references to an array's memory with an atomic add at each place an
    array variable is copied, which in the event loop is at each call of an inlined step that
    takes it: an atomic add and subtract, a few ns each, several times per event (the tally's,
    the batches', the impact sums' arrays: over half the time of a bead-bead renewal at
    nu_c = 1000, perf). On a view with no owner the count is a test of a null pointer.

    The caller must keep ``array`` itself in use until its views' last use: numba frees an
    array after its own last use, and a view does not keep it alive (``loop.run_point``)."""
    if not isinstance(array, numba.types.Array):
        return None

    def codegen(context, builder, signature, args):
        src = context.make_array(array)(context, builder, value=args[0])
        view = context.make_array(array)(context, builder)
        for field in ("nitems", "itemsize", "data", "shape", "strides"):
            setattr(view, field, getattr(src, field))
        view.meminfo = cgutils.get_null_value(src.meminfo.type)
        view.parent = cgutils.get_null_value(src.parent.type)
        return view._getvalue()

    return array(array), codegen
