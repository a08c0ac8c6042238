"""The nu_c -> infinity limit of the renewal model, computed without event-driven simulation.

Units are the simulator's: heights in A, time in 1/omega (plate phase theta = time + phase),
velocities in A omega. The plate is at cos(theta) with velocity -sin(theta); in flight the bead
decelerates at 1/Gamma, and its energy H = Gamma v^2 / 2 + h is conserved between plate
collisions. A bead-bead collision (a "renewal", ``sim.renewal.renew``) keeps H and draws the plate
phase uniform in [0, 2 pi) and v uniform in [-v_max, v_max], v_max = sqrt(2 e / Gamma), with
e = H (e = H + 1 for H < 0, the kernel's rule), rejecting the draws below the plate.

Derivation
----------
1. *The state between plate collisions.* As nu_c -> infinity the bead is renewed infinitely
   often between two plate collisions, so at every instant its (theta, v) is distributed as a
   renewal draws it: uniform, with density 1/Z(H), on the set
       D(H) = {(theta, v): |v| <= v_max, h = H - Gamma v^2 / 2 > cos theta}.
   The lowest height the renewal allows is h_min = H - Gamma v_max^2 / 2 (0 for H >= 0, -1 for
   H < 0). Where cos theta <= h_min the plate is below every allowed height and D is the full
   strip |v| <= v_max: a bead that flies out of it through h = h_min is put back by the next
   renewal without touching the plate. The plate bounds D only where h_min < cos theta < H,
   at the two velocities v = +-w(theta), w = sqrt(2 (H - cos theta) / Gamma). So
       Z(H) = 2 v_max (2 pi - 2 theta_b) + 4 int_{theta_a}^{theta_b} w dtheta,
   with theta_a = arccos(min(H, 1)) and theta_b = arccos(h_min) (pi/2 for H >= 0).
2. *The plate-collision rate* is the flux of that density through the plate's part of the
   boundary of D. In (theta, v) the flight moves at (1, -1/Gamma); the gap g = h - cos theta
   changes at dg/dt = v + sin theta (bead velocity minus plate velocity), and the collisions are
   the crossings with dg/dt < 0. With |dg/dv| = Gamma |v| = Gamma w on the boundary,
       R(H) = (1 / Z) int dtheta sum_{v = +-w} max(0, -(v + sin theta)) / (Gamma w),
   over the contact angles (theta_a < |theta| < theta_b). The time to the next collision is
   exponential with mean 1 / R(H) (the state is renewed at every instant, so memoryless).
3. *The impact* happens at (theta, v_in) with the density of that flux: the plate is at
   h = cos theta, with velocity v_p = -sin theta; Eq. (2) gives v_out = (1 + eps) v_p - eps v_in
   and the new energy H' = Gamma v_out^2 / 2 + cos theta. As the state is renewed at once, H'
   is all the bead keeps: H from one plate collision to the next is a Markov chain with the
   kernel K(H -> H') of step 3, and the holding time of state H has mean 1 / R(H). Sticking has
   no place in the limit (a renewal lifts the bead at once), and Eq. (2) is the paper's.
4. *The time average* of H_b is the semi-Markov average: with pi the stationary distribution of
   the chain over collisions, <H_b> = E_pi[H / R(H)] / E_pi[1 / R(H)].

Numerics
--------
The kernel is discretised on a grid uniform in x = sqrt(H + 1) (relative resolution at large
H), from H = -1 to a cap many times the random-phase estimate below; each grid state sends its
impacts, from a midpoint quadrature of the flux in s (theta = theta_a + (theta_b - theta_a) s^2,
which removes the 1/w singularity at the tip theta_a), to its two neighbouring grid states by
linear interpolation in x. The stationary vector solves pi (P - I) = 0. The scheme is second
order in the grid step (halving it divides the change by 4; the node count matters far less), so
``mean_height`` computes on two grids, a coarse one and one twice as fine, and reports the
Richardson extrapolation m_fine + (m_fine - m_coarse) / 3, with |m_fine - m_coarse| / 3, the
estimated error of the fine value, as its error ``se_H`` (conservative for the extrapolation).

The random-phase estimate
-------------------------
At high energy (v_max >> 1, the literature's high-bounce limit) the impacts come at speed
u ~ v_max, uniformly in the phase of the plate's upper half-cycle, weighted by the approach
speed u + V (V = -sin theta): E[V] = 1/(2u), Var V = 1/2. Per collision u' = eps u + (1+eps) V,
a diffusion in u with drift -(1-eps) u + (1+eps)/(2u) and variance (1+eps)^2/2, whose
stationary law over collisions is u^(2/(1+eps)) exp(-2 (1-eps) u^2 / (1+eps)^2). The holding
time is proportional to u (R ~ 1 / (4 Gamma v_max)), so the time average is
    <H_b> ~ Gamma <u^2>_t / 2 = Gamma (1 + eps)(2 + eps) / [4 (1 - eps)]   (``random_phase``),
which is Eq. (3) with a* = 3/2, b = 5/6 (to first order in 1 - eps) and Gamma_s = 0: the
estimate is leading order in 1/v_max and in 1 - eps.
"""

