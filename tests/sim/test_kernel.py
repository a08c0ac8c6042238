"""Kernels against independent oracles: brute-force root search, quadrature, uniformity tests."""

import math

import numpy as np
import pytest
from scipy import integrate, stats

from bouncing_bead.sim import plate, records, renewal, rng, sinusoid, tally
from tests.support import brute_first_root, gap

S = plate.SINUSOID


def flight_start(gamma, h, v, theta):
    """The sinusoid's first safe time of a flight from (h, v) at phase theta."""
    return sinusoid.flight_start(S, gamma, h, v, theta, math.cos(theta), -math.sin(theta))


def known_state(theta, known):
    """(z0, vp0, turns) for the contact search: the plate's state at theta (its evaluations up
    to TURN_MAX along the flight are then rotations of it, ``sinusoid.turn``) or unknown (NaN:
    each is ``cos_sin``'s)."""
    if known:
        return math.cos(theta), -math.sin(theta), 0
    return math.nan, math.nan, 0


def plate_at(theta, s, exact_sum):
    """(cos, -sin) at theta + s: the sum rounded to a float, or exact (in long double)."""
    x = np.longdouble(theta) + np.longdouble(s) if exact_sum else theta + s
    return float(np.cos(x)), float(-np.sin(x))


def state_error(found, theta):
    """What the plate's state at a root may be off by: 2e-16 computed at its phase (at the
    phase theta + root as rounded); rotated, against the exact sum, 1.5 ulp of 1 per rotation
    (``test_a_turn_is_the_rotation_to_an_ulp``), 2e-16 more, and the rounding of the phase
    that the first state of the chain was computed at (at most an ulp of theta + root)."""
    if found.turns == 0:
        return 2e-16
    return 2e-16 + 1.7e-16 * found.turns + float(np.spacing(theta + found.s))


def rotations_possible(found, known):
    """A search rotates a state it has: its previous evaluation's (``found.steps`` of them
    before the root), or the caller's where that is known."""
    return found.turns <= found.steps + (1 if known else 0)


def search(gamma, h, v, theta, s, s_max, known):
    return sinusoid.contact(S, gamma, h, v, theta, s, s_max, *known_state(theta, known))


def first_root(gamma, h, v, theta, s, s_max, known=False):
    """The root the sinusoid's contact search reports in [s, s_max], or None if it finds that
    there is none (a search that hits its step bound fails the test)."""
    found = search(gamma, h, v, theta, s, s_max, known)
    assert found.found != records.SEARCH_BUDGET
    return found.s if found.found == records.SEARCH_FOUND else None


def random_flights(n, seed):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        gamma = rng.uniform(0.3, 5.0)
        theta = rng.uniform(0, 2 * np.pi)
        h = np.cos(theta) + rng.exponential(0.5)
        v = rng.uniform(-3, 3)
        yield gamma, h, v, theta


@pytest.mark.parametrize("known", [False, True])
def test_first_contact_matches_brute_force_on_random_flights(known):
    checked = rotated = 0
    for gamma, h, v, theta in random_flights(150, seed=1):
        s_max = 30.0
        found = search(gamma, h, v, theta, flight_start(gamma, h, v, theta), s_max, known)
        root, z, vp = found.s, found.z, found.vp
        ref = brute_first_root(gamma, h, v, theta, 0.0, s_max)
        if ref < 0:
            assert found.found == records.SEARCH_NONE and root == s_max
            assert math.isnan(z) and math.isnan(vp)
        else:
            assert root == pytest.approx(ref, abs=1e-7), (gamma, h, v, theta)
            # the plate's position and velocity handed to the impact are those at the root: at
            # the phase theta + root as rounded (cos_sin's argument), or, rotated, at the exact
            # sum (long double), within the rotations' ulps of 1
            assert rotations_possible(found, known)
            assert (z, vp) == pytest.approx(plate_at(theta, root, found.turns > 0),
                                            abs=state_error(found, theta))
            checked += 1
            rotated += found.turns > 0
    assert checked > 100
    assert rotated > checked // 2  # the steps that close on a root rotate


