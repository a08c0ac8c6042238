"""Compare two full runs whose kernels differ in rounding: as independent samples, not bits.

    uv run python tools/compare_samples.py BEFORE/results AFTER/results

A change that moves floating-point operations (a new contact step, say) changes a chaotic
run after a few hundred collisions, so ``compare_results.py`` finds differences everywhere.
What must hold instead is that the two runs agree as two independent samples of the same
process would. For each run of the sweeps' tables (``runs_<sweep>.parquet``, one row per
parameter point and replicate, matched on those keys):

* a run that is chaotic in both (or has bead-bead renewals, nu_c > 0: a Poisson process
  either way) gives z = (mean_H_after - mean_H_before) / sqrt(sem_before^2 + sem_after^2);
  over all of them the z-scores must look like draws of a standard normal (Kolmogorov-Smirnov
  p > 0.01) and none may exceed |z| > 4.5 (for ~10^4 normal draws, P(max |z| > 4.5) ~ 7 %);
* every other run (a periodic orbit, a sticking cycle, a stuck bead, at nu_c = 0) has a mean
  that round-off does not choose unless the attractor changes: it is compared by its
  relative change, and a change of attractor is counted;
* the deterministic sweep (deterministic release, whose cycles round-off picks) is exempt:
  its shifts are printed, as the attractors it ends on.

Then the fitted constants (``constants*.csv``, ``limit_constants.csv``) side by side, with
the shift in units of their standard error. Exits 1 if a test above fails; prints its
figures either way. Runs with identical bits on both sides are counted apart (z = 0 exactly
is not a draw).
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np
import pandas as pd
from scipy import stats

KEYS = ["sweep", "eps", "nu_c", "gamma", "replicate"]
SAMPLED = ("collisions", "free", "limit")
EXEMPT = ("deterministic",)
Z_MAX = 4.5
KS_P_MIN = 0.01


def runs(results: Path, sweep: str) -> pd.DataFrame:
    path = results / "tables" / f"runs_{sweep}.parquet"
    if not path.is_file():
        raise SystemExit(f"compare_samples: {path} not found (a full run's results/ is expected)")
    return pd.read_parquet(path)


def paired(before: Path, after: Path, sweep: str) -> pd.DataFrame:
    a, b = runs(before, sweep), runs(after, sweep)
    cols = KEYS + ["mean_H", "sem_H", "attractor"]
    both = a[cols].merge(b[cols], on=KEYS, suffixes=("_0", "_1"), validate="one_to_one")
    if len(both) != len(a) or len(both) != len(b):
        raise SystemExit(f"compare_samples: runs_{sweep}: the two runs hold other points "
                         f"({len(a)} and {len(b)} rows, {len(both)} in common)")
    return both


def zscores(both: pd.DataFrame):
    same = both["mean_H_0"].to_numpy() == both["mean_H_1"].to_numpy()
    stochastic = (both["nu_c"] > 0) | ((both["attractor_0"] == "chaotic")
                                       & (both["attractor_1"] == "chaotic"))
    se = np.sqrt(both["sem_H_0"] ** 2 + both["sem_H_1"] ** 2)
    z = (both["mean_H_1"] - both["mean_H_0"]) / se
    usable = stochastic & ~same & np.isfinite(z)
    return z[usable].to_numpy(), int((stochastic & same).sum()), usable, stochastic


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("before", type=Path)
    ap.add_argument("after", type=Path)
    args = ap.parse_args()
    all_z, failed = [], False
    print(f"{'sweep':>13} {'runs':>5} {'z-scored':>8} {'same bits':>9} {'max |z|':>7} "
          f"{'KS p':>6} {'other runs':>10} {'max rel. change':>15} {'attractor changed':>17}")
    for sweep in SAMPLED + EXEMPT:
        both = paired(args.before, args.after, sweep)
        z, n_same, usable, stochastic = zscores(both)
        rest = both[~stochastic]
        rel = ((rest["mean_H_1"] - rest["mean_H_0"]).abs() / rest["mean_H_0"].abs()).max()
        changed = int((rest["attractor_0"] != rest["attractor_1"]).sum())
        p = stats.kstest(z, "norm").pvalue if len(z) > 1 else math.nan
        zmax = np.abs(z).max() if len(z) else math.nan
        print(f"{sweep:>13} {len(both):5d} {len(z):8d} {n_same:9d} {zmax:7.2f} {p:6.3f} "
              f"{len(rest):10d} {rel if len(rest) else math.nan:15.2e} {changed:17d}"
              + ("   (exempt)" if sweep in EXEMPT else ""))
        if sweep in SAMPLED:
            all_z.append(z)
    z = np.concatenate(all_z)
    if len(z) < 2:
        print(f"\nall sampled runs: {len(z)} z-scores (the means are the same bits)")
    else:
        p = stats.kstest(z, "norm").pvalue
        zmax = float(np.abs(z).max())
        print(f"\nall sampled runs: {len(z)} z-scores, mean {z.mean():+.3f}, "
              f"sd {z.std(ddof=1):.3f}, max |z| {zmax:.2f}, KS p = {p:.3f}")
    if len(z) >= 2 and (p <= KS_P_MIN or zmax > Z_MAX):
        failed = True
        print(f"FAIL: the z-scores are not those of a standard normal (KS p <= {KS_P_MIN} or "
              f"max |z| > {Z_MAX})")
    print("\nfitted constants (shift in units of the larger standard error)")
    for name in ("constants.csv", "constants_free.csv", "limit_constants.csv"):
        fa, fb = args.before / "tables" / name, args.after / "tables" / name
        if not (fa.is_file() and fb.is_file()):
            continue
        a, b = pd.read_csv(fa), pd.read_csv(fb)
        key = a.columns[0]
        if "value" not in a.columns or "se" not in a.columns:
            continue
        m = a[[key, "value", "se"]].merge(b[[key, "value", "se"]], on=key, suffixes=("_0", "_1"))
        for r in m.itertuples(index=False):
            se = max(r.se_0, r.se_1)
            shift = (r.value_1 - r.value_0) / se if se > 0 else math.nan
            print(f"  {name:20s} {getattr(r, key):24s} {r.value_0:12.5g} -> {r.value_1:12.5g}"
                  f"  (se {r.se_0:.2g} / {r.se_1:.2g}; shift {shift:+.2f} se)")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
