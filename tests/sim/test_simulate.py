"""The public API: conservation laws, sticking, Poisson events, determinism, input checks."""

import math
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest
from scipy import stats

import bouncing_bead as bb
from tests.support import brute_first_root


def test_energy_bookkeeping_per_collision():
    gamma, eps = 2.0, 0.88
    df = bb.trajectory(gamma, eps, h0=4.0, v0=0.0, phase0=0.3, n_collisions=3000)
    ev = df["event"].to_numpy()
    vb, va, ph = (df[c].to_numpy() for c in ("v_before", "v_after", "phase"))
    # Eq. (2) at every collision the bead bounces from
    bounce = ev == "collision"
    assert bounce.sum() > 2900
    np.testing.assert_allclose(va[bounce], ((1 + eps) * -np.sin(ph) - eps * vb)[bounce],
                               atol=1e-12)
    # H_b is conserved in flight: after bounce n it equals H_b just before the next contact
    nxt = bounce[:-1] & (ev[1:] != "release")
    h_after = (0.5 * gamma * va[:-1] ** 2 + np.cos(ph[:-1]))[nxt]
    h_before = (0.5 * gamma * vb[1:] ** 2 + np.cos(ph[1:]))[nxt]
    np.testing.assert_allclose(h_before, h_after, rtol=1e-10, atol=1e-10)


def test_collision_times_agree_with_an_independent_event_finder():
    """Second method: replay the first collisions with the brute-force root search."""
    gamma, eps = 1.7, 0.8
    df = bb.trajectory(gamma, eps, h0=2.0, v0=0.3, phase0=1.0, n_collisions=25)
    t, theta, h, v = 0.0, 1.0, 2.0, 0.3
    for row in df.itertuples():
        s0 = 0.0 if t == 0.0 else 1e-6
        s = brute_first_root(gamma, h, v, theta, s0, 60.0, step=1e-3)
        t += s
        theta = (theta + s) % (2 * math.pi)
        assert row.time == pytest.approx(t, abs=1e-7)
        vin = v - s / gamma
        h, v = math.cos(theta), (1 + eps) * -math.sin(theta) - eps * vin
        t, theta, v = row.time, row.phase, row.v_after  # re-anchor on the simulator's state


def test_takeoff_from_rest_at_gamma_cos_equal_one():
    gamma = 2.0
    df = bb.trajectory(gamma, 0.5, h0=None, v0=None, phase0=math.pi, n_collisions=3, stuck=True,
                       release_noise=0.0)  # the exact release (the default delays it)
    first = df.iloc[0]
    assert first["event"] == "release"
    assert gamma * math.cos(first["phase"]) == pytest.approx(1.0, abs=1e-12)
    assert math.sin(first["phase"]) < 0
    assert first["phase"] == pytest.approx(2 * math.pi - math.acos(1 / gamma), abs=1e-12)


@pytest.mark.parametrize("gamma", [0.3, 0.8, 0.999])
def test_bead_at_rest_below_gamma_one_stays_for_the_whole_run(gamma):
    state = bb.State(phase=2.0, h=math.cos(2.0), v=-math.sin(2.0), stuck=True)
    r = bb.simulate(gamma, 0.7, n_periods=50, n_transient=3, state=state)
    assert r.status == "ok" and r.attractor == "stuck"
    assert r.stuck_fraction == pytest.approx(1.0, abs=1e-12)
    assert r.n_collisions == 0
    # <Gamma sin^2/2 + cos> over whole periods is Gamma/4
    assert r.mean_H == pytest.approx(gamma / 4, abs=1e-12)


def test_dropped_bead_below_gamma_1_without_periodic_orbit_ends_stuck():
    eps = 0.5
    gamma = 0.5 * bb.gamma_k(1, eps)  # no period-1 orbit, and Gamma < 1
    r = bb.simulate(gamma, eps, n_periods=100, n_transient=100, h0=3.0, phase0=0.0)
    assert r.attractor == "stuck" and r.final_state.stuck
    assert r.mean_H == pytest.approx(gamma / 4, abs=1e-9)


