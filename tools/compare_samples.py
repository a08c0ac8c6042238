"""Compare two full runs whose kernels differ in rounding: as samples, not bits.

    uv run python tools/compare_samples.py BEFORE/results AFTER/results

A change that moves floating-point operations (a new contact step, say) changes a chaotic
run after a few hundred collisions, so ``compare_results.py`` finds differences everywhere.
What must hold instead is that the two runs agree at least as well as two independent samples
of the same process would. Each run of the sweeps' tables (``runs_<sweep>.parquet``, one row
per parameter point and replicate) is matched with its twin on those keys, and its mean
energy is compared by z = (mean_H_after - mean_H_before) / sqrt(sem_before^2 + sem_after^2)
where the run is a sample: chaotic in both, or with bead-bead renewals (nu_c > 0).

The error of a run's mean is taken from the replicates' own spread, not from the run's
``sem_H``: at intermittent points the replicates of one point scatter 1.3-1.8 times their own
standard errors (the batch-means error misses rare long excursions), and a cut on z built from
``sem_H`` fails there for no change of the code. At a point with n >= 3 replicates in each run,
the pair of replicate r is compared with the pooled variance of the *other* 2 (n - 1) runs of
the point, before and after (each about its own run's mean, so a shift between the codes does
not enter it):

    t = (mean_H_after - mean_H_before) / sqrt(2 s^2),   s^2 = (SS_before + SS_after) / (2 n - 4)

with SS leaving replicate r out; t follows Student's t with 2 n - 4 degrees of freedom where
the replicates are independent normal samples, and is mapped onto the standard normal with the
same tail probability (z = Phi^-1(F_t(t))). Points with fewer replicates keep the z of their
``sem_H``. Both z are printed; the tests below read the replicate one.

The twins share their seed, so they are not independent: where bead-bead renewals come often,
the same draws keep the two trajectories together, and z is far below 1 (at nu_c >= 3 the two
end in the same state to 1e-6). So the tests are one-sided, against a standard normal:

* none has |z| > 4.5 (for ~10^4 normal draws, P(max |z| > 4.5) is about 7 %);
* |z| is not stochastically larger than |N(0, 1)| (one-sided Kolmogorov-Smirnov, p > 0.01):
  no wider spread than independent samples would show;
* the mean of z is 0 within 4 of its standard errors: no bias;
* the replicates after the change scatter no more than before (one-sided F test of the pooled
  within-point variances, each point weighted by its squared standard error, p > 0.01): a
  precision the change lost would widen the replicate error above and pass the z tests.

Where the twins have decorrelated (their final states differ by more than 1e-6) and renewals
are rare (nu_c <= 0.3), they are independent samples, and the two-sided test is printed per
nu_c too, for the record. The other runs (a periodic orbit, a sticking cycle, a stuck bead,
at nu_c = 0) have a mean that round-off does not choose unless the attractor changes: their
largest relative change and the attractors that changed are printed. The deterministic sweep
(the paper's release, whose cycles round-off picks) is exempt and printed the same way. Then
the fitted constants (``constants*.csv``, ``limit_constants.csv``) side by side, with their
shift in units of the larger standard error. Exits 1 if a test above fails.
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
BIAS_SE_MAX = 4.0
F_P_MIN = 0.01
MIN_REPLICATES = 3
"""Fewer replicates per point in a run: the z of the runs' own ``sem_H``."""
DECORRELATED = 1e-6
"""Final phase (rad) or velocity (A omega) apart by more than this: the twins have parted."""
RARE_RENEWALS = 0.3


def runs(results: Path, sweep: str) -> pd.DataFrame:
    path = results / "tables" / f"runs_{sweep}.parquet"
    if not path.is_file():
        raise SystemExit(f"compare_samples: {path} not found (a full run's results/ is expected)")
    return pd.read_parquet(path)


