"""Kernels of the Fourier-series plate against independent computations: PlateMotion, finite
differences, dense grids refined by brentq, quadrature, and the sinusoid kernels of ``flight``."""

import math
import warnings

import numpy as np
import pytest
from scipy import integrate, optimize

from bouncing_bead.sim import plate, records, sinusoid
from bouncing_bead.sim import plate_motion as PM
from bouncing_bead.sim import series as PL
from bouncing_bead.sim.plate_motion import PlateMotion

TWO_PI = 2 * math.pi
NAN = math.nan  # a plate state not known to the search (records.Bead.plate_z)
NONE = np.zeros((0, 3))


def random_plate(rng, max_terms=3):
    """A valid plate of up to ``max_terms`` harmonics (orders 2..5, amplitudes up to 4 %)."""
    while True:
        n = int(rng.integers(1, max_terms + 1))
        ks = rng.choice([2, 3, 4, 5], size=n, replace=False)
        terms = tuple((int(k), float(rng.uniform(0, 0.04)), float(rng.uniform(0, TWO_PI)))
                      for k in ks)
        if sum(k * k * a for k, a, _ in terms) < 0.8:
            return terms


def as_harm(terms, spare=1):
    """The kernel's array, with ``spare`` unused rows of junk after the n rows in use."""
    harm = np.full((len(terms) + spare, 3), 7.0)
    if terms:
        harm[: len(terms)] = terms
    return harm, len(terms)


def series_of(harm, n):
    """The kernel's plate (``plate.Series``) of the harmonics ``harm`` (first n rows)."""
    crest, m2, m3, m4 = PM.plate_bounds(harm, n)
    return plate.Series(harm, n, crest, -crest, m2, m3, m4)


def series_start(gamma, harm, n, h, v, theta):
    """The series' first safe time of a flight (it evaluates the plate's state itself)."""
    return PL.flight_start(series_of(harm, n), gamma, h, v, theta, math.nan, math.nan)


def series_delay(gamma, harm, n, theta):
    """The series' release delay: +inf where it finds none (a search that hits its step bound
    fails the test)."""
    found = PL.release_delay(series_of(harm, n), gamma, theta)
    assert found.found != records.SEARCH_BUDGET
    return found.s


def root_of(found):
    """The root of a contact search, or None where it found that there is none."""
    assert found.found != records.SEARCH_BUDGET
    return found.s if found.found == records.SEARCH_FOUND else None


S = plate.SINUSOID


def sinusoid_start(gamma, h, v, theta):
    return sinusoid.flight_start(S, gamma, h, v, theta, math.cos(theta), -math.sin(theta))


def plates(seed, count):
    rng = np.random.default_rng(seed)
    return [random_plate(rng) for _ in range(count)]


def z_numpy(terms, x, order=0):
    """d^order z at x (an array), written out independently of both implementations: (P1)
    itself for order 0, the real part of (i k)^order exp(i (k x + phi)) above."""
    if order == 0:
        return np.cos(x) + sum(a * np.cos(k * x + phi) for k, a, phi in terms)
    out = np.real(1j**order * np.exp(1j * x))
    for k, a, phi in terms:
        out = out + a * np.real((1j * k) ** order * np.exp(1j * (k * x + phi)))
    return out