def test_bead_bead_event_count_is_poisson():
    nu_c, n_periods, n_runs = 0.5, 400, 200
    counts = np.array([
        bb.simulate(1.8, 0.8, n_periods=n_periods, n_transient=5, nu_c=nu_c, seed=s).n_bead_events
        for s in range(n_runs)
    ])
    lam = nu_c * n_periods
    # mean: the sum of the counts is Poisson(n_runs * lam)
    total = counts.sum()
    assert stats.poisson.cdf(total, n_runs * lam) > 1e-4
    assert stats.poisson.sf(total - 1, n_runs * lam) > 1e-4
    # dispersion: (n - 1) s^2 / mean ~ chi2(n - 1) for Poisson counts
    d = (n_runs - 1) * counts.var(ddof=1) / counts.mean()
    assert 1e-4 < stats.chi2.cdf(d, n_runs - 1) < 1 - 1e-4


def test_renewals_do_not_make_sticks():
    # The sticking cutoff is on the time between two bounces. A renewal is not a bounce: if it
    # restarted that clock, every collision within the cutoff of a renewal would stick, a
    # share 1 - exp(-nu_c cutoff / 2 pi) of them (80 % here, with an exaggerated cutoff). In
    # the limit of frequent renewals sticking needs a chatter of bounces, which renewals break.
    r = bb.simulate(1.5, 0.8, nu_c=1000.0, cutoff=1e-2, n_periods=500, n_transient=50, seed=3,
                    release_noise=1e-3)
    assert r.n_collisions > 100
    assert r.n_sticks < 0.01 * r.n_collisions


def test_mean_and_batch_sem_agree_with_a_replay_of_the_collisions():
    """Second method for the time average: integrate H_b piecewise from the recorded collisions
    (numpy, outside the kernel) and form the batch means by hand."""
    gamma, eps, n_periods, nb = 2.6, 0.85, 5000, 20
    st = bb.initial_state(2)
    r = bb.simulate(gamma, eps, n_periods=n_periods, n_transient=0, state=st, n_batches=nb)
    t_end = 2 * np.pi * n_periods
    df = bb.trajectory(gamma, eps, h0=st.h, v0=st.v, phase0=st.phase,
                       n_collisions=r.n_collisions + 10, t_max=t_end)
    assert (df["event"] == "collision").all()  # no sticking in this stretch: H_b is piecewise flat
    t = np.r_[0.0, df["time"].to_numpy(), t_end]
    big_h = np.r_[0.5 * gamma * st.v**2 + st.h,
                  0.5 * gamma * df["v_after"].to_numpy() ** 2 + np.cos(df["phase"].to_numpy())]
    cum = np.r_[0.0, np.cumsum(big_h * np.diff(t))]

    def integral_to(x):
        i = np.clip(np.searchsorted(t, x, side="right") - 1, 0, len(big_h) - 1)
        return cum[i] + big_h[i] * (x - t[i])

    batch_means = np.diff(integral_to(np.linspace(0, t_end, nb + 1))) / (t_end / nb)
    assert r.mean_H == pytest.approx(batch_means.mean(), rel=1e-10)
    assert r.sem_H == pytest.approx(batch_means.std(ddof=1) / np.sqrt(nb), rel=1e-8)


@pytest.mark.slow
def test_same_seed_same_bits_in_another_process():
    code = ("import bouncing_bead as bb; r = bb.simulate(1.9, 0.85, n_periods=3000, nu_c=0.3, "
            "seed=99); print(r.mean_H.hex(), r.sem_H.hex(), r.n_collisions, r.n_bead_events)")
    out = [subprocess.run([sys.executable, "-c", code], check=True, capture_output=True,
                          text=True).stdout for _ in range(2)]
    r = bb.simulate(1.9, 0.85, n_periods=3000, nu_c=0.3, seed=99)
    here = f"{r.mean_H.hex()} {r.sem_H.hex()} {r.n_collisions} {r.n_bead_events}\n"
    assert out[0] == out[1] == here
    assert bb.simulate(1.9, 0.85, n_periods=3000, nu_c=0.3, seed=100).mean_H != r.mean_H