def test_each_step_of_the_search_keeps_the_gap_positive():
    """contact_step and takeoff_step against the gap itself, sampled densely over each step
    they return (from points near a contact, where the local curvature bound is the one in use,
    and far from it): the gap never goes below zero inside a step, and near a contact the
    step is a large part of the way to the root (the reason for the local bound)."""
    rng = np.random.default_rng(11)
    local_used = 0
    for _ in range(4000):
        gamma = rng.uniform(1.01, 5.0)
        theta = rng.uniform(0, 2 * np.pi)
        inv_g = 1.0 / gamma
        m = 1.0 + inv_g
        if rng.random() < 0.5:  # a take-off from the plate
            h = math.cos(theta)
            v = -math.sin(theta) + rng.exponential(0.05)
            d = plate.takeoff_step(v + math.sin(theta), inv_g - math.cos(theta), m, 1.0)
            f0 = 0.0
        else:  # coming down onto the plate, a little above it
            h = math.cos(theta) + rng.exponential(1e-3)
            v = -math.sin(theta) - rng.exponential(0.05)
            f0 = float(gap(gamma, h, v, theta, 0.0))
            fp = v + math.sin(theta)
            if f0 <= 0.0 or fp >= 0.0:
                continue
            d = plate.contact_step(f0, fp, inv_g - math.cos(theta), m, 1.0)
            local_used += 1.0 * d > 2.0 * f0 / (math.sqrt(fp * fp + 2 * m * f0) - fp) * 1.000001
        assert d > 0.0
        u = np.linspace(0.0, d, 4001)[1:]
        g = gap(gamma, h, v, theta, u)
        assert g.min() >= -1e-15 * (1 + abs(h) + abs(v) * d), (gamma, h, v, theta, d)
    assert local_used > 1000


def test_a_local_step_stops_short_of_the_root_of_its_bound_and_close_to_it():
    """contact_step where it takes the local bound k = max(curv, 0) + m3 D / 3 (D = f / -fp)
    and the series of the root: against the root of f + fp d - k d^2 / 2 in long double, the
    step is never beyond it (the bound stays positive over the step) and short of it by at
    most 7 e^4 / 128 of it, e = 2 k f / fp^2 (the first term the series leaves out)."""
    rng = np.random.default_rng(5)
    series = 0
    for _ in range(200_000):
        m3 = rng.choice([1.0, rng.uniform(1.0, 30.0)])
        m = rng.uniform(1.0, 3.0) * m3 ** (2 / 3)
        fp = -rng.exponential(1.0)
        f = rng.exponential(1.0) * 10.0 ** rng.uniform(-12, 0)
        curv = rng.uniform(-m, m)
        kc = max(curv, 0.0)
        if not m3 * f < 3.0 * (m - kc) * -fp:
            continue  # the global bound: the exact root, as before
        d = plate.contact_step(f, fp, curv, m, m3)
        k = np.longdouble(kc) + np.longdouble(m3) * (np.longdouble(f) / -np.longdouble(fp)) / 3
        ff, ffp = np.longdouble(f), np.longdouble(fp)
        root = 2 * ff / (np.sqrt(ffp * ffp + 2 * k * ff) - ffp)
        e = float(2 * k * ff / (ffp * ffp))
        if e > plate.SERIES_STEP_MAX:
            assert d == pytest.approx(float(root), rel=1e-14)
            continue
        series += 1
        assert d <= float(root) * (1 + 4e-16)
        assert d >= float(root) * (1 - 7 * e**4 / 128 - 4e-16)
    assert series > 50_000


@pytest.mark.parametrize("known", [False, True])
@pytest.mark.parametrize("offset", [-1e-6, -1e-9, -1e-11, 1e-9, 1e-6])
@pytest.mark.parametrize("gamma,theta_g", [(2.0, 0.3), (3.0, -0.5), (1.3, 0.1), (5.0, 1.0)])
def test_grazing_contacts_are_never_missed(gamma, theta_g, offset, known):
    """A parabola tangent to the plate at u = 0 (where the plate is more curved than the
    parabola), shifted by ``offset``. The flight starts from the last crossing before that
    point (a take-off from the plate). Below the plate the search must stop just before the
    tangency; above it, it must pass it."""
    f2 = math.cos(theta_g) - 1 / gamma
    assert f2 > 0  # local minimum of the gap at the tangency
    v_g, h_g = -math.sin(theta_g), math.cos(theta_g) + offset
    # parabola through (0, h_g) with slope v_g, expressed from an earlier time -tau
    taus = np.arange(0.02, 40.0, 1e-3)
    f_back = gap(gamma, h_g, -v_g, -theta_g, taus)  # time-reversed gap, same curvatures
    tau = taus[np.flatnonzero(f_back <= 0)[0]]
    lo, hi = tau - 1e-3, tau
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if gap(gamma, h_g, -v_g, -theta_g, mid) > 0 else (lo, mid)
    tau = hi
    theta0 = theta_g - tau
    v0 = v_g + tau / gamma
    h0 = math.cos(theta0)  # on the plate, moving away from it
    start = flight_start(gamma, h0, v0, theta0)
    root = first_root(gamma, h0, v0, theta0, start, tau + 3.0, known)
    if offset < -1e-12:
        width = math.sqrt(2 * -offset / f2)
        assert tau - 1.5 * width <= root <= tau + 1e-12
        assert abs(gap(gamma, h0, v0, theta0, root)) < 1e-10
    else:
        assert root is None or root > tau + 1e-3