def paired(before: Path, after: Path, sweep: str) -> pd.DataFrame:
    a, b = runs(before, sweep), runs(after, sweep)
    cols = KEYS + ["mean_H", "sem_H", "attractor", "final_phase", "final_v"]
    both = a[cols].merge(b[cols], on=KEYS, suffixes=("_0", "_1"), validate="one_to_one")
    if len(both) != len(a) or len(both) != len(b):
        raise SystemExit(f"compare_samples: runs_{sweep}: the two runs hold other points "
                         f"({len(a)} and {len(b)} rows, {len(both)} in common)")
    same = both["mean_H_0"].to_numpy() == both["mean_H_1"].to_numpy()
    both["sample"] = ((both["nu_c"] > 0) | ((both["attractor_0"] == "chaotic")
                                            & (both["attractor_1"] == "chaotic"))) & ~same
    both["same_bits"] = same
    both["z_sem"] = (both["mean_H_1"] - both["mean_H_0"]) / np.sqrt(both["sem_H_0"] ** 2
                                                                   + both["sem_H_1"] ** 2)
    both = replicate_z(both)
    dphase = np.abs(np.angle(np.exp(1j * (both["final_phase_1"] - both["final_phase_0"]))))
    both["parted"] = (dphase > DECORRELATED) | (
        (both["final_v_1"] - both["final_v_0"]).abs() > DECORRELATED)
    return both


POINT = ["sweep", "eps", "nu_c", "gamma"]


