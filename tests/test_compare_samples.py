"""tools/compare_samples.py on real parquet files: twin runs drawn as known samples pass, a
bias or a spread wider than the runs' errors fails, shared-seed twins (z near 0) pass, and the
deterministic sweep never decides."""

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

_PATH = Path(__file__).resolve().parents[1] / "tools" / "compare_samples.py"
_spec = importlib.util.spec_from_file_location("compare_samples", _PATH)
compare_samples = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(compare_samples)

SEM = 0.05


def _runs(sweep, n, nu_c, rng):
    gamma = np.repeat(np.linspace(1.0, 3.0, n // 4), 4)[:n]
    return pd.DataFrame({
        "sweep": sweep, "eps": 0.8, "nu_c": nu_c, "gamma": gamma,
        "replicate": np.tile(np.arange(4), n // 4)[:n],
        "mean_H": 5.0 * gamma, "sem_H": SEM, "attractor": "chaotic",
        "final_phase": rng.uniform(0, 6.28, n), "final_v": rng.normal(size=n),
    })


def _write(root, tables):
    (root / "tables").mkdir(parents=True)
    for sweep, t in tables.items():
        t.to_parquet(root / "tables" / f"runs_{sweep}.parquet")
    return root


def _pair(tmp_path, shift=0.0, spread=1.0, shared_limit=False, seed=1):
    """Before and after: each sampled run's two means differ by a draw of
    N(shift, spread^2 (2 SEM^2)), independent final states; the limit sweep's twins either
    independent too or, with shared_limit, the same trajectory (equal final state, means a
    hair apart)."""
    rng = np.random.default_rng(seed)
    before = {s: _runs(s, n, nu, rng) for s, n, nu in
              [("collisions", 800, 0.1), ("free", 800, 0.0), ("limit", 200, 1000.0),
               ("deterministic", 200, 0.0)]}
    after = {}
    for s, t in before.items():
        a = t.copy()
        a["mean_H"] += SEM * np.sqrt(2) * (shift + spread * rng.normal(size=len(a)))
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


@pytest.mark.parametrize("shift,spread", [(0.3, 1.0), (0.0, 1.5)])
def test_a_bias_or_a_wider_spread_fails(tmp_path, monkeypatch, capsys, shift, spread):
    # 0.3 of the combined error over 1800 runs is ~13 standard errors of the mean; a spread 1.5
    # times the runs' own errors is what underestimated errors or a changed process would give
    assert _main(monkeypatch, *_pair(tmp_path, shift=shift, spread=spread)) == 1
    assert "FAIL" in capsys.readouterr().out


def test_other_points_are_a_clear_error(tmp_path):
    before, after = _pair(tmp_path)
    t = pd.read_parquet(after / "tables" / "runs_free.parquet").iloc[1:]
    t.to_parquet(after / "tables" / "runs_free.parquet")
    with pytest.raises(SystemExit, match="runs_free: the two runs hold other points"):
        compare_samples.paired(before, after, "free")
