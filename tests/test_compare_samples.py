"""tools/compare_samples.py on real parquet files: twin runs drawn as known samples pass, a
bias or a spread wider than the runs' errors fails, shared-seed twins (z near 0) pass, and the
deterministic sweep never decides."""

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scipy import stats

_PATH = Path(__file__).resolve().parents[1] / "tools" / "compare_samples.py"
_spec = importlib.util.spec_from_file_location("compare_samples", _PATH)
compare_samples = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(compare_samples)

SEM = 0.05


def _runs(sweep, n, nu_c, rng, scatter):
    """Four replicates per Gamma, each run's mean 5 Gamma + a draw of N(0, scatter^2), its
    reported standard error SEM."""
    gamma = np.repeat(np.linspace(1.0, 3.0, n // 4), 4)[:n]
    return pd.DataFrame({
        "sweep": sweep, "eps": 0.8, "nu_c": nu_c, "gamma": gamma,
        "replicate": np.tile(np.arange(4), n // 4)[:n],
        "mean_H": 5.0 * gamma + scatter * rng.normal(size=n), "sem_H": SEM,
        "attractor": "chaotic",
        "final_phase": rng.uniform(0, 6.28, n), "final_v": rng.normal(size=n),
    })


def _write(root, tables):
    (root / "tables").mkdir(parents=True)
    for sweep, t in tables.items():
        t.to_parquet(root / "tables" / f"runs_{sweep}.parquet")
    return root


def _pair(tmp_path, shift=0.0, spread=1.0, inflation=1.0, shared_limit=False, seed=1):
    """Before and after, each run an independent draw about the point's mean with a scatter
    ``inflation`` times its reported SEM (1.3-1.8 at intermittent points of the real runs);
    after, ``spread`` times that scatter and shifted by ``shift`` times the pair's combined
    scatter. The limit sweep's twins either independent too or, with shared_limit, the same
    trajectory (equal final state, means a hair apart)."""
    rng = np.random.default_rng(seed)
    scatter = inflation * SEM
    before = {s: _runs(s, n, nu, rng, scatter) for s, n, nu in
              [("collisions", 800, 0.1), ("free", 800, 0.0), ("limit", 200, 1000.0),
               ("deterministic", 200, 0.0)]}
    after = {}
    for s, t in before.items():
        a = t.copy()
        a["mean_H"] = (5.0 * t["gamma"] + shift * scatter * np.sqrt(1 + spread ** 2)
                       + spread * scatter * rng.normal(size=len(a)))
        a["final_phase"] = rng.uniform(0, 6.28, len(a))
        if s == "limit" and shared_limit:
            a["mean_H"] = t["mean_H"] + 1e-6 * SEM * rng.normal(size=len(a))
            a["final_phase"] = t["final_phase"]
        if s == "deterministic":  # exempt: whatever it does decides nothing
            a["mean_H"] += 100 * SEM
        after[s] = a
    return _write(tmp_path / "before", before), _write(tmp_path / "after", after)


def _main(monkeypatch, before, after):
    monkeypatch.setattr(sys, "argv", ["compare_samples", str(before), str(after)])
    return compare_samples.main()


def test_independent_samples_of_the_same_process_pass(tmp_path, monkeypatch):
    assert _main(monkeypatch, *_pair(tmp_path)) == 0


def test_twins_that_share_their_trajectory_pass(tmp_path, monkeypatch):
    assert _main(monkeypatch, *_pair(tmp_path, shared_limit=True)) == 0


def test_errors_the_runs_underestimate_pass_on_the_replicates_spread(tmp_path, monkeypatch):
    # replicates scattering 1.6x their own errors, as at intermittent points: the runs' sem_H
    # alone would call two samples of one process different
    before, after = _pair(tmp_path, inflation=1.6)
    assert _main(monkeypatch, before, after) == 0
    both = pd.concat([compare_samples.paired(before, after, s) for s in ("free", "collisions")])
    assert compare_samples.one_sided(both["z_sem"].to_numpy()) < compare_samples.KS_P_MIN


@pytest.mark.parametrize("shift,spread", [(0.3, 1.0), (0.0, 1.5)])
def test_a_bias_or_a_wider_scatter_fails(tmp_path, monkeypatch, capsys, shift, spread):
    # a shift of 0.3 of the pair's scatter over 1800 runs is ~13 standard errors of the mean z;
    # replicates 1.5x as scattered after the change are precision lost (the F test; the z of
    # the pooled spread stays N(0, 1))
    assert _main(monkeypatch, *_pair(tmp_path, shift=shift, spread=spread, inflation=1.6)) == 1
    assert "FAIL" in capsys.readouterr().out


def test_replicate_z_is_students_t_of_the_other_replicates():
    # one point, n = 5 replicates a side, by hand: replicate r against the pooled variance of
    # the other 4 + 4 runs about their own means, 2 n - 4 = 6 degrees of freedom
    rng = np.random.default_rng(3)
    x0, x1 = rng.normal(size=5), rng.normal(size=5) + 0.5
    both = pd.DataFrame({"sweep": "free", "eps": 0.8, "nu_c": 0.0, "gamma": 1.5,
                         "mean_H_0": x0, "mean_H_1": x1, "z_sem": 0.0})
    z = compare_samples.replicate_z(both)["z"].to_numpy()
    for r in range(5):
        o0, o1 = np.delete(x0, r), np.delete(x1, r)
        s2 = (((o0 - o0.mean()) ** 2).sum() + ((o1 - o1.mean()) ** 2).sum()) / 6
        t = (x1[r] - x0[r]) / np.sqrt(2 * s2)
        assert z[r] == pytest.approx(stats.norm.ppf(stats.t.cdf(t, 6)), rel=1e-9)


def test_points_of_two_replicates_keep_the_z_of_their_errors():
    both = pd.DataFrame({"sweep": "free", "eps": 0.8, "nu_c": 0.0, "gamma": [1.5, 1.5],
                         "mean_H_0": [1.0, 2.0], "mean_H_1": [1.5, 1.0], "z_sem": [0.7, -0.2]})
    out = compare_samples.replicate_z(both)
    assert out["z"].tolist() == [0.7, -0.2] and set(out["z_from"]) == {"sem"}


def test_other_points_are_a_clear_error(tmp_path):
    before, after = _pair(tmp_path)
    t = pd.read_parquet(after / "tables" / "runs_free.parquet").iloc[1:]
    t.to_parquet(after / "tables" / "runs_free.parquet")
    with pytest.raises(SystemExit, match="runs_free: the two runs hold other points"):
        compare_samples.paired(before, after, "free")