def collapse_flights(n, seed):
    """Take-offs from the plate as in an inelastic collapse: Gamma in (1, 1.4], a phase where
    the plate's acceleration is above -g (cos theta < 1 / Gamma, the bead comes back), and a
    velocity relative to the plate from 1e-7 to 0.2, log-uniform: flights of about 1e-6 to
    0.4, most of them within ``sinusoid.TURN_MAX``."""
    rng = np.random.default_rng(seed)
    while n > 0:
        gamma = rng.uniform(1.0, 1.4)
        theta = rng.uniform(0, 2 * np.pi)
        if not math.cos(theta) < 1 / gamma - 0.02:
            continue
        rel = 10 ** rng.uniform(-7, math.log10(0.2))
        n -= 1
        yield gamma, math.cos(theta), -math.sin(theta) + rel, theta, rel


@pytest.mark.parametrize("known", [False, True])
def test_short_flights_after_an_impact_match_brute_force(known):
    """The flights of a collapse, the plate's state at the take-off known (the search rotates
    it, ``sinusoid.turn``) or not: the first contact is brute force's (a grid 500 times finer
    than the flight, then bisection), never a root stepped over, and the plate's position and
    velocity handed to the impact are cos and -sin at the root to 5e-16."""
    rotated = 0
    for gamma, h, v, theta, rel in collapse_flights(300, seed=11):
        b = 1 / gamma - math.cos(theta)  # f(u) ~ rel u - b u^2 / 2: the root near 2 rel / b
        approx = 2 * rel / b
        s_max = 3 * approx + 1e-3
        start = flight_start(gamma, h, v, theta)
        found = search(gamma, h, v, theta, start, s_max, known)
        ref = brute_first_root(gamma, h, v, theta, start, s_max, step=s_max / 500)
        if ref < 0:  # the flight is longer than the quadratic says (large rel)
            assert found.found == records.SEARCH_NONE, (gamma, theta, rel)
            continue
        assert found.found == records.SEARCH_FOUND, (gamma, theta, rel)
        # a contact is a gap below GAP_TOL: the root within GAP_TOL / |f'| before the true
        # one, either side of it by the rounding of a gap of order 1, as the search and as brute
        # force compute it (a few 1e-16 each), over |f'|
        slope = abs(v - found.s / gamma + math.sin(theta + found.s))
        rounding = 1e-15 / slope
        assert ref - 2e-12 / slope - rounding <= found.s <= ref + rounding, (gamma, theta, rel)
        # within TURN_MAX of a known take-off every evaluation is a rotation of the one before
        # it, the first of the impact's; otherwise of the search's own evaluations
        assert rotations_possible(found, known)
        if known and found.s <= sinusoid.TURN_MAX:
            assert found.turns == found.steps + 1
        rotated += found.turns > 0
        assert (found.z, found.vp) == pytest.approx(plate_at(theta, found.s, found.turns > 0),
                                                    abs=state_error(found, theta))
    # known: every root within TURN_MAX; not: those found past the search's first evaluation
    assert rotated > (200 if known else 100)


def test_a_turn_is_the_rotation_to_an_ulp():
    """``sinusoid.turn`` against cos and sin of theta + u in long double, for 10^5 phases and
    offsets in [0, TURN_MAX] (log-uniform down to 1e-12, and 0): within 1.5 ulp of 1 (its
    results are rounded near their own size; the phase theta + u is taken exact, as the
    rotation does), and a u of 0 gives the state back."""
    rng = np.random.default_rng(12)
    n = 100_000
    theta = rng.uniform(0, 2 * np.pi, n)
    u = np.where(rng.random(n) < 0.5, rng.uniform(0, sinusoid.TURN_MAX, n),
                 10 ** rng.uniform(-12, math.log10(sinusoid.TURN_MAX), n))
    c0, s0 = np.cos(theta), np.sin(theta)
    got = np.array([sinusoid.turn(a, b, x) for a, b, x in zip(c0, s0, u, strict=True)])
    # the exact rotation of (c0, s0) by u: c0 cos u - s0 sin u, in extended precision
    ul = u.astype(np.longdouble)
    cu, su = np.cos(ul), np.sin(ul)
    c0l, s0l = c0.astype(np.longdouble), s0.astype(np.longdouble)
    want = np.stack([c0l * cu - s0l * su, s0l * cu + c0l * su], axis=1)
    err = np.abs(got.astype(np.longdouble) - want).max()
    assert float(err) <= 1.5 * 2.0**-52
    assert sinusoid.turn(0.6, 0.8, 0.0) == (0.6, 0.8)


