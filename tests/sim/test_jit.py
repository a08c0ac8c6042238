"""The package's change to numba's inliner (``_jit._NoCopyOfFreshIR``): inlining a nested
``inline="always"`` step without copying the callee IR that was made for that one call site
must give the machine code that numba's own inliner gives, and the function must compute what
it computes uninlined."""

import math
import subprocess
import sys

from numba.core import inline_closurecall as icc

from bouncing_bead import _jit

NESTED_STEPS = '''
import math
import numba

@numba.njit(inline="always")
def leaf(x, k):
    if x > k:
        return x - k
    return k - x

@numba.njit(inline="always")
def middle(x, n):
    total = 0.0
    for k in range(n):
        if k % 2:
            total += leaf(x, float(k))
        else:
            total -= leaf(x * 0.5, float(k))
    return total

@numba.njit
def top(x, n):
    a = middle(x, n)
    b = middle(a, n + 1)
    return leaf(a, b) + math.sqrt(abs(b))
'''
"""Three levels of steps, the two inner ones inlined and each called at more than one site,
with branches and a loop (several blocks each)."""

COMPILE = '''
import copy, sys
from numba.core import inline_closurecall as icc
import bouncing_bead._jit
if sys.argv[1] == "numba":  # numba's own inliner, the package's change undone
    icc.InlineWorker.inline_function = icc.InlineWorker.inline_function.__wrapped__
    icc.copy = copy
space = {}
exec(sys.argv[2], space)
top = space["top"]
print(repr(top(1.7, 9)))
print(top.inspect_llvm(top.signatures[0]))
'''
"""Compiles ``NESTED_STEPS`` in a fresh process (the labels and ids numba numbers its IR
with count on within a process) and prints top(1.7, 9) and its LLVM IR."""


def _plain(x, n):
    """``top`` of ``NESTED_STEPS`` in plain Python."""

    def leaf(x, k):
        return x - k if x > k else k - x

    def middle(x, n):
        total = 0.0
        for k in range(n):
            total += leaf(x, float(k)) if k % 2 else -leaf(x * 0.5, float(k))
        return total

    a = middle(x, n)
    b = middle(a, n + 1)
    return leaf(a, b) + math.sqrt(abs(b))


def _compiled(inliner):
    res = subprocess.run([sys.executable, "-c", COMPILE, inliner, NESTED_STEPS],
                         capture_output=True, text=True, timeout=300, check=True)
    value, llvm = res.stdout.split("\n", 1)
    return float(value), llvm


def test_the_inliner_skips_only_the_copies_of_its_own_fresh_ir():
    assert getattr(icc.InlineWorker.inline_function, "skips_fresh_copies", False)
    assert isinstance(icc.copy, _jit._NoCopyOfFreshIR)


def test_inlining_without_the_copies_gives_numbas_machine_code():
    ours, ours_ir = _compiled("package")
    numbas, numbas_ir = _compiled("numba")
    assert ours == numbas == _plain(1.7, 9)
    assert ours_ir == numbas_ir
    # the steps were inlined: their variables are top's, and top calls neither
    assert "middle_v" in ours_ir
    assert not [line for line in ours_ir.splitlines()
                if " call " in line and ("4leaf" in line or "6middle" in line)]


def test_the_skip_is_installed_once():
    before = icc.InlineWorker.inline_function
    _jit._skip_fresh_ir_copies()
    assert icc.InlineWorker.inline_function is before


OPT_LEVELS = '''
import json
import numba
from numba.core import codegen, config
import bouncing_bead._jit as jit_options
from bouncing_bead.sim import plate

seen = []
final = codegen.CPUCodeLibrary._optimize_final_module

def record(self):
    seen.append((self.name, int(config.OPT)))
    return final(self)

codegen.CPUCodeLibrary._optimize_final_module = record

@numba.njit
def users_own(x):
    return x * 0.5 + 1.0

users_own(1.0)
plate.wrap_phase(7.0)  # a kernel of the package, compiled standalone from Python
users_own(1)           # the user's again, after it
print(json.dumps({"seen": seen, "after": int(config.OPT), "kernel_opt": jit_options.KERNEL_OPT}))
'''


def test_the_kernels_compile_at_their_own_level_and_the_users_code_at_numbas():
    """In a fresh process and cache: LLVM optimises the library of a kernel of the package at
    ``_jit.KERNEL_OPT`` and a user's own function, compiled before and after it, at numba's
    level (3, NUMBA_OPT unset), which is numba's setting again once the kernel is compiled."""
    import json
    import os
    import tempfile

    env = {k: v for k, v in os.environ.items() if k != "NUMBA_OPT"}
    with tempfile.TemporaryDirectory() as cache:
        env["NUMBA_CACHE_DIR"] = cache
        out = subprocess.run([sys.executable, "-c", OPT_LEVELS], env=env, check=True,
                             capture_output=True, text=True, timeout=300).stdout
    res = json.loads(out.splitlines()[-1])
    levels = {}
    for name, level in res["seen"]:
        kind = "kernel" if "wrap_phase" in name else ("user" if "users_own" in name else None)
        if kind:
            levels.setdefault(kind, set()).add(level)
    assert levels == {"user": {3}, "kernel": {res["kernel_opt"]}}
    assert res["kernel_opt"] != 3
    assert res["after"] == 3
