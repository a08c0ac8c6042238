"""Speed and memory of the simulator. Prints its figures; asserts nothing.

    uv run python benchmarks/bench_simulate.py            # full (about a minute on 2 cores)
    uv run python benchmarks/bench_simulate.py --quick    # 10x fewer periods

Reports, for each benchmark point of issue 2 (nu_c = 0, 10^6 plate periods): collisions per
second and plate periods per second on one core; the cost per bead-bead renewal at
nu_c / nu = 30, 300 and 1000 (and how many renewals one plate collision costs); then the
scaling of simulate_many over 1 and 2 threads; then the peak resident memory of a run at 10^5
and 10^7 periods (each in a fresh process), which must not grow with n_periods since averages
are streamed.
"""

import argparse
import os
import platform
import subprocess
import sys
import time

import numba
import numpy as np
import pandas as pd

import bouncing_bead as bb

POINTS = [(2.0, 0.88), (1.5, 0.8), (2.5, 0.95), (1.2, 0.7)]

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


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="10x fewer periods")
    args = ap.parse_args()
    n_periods = 10**5 if args.quick else 10**6
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"numba {numba.__version__}, python {platform.python_version()}")
    bb.simulate(2.0, 0.88, n_periods=10, seed=0)  # load the compiled kernels

    print(f"\none core, nu_c = 0, {n_periods:.0e} periods (best of 3)")
    print(f"{'gamma':>6} {'eps':>5} {'collisions':>11} {'seconds':>8} {'Mcoll/s':>8} "
          f"{'Mperiods/s':>10}")
    for gamma, eps in POINTS:
        dt, r = best_of(lambda g=gamma, e=eps: bb.simulate(g, e, n_periods=n_periods, seed=1), 3)
        print(f"{gamma:6.2f} {eps:5.2f} {r.n_collisions:11d} {dt:8.3f} "
              f"{r.n_collisions / dt / 1e6:8.2f} {(n_periods + 1000) / dt / 1e6:10.2f}")

    # bead-bead renewals: at large nu_c nearly every event is a renewal (a phase and velocity
    # draw, then the exact first contact of the new flight), so their cost sets the limit sweep's
    print("\none core, bead-bead renewals (eps 0.88, gamma 1.5), 2e6 renewals (best of 3)")
    print(f"{'nu_c/nu':>8} {'renewals':>10} {'collisions':>11} {'seconds':>8} {'ns/renewal':>11} "
          f"{'renewals/collision':>19}")
    for nu_c in (30.0, 300.0, 1000.0):
        periods = int(2e6 / nu_c) // (10 if args.quick else 1)
        dt, r = best_of(lambda n=nu_c, p=periods: bb.simulate(
            1.5, 0.88, nu_c=n, n_periods=p, n_transient=0, seed=1, release_noise=1e-3), 3)
        print(f"{nu_c:8g} {r.n_bead_events:10d} {r.n_collisions:11d} {dt:8.3f} "
              f"{1e9 * dt / (r.n_bead_events + r.n_collisions):11.0f} "
              f"{r.n_bead_events / max(r.n_collisions, 1):19.0f}")

    n_points = 16
    table = pd.DataFrame({
        "gamma": np.linspace(1.2, 2.8, n_points), "eps": 0.85,
        "n_periods": n_periods // 4, "seed": np.arange(n_points),
    })
    bb.simulate_many(table.head(2), threads=1)
    bb.simulate_many(table.head(2), threads=2)
    print(f"\nsimulate_many, {n_points} points x {n_periods // 4:.0e} periods")
    times = {}
    for threads in sorted({1, min(2, numba.config.NUMBA_NUM_THREADS)}):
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