@pytest.mark.parametrize("terms", [(), *plates(1, 6)])
def test_derivatives_match_plate_motion_and_finite_differences(terms):
    harm, n = as_harm(terms)
    pm = PlateMotion(terms)
    rng = np.random.default_rng(2)
    h = 1e-5
    for x in rng.uniform(-10, 20, 25):
        for order in range(5):
            d = PL.plate_derivative(harm, n, x, order)
            assert d == pytest.approx(float(pm.derivative(x, order)), abs=1e-13)
            assert d == pytest.approx(float(z_numpy(terms, np.array(x), order)), abs=1e-12)
        # the derivatives of the numpy series by central differences (error ~ h^2 m_{j+2} / 6)
        grid = z_numpy(terms, x + h * np.arange(-2, 3))
        fd = [grid[2], (grid[3] - grid[1]) / (2 * h),
              (grid[3] - 2 * grid[2] + grid[1]) / h**2]
        for order, ref in enumerate(fd):
            assert PL.plate_derivative(harm, n, x, order) == pytest.approx(ref, abs=1e-5)
        for order in (3, 4):  # from the kernel's own lower derivative
            lo = PL.plate_derivative(harm, n, x - h, order - 1)
            hi = PL.plate_derivative(harm, n, x + h, order - 1)
            assert PL.plate_derivative(harm, n, x, order) == pytest.approx((hi - lo) / (2 * h),
                                                                          abs=1e-7)


@pytest.mark.parametrize("n_terms", range(0, PM.SCALAR_TERMS + 1))
def test_derivative_at_one_float_is_the_array_code_bit_for_bit(n_terms):
    """PlateMotion.derivative at one float (its scalar path, up to SCALAR_TERMS harmonics) gives
    the numbers of its array code (a row of one theta), bit for bit: the periodic-orbit
    searches moved to the scalar path unchanged. Where numpy's cosine is not the C library's
    (a build with its own vector cosine), the two cannot agree bit for bit: skipped, saying so."""
    rng = np.random.default_rng(40 + n_terms)
    theta = rng.uniform(-40.0, 40.0, 400)
    if not np.array_equal(np.cos(theta), [math.cos(t) for t in theta]):
        pytest.skip("numpy's cosine differs from the C library's on this machine")
    ks = rng.choice(np.arange(2, 30), size=n_terms, replace=False)
    amps = rng.uniform(0.1, 1.0, n_terms) * 0.9 / max(n_terms, 1) / ks**2
    phases = rng.uniform(-7, 7, n_terms).tolist()
    pm = PlateMotion(tuple(zip(ks.tolist(), amps.tolist(), phases, strict=True)))
    for order in range(4):
        rows = np.array([pm.derivative(np.array([t]), order)[0] for t in theta])
        one = np.array([pm.derivative(float(t), order) for t in theta])
        assert isinstance(pm.derivative(float(theta[0]), order), np.float64)
        assert np.array_equal(one, rows)


def test_the_scalar_path_is_taken_only_where_it_gives_the_array_codes_numbers(monkeypatch):
    """More harmonics than SCALAR_TERMS (numpy then sums pairwise) and a non-finite phase
    (math.cos raises where np.cos gives NaN) take the array code."""
    many = PlateMotion(tuple((k, 1e-4, 0.1 * k) for k in range(2, PM.SCALAR_TERMS + 3)))
    few = PlateMotion(((2, 0.01, 0.3),))

    def refuse(*args):
        raise AssertionError("scalar path taken")

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        monkeypatch.setattr(PlateMotion, "_derivative_scalar", refuse)
        many.derivative(0.7, 1)
        assert math.isnan(few.derivative(math.inf, 0))
        assert math.isnan(few.derivative(math.nan, 2))
        with pytest.raises(AssertionError, match="scalar path"):
            few.derivative(0.7, 1)


@pytest.mark.parametrize("terms", [(), *plates(3, 8)])
def test_bounds_hold_on_a_fine_grid(terms):
    harm, n = as_harm(terms)
    crest, m2, m3, m4 = PM.plate_bounds(harm, n)
    x = np.linspace(0, TWO_PI, 100_001)
    assert z_numpy(terms, x).max() <= crest + 1e-15
    for order, m in [(2, m2), (3, m3), (4, m4)]:
        assert np.abs(z_numpy(terms, x, order)).max() <= m + 1e-15
    if not terms:
        assert (crest, m2, m3, m4) == (1.0, 1.0, 1.0, 1.0)
    else:  # an in-phase series reaches its bound: the bound is not loose by construction
        assert crest == pytest.approx(1 + sum(a for _, a, _ in terms))