from __future__ import annotations

import math
from collections import namedtuple

import numpy as np
import pandas as pd

from ..io import write_csv

GRID = 200  # grid states of the coarse discretisation (the fine one has twice as many)
NODES = 800  # quadrature nodes per branch of the contact curve (coarse)
H_CAP = 14.0  # the grid goes up to H_CAP x the random-phase estimate (+ 3)
COLUMNS = ["eps", "gamma", "mean_H", "se_H", "collisions_per_period", "collision_mean_H",
           "tail_mass"]


def random_phase(eps, gamma):
    """The random-phase (diffusion) estimate of <H_b> at high energy (see module docstring)."""
    eps = np.asarray(eps, dtype=float)
    return np.asarray(gamma, dtype=float) * (1 + eps) * (2 + eps) / (4 * (1 - eps))


def _check(eps, gamma):
    if not (0.0 < eps < 1.0):
        raise ValueError(f"renewal_limit: eps must be in (0, 1), got {eps!r}")
    if not (gamma > 0.0 and math.isfinite(gamma)):
        raise ValueError(f"renewal_limit: gamma must be positive and finite, got {gamma!r}")


def _extent(big_h, gamma):
    """(v_max, h_min, theta_a, theta_b) of the renewal set D(H), arrays over H."""
    big_h = np.asarray(big_h, dtype=float)
    e = np.where(big_h >= 0.0, big_h, big_h + 1.0)
    v_max = np.sqrt(2.0 * np.maximum(e, 0.0) / gamma)
    h_min = np.where(big_h >= 0.0, 0.0, -1.0)
    theta_a = np.arccos(np.clip(big_h, -1.0, 1.0))
    theta_b = np.arccos(h_min)
    return v_max, h_min, theta_a, theta_b


BLOCK_ROWS = 8
"""Energies (grid states) per block of the row-by-row work of ``_contact`` and ``_chain``: the
node arrays of a block (8 x 4 x ``nodes`` values each) stay in the cache through its dozen
operations, where whole arrays (tens of MB) would go through memory at each."""


def _blocks(n_rows):
    """The slices of ``BLOCK_ROWS`` rows that cover ``n_rows`` rows."""
    return [slice(r, r + BLOCK_ROWS) for r in range(0, n_rows, BLOCK_ROWS)]


def contact_flux(big_h, gamma, nodes=NODES):
    """Quadrature of the plate collisions out of the uniform density on D(H).

    Returns (Z, theta, v_in, flux) for an array of energies (shape (n,)): Z[n] is the area of
    D(H_n); theta, v_in, flux (shape (n, 4 * nodes)) are the impact phase, the bead velocity at
    impact and the flux weight of each node (unnormalised density 1: the collision rate is
    flux.sum(1) / Z).
    """
    return _contact(big_h, gamma, nodes)[:4]


