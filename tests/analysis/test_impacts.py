"""The statistics at impact per point (``analysis.impacts``) against what is known without the
code: exact exponentials for the decay fit, numpy's mean and standard error for the point
table, the closed form of the flux map's rho_1, and tables built to hold or to break each
claim C1-C3."""

import math

import numpy as np
import pandas as pd
import pytest

from bouncing_bead.analysis import impacts
from bouncing_bead.sim import impact_stats

N_LAGS = impact_stats.N_LAGS


@pytest.mark.parametrize("rate", [0.02, 0.2, 0.5])
def test_the_decay_fit_of_an_exponential_is_its_rate(rate):
    rho = np.exp(-rate * np.arange(1, N_LAGS + 1))
    got, curvature, lags = impacts.decay_fit(rho)
    assert got == pytest.approx(rate, rel=1e-12)
    assert curvature < 1e-12
    assert rho[lags - 1] > impacts.DECAY_FLOOR  # every lag above the floor, and no more
    assert lags == N_LAGS or rho[lags] <= impacts.DECAY_FLOOR


def test_the_decay_fit_stops_at_the_floor_and_needs_three_lags():
    rho = np.array([0.5, 0.25, 0.12, 0.04, 0.3] + [0.2] * (N_LAGS - 5))
    rate, _, lags = impacts.decay_fit(rho)
    assert lags == 3 and rate == pytest.approx(-np.polyfit([1, 2, 3], np.log(rho[:3]), 1)[0])
    assert np.isnan(impacts.decay_fit([0.5, 0.01] + [0.5] * (N_LAGS - 2))[0])
    bent = np.exp(-0.1 * np.arange(1, N_LAGS + 1) ** 1.5)
    assert impacts.decay_fit(bent)[1] > 0.1


def _runs(values, rho=None, sweep="free", eps=0.8, nu_c=0.0, gamma=2.0, n=1000):
    """A runs table of one point: the scalar statistics ``values`` (one per run), the clean
    rho_k of each run (rows of ``rho``; default exp(-0.3 k) with a run-to-run scatter)."""
    runs = len(values)
    k = np.arange(1, N_LAGS + 1)
    if rho is None:
        jitter = np.random.default_rng(3).normal(0.0, 0.01, (runs, N_LAGS))
        rho = np.exp(-0.3 * k) * (1 + jitter)
    row = {"sweep": [sweep] * runs, "eps": [eps] * runs, "nu_c": [nu_c] * runs,
           "gamma": [gamma] * runs, "impact_n": [n] * runs, "impact_rho_clean": list(rho),
           "impact_rho_all": list(rho), "impact_pairs_clean": [np.full(N_LAGS, n - 1)] * runs}
    for s in impacts.SCALARS:
        row[f"impact_{s}"] = list(values)
    for h in ("phase_hist", "velocity_hist", "speed_hist"):
        row[f"impact_{h}"] = [np.arange(64)] * runs
    return pd.DataFrame(row)


def test_the_point_table_is_the_mean_and_standard_error_over_the_runs():
    values = [0.1, 0.3, 0.2, np.nan]
    table = impacts.point_table(_runs(values))
    assert len(table) == 1
    row = table.iloc[0]
    finite = np.array(values[:3])
    assert row["resultant"] == pytest.approx(finite.mean())
    assert row["resultant_se"] == pytest.approx(finite.std(ddof=1) / math.sqrt(3))
    assert row["n_resultant"] == 3 and row["n_runs"] == 4 and row["n_impacts"] == 4000
    assert row["decay_rate"] == pytest.approx(0.3, abs=3 * row["decay_rate_se"])
    assert row["decay_ratio"] == pytest.approx(row["decay_rate"] / -math.log(0.8))
    np.testing.assert_array_equal(row["phase_hist"], 4 * np.arange(64))
    with pytest.raises(ValueError, match="impact_statistics = 0"):
        impacts.point_table(_runs(values).drop(columns=["impact_resultant"]))


def _acf(x, lags=N_LAGS):
    x = x - x.mean()
    return np.array([(x[:-k] * x[k:]).mean() for k in range(1, lags + 1)]) / (x**2).mean()


def test_an_exact_ar1_is_exponential_within_its_errors_and_a_bent_decay_is_not():
    """Runs of an AR(1) x' = phi x + noise (rho_k = phi^k exactly) through the point table: the
    weighted fit finds rate -ln phi and no bend; a decay that is not exponential (the sum of
    two AR(1) of different rates) is refused by the chi^2."""
    rng = np.random.default_rng(7)
    n, runs, phi = 20_000, 8, 0.8

    def ar1(p):
        x = np.empty(n)
        x[0] = rng.normal()
        e = rng.normal(size=n)
        for i in range(1, n):
            x[i] = p * x[i - 1] + e[i]
        return x

    exact = [_acf(ar1(phi)) for _ in range(runs)]
    row = impacts.point_table(_runs([0.2] * runs, rho=exact, n=n)).iloc[0]
    assert row["decay_rate"] == pytest.approx(-math.log(phi), abs=3 * row["decay_rate_se"])
    assert row["decay_p"] > 0.01
    bent = [_acf(ar1(0.95) + 2.0 * ar1(0.3)) for _ in range(runs)]
    assert impacts.point_table(_runs([0.2] * runs, rho=bent, n=n)).iloc[0]["decay_p"] < 1e-3