def gap(terms, gamma, h, v, theta, s):
    return h + v * s - 0.5 * s * s / gamma - z_numpy(terms, theta + s)


def brute_first_contact(terms, gamma, h, v, theta, s0, s_max, points=200_001):
    """First root of the gap in [s0, s_max]: a grid of ``points``, each cell whose curvature
    bound allows a dip below zero between two positive samples re-gridded 2001 times, then
    brentq on the first sign change. -1.0 if none."""
    m = 1.0 / gamma + 1.0 + sum(k * k * a for k, a, _ in terms)
    s = np.linspace(s0, s_max, points)
    f = gap(terms, gamma, h, v, theta, s)
    step = s[1] - s[0]
    for i in np.flatnonzero(np.minimum(f[:-1], f[1:]) - m * step**2 / 8 <= 0):
        fine = np.linspace(s[i], s[i + 1], 2001)
        ff = gap(terms, gamma, h, v, theta, fine)
        neg = np.flatnonzero(ff <= 0)
        if neg.size:
            j = neg[0]
            if j == 0:
                return fine[0]
            return optimize.brentq(lambda u: gap(terms, gamma, h, v, theta, u),
                                   fine[j - 1], fine[j], xtol=1e-15)
    return -1.0


def search(terms, gamma, h, v, theta, s_max):
    harm, n = as_harm(terms)
    start = series_start(gamma, harm, n, h, v, theta)
    return PL.contact(series_of(harm, n), gamma, h, v, theta, start, s_max, NAN, NAN, 0)


def test_first_contact_matches_brute_force_on_random_flights():
    rng = np.random.default_rng(4)
    found = 0
    for _ in range(50):
        terms = random_plate(rng)
        gamma = rng.uniform(1.2, 4.0)
        theta = rng.uniform(0, TWO_PI)
        z0 = float(z_numpy(terms, np.array(theta)))
        if rng.random() < 0.5:  # above the plate
            h, v = z0 + rng.exponential(0.5), rng.uniform(-3, 3)
        else:  # a take-off from the plate
            h, v = z0, float(z_numpy(terms, np.array(theta), 1)) + rng.uniform(0.01, 3)
        res = search(terms, gamma, h, v, theta, 30.0)
        root, z_root, dz_root = root_of(res), res.z, res.vp
        ref = brute_first_contact(terms, gamma, h, v, theta, 1e-9 if h == z0 else 0.0, 30.0)
        assert res.steps < 1000
        if ref < 0:
            assert root is None, (terms, gamma, h, v, theta)
        else:
            assert root == pytest.approx(ref, abs=1e-8), (terms, gamma, h, v, theta)
            # the plate's state handed to the impact is the series' at the root
            assert z_root == pytest.approx(float(z_numpy(terms, np.array(theta + root))),
                                           abs=1e-14)
            assert dz_root == pytest.approx(
                float(z_numpy(terms, np.array(theta + root), 1)), abs=1e-13)
            found += 1
    assert found > 30


def grazing_flight(terms, gamma, x_g, offset):
    """A flight whose parabola is tangent to the plate at phase x_g (where the plate curves
    down more than the parabola) and shifted by ``offset``, started 1.5 before the tangency
    (the caller checks, by brute force, that nothing else happens before it)."""
    u_g = 1.5
    zg, dzg = float(z_numpy(terms, np.array(x_g))), float(z_numpy(terms, np.array(x_g), 1))
    h0 = zg + offset - dzg * u_g - u_g**2 / (2 * gamma)
    return h0, dzg + u_g / gamma, x_g - u_g, u_g