def _contact(big_h, gamma, nodes):
    """``contact_flux``, with sin theta and cos theta of its nodes (shape (n, 4 * nodes)) after
    it: the flux needs them on one side of each branch, and the chain needs them at every node
    (each side's values are computed once and copied to the nodes that share the phase)."""
    big_h = np.atleast_1d(np.asarray(big_h, dtype=float))
    v_max, h_min, theta_a, theta_b = _extent(big_h, gamma)
    s = (np.arange(nodes) + 0.5) / nodes
    span = np.maximum(theta_b - theta_a, 0.0)[:, None]
    z = np.empty(len(big_h))
    theta, v_in, flux, sin_theta, cos_theta = (np.empty((len(big_h), 4 * nodes))
                                               for _ in range(5))
    for rows in _blocks(len(big_h)):  # each energy's nodes are its own
        th = theta_a[rows, None] + span[rows] * s**2  # one side, theta in (theta_a, theta_b)
        dth = span[rows] * 2.0 * s / nodes
        cos_th = np.cos(th)
        w = np.sqrt(np.maximum(2.0 * (big_h[rows, None] - cos_th) / gamma, 0.0))
        z[rows] = (2.0 * v_max[rows] * (2.0 * math.pi - 2.0 * theta_b[rows])
                   + 4.0 * np.sum(w * dth, axis=1))
        contact, gamma_w = w > 0.0, gamma * w
        block = 0
        for side in (1.0, -1.0):  # plate moving down (sin > 0) and up (sin < 0)
            t = side * th
            sin_t = np.sin(t)
            cos_t = cos_th if side > 0.0 else np.cos(t)
            for root in (1.0, -1.0):  # the bead at the plate going up or down
                cols = slice(block * nodes, (block + 1) * nodes)
                v = root * w
                with np.errstate(divide="ignore", invalid="ignore"):
                    f = np.where(contact, np.maximum(-(v + sin_t), 0.0) / gamma_w, 0.0) * dth
                theta[rows, cols], v_in[rows, cols], flux[rows, cols] = t, v, f
                sin_theta[rows, cols], cos_theta[rows, cols] = sin_t, cos_t
                block += 1
    return z, theta, v_in, flux, sin_theta, cos_theta


def collision_rate(big_h, gamma, nodes=NODES):
    """R(H): plate collisions per unit dimensionless time (1/omega) in the limit, array over H."""
    z, _, _, flux = contact_flux(big_h, gamma, nodes)
    return flux.sum(axis=1) / z


Chain = namedtuple("Chain", ["big_h", "theta", "v_in", "v_p", "cos_theta", "prob", "rate",
                             "tail", "j", "frac", "pi"])
"""The discretised chain on one grid: the grid states' energies, each state's impact nodes
(phase, bead velocity, plate velocity -sin theta, cos theta, probability), its collision rate
and the weight of its impacts beyond the cap, each node's next state (grid index j and
fraction toward j + 1), and the stationary law pi over collisions. The nodes' sine and cosine
are kept for ``_impacts``: they are the costliest arrays of the chain."""


def _chain(eps, gamma, n_grid, nodes):
    h_est = float(random_phase(eps, gamma)) + 3.0
    x_max = math.sqrt(H_CAP * h_est + 1.0)
    x = np.linspace(0.0, x_max, n_grid + 1)[1:]  # H = x^2 - 1 in (-1, H_max]
    big_h = x**2 - 1.0
    z, theta, v_in, flux, sin_theta, cos_theta = _contact(big_h, gamma, nodes)
    total = flux.sum(axis=1)
    rate = total / z
    v_p = -sin_theta
    dx = x[1] - x[0]
    over = np.empty(n_grid)  # each state's flux of impacts beyond the cap
    j = np.empty(flux.shape, dtype=np.int64)
    frac, prob, p = np.empty(flux.shape), np.empty(flux.shape), np.empty((n_grid, n_grid))
    for rows in _blocks(n_grid):  # a state's impacts fill only its own row of P
        v_out = (1.0 + eps) * v_p[rows] - eps * v_in[rows]
        h_new = 0.5 * gamma * v_out**2 + cos_theta[rows]
        pos = (np.sqrt(np.maximum(h_new + 1.0, 0.0)) - x[0]) / dx  # fractional grid index
        over[rows] = np.where(pos > n_grid - 1, flux[rows], 0.0).sum(axis=1)
        np.clip(pos, 0.0, n_grid - 1.0, out=pos)
        j[rows] = np.minimum(np.floor(pos).astype(np.int64), n_grid - 2)
        frac[rows] = pos - j[rows]
        prob[rows] = flux[rows] / total[rows, None]
        n_rows = len(pos)
        flat = (np.arange(n_rows)[:, None] * n_grid + j[rows]).ravel()
        size = n_rows * n_grid
        p[rows] = (np.bincount(flat, (prob[rows] * (1.0 - frac[rows])).ravel(), size)
                   + np.bincount(flat + 1, (prob[rows] * frac[rows]).ravel(), size)
                   ).reshape(n_rows, n_grid)
    tail = over / total
    # stationary pi: pi P = pi, sum pi = 1 (one equation replaced by the normalisation)
    a = p.T - np.eye(n_grid)
    a[-1, :] = 1.0
    rhs = np.zeros(n_grid)
    rhs[-1] = 1.0
    pi = np.linalg.solve(a, rhs)
    pi = np.maximum(pi, 0.0)
    pi /= pi.sum()
    return Chain(big_h, theta, v_in, v_p, cos_theta, prob, rate, tail, j, frac, pi)