def test_uniform_phases_do_not_pass_for_impacts_that_avoid_randomness():
    """C1 on runs whose phases are uniform (the resultant of 20000 uniform phases per run):
    the claim must not come out as holding."""
    rng = np.random.default_rng(11)
    n, runs = 20_000, 8
    res = [abs(np.exp(1j * rng.uniform(0, 2 * np.pi, n)).mean()) for _ in range(runs)]
    frame = _runs(res, n=n)
    frame["impact_velocity_corr1"] = rng.normal(0.0, 1 / math.sqrt(n), runs)
    points = impacts.point_table(frame).assign(flux_map_decay_rate=0.5,
                                               limit_velocity_corr1=np.nan)
    t = impacts.claims_rows(points, STAR, [1.0, 2.5], CFG, 0.95)
    assert t.loc[t["claim"].str.startswith("C1"), "verdict"].iloc[0] != "agrees"


@pytest.mark.parametrize("eps", [0.95, 0.98])
def test_the_flux_maps_rho1_is_its_closed_form(eps):
    """The Monte Carlo of the map against rho_1 from its stationary law's moments (derived in
    ``flux_map_rho1``); (1 - rho_1) / (1 - eps) is 2.3, not the 1 of eps^k."""
    rho = impacts.flux_map(eps)
    assert rho[0] == pytest.approx(impacts.flux_map_rho1(eps), abs=0.004)
    assert 2.2 < (1 - impacts.flux_map_rho1(eps)) / (1 - eps) < 2.4


def _flux_map_numpy(eps, chains, steps, burn, seed):
    """``impacts.flux_map`` written in numpy, a step of all chains at a time: the rejection
    draws round by round (the phases of the chains not yet accepted, then their tests)."""
    rng = np.random.default_rng([seed, round(eps * 1e6)])
    v = np.full(chains, math.sqrt((1 + eps) / (2 * (1 - eps))))
    kept = np.empty((steps, chains))
    for t in range(steps + burn):
        u = np.empty(chains)
        todo = np.arange(chains)
        while len(todo):
            th = rng.uniform(0.0, 2 * math.pi, len(todo))
            ok = rng.uniform(0.0, 1.0, len(todo)) * (v[todo] + 1.0) < v[todo] - np.sin(th)
            u[todo[ok]] = -np.sin(th[ok])
            todo = todo[~ok]
        v = eps * v + (1 + eps) * u
        if t >= burn:
            kept[t - burn] = v
    x = kept - kept.mean()
    return np.array([(x[:-k] * x[k:]).mean() for k in range(1, N_LAGS + 1)]) / (x**2).mean()


@pytest.mark.parametrize("eps", [0.3, 0.88])
def test_the_flux_maps_compiled_chains_are_the_numpy_ones(eps):
    """The compiled chains draw what the numpy version draws, in its order: the same rho_k,
    bit for bit (at eps 0.3 the slow beads are rejected many times in a row)."""
    args = dict(chains=300, steps=400, burn=50, seed=7)
    assert np.array_equal(impacts.flux_map(eps, **args), _flux_map_numpy(eps, **args))


def _points(resultant, c1, rho_rate, limit_c1=-0.1, c1_at_large=None):
    rows = []
    for g in (1.0, 1.5, 2.0, 2.5):
        base = {"sweep": "free", "eps": 0.8, "nu_c": 0.0, "gamma": g, "n_impacts": 10**5,
                "resultant": resultant, "resultant_se": 0.002, "velocity_corr1": c1,
                "velocity_corr1_se": 0.003, "decay_rate": rho_rate, "decay_curvature": 0.01,
                "decay_p": 0.5, "decay_ratio": rho_rate / -math.log(0.8), "n_runs": 8,
                "flux_map_decay_rate": 0.5, "limit_velocity_corr1": limit_c1}
        rows.append(base)
        for nu in (1.0, 30.0, 1000.0):
            c = c1_at_large if (c1_at_large is not None and nu == 1000.0) else limit_c1
            rows.append(dict(base, sweep="collisions" if nu < 30 else "limit", nu_c=nu,
                             velocity_corr1=c))
    return pd.DataFrame(rows)


CFG = {"gamma": 2.0, "memory_level": 0.05}
STAR = pd.DataFrame({"eps": [0.8], "nu_c_star": [0.5]})


def verdicts(points):
    t = impacts.claims_rows(points, STAR, [1.0, 2.5], CFG, 0.95)
    return dict(zip(t["claim"].str[:2], t["verdict"], strict=True))


def test_the_claims_hold_on_a_table_made_to_hold_them():
    got = verdicts(_points(resultant=0.3, c1=-0.2, rho_rate=0.22, c1_at_large=0.001))
    assert got == {"C1": "agrees", "C2": "agrees", "C3": "agrees"}


def test_the_claims_fail_on_a_table_made_to_break_them():
    # phases as uniform as 1e5 impacts allow, no memory; a bent decay; memory at large nu_c
    pts = _points(resultant=0.001, c1=0.0, rho_rate=0.22, limit_c1=-0.15)
    pts["decay_p"] = 1e-6
    got = verdicts(pts)
    assert got == {"C1": "disagrees", "C2": "disagrees", "C3": "disagrees"}
    memory, _ = impacts.memory_table(pts, STAR, 2.0, 0.05, 0.95)
    assert memory["nu_gone"].iloc[0] == 1.0  # at the limit's from the first nu_c > 0