@pytest.mark.parametrize("offset", [-1e-6, -1e-9, -1e-11, 1e-9, 1e-6])
def test_near_grazing_contacts_are_never_missed(offset):
    rng = np.random.default_rng(5)
    checked = 0
    while checked < 12:
        terms = random_plate(rng)
        gamma = rng.uniform(1.2, 4.0)
        x_g = rng.uniform(-0.6, 0.6)  # near the crest: z'' < -1/Gamma, the gap has a minimum
        if -float(z_numpy(terms, np.array(x_g), 2)) < 1 / gamma + 0.05:
            continue
        h, v, theta, u_g = grazing_flight(terms, gamma, x_g, offset)
        ref = brute_first_contact(terms, gamma, h, v, theta, 0.0, u_g + 0.3)
        if 0 <= ref < u_g - 0.01:  # the plate catches the bead elsewhere first
            continue
        harm, n = as_harm(terms)
        root = root_of(PL.contact(series_of(harm, n), gamma, h, v, theta, 0.0, u_g + 0.3, NAN,
                                  NAN, 0))
        if offset < 0:
            assert ref >= 0 and root == pytest.approx(ref, abs=1e-6), (terms, gamma, x_g)
            assert root <= ref + 1e-12
        else:
            assert ref < 0 and root is None, (terms, gamma, x_g)
        checked += 1


def test_sinusoid_kernels_agree_with_flight():
    rng = np.random.default_rng(6)
    harm, n = as_harm((), spare=2)
    for _ in range(200):
        gamma = rng.uniform(1.05, 5.0)
        theta = rng.uniform(0, TWO_PI)
        h = math.cos(theta) + (rng.exponential(0.5) if rng.random() < 0.5 else 0.0)
        v = rng.uniform(-3, 3)
        start = sinusoid_start(gamma, h, v, theta)
        assert series_start(gamma, harm, n, h, v, theta) == pytest.approx(start, abs=1e-12)
        # the same steps; the sinusoid's cosine and sine are cos_sin's at every phase (no
        # state known, NaN, and none rotated, NO_TURNS), the series' libm's (both within 1
        # ulp), so the root and the plate's state there agree to rounding (NaN where there is
        # no root)
        got = PL.contact(series_of(harm, n), gamma, h, v, theta, start, 30.0, NAN, NAN, 0)
        ref = sinusoid.contact(S, gamma, h, v, theta, start, 30.0, NAN, NAN, records.NO_TURNS)
        assert got.found == ref.found and got.steps == ref.steps
        np.testing.assert_allclose(got.s, ref.s, rtol=1e-14, atol=1e-14)
        np.testing.assert_allclose([got.z, got.vp], [ref.z, ref.vp], rtol=0, atol=1e-15)
        delay = sinusoid.release_delay(S, gamma, theta).s
        assert series_delay(gamma, harm, n, theta) == pytest.approx(delay, abs=1e-12)
        s = rng.uniform(0, 20)
        assert PL.stuck_integral(series_of(harm, n), gamma, theta, s) == pytest.approx(
            sinusoid.stuck_integral(S, gamma, theta, s), abs=1e-12)
        # just released (model's release phase): the gap curves upward until cos = 1/Gamma
        th_r = plate.wrap_phase(theta + delay)
        if th_r != theta:
            hv = (math.cos(th_r), -math.sin(th_r), th_r)
            assert series_start(gamma, harm, n, *hv) == pytest.approx(sinusoid_start(gamma, *hv),
                                                                     abs=1e-12)
    assert series_delay(0.9, harm, n, 1.0) == math.inf
    assert PL.never_releases(series_of(harm, n), 0.9)
    assert not PL.never_releases(series_of(harm, n), 1.1)


def curvature_gap(terms, theta, gamma, sign):
    """s -> sign (z''(theta + s) + 1/Gamma), from the numpy series."""
    return lambda s: sign * (z_numpy(terms, theta + s, 2) + 1 / gamma)


def first_crossing(fun, s_max, points=50_001):
    """First s in [0, s_max] where fun < 0: a grid, then brentq; inf if none."""
    s = np.linspace(0, s_max, points)
    neg = np.flatnonzero(fun(s) < 0)
    if not neg.size:
        return math.inf
    i = neg[0]
    return 0.0 if i == 0 else optimize.brentq(fun, s[i - 1], s[i], xtol=1e-15)