def test_flight_starting_on_the_plate_does_not_report_its_own_takeoff():
    gamma, theta = 2.0, 1.0
    h, v = math.cos(theta), -math.sin(theta) + 0.5  # moving away from the plate
    start = flight_start(gamma, h, v, theta)
    assert start > 0
    root = first_root(gamma, h, v, theta, start, 50.0)
    assert root == pytest.approx(brute_first_root(gamma, h, v, theta, 1e-3, 50.0), abs=1e-7)


def test_release_happens_where_gamma_cos_equals_one_with_cos_increasing():
    for gamma in (1.01, 1.5, 2.0, 4.0):
        for theta in np.linspace(0, 2 * np.pi, 13)[:-1]:
            found = sinusoid.release_delay(S, gamma, theta)
            assert found.found == records.SEARCH_FOUND
            d = found.s
            th = theta + d
            if math.cos(theta) >= 1 / gamma:
                assert d == 0.0
            else:
                assert gamma * math.cos(th) == pytest.approx(1.0, abs=1e-12)
                assert math.sin(th) < 0  # d cos / dt = -sin > 0
                assert 0 <= d < 2 * np.pi
    for gamma, theta in ((1.0, 3.0), (0.7, 0.0)):
        never = sinusoid.release_delay(S, gamma, theta)
        assert never.found == records.SEARCH_NONE and never.s == math.inf
        assert sinusoid.never_releases(S, gamma)
    assert not sinusoid.never_releases(S, 1.01)


@pytest.mark.parametrize("gamma,theta,s", [(0.8, 0.0, 2 * np.pi), (2.0, 1.3, 0.7), (3.0, 5.0, 9.1)])
def test_stuck_integral_matches_quadrature(gamma, theta, s):
    ref, _ = integrate.quad(
        lambda u: 0.5 * gamma * math.sin(theta + u) ** 2 + math.cos(theta + u), 0, s,
        epsabs=1e-13, limit=200,
    )
    assert sinusoid.stuck_integral(S, gamma, theta, s) == pytest.approx(ref, abs=1e-11)


def test_accumulate_splits_an_interval_exactly_over_batches():
    gamma, batch_len, t_w = 1.7, 0.9, 2.0
    params = np.zeros(1, dtype=records.PARAMS)
    params[0]["gamma"], params[0]["t_window"], params[0]["batch_len"] = gamma, t_w, batch_len
    p = params[0]
    batch = np.zeros(5)
    # stuck interval starting before the window and ending inside batch 3
    inside, _ = tally.accumulate(batch, 1.0, 4.0, 0.0, True, 0.4, p, S)
    assert inside == pytest.approx(3.0, abs=1e-14)  # the part of [1, 5] in the window
    whole = sinusoid.stuck_integral(S, gamma, 0.4 + (t_w - 1.0), 3.0)
    assert batch.sum() == pytest.approx(whole, abs=1e-12)
    assert batch[4] == 0.0 and batch[3] != 0.0
    batch[:] = 0
    tally.accumulate(batch, 0.0, 100.0, 2.5, False, 0.0, p, S)
    np.testing.assert_allclose(batch, 2.5 * batch_len, rtol=1e-13)


def test_rng_is_uniform_and_fixed_by_the_seed():
    state = np.empty(4, dtype=np.uint64)
    rng.rng_init(12345, state)
    x = np.array([rng.rng_uniform(state) for _ in range(20000)])
    rng.rng_init(12345, state)
    y = np.array([rng.rng_uniform(state) for _ in range(5)])
    assert np.array_equal(x[:5], y)
    assert stats.kstest(x, "uniform").pvalue > 1e-3
    assert 0.0 <= x.min() and x.max() < 1.0