@pytest.mark.parametrize("threads", [2, 9])  # 9: more threads than runs
def test_simulate_many_equals_point_by_point(threads):
    table = pd.DataFrame({
        "gamma": [0.9, 1.2, 2.0, 2.5, 1.05, 3.0],
        "eps": [0.88, 0.7, 0.88, 0.95, 0.9, 0.5],
        "nu_c": [0.0, 0.0, 0.3, 1.0, 0.0, 0.0],
        "seed": [1, 2, 3, 4, 5, 6],
        "n_periods": [2000, 1000, 3000, 1500, 500, 800],
    })
    parallel = bb.simulate_many(table, threads=threads)
    serial = bb.simulate_many(table, threads=1)
    pd.testing.assert_frame_equal(parallel, serial, check_exact=True)
    for rec, row in zip(table.to_dict("records"), parallel.itertuples(), strict=True):
        r = bb.simulate(**rec)
        assert (row.mean_H, row.sem_H, row.n_collisions, row.attractor, row.final_h) == (
            r.mean_H, r.sem_H, r.n_collisions, r.attractor, r.final_state.h)


def test_final_state_continues_a_run():
    """Two halves chained through final_state give the same averages as one run over both
    (the exact model: a regularised release would draw from a stream the state does not
    carry). On the period-1 orbit, stable at (1.5, 0.5) (Gamma_1 = pi (1 - eps)/(1 + eps) = 1.05
    and below its flip bound 1.53): the second half's contact search, started from the cut, rounds
    otherwise than the whole run's, and on a stable orbit that difference decays, where in a
    chaotic run it would grow into another trajectory within a few hundred collisions."""
    kw = dict(gamma=1.5, eps=0.5, seed=4, release_noise=0.0, extrapolate_cycles=False)
    whole = bb.simulate(n_periods=2000, n_transient=0, **kw)
    first = bb.simulate(n_periods=1000, n_transient=0, **kw)
    second = bb.simulate(n_periods=1000, n_transient=0, state=first.final_state, **kw)
    assert (whole.attractor, whole.period) == ("periodic", 1)
    assert 0.5 * (first.mean_H + second.mean_H) == pytest.approx(whole.mean_H, rel=1e-9)


def test_budget_is_reported_not_hung():
    """Just above Gamma = 1 a released bead chatters back onto the plate every period, with
    ~log(cutoff)/log(eps) ~ 60 bounces: more than a budget of 10 events per period allows."""
    kw = dict(gamma=1.01, eps=0.9, n_periods=200, n_transient=0, max_events_per_period=10,
              state=bb.State(phase=3.0, h=math.cos(3.0), v=-math.sin(3.0), stuck=True))
    with pytest.raises(bb.SimulationBudgetError, match="max_events_per_period"):
        bb.simulate(**kw)
    assert bb.simulate(**kw, allow_incomplete=True).status == "event_budget"
    r = bb.simulate(**(kw | dict(max_events_per_period=2000)))
    # the bead sticks and is released once a period: a sticking cycle of one period
    assert r.status == "ok" and r.attractor == "sticking_cycle" and r.period == 1
    assert r.cycle_periods == 1 and r.n_sticks == 200
    assert r.n_bounces > 30  # the chattering cycle: many bounces, one release, per period


def test_budget_counts_every_renewal():
    """At nu_c = 1000 the loop makes most bead-bead events in a row (``loop.glide``): the run
    that hits its budget has made exactly that many events, each a renewal or a collision (a
    bead this fast never sticks), and no more."""
    from bouncing_bead.sim.api import _event_budget

    kw = dict(gamma=2.0, eps=0.9, nu_c=1000.0, n_periods=100, n_transient=0, seed=3,
              max_events_per_period=200, allow_incomplete=True)
    budget = _event_budget(0, 100, 200)
    cut = bb.simulate(**kw)
    assert cut.status == "event_budget" and cut.n_sticks == 0
    assert cut.n_bead_events + cut.n_collisions == budget
    whole = bb.simulate(**(kw | dict(max_events_per_period=2000)))
    assert whole.status == "ok" and whole.n_bead_events + whole.n_collisions > budget