def mean_height(eps, gamma, n_grid=GRID, nodes=NODES):
    """<H_b>(eps, Gamma) in the nu_c -> infinity limit. Returns a dict with mean_H and se_H
    (Richardson extrapolation from the grid (n_grid, nodes) and one twice as fine, and its
    error estimate), collisions_per_period (plate collisions per plate period, time-averaged)
    and tail_mass (the stationary weight of impacts beyond the grid's
    cap, clamped into its last state; it must be negligible)."""
    return limit_point(eps, gamma, n_grid, nodes)[0]


def limit_point(eps, gamma, n_grid=GRID, nodes=NODES):
    """(``mean_height``, ``impact_law``) of one (eps, Gamma), from one solve of each grid."""
    eps, gamma = float(eps), float(gamma)
    _check(eps, gamma)
    chains = _chain(eps, gamma, n_grid, nodes), _chain(eps, gamma, 2 * n_grid, 2 * nodes)
    coarse, fine = (_heights(c) for c in chains)
    if fine[2] > 1e-6:
        raise RuntimeError(f"renewal_limit: at eps={eps}, gamma={gamma} a weight {fine[2]:.2g} "
                           "of the impacts lands beyond the grid's cap; raise H_CAP")
    change = fine[0] - coarse[0]
    height = {"eps": eps, "gamma": gamma, "mean_H": fine[0] + change / 3.0,
              "se_H": abs(change) / 3.0, "collisions_per_period": 2.0 * math.pi * fine[1],
              "collision_mean_H": fine[3] + (fine[3] - coarse[3]) / 3.0, "tail_mass": fine[2]}
    coarse, fine = _impacts(chains[0], histograms=False), _impacts(chains[1])
    law = {"eps": eps, "gamma": gamma}
    for key in IMPACT_LAW_FIELDS:
        law[key] = fine[key]
        law[key + "_err"] = abs(fine[key] - coarse[key])
    law["phase_hist"] = fine["phase_hist"]
    law["velocity_hist"] = fine["velocity_hist"]
    return height, law


IMPACT_BINS = 64
"""Bins of the limit's impact-phase and plate-velocity laws (those of ``sim.impact_stats``)."""

IMPACT_LAW_FIELDS = ("mean_cos", "mean_sin", "resultant", "mean_velocity", "sd_velocity",
                     "velocity_corr1", "mean_speed", "rms_speed")


def impact_law(eps, gamma, n_grid=GRID, nodes=NODES):
    """The statistics of the impacts in the nu_c -> infinity limit, over the collisions of the
    chain's stationary law (step 3 of the derivation): <cos theta>, <sin theta>,
    |<e^{i theta}>|, <U> (U = -sin theta, the plate's velocity) and its standard deviation, the
    correlation of U at successive impacts (through the energy alone: given H, the next impact
    is drawn afresh), <u> and sqrt(<u^2>) of the impact speed u = U - v_in, and the laws of
    theta and U in ``IMPACT_BINS`` bins (probabilities, from the fine grid).

    Each scalar is the fine grid's value; ``<field>_err`` is |fine - coarse|, its change from
    the coarse grid (for a second-order scheme, three times the fine grid's error)."""
    return limit_point(eps, gamma, n_grid, nodes)[1]


