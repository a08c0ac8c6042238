"""Speed and memory of the simulator. Prints its figures; asserts nothing.

    uv run python benchmarks/bench_simulate.py            # full (about a minute on 2 cores)
    uv run python benchmarks/bench_simulate.py --quick    # 10x fewer periods
    uv run python benchmarks/bench_simulate.py --baseline ../old-checkout   # side by side

Reports, for each benchmark point of issue 2 (nu_c = 0, 10^6 plate periods): collisions per
second and plate periods per second on one core; the cost per collision at three points that
end on sticking cycles (STICKING_POINTS, 10^5 periods); the cost per bead-bead renewal at
nu_c / nu = 30, 300 and 1000 (and how many renewals one plate collision costs); the profile of
where the kernel's time goes (``kernel_parts``): the contact-search evaluations per plate
collision by Gamma band (chattering is (1.0, 1.3]) and the cost of each part of a renewal at
nu_c / nu = 300 and 1000 (this code only: the parts are its own functions); then the
scaling of simulate_many over 1 and 2 threads; then the peak resident memory of a run at 10^5
and 10^7 periods (each in a fresh process), which must not grow with n_periods since averages
are streamed.

With ``--baseline DIR`` (another checkout of this repository, e.g. a git worktree of the last
release) the one-core figures are measured for both codes in turn, each call in a fresh
process that imports the package from its checkout's ``src/``, alternating baseline and this
code, and the ratio baseline/this is printed beside them (above 1: this code is faster).
"""

import argparse
import math
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

import numba
import numpy as np
import pandas as pd

import bouncing_bead as bb
from bouncing_bead.sim.api import default_threads

sys.path.insert(0, str(Path(__file__).resolve().parent))
import kernel_parts  # noqa: E402

POINTS = [(2.0, 0.88), (1.5, 0.8), (2.5, 0.95), (1.2, 0.7), (1.1, 0.8), (1.25, 0.9)]
"""(gamma, eps) of the one-core collision figures; the last three chatter."""

STICKING_POINTS = [(1.1, 0.9, 3), (1.3, 0.8, 1), (1.26, 0.9, 3)]
"""(gamma, eps, seed) that end on a sticking cycle, each cycle an inelastic collapse of 14-81
bounces (with the seed 1 of POINTS, (1.1, 0.8) and (1.2, 0.7) settle on period-1 orbits, and so
does (1.1, 0.9) with seeds 1, 2 and 4: one collision per period)."""

STEP_POINTS = [(1.05, 0.7), (1.1, 0.8), (1.2, 0.7), (1.25, 0.9), (1.5, 0.88), (2.0, 0.88),
               (2.5, 0.95), (3.0, 0.9)]
"""(gamma, eps) where the contact-search evaluations per collision are counted."""

MEMORY_PROBE = """
import resource, sys
import bouncing_bead as bb
bb.simulate(1.5, 0.8, n_periods=10, seed=1)
base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
r = bb.simulate(1.5, 0.8, n_periods=int(sys.argv[1]), seed=1)
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
print(base, peak, r.n_collisions)
"""


def best_of(fn, repeat):
    best = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        dt = time.perf_counter() - t0
        best = dt if best is None or dt < best else best
    return best, out


TIMED_CALL = """
import sys, time
import bouncing_bead as bb
kwargs, repeat = eval(sys.argv[1]), int(sys.argv[2])
bb.simulate(**{**kwargs, "n_periods": 10})  # load the compiled kernels
best = None
for _ in range(repeat):
    t0 = time.perf_counter()
    r = bb.simulate(**kwargs)
    dt = time.perf_counter() - t0
    best = dt if best is None or dt < best else best
print(best, r.n_collisions, r.n_bead_events)
"""