@pytest.mark.parametrize(
    "kwargs,name",
    [
        (dict(eps=1.0), "eps"),
        (dict(eps=-0.1), "eps"),
        (dict(gamma=0.0), "gamma"),
        (dict(gamma=float("nan")), "gamma"),
        (dict(gamma="fast"), "gamma"),
        (dict(n_periods=0), "n_periods"),
        (dict(n_periods=2.5), "n_periods"),
        (dict(nu_c=-1.0), "nu_c"),
        (dict(cutoff=0.0), "cutoff"),
        (dict(h0=-2.0, phase0=0.0), "h0"),
        (dict(seed=-1), "seed"),
        (dict(n_transient=-5), "n_transient"),
    ],
)
def test_bad_input_names_the_parameter(kwargs, name):
    args = dict(gamma=1.5, eps=0.8, n_periods=10) | kwargs
    with pytest.raises(ValueError, match=name):
        bb.simulate(**args)


def test_simulate_many_names_the_bad_row_and_missing_column():
    with pytest.raises(ValueError, match="row 1: eps"):
        bb.simulate_many({"gamma": [1.5, 1.5], "eps": [0.8, 1.5], "n_periods": [10, 10]})
    with pytest.raises(ValueError, match="n_periods"):
        bb.simulate_many({"gamma": [1.5], "eps": [0.8]})


def test_point_seed_depends_on_the_point_only():
    assert bb.point_seed(0.88, 1.15, 0.0, 3) == bb.point_seed(0.88, 1.1500000000000001, 0.0, 3)
    seeds = {bb.point_seed(0.88, g, 0.0, r) for g in (1.0, 1.05) for r in range(4)}
    assert len(seeds) == 8


def test_a_bead_that_never_comes_down_is_labelled_so():
    """At Gamma = 1e6 a bead dropped from 10 A takes sqrt(2 * 10 * 1e6) ~ 4500 units of time
    (> 700 periods) to land: a 100-period window holds no collision."""
    r = bb.simulate(1e6, 0.9, n_periods=100, n_transient=0)
    assert r.n_collisions == 0 and r.attractor == "no_collision" and r.status == "ok"


@pytest.mark.parametrize("key, value", [("n_periods", 2**63), ("n_transient", 10**14),
                                        ("max_periods", 10**14)])
def test_run_lengths_beyond_the_range_are_refused_naming_the_key(key, value):
    kw = dict(n_periods=100)
    if key == "max_periods":
        kw.update(target_rel_se=0.01)
    kw[key] = value
    with pytest.raises(ValueError, match=rf"{key} must be <= 1e\+13, got {value}"):
        bb.simulate(2.0, 0.9, **kw)


@pytest.mark.slow
def test_ctrl_c_stops_a_run_that_would_take_years():
    """simulate(n_periods=1e12) in a fresh process: one SIGINT stops it within a few seconds
    (the kernel looks at the stop flag every ~10 ms of work) with SimulationInterrupted. The
    child says when its kernels are compiled (a signal during a compilation waits for it to
    end), then, from a thread of its own, when its main thread waits in Thread.join on the long
    run's kernel thread (the runner's worker: where Ctrl-C becomes SimulationInterrupted); the
    parent waits for each line, with a bound, instead of a fixed time."""
    import signal
    import time

    from tests.support import read_line

    # The child starts with SIGINT handled and unblocked whatever it inherits from this
    # process (in the full suite it inherited a disposition that kept SIGINT from it).
    code = ("import signal, threading, time\n"
            "signal.signal(signal.SIGINT, signal.default_int_handler)\n"
            "signal.pthread_sigmask(signal.SIG_UNBLOCK, [signal.SIGINT])\n"
            "import bouncing_bead as bb\n"
            "bb.simulate(2.0, 0.95, n_periods=10)\n"
            "print('ready', flush=True)\n"
            "import sys\n"
            "def waiting(main=threading.main_thread().ident):\n"
            "    f = sys._current_frames().get(main)\n"
            "    while f is not None and f.f_code.co_name != 'join':\n"
            "        f = f.f_back\n"
            "    return f is not None\n"
            "def announce(deadline=time.monotonic() + 60):\n"
            "    while not waiting() and time.monotonic() < deadline:\n"
            "        time.sleep(0.001)\n"
            "    print('running' if waiting() else 'no kernel thread', flush=True)\n"
            "threading.Thread(target=announce, daemon=True).start()\n"
            "bb.simulate(2.0, 0.95, n_periods=10**12, max_events_per_period=100)\n")
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        assert read_line(proc.stdout, 300, "the child's 'ready'").strip() == "ready"
        assert read_line(proc.stdout, 60, "the long run's start").strip() == "running"
        assert proc.poll() is None  # it cannot end by itself: 10^12 periods
        t0 = time.monotonic()
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60)
        assert time.monotonic() - t0 < 5.0
        assert proc.returncode != 0 and "SimulationInterrupted" in err
    finally:  # a failed assertion must not leave a run of 10^12 periods behind
        if proc.poll() is None:
            proc.kill()
            proc.wait(timeout=30)