def replicate_z(both: pd.DataFrame) -> pd.DataFrame:
    """Add the point's replicate count ``n``, its sums of squares about each run's mean
    (``ss_0``, ``ss_1``) and ``z``: the replicate z of the module's doc where the point has at
    least ``MIN_REPLICATES`` replicates and a nonzero spread, else ``z_sem``."""
    gid = both.groupby(POINT, sort=False).ngroup()
    n = gid.map(gid.value_counts()).to_numpy(float)
    z = both["z_sem"].to_numpy(float).copy()
    loo = np.zeros(len(both))
    for side in ("0", "1"):
        x = both[f"mean_H_{side}"]
        dev = (x - x.groupby(gid).transform("mean")).to_numpy(float)
        ss = pd.Series(dev ** 2).groupby(gid.to_numpy()).transform("sum").to_numpy()
        both[f"ss_{side}"] = ss
        with np.errstate(divide="ignore", invalid="ignore"):
            # the sum of squares of the other n - 1 replicates about their own mean
            loo += ss - n / (n - 1.0) * dev ** 2
    df = 2.0 * n - 4.0
    ok = (n >= MIN_REPLICATES) & (loo > 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (both["mean_H_1"].to_numpy(float) - both["mean_H_0"].to_numpy(float)) / np.sqrt(
            2.0 * loo / df)
    tail = stats.t.sf(np.abs(t[ok]), df[ok])
    z[ok] = np.sign(t[ok]) * stats.norm.isf(tail)
    both["n"] = n
    both["z"] = z
    both["z_from"] = np.where(ok, "replicates", "sem")
    return both


def scatter_ratio(t: pd.DataFrame) -> tuple[float, float, float]:
    """The pooled within-point variance of the runs after the change over that before, each
    point weighted by 1 / (its mean squared ``sem_H``), with its degrees of freedom (both
    sides the same) and the one-sided p of an F test that the after side scatters more.
    Points of ``MIN_REPLICATES`` replicates or more, sampled runs only."""
    pts = t[t["sample"] & (t["n"] >= MIN_REPLICATES)].groupby(POINT, sort=False).agg(
        ss_0=("ss_0", "first"), ss_1=("ss_1", "first"), n=("n", "first"),
        sem2=("sem_H_0", lambda s: float(np.mean(s.to_numpy() ** 2))),
        sem2_1=("sem_H_1", lambda s: float(np.mean(s.to_numpy() ** 2))))
    pts = pts[(pts["sem2"] + pts["sem2_1"]) > 0]
    if pts.empty:
        return math.nan, 0.0, math.nan
    w = 2.0 / (pts["sem2"] + pts["sem2_1"])
    dof = float((pts["n"] - 1).sum())
    ratio = float((w * pts["ss_1"]).sum() / (w * pts["ss_0"]).sum())
    return ratio, dof, float(stats.f.sf(ratio, dof, dof))


def one_sided(z: np.ndarray) -> float:
    """p of |z| being stochastically larger than |N(0, 1)| (one-sided KS)."""
    return float(stats.kstest(np.abs(z), stats.halfnorm.cdf, alternative="less").pvalue)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("before", type=Path)
    ap.add_argument("after", type=Path)
    args = ap.parse_args()
    tables = {sweep: paired(args.before, args.after, sweep) for sweep in SAMPLED + EXEMPT}

    print(f"{'sweep':>13} {'runs':>5} {'same bits':>9} {'samples':>7} {'max |z|':>7} "
          f"{'sd z':>5} {'other runs':>10} {'max rel. change':>15} {'attractor changed':>17}")
    for sweep, t in tables.items():
        z = t.loc[t["sample"], "z"].to_numpy()
        rest = t[~t["sample"] & ~t["same_bits"]]
        rel = ((rest["mean_H_1"] - rest["mean_H_0"]).abs() / rest["mean_H_0"].abs()).max()
        changed = int((t["attractor_0"] != t["attractor_1"]).sum())
        print(f"{sweep:>13} {len(t):5d} {int(t['same_bits'].sum()):9d} {len(z):7d} "
              f"{np.abs(z).max() if len(z) else math.nan:7.2f} "
              f"{z.std(ddof=1) if len(z) > 1 else math.nan:5.2f} {len(rest):10d} "
              f"{rel if len(rest) else math.nan:15.2e} {changed:17d}"
              + ("   (exempt)" if sweep in EXEMPT else ""))

    sampled = pd.concat([tables[s] for s in SAMPLED])
    z = sampled.loc[sampled["sample"], "z"].to_numpy()
    failed = False
    if len(z) < 2:
        print(f"\nall sampled runs: {len(z)} samples (the means are the same bits)")
    else:
        zmax = float(np.abs(z).max())
        p = one_sided(z)
        bias = z.mean() / (z.std(ddof=1) / math.sqrt(len(z)))
        print(f"\nall sampled runs: {len(z)} z-scores, mean {z.mean():+.4f} ({bias:+.2f} of its "
              f"standard errors), sd {z.std(ddof=1):.3f}, max |z| {zmax:.2f}; "
              f"|z| wider than |N(0,1)|: one-sided KS p = {p:.3f}")
        rows = sampled[sampled["sample"]]
        z_sem = rows["z_sem"].to_numpy()
        n_rep = int((rows["z_from"] == "replicates").sum())
        print(f"  z from the replicates' spread at {n_rep} of {len(z)} (the others: from "
              f"sem_H); for the record, z from sem_H everywhere: sd {z_sem.std(ddof=1):.3f}, "
              f"max |z| {np.abs(z_sem).max():.2f}, one-sided KS p = {one_sided(z_sem):.3f}")
        ratio, dof, p_f = scatter_ratio(sampled)
        print(f"  replicate scatter after / before (pooled, {dof:.0f} degrees of freedom each): "
              f"{ratio:.4f}, one-sided F p = {p_f:.3f}")
        checks = [(zmax <= Z_MAX, f"max |z| <= {Z_MAX}"),
                  (p > KS_P_MIN, f"one-sided KS p > {KS_P_MIN}"),
                  (abs(bias) <= BIAS_SE_MAX, f"|mean z| <= {BIAS_SE_MAX} standard errors"),
                  (not p_f < F_P_MIN, f"replicates scatter no more: one-sided F p > {F_P_MIN}")]
        for ok, what in checks:
            print(f"  {'ok  ' if ok else 'FAIL'} {what}")
            failed |= not ok
    print(f"\nparted twins (final states > {DECORRELATED:g} apart), nu_c <= {RARE_RENEWALS:g}: "
          "independent samples, two-sided KS against N(0, 1)")
    for (sweep, nu_c), g in sampled[sampled["sample"] & sampled["parted"]
                                    & (sampled["nu_c"] <= RARE_RENEWALS)].groupby(["sweep",
                                                                                   "nu_c"]):
        zz = g["z"].to_numpy()
        if len(zz) > 2:
            print(f"  {sweep:>10} nu_c {nu_c:<6g} {len(zz):5d} runs, mean {zz.mean():+.3f}, "
                  f"sd {zz.std(ddof=1):.3f}, KS p = {stats.kstest(zz, 'norm').pvalue:.3f}")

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