def timed_call(src, kwargs, repeat):
    """(best seconds of ``repeat`` calls, collisions, bead-bead events) of bb.simulate(**kwargs)
    in a fresh process that imports the package from ``src``."""
    env = dict(os.environ, PYTHONPATH=str(src))
    out = subprocess.run([sys.executable, "-c", TIMED_CALL, repr(kwargs), str(repeat)],
                         check=True, capture_output=True, text=True, env=env).stdout.split()
    return float(out[0]), int(out[1]), int(out[2])


def one_core(kwargs, sources, repeat=3, rounds=3):
    """Best time of ``repeat`` calls for each source directory; with two, ``rounds`` processes
    of each in turn (baseline, this, baseline, ...), each timing ``repeat`` calls, so that a
    drift of the machine's speed falls on both. With one source, the calls run in this
    process."""
    if len(sources) == 1:
        dt, r = best_of(lambda: bb.simulate(**kwargs), repeat)
        return [dt], r.n_collisions, r.n_bead_events
    best = [math.inf] * len(sources)
    for _ in range(rounds):
        for i, src in enumerate(sources):
            dt, coll, bead = timed_call(src, kwargs, repeat)
            best[i] = min(best[i], dt)
    return best, coll, bead


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="10x fewer periods")
    ap.add_argument("--baseline", type=Path, metavar="DIR",
                    help="another checkout: time its code beside this one's (one-core figures)")
    args = ap.parse_args()
    sources = [Path(__file__).resolve().parents[1] / "src"]
    if args.baseline is not None:
        if not (args.baseline / "src" / "bouncing_bead").is_dir():
            ap.error(f"--baseline {args.baseline}: no src/bouncing_bead there (a checkout of "
                     "this repository is expected)")
        sources.insert(0, args.baseline.resolve() / "src")
        print(f"baseline: {args.baseline.resolve()}; ratio = baseline time / this time")
    n_periods = 10**5 if args.quick else 10**6
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"numba {numba.__version__}, python {platform.python_version()}")
    bb.simulate(2.0, 0.88, n_periods=10, seed=0)  # load the compiled kernels

    def columns(times):
        cols = "".join(f"{t:8.3f}" for t in times)
        return cols + (f" {times[0] / times[1]:6.3f}" if len(times) == 2 else "")

    head = "".join(f" {'s (' + w + ')':>8}" for w in (["base", "this"] if len(sources) == 2
                                                      else ["this"]))
    head += "  ratio" if len(sources) == 2 else ""
    best = "best of 3" if len(sources) == 1 else "best of 3 rounds of 3, alternating"
    print(f"\none core, nu_c = 0, {n_periods:.0e} periods, no cycle extrapolated ({best})")
    print(f"{'gamma':>6} {'eps':>5} {'collisions':>11}{head} {'Mcoll/s':>8} {'Mperiods/s':>10}")
    for gamma, eps in POINTS:
        # every collision simulated: an exact cycle's extrapolation would count collisions
        # that were never computed (the chattering points end on such cycles)
        kwargs = dict(gamma=gamma, eps=eps, n_periods=n_periods, seed=1,
                      extrapolate_cycles=False)
        times, coll, _ = one_core(kwargs, sources)
        dt = times[-1]
        print(f"{gamma:6.2f} {eps:5.2f} {coll:11d}{columns(times)} {coll / dt / 1e6:8.2f} "
              f"{(n_periods + 1000) / dt / 1e6:10.2f}")

    print(f"\none core, sticking cycles, nu_c = 0, {n_periods // 10:.0e} periods, no cycle "
          f"extrapolated ({best})")
    print(f"{'gamma':>6} {'eps':>5} {'seed':>4} {'collisions':>11}{head} {'ns/collision':>13}")
    for gamma, eps, seed in STICKING_POINTS:
        kwargs = dict(gamma=gamma, eps=eps, n_periods=n_periods // 10, n_transient=0, seed=seed,
                      extrapolate_cycles=False)
        times, coll, _ = one_core(kwargs, sources)
        print(f"{gamma:6.2f} {eps:5.2f} {seed:4d} {coll:11d}{columns(times)} "
              f"{1e9 * times[-1] / coll:13.1f}")

    # bead-bead renewals: at large nu_c nearly every event is a renewal (a phase and velocity
    # draw, then the exact first contact of the new flight), so their cost sets the limit sweep's
    print(f"\none core, bead-bead renewals (eps 0.88, gamma 1.5), 2e6 renewals ({best})")
    print(f"{'nu_c/nu':>8} {'renewals':>10} {'collisions':>11}{head} {'ns/renewal':>11} "
          f"{'renewals/collision':>19}")
    for nu_c in (30.0, 300.0, 1000.0):
        periods = int(2e6 / nu_c) // (10 if args.quick else 1)
        kwargs = dict(gamma=1.5, eps=0.88, nu_c=nu_c, n_periods=periods, n_transient=0, seed=1,
                      release_noise=1e-3)
        times, coll, bead = one_core(kwargs, sources)
        print(f"{nu_c:8g} {bead:10d} {coll:11d}{columns(times)} "
              f"{1e9 * times[-1] / (bead + coll):11.0f} {bead / max(coll, 1):19.0f}")

    print("\nprofile: contact-search evaluations per plate collision (nu_c = 0, 10^5 "
          "collisions replayed through the kernel's search)")
    print(f"{'band':>11} {'gamma':>6} {'eps':>5} {'collisions':>11} {'evaluations':>12}")
    for gamma, eps in STEP_POINTS:
        band = "(1.0, 1.3]" if 1.0 < gamma <= 1.3 else ("(1.3, 2.0]" if gamma <= 2.0
                                                         else "(2.0, 3.0]")
        flights, per = kernel_parts.contact_steps(gamma, eps, 10**4 if args.quick else 10**5)
        print(f"{band:>11} {gamma:6.2f} {eps:5.2f} {flights:11d} {per:12.2f}")
    print("\nprofile: the parts of a renewal (eps 0.88, gamma 1.5; ns per renewal, best of 3; "
          "the bookkeeping is the run's measured cost less the first three parts)")
    for nu_c in (300.0, 1000.0):
        big_h, total, parts = kernel_parts.renewal_parts(1.5, 0.88, nu_c,
                                                         2 * 10**5 if args.quick else 2 * 10**6)
        print(f"  nu_c/nu = {nu_c:g} (H_b = {big_h:.1f}): {total:.1f} ns per event in the run")
        for part, ns in parts.items():
            print(f"    {part:50s} {ns:6.1f}")

    n_points = 16
    table = pd.DataFrame({
        "gamma": np.linspace(1.2, 2.8, n_points), "eps": 0.85,
        "n_periods": n_periods // 4, "seed": np.arange(n_points),
    })
    bb.simulate_many(table.head(2), threads=1)
    bb.simulate_many(table.head(2), threads=2)
    print(f"\nsimulate_many, {n_points} points x {n_periods // 4:.0e} periods")
    times = {}
    for threads in sorted({1, min(2, default_threads())}):
        times[threads], res = best_of(lambda t=threads: bb.simulate_many(table, threads=t), 2)
        coll = int(res["n_collisions"].sum())
        print(f"  {threads} thread(s): {times[threads]:.3f} s, {coll / times[threads] / 1e6:.2f} "
              f"Mcoll/s, speed-up {times[1] / times[threads]:.2f}")

    print("\npeak resident memory (fresh process, gamma 1.5, eps 0.8)")
    for n in (10**5, 10**7):
        out = subprocess.run([sys.executable, "-c", MEMORY_PROBE, str(n)], check=True,
                             capture_output=True, text=True).stdout.split()
        base, peak, coll = (int(x) for x in out)
        print(f"  {n:.0e} periods: {coll:9d} collisions, peak RSS {peak / 1024:.1f} MiB "
              f"(after import: {base / 1024:.1f} MiB)")


if __name__ == "__main__":
    main()