def _solve(eps, gamma, n_grid, nodes):
    """(<H_b>, collisions per unit time, tail weight, <H> over collisions) on one grid."""
    return _heights(_chain(eps, gamma, n_grid, nodes))


def _heights(c):
    hold = c.pi / c.rate
    mean_h = float(np.sum(hold * c.big_h) / np.sum(hold))
    mean_rate = float(1.0 / np.sum(hold))  # collisions per unit time, time-averaged
    return mean_h, mean_rate, float(np.sum(c.pi * c.tail)), float(np.sum(c.pi * c.big_h))


def _impacts(c, histograms=True):
    """The statistics of ``impact_law`` on the chain ``c``; its laws in bins too if
    ``histograms`` (the costliest part: ``impact_law`` reports only the fine grid's)."""
    weight = c.pi[:, None] * c.prob  # each (state, node): the stationary law of an impact
    v_p = c.v_p
    mean_u_state = (c.prob * v_p).sum(axis=1)  # E[U | H]
    next_u = np.empty(c.j.shape)  # E[U' | node]
    for rows in _blocks(len(c.pi)):
        j, frac = c.j[rows], c.frac[rows]
        next_u[rows] = mean_u_state[j] * (1.0 - frac) + mean_u_state[1:][j] * frac
    speed = v_p - c.v_in
    weight_u = weight * v_p
    mean_u = float(weight_u.sum())
    var_u = float((weight * v_p**2).sum()) - mean_u**2
    mean_cos = float((weight * c.cos_theta).sum())
    mean_sin = -mean_u  # the same sum of the negated terms: rounding is symmetric in sign
    stats = {"mean_cos": mean_cos, "mean_sin": mean_sin,
             "resultant": math.hypot(mean_cos, mean_sin), "mean_velocity": mean_u,
             "sd_velocity": math.sqrt(max(var_u, 0.0)),
             "velocity_corr1": (float((weight_u * next_u).sum()) - mean_u**2) / var_u,
             "mean_speed": float((weight * speed).sum()),
             "rms_speed": math.sqrt(float((weight * speed**2).sum()))}
    if histograms:
        stats["phase_hist"] = np.histogram(np.mod(c.theta, 2.0 * math.pi).ravel(),
                                           np.linspace(0.0, 2.0 * math.pi, IMPACT_BINS + 1),
                                           weights=weight.ravel())[0]
        stats["velocity_hist"] = np.histogram(v_p.ravel(), np.linspace(-1.0, 1.0,
                                                                       IMPACT_BINS + 1),
                                              weights=weight.ravel())[0]
    return stats


def limit_table(eps_values, gamma_values, n_grid=GRID, nodes=NODES):
    """mean_height at every (eps, Gamma) pair of the two lists (a grid), as a DataFrame."""
    rows = [mean_height(e, g, n_grid, nodes) for e in eps_values for g in gamma_values]
    return pd.DataFrame(rows, columns=COLUMNS)


def write_table(points, output, impacts_output=None, provenance=None):
    """The renewal_limit rule: ``mean_height`` at each (eps, Gamma) of ``points``, with the
    random-phase estimate beside it, written to the CSV ``output``; and ``impact_law`` at the
    same points to the parquet ``impacts_output`` (if given; the laws as lists, ``provenance``
    in its metadata)."""
    solved = [limit_point(e, g) for e, g in points]
    table = pd.DataFrame([h for h, _ in solved], columns=COLUMNS)
    table["random_phase_H"] = random_phase(table["eps"], table["gamma"])
    write_csv(table, output)
    print(table.to_string())
    if impacts_output is not None:
        from ..io import write_parquet

        laws = [law for _, law in solved]
        cols = {k: (np.array([law[k] for law in laws]) if k not in ("phase_hist", "velocity_hist")
                    else np.array([law[k] for law in laws]).reshape(len(laws), IMPACT_BINS))
                for k in laws[0]} if laws else {}
        write_parquet(cols, impacts_output, provenance)