def accepted_velocity_cdf(big_h, gamma, v):
    """CDF of the renewed velocity: the paper's uniform draw of (phase, v), kept where the bead
    is above the plate. Given v, a fraction 1 - arccos(h)/pi of the phases has cos < h."""
    e = big_h if big_h >= 0 else big_h + 1
    vmax = math.sqrt(2 * e / gamma)
    grid = np.linspace(-vmax, vmax, 20001)
    hh = big_h - 0.5 * gamma * grid**2
    dens = np.where(hh >= 1, 1.0, 1 - np.arccos(np.clip(hh, -1, 1)) / np.pi)
    cdf = integrate.cumulative_trapezoid(dens, grid, initial=0)
    return np.interp(v, grid, cdf / cdf[-1])


@pytest.mark.parametrize("big_h,gamma", [(20.0, 2.0), (1.5, 1.2), (0.2, 0.9), (-0.5, 0.8)])
def test_renewal_keeps_the_energy_and_follows_the_papers_distribution(big_h, gamma):
    state = np.empty(4, dtype=np.uint64)
    rng.rng_init(7, state)
    vs = []
    for _ in range(4000):
        th, h, v, ok = renewal.renew(S, big_h, gamma, 0.0, math.nan, math.nan, state)
        assert ok
        assert 0.5 * gamma * v * v + h == pytest.approx(big_h, rel=1e-14, abs=1e-14)
        assert h > math.cos(th)
        vs.append(v)
    res = stats.kstest(vs, lambda v: accepted_velocity_cdf(big_h, gamma, v))
    assert res.pvalue > 1e-3


def test_the_records_outlive_their_calls():
    """numba frees an array after its last use, and a record taken from it (``arr[0]``) does not
    keep it alive: a call given ``arr[0]`` as the array's last use reads freed memory while it
    runs (a new allocation may take it). So ``loop.run_point`` hands its one-record arrays to
    the functions it calls, which take the record inside; read from its source with ``ast``.
    (Given ``hist[0]``, ``finish`` classified a history that another run's allocation had
    taken, in 1 of 128 runs of one job of the full config.)"""
    import ast
    import inspect

    from bouncing_bead.sim import loop

    tree = ast.parse(inspect.getsource(loop.run_point.py_func))
    local_arrays = {t.id for node in ast.walk(tree) if isinstance(node, ast.Assign)
                    for t in node.targets if isinstance(t, ast.Name)
                    and isinstance(node.value, ast.Call)
                    and ast.unparse(node.value.func) == "np.zeros"}
    assert {"win", "hist", "cyc", "rel", "ren"} <= local_arrays
    views = [ast.unparse(arg) for node in ast.walk(tree) if isinstance(node, ast.Call)
             for arg in node.args if isinstance(arg, ast.Subscript)
             and isinstance(arg.value, ast.Name) and arg.value.id in local_arrays]
    assert views == []
    # a view with no owner (_jit.borrowed) of a local array: the array is used by a later call
    calls = sorted((node for node in ast.walk(tree) if isinstance(node, ast.Call)),
                   key=lambda node: (node.lineno, node.col_offset))
    for i, node in enumerate(calls):
        for arg in node.args:
            if (isinstance(arg, ast.Call) and ast.unparse(arg.func) == "borrowed"
                    and isinstance(arg.args[0], ast.Name) and arg.args[0].id in local_arrays):
                later = [ast.unparse(a) for c in calls[i + 1:] if c.lineno > node.lineno
                         for a in c.args]
                assert arg.args[0].id in later, ast.unparse(node)


def test_a_borrowed_view_is_its_array():
    """``_jit.borrowed``: the same elements, shape and strides (a strided 2-d slice), writes
    through it land in the array; anything but an array is refused at compile time."""
    import numba

    from bouncing_bead._jit import borrowed

    @numba.njit
    def fill(a):
        v = borrowed(a)
        for i in range(v.shape[0]):
            for j in range(v.shape[1]):
                v[i, j] = 10.0 * i + j
        return v.shape, v.strides

    base = np.zeros((6, 8))
    view = base[1::2, ::3]
    shape, strides = fill(view)
    assert shape == view.shape and strides == view.strides
    expected = np.zeros((6, 8))
    expected[1::2, ::3] = 10.0 * np.arange(3)[:, None] + np.arange(3)[None, :]
    np.testing.assert_array_equal(base, expected)

    @numba.njit
    def scalar(x):
        return borrowed(x)

    with pytest.raises(numba.core.errors.TypingError):
        scalar(1.0)