def test_release_delay_matches_grid_and_brentq():
    rng = np.random.default_rng(7)
    released = 0
    for _ in range(40):
        terms = random_plate(rng)
        harm, n = as_harm(terms)
        gamma = rng.uniform(1.2, 4.0)
        theta = rng.uniform(0, TWO_PI)
        delay = series_delay(gamma, harm, n, theta)
        ref = first_crossing(curvature_gap(terms, theta, gamma, 1.0), TWO_PI)
        assert delay == pytest.approx(ref, abs=1e-12), (terms, gamma, theta)
        if delay > 0:
            released += 1
            # the returned phase is the first past the crossing: z'' < -1/Gamma there
            assert PL.plate_derivative(harm, n, theta + delay, 2) < -1 / gamma
            # the flight that starts there: the gap curves upward until z'' = -1/Gamma again
            th_r = theta + delay
            h, v = PL.plate_derivative(harm, n, th_r, 0), PL.plate_derivative(harm, n, th_r, 1)
            start = series_start(gamma, harm, n, h, v, th_r)
            ref = first_crossing(curvature_gap(terms, th_r, gamma, -1.0), TWO_PI)
            assert start == pytest.approx(ref, abs=1e-12)
            # from the safe side: the gap's curvature is still >= 0 there
            assert -PL.plate_derivative(harm, n, th_r + start, 2) - 1 / gamma >= 0
    assert released > 12


@pytest.mark.parametrize("margin", [-0.05, -1e-9, 1e-8, 1e-3])
def test_release_near_the_threshold(margin):
    """Gamma around 1 / max(-z''): no release below it (inf), a shallow one above it."""
    rng = np.random.default_rng(8)
    for _ in range(5):
        terms = random_plate(rng)
        harm, n = as_harm(terms)
        peak = PlateMotion(terms)._extremum(2, -1.0)[0]  # max of -z''
        gamma = (1 + margin) / peak
        theta = rng.uniform(0, TWO_PI)
        delay = series_delay(gamma, harm, n, theta)
        if margin < 0:
            assert delay == math.inf
            continue
        ref = first_crossing(curvature_gap(terms, theta, gamma, 1.0), TWO_PI, points=500_001)
        assert delay == pytest.approx(ref, abs=1e-9 if margin > 1e-6 else 1e-6)


@pytest.mark.parametrize("terms", [(), *plates(9, 6)])
def test_stuck_integral_matches_quadrature(terms):
    harm, n = as_harm(terms)
    rng = np.random.default_rng(10)
    pm = PlateMotion(terms)
    for _ in range(6):
        gamma = rng.uniform(0.5, 4.0)
        theta = rng.uniform(-3, 10)

        def energy(x, gamma=gamma):
            return gamma * float(pm.dz(x)) ** 2 / 2 + float(pm.z(x))

        for s in (1e-6, rng.uniform(0, 1), rng.uniform(1, 25)):
            ref, _ = integrate.quad(energy, theta, theta + s, epsabs=0, epsrel=1e-13, limit=400)
            assert PL.stuck_integral(series_of(harm, n), gamma, theta, s) == pytest.approx(
                ref, rel=1e-10)


def test_plate_triple_is_the_series_three_derivatives():
    """plate_triple, whose (z, z', z'') the contact search takes from one call, against the
    numpy series at orders 0 to 2 (and 2 to 4, as the release search's pair uses them)."""
    rng = np.random.default_rng(12)
    for _ in range(50):
        terms = random_plate(rng)
        harm, n = as_harm(terms)
        x = rng.uniform(-20.0, 20.0)
        for order in (0, 2):
            got = PL.plate_triple(harm, n, x, order)
            want = [float(z_numpy(terms, np.array(x), order + j)) for j in range(3)]
            np.testing.assert_allclose(got, want, rtol=0, atol=1e-11)
            assert PL.plate_pair(harm, n, x, order) == got[:2]
