"""``impacts`` and ``trajectory`` with renewals against what is known without them: the run's own
count of collisions, the impact law (Eq. 2), the plate's velocity, the trajectory of the same
start, and the Poisson statistics of the bead-bead events."""

import math

import numpy as np
import pytest

import bouncing_bead as bb


@pytest.mark.parametrize("gamma,eps,nu_c", [(2.2, 0.85, 0.0), (1.15, 0.9, 0.0), (2.5, 0.6, 30.0)])
def test_the_rows_are_the_collisions_of_the_runs_window(gamma, eps, nu_c):
    args = dict(nu_c=nu_c, n_periods=1500, n_transient=300, seed=4)
    imp = bb.impacts(gamma, eps, **args)
    run = bb.simulate(gamma, eps, **args, extrapolate_cycles=False)
    assert len(imp) == run.n_collisions
    assert int(imp["stuck"].sum()) == run.n_sticks
    t_w = 2 * math.pi * 300
    assert imp["time"].min() >= t_w and imp["time"].max() <= t_w + 2 * math.pi * 1500
    assert np.all(np.diff(imp["time"]) > 0)


def test_each_row_obeys_the_impact_law_and_the_plate_motion():
    eps = 0.8
    imp = bb.impacts(1.8, eps, nu_c=5.0, n_periods=3000, seed=2)
    u = imp["plate_velocity"].to_numpy()
    np.testing.assert_allclose(u, -np.sin(imp["phase"]), atol=1e-15)
    assert ((imp["phase"] >= 0) & (imp["phase"] < 2 * math.pi)).all()
    bounce = ~imp["stuck"].to_numpy()
    want = (1 + eps) * u[bounce] - eps * imp["v_before"].to_numpy()[bounce]  # Eq. (2)
    np.testing.assert_allclose(imp["v_after"].to_numpy()[bounce], want, rtol=1e-12, atol=1e-12)
    assert (imp["v_before"] < u).all()  # the bead comes down onto the plate


def test_at_nu_c_0_they_are_the_collisions_of_the_trajectory_of_the_same_start():
    start = dict(h0=3.0, v0=0.5, phase0=1.1)
    imp = bb.impacts(2.0, 0.88, n_periods=400, n_transient=0, seed=7, **start)
    traj = bb.trajectory(2.0, 0.88, n_collisions=len(imp), seed=7, **start)
    hits = traj[traj["event"].isin(["collision", "stick"])]
    for col in ("time", "phase", "v_before", "v_after"):
        np.testing.assert_array_equal(imp[col].to_numpy(), hits[col].to_numpy())


def test_renewed_marks_the_impacts_that_follow_a_renewal_of_the_trajectory():
    """The same start and seed at nu_c > 0: the trajectory lists the renewals themselves; an
    impact is ``renewed`` where one lies between it and the impact before."""
    start = dict(h0=2.0, v0=0.0, phase0=0.4)
    imp = bb.impacts(2.4, 0.8, nu_c=0.7, n_periods=300, n_transient=0, seed=11, **start)
    traj = bb.trajectory(2.4, 0.8, n_collisions=len(imp), nu_c=0.7, seed=11, max_rows=10_000,
                         **start)
    hit = traj["event"].isin(["collision", "stick"]).to_numpy()
    np.testing.assert_array_equal(imp["time"].to_numpy(), traj["time"].to_numpy()[hit])
    renewals = np.cumsum(traj["event"].to_numpy() == "renewal")[hit]
    want = np.diff(np.concatenate([[0], renewals])) > 0
    np.testing.assert_array_equal(imp["renewed"].to_numpy(), want)
    assert 0.1 < want.mean() < 0.9  # the comparison means something


def test_the_renewals_are_a_poisson_process():
    """Bead-bead events come at rate nu_c per plate period whatever the bead does: the times
    between the renewals a trajectory records are exponential with mean 2 pi / nu_c
    (Kolmogorov-Smirnov)."""
    from scipy import stats

    nu_c = 40.0
    traj = bb.trajectory(2.5, 0.6, h0=2.0, v0=0.0, phase0=0.3, n_collisions=300, nu_c=nu_c,
                         seed=5)
    times = traj["time"].to_numpy()[(traj["event"] == "renewal").to_numpy()]
    gaps = np.diff(times)
    assert len(gaps) > 1000
    assert stats.kstest(gaps, "expon", args=(0, 2 * math.pi / nu_c)).pvalue > 1e-3


def test_the_trajectory_records_renewals_at_their_rate():
    nu_c = 40.0
    traj = bb.trajectory(2.5, 0.6, h0=2.0, v0=0.0, phase0=0.3, n_collisions=200, nu_c=nu_c,
                         seed=5)
    n = int((traj["event"] == "renewal").sum())
    expected = nu_c * traj["time"].iloc[-1] / (2 * math.pi)
    assert abs(n - expected) < 5 * math.sqrt(expected)
    assert int(traj["event"].isin(["collision", "stick"]).sum()) == 200


def test_the_rows_are_bounded_and_the_bound_named():
    with pytest.raises(ValueError, match="max_rows=10"):
        bb.impacts(2.2, 0.85, n_periods=500, seed=1, max_rows=10)
    with pytest.raises(ValueError, match="max_rows=5"):
        bb.trajectory(2.5, 0.6, h0=2.0, v0=0.0, phase0=0.3, n_collisions=50, nu_c=100.0,
                      max_rows=5)
    with pytest.raises(TypeError, match="impacts.*relese_noise"):
        bb.impacts(2.2, 0.85, n_periods=10, relese_noise=0.0)
