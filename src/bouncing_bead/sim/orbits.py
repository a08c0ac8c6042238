"""Periodic orbits of the freely bouncing bead (nu_c = 0): Gamma_k, E_k (Eq. 6), stability.

A period-k orbit bounces once every k plate periods at the same plate phase theta*. Its flight
lasts T = 2 pi k (units 1/omega), so it leaves with v* = T / (2 Gamma) = pi k / Gamma and
returns at the same height; Eq. (2) then fixes the plate velocity -sin(theta*) = Gamma_k / Gamma
with Gamma_k = k pi (1 - eps) / (1 + eps): the orbit exists for Gamma >= Gamma_k.

Linearising the exact map (collision phase, take-off velocity) about the orbit with
cos(theta*) > 0 gives the Jacobian [[1, Gamma(1+eps)], [-(1+eps) c, eps^2 - Gamma c (1+eps)^2]]
with c = cos(theta*): determinant eps^2, trace 1 + eps^2 - (1+eps)^2 sqrt(Gamma^2 - Gamma_k^2).
Both eigenvalues lie inside the unit circle iff |trace| < 1 + eps^2, i.e. for
Gamma_k < Gamma < sqrt(Gamma_k^2 + [2 (1 + eps^2) / (1 + eps)^2]^2); the orbit with
cos(theta*) < 0 is always unstable. At the upper bound an eigenvalue crosses -1 (period doubling).
"""

import math


def gamma_k(k, eps):
    """Lowest acceleration at which the period-k orbit exists: k pi (1 - eps) / (1 + eps)."""
    return k * math.pi * (1.0 - eps) / (1.0 + eps)


def energy_k(k, eps, gamma):
    """Dimensionless energy E_k / (m g^2 / omega^2) of the period-k orbit, Eq. (6):
    pi^2 k^2 / 2 + sqrt(Gamma^2 - Gamma_k^2). NaN below Gamma_k."""
    gk = gamma_k(k, eps)
    if gamma < gk:
        return math.nan
    return 0.5 * math.pi**2 * k**2 + math.sqrt(gamma**2 - gk**2)


def mean_height_k(k, eps, gamma):
    """Time-averaged H_b = E / (m g A) of the period-k orbit: energy_k / Gamma (H_b is constant
    along the orbit, which never sticks)."""
    return energy_k(k, eps, gamma) / gamma


def stability_bound(k, eps):
    """Upper end of the stability range (Gamma_k, bound) of the period-k orbit (see above)."""
    return math.hypot(gamma_k(k, eps), 2.0 * (1.0 + eps**2) / (1.0 + eps) ** 2)


def orbit_state(k, eps, gamma):
    """(phase, h, v) just after a bounce on the stable-branch period-k orbit (cos(theta*) > 0)."""
    gk = gamma_k(k, eps)
    if gamma < gk:
        raise ValueError(f"no period-{k} orbit at gamma={gamma!r} < Gamma_k={gk!r}")
    s = -gk / gamma
    c = math.sqrt(max(0.0, 1.0 - s * s))
    theta = math.atan2(s, c) % (2.0 * math.pi)
    return theta, c, math.pi * k / gamma