def test_progress_bar_counts_the_finished_runs(capsys):
    table = pd.DataFrame({"gamma": [1.5, 2.0, 2.5], "eps": 0.9, "n_periods": 500})
    bb.simulate_many(table, progress=True)
    err = capsys.readouterr().err
    assert "simulate" in err and "3/3" in err
    bb.simulate_many(table, progress=False)
    assert "simulate" not in capsys.readouterr().err


@pytest.mark.slow
@pytest.mark.parametrize("threads", [1, 2])
def test_a_stopped_batch_keeps_the_runs_that_finished(monkeypatch, threads):
    """request_stop from another thread while simulate_many runs one long run after short
    ones, in one thread or two: the short runs' rows come back in the exception, equal to
    running them alone."""
    import importlib
    import threading

    from tests.support import wait_until

    simulate_module = importlib.import_module("bouncing_bead.sim.api")

    table = pd.DataFrame({"gamma": [1.5, 2.0, 2.0], "eps": [0.9, 0.9, 0.95],
                          "n_periods": [500, 500, 10**11], "seed": [1, 2, 3]})
    # The batch's progress counter (the kernel marks each finished run in ``done``), seen
    # through the runner call: the stop is asked once both short runs have finished, so while
    # the long one runs, not after a fixed time.
    counters = []
    call_kernel = simulate_module._call_kernel

    def watched(work, n_runs=1, done=None, progress=None):
        counters.append(done)
        return call_kernel(work, n_runs, done, progress)

    failure = []

    def stop_after_the_short_runs():
        try:
            wait_until(lambda: counters and counters[-1] is not None
                       and int(counters[-1].sum()) >= 2, 120, "the two short runs to finish")
        except AssertionError as err:
            failure.append(err)
        bb.request_stop()  # also on failure: the long run must not go on for 10^11 periods

    monkeypatch.setattr(simulate_module, "_call_kernel", watched)
    stopper = threading.Thread(target=stop_after_the_short_runs)
    stopper.start()
    with pytest.raises(bb.SimulationInterrupted) as info:
        bb.simulate_many(table, threads=threads, progress=False, max_events_per_period=100)
    stopper.join()
    assert not failure, failure[0]
    assert int(counters[-1].sum()) == 2  # the long run had not finished
    kept = info.value.partial
    assert list(kept["seed"]) == [1, 2]
    alone = bb.simulate_many(table.iloc[:2], threads=1)
    np.testing.assert_array_equal(kept["mean_H"], alone["mean_H"])


@pytest.mark.parametrize("cutoff", [2 * np.pi, 10.0])
def test_a_cutoff_of_a_plate_period_or_more_is_refused_with_the_reason(cutoff):
    # a flight shorter than the cutoff ends in a stick: a cutoff of one period (2 pi in units
    # of 1/omega) or more would stick every period-1 bounce, so the API refuses it as the
    # config's schema does
    with pytest.raises(ValueError, match=r"cutoff must be in \(0, 2 pi\).*period"):
        bb.simulate(1.5, 0.8, cutoff=cutoff, n_periods=10)
