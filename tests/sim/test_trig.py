"""``sinusoid.cos_sin`` against cos and sin in long double (80-bit on x86-64: 11 more bits than the
double results), on random arguments over the ranges the contact search meets and beyond,
at the multiples of pi/2 and their neighbours, and past its range (libm's values)."""

import math

import numpy as np
import pytest

from bouncing_bead._jit import jit
from bouncing_bead.sim import sinusoid as trig

pytestmark = pytest.mark.skipif(np.finfo(np.longdouble).eps > 1e-18,
                                reason="needs an extended long double as the reference")


@jit
def _both(xs):
    c = np.empty_like(xs)
    s = np.empty_like(xs)
    for i in range(xs.shape[0]):
        c[i], s[i] = trig.cos_sin(xs[i])
    return c, s


def _ulps(got, exact):
    """|got - exact| in units of the last place of the double nearest to exact."""
    spacing = np.spacing(np.abs(exact.astype(np.float64))).astype(np.longdouble)
    return np.abs((got.astype(np.longdouble) - exact) / spacing).astype(np.float64)


@pytest.mark.parametrize("lo, hi", [(-1.0, 1.0), (0.0, 2 * math.pi), (0.0, 40.0),
                                    (-1e3, 1e3)])
def test_cos_and_sin_are_within_one_ulp(lo, hi):
    xs = np.random.default_rng(int(hi)).uniform(lo, hi, 2_000_000)
    c, s = _both(xs)
    x = xs.astype(np.longdouble)
    assert _ulps(c, np.cos(x)).max() < 1.0
    assert _ulps(s, np.sin(x)).max() < 1.0
    # and about libm's accuracy: its values, not another function's
    assert np.mean(c != np.cos(xs)) < 0.06 and np.mean(s != np.sin(xs)) < 0.06


def test_at_the_multiples_of_half_pi_the_small_value_keeps_its_absolute_accuracy():
    """Where cos or sin crosses 0 the reduction cancels; its tail keeps the error of the
    small value ~1e-25, far below an ulp of 1."""
    k = np.arange(-200, 201)
    xs = k * (np.pi / 2)
    xs = np.concatenate([xs, np.nextafter(xs, -np.inf), np.nextafter(xs, np.inf)])
    c, s = _both(xs)
    x = xs.astype(np.longdouble)
    assert float(np.abs(c - np.cos(x)).max()) < 1e-22
    assert float(np.abs(s - np.sin(x)).max()) < 1e-22


def test_beyond_its_range_and_at_special_values_it_is_libm():
    xs = np.array([trig.REDUCE_MAX, -trig.REDUCE_MAX, 3e5, 1e300, np.inf, -np.inf, np.nan, 0.0,
                   -0.0])
    c, s = _both(xs)
    with np.errstate(invalid="ignore"):
        assert np.array_equal(c, np.cos(xs), equal_nan=True)
        assert np.array_equal(s, np.sin(xs), equal_nan=True)
    assert np.signbit(s[-1]) and not np.signbit(s[-2])
