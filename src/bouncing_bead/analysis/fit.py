"""The paper's equations and the fits of its constants to the simulations.

- Eq. (3), nu_c = 0: <H_b> = <E>/(m g A) = a (Gamma - Gamma_s) / D(eps), with
  D(eps) = (1 - eps) + b (1 - eps)^2: per (eps, nu_c) a straight line -alpha + beta Gamma with
  beta = a / D(eps) and Gamma_s = alpha / beta; fitted globally for a0, b, Gamma_s0;
- Eq. (7): Gamma_s = Gamma_s0 exp(-nu_c / nu_c*), fitted per eps, then nu_c* = c (1 - eps)^p;
- Eq. (8): a = a* + (a0 - a*) exp(-nu_c / nu_c*), fitted for a*.

Everything works on an ``Ensemble``: the per-run mean heights of one sweep arranged as a matrix
(point x replicate), so that the bootstrap over initial conditions is an index draw. The verdict
compares each constant with the paper's (``bouncing_bead.paper``).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field, replace

import numpy as np
from scipy import optimize

from .. import defaults, paper

# (value, error) of each fitted constant as printed in the paper, in the table's order.
PAPER = {k: (c.value, c.error) for k, c in paper.CONSTANTS.items()}
CONSTANTS = list(PAPER)


def _schema_default(key, convert=None, fallback=None):
    """A field whose default is the config schema's default of ``fit.<key>`` (converted by
    ``convert``), or ``fallback`` where the schema gives none: the one home of each default,
    which the workflow, the API and the CLI read alike (``bouncing_bead.defaults``)."""

    def make():
        value = defaults.block("fit").get(key, fallback)
        return convert(value) if convert is not None and value is not None else value

    return field(default_factory=make)


@dataclass(frozen=True)
class FitChoices:
    """The open choices of the fits (see config ``fit``); a choice left out takes the config
    schema's default."""

    gamma_range: tuple = _schema_default("gamma_range", lambda v: tuple(float(x) for x in v))
    exclude_attractors: tuple = _schema_default("exclude_attractors", tuple, ())
    ensemble: str = _schema_default("ensemble")
    weights: str = _schema_default("weights")
    exclude_eps: tuple = _schema_default("exclude_eps", tuple, ())
    # the nu_c = 0 sweep of Eq. (3) (e.g. 'deterministic')
    free_sweep: str = _schema_default("free_sweep", fallback="free")
    # sticking cycles of fewer events count as periodic orbits (see Ensemble.from_runs)
    short_cycle_events: int = _schema_default("short_cycle_events", int, 0)
    # how the points of one fit count (POINT_WEIGHTS)
    point_weights: str = _schema_default("point_weights")

    @property
    def min_included(self):
        """Fewest included runs of a point that enters a fit (``MIN_INCLUDED``)."""
        return MIN_INCLUDED[self.point_weights]

    @classmethod
    def from_config(cls, cfg):
        base = cls()
        kw = {}
        if "gamma_range" in cfg:
            lo, hi = (float(x) for x in cfg["gamma_range"])
            if not lo < hi:
                raise ValueError(f"fit.gamma_range must be [low, high] with low < high, got "
                                 f"{cfg['gamma_range']!r}")
            kw["gamma_range"] = (lo, hi)
        for key in ("exclude_attractors", "exclude_eps"):
            if key in cfg:
                kw[key] = tuple(cfg[key])
        for key in ("ensemble", "weights", "free_sweep", "point_weights"):
            if key in cfg:
                kw[key] = cfg[key]
        if "short_cycle_events" in cfg:
            kw["short_cycle_events"] = int(cfg["short_cycle_events"])
        if kw.get("ensemble", base.ensemble) not in ("mean", "median"):
            raise ValueError(f"fit.ensemble must be 'mean' or 'median', got {kw['ensemble']!r}")
        if kw.get("weights", base.weights) not in ("relative", "absolute"):
            raise ValueError(f"fit.weights must be 'relative' or 'absolute', got "
                             f"{kw['weights']!r}")
        if kw.get("point_weights", base.point_weights) not in POINT_WEIGHTS:
            raise ValueError(f"fit.point_weights must be one of {list(POINT_WEIGHTS)}, got "
                             f"{kw['point_weights']!r}")
        return replace(base, **kw)


POINT_WEIGHTS = ("runs", "points")
"""How the points of a fit count (``fit.point_weights``):

- ``runs``: each included run alike. A point enters with a weight proportional to its included
  runs (the inverse variance of their mean, the runs' scatter being alike), from one run on.
  A point where few runs end chaotic then counts little, and as its count changes from one
  set of initial conditions to another, its weight changes by as little.
- ``points``: each point alike, from two included runs on. A point
  of one or two chaotic runs weighs as much as one of eight, and it enters or leaves the fit
  whole as its count crosses two: at such a point of high leverage the constants jump between
  two values from one set of initial conditions to another."""

MIN_INCLUDED = {"runs": 1, "points": 2}
"""Fewest included runs of a point that enters a fit (``Ensemble.fitted``), by
``point_weights``."""


@dataclass(frozen=True)
class Ensemble:
    """One sweep's runs as matrices: ``mean_H[p, r]`` for point p and replicate r (NaN where
    a run is missing or excluded), with the point coordinates ``eps``, ``nu_c``, ``gamma``.

    ``present[p, r]``: the run exists, excluded or not (default: where ``mean_H`` is finite);
    ``runs_H``: the included runs' values before ``fitted`` left thin points out (default:
    ``mean_H``); ``min_included``: the fewest included runs of a point that enters a fit (set
    by ``fitted``). The bootstrap draws among the present runs and applies the exclusion and the
    thin-point rule to each draw (``resample``, ``statistic``)."""

    eps: np.ndarray
    nu_c: np.ndarray
    gamma: np.ndarray
    mean_H: np.ndarray
    present: np.ndarray | None = None
    runs_H: np.ndarray | None = None
    min_included: int = MIN_INCLUDED["points"]

    def _present(self):
        return np.isfinite(self.mean_H) if self.present is None else self.present

    def _runs(self):
        return self.mean_H if self.runs_H is None else self.runs_H

    @classmethod
    def from_runs(cls, runs, exclude_attractors=(), short_cycle_events=0):
        """Build from a DataFrame of runs (columns eps, nu_c, gamma, replicate, mean_H,
        attractor): one row per point, one column per replicate.

        Runs whose attractor is in ``exclude_attractors`` become NaN, at nu_c = 0 only: with
        bead-bead events a run hops between attractors and its average includes them all (its
        label only says where it was after its last event), so no such run is excluded.
        A sticking cycle of fewer than ``short_cycle_events`` events counts as a periodic
        orbit (the deterministic release's short cycles, which a search for periods of up to
        512 events finds, as the first version of this code did)."""
        runs = runs.copy()
        label = runs["attractor"]
        if short_cycle_events > 0 and "cycle_events" in runs:
            short = (label == "sticking_cycle") & (runs["cycle_events"] < short_cycle_events)
            label = label.where(~short, "periodic")
        drop = label.isin(list(exclude_attractors)) & (runs["nu_c"] == 0)
        runs["included_H"] = runs["mean_H"].where(~drop)
        wide = runs.pivot_table(index=["eps", "nu_c", "gamma"], columns="replicate",
                                values=["mean_H", "included_H"], aggfunc="first",
                                dropna=False)
        idx = wide.index.to_frame(index=False)
        return cls(idx["eps"].to_numpy(float), idx["nu_c"].to_numpy(float),
                   idx["gamma"].to_numpy(float), wide["included_H"].to_numpy(float),
                   present=np.isfinite(wide["mean_H"].to_numpy(float)))

    def included(self):
        """Per point, the number of runs that enter its statistic (finite mean_H)."""
        return np.sum(np.isfinite(self.mean_H), axis=1)

    def fitted(self, min_included):
        """The ensemble the fits use: points with fewer than ``min_included`` included runs
        left out (all NaN), the runs kept for the bootstrap's draws (``runs_H``), and each
        resample held to the same rule (``statistic``)."""
        thin = self.included() < min_included
        if not thin.any():
            return replace(self, min_included=min_included)
        h = self.mean_H.copy()
        h[thin] = np.nan
        return replace(self, mean_H=h, present=self._present(), runs_H=self._runs(),
                       min_included=min_included)

    def resample(self, rng):
        """The index (point x replicate) of one bootstrap resample: each point draws as many
        runs as it has, with replacement, among all its runs, those of an excluded attractor
        too. Which attractor a run ends on is as random as its mean, so ``statistic`` applies
        the exclusion and the thin-point rule to each draw: a point's included count, and
        whether it is fitted at all, vary from resample to resample as from one set of initial
        conditions to another. (Drawing among the included runs only holds those counts at
        the sample's, and misses that variance: at the coexistence points near Gamma_s it
        made the errors of a0, b and Gamma_s0 some 6-18 times too small.) Columns past a
        point's run count keep its missing runs."""
        present = self._present()
        n = present.sum(axis=1)
        order = np.argsort(~present, axis=1, kind="stable")  # present runs first
        pick = np.minimum((rng.random(self.mean_H.shape) * n[:, None]).astype(np.int64),
                          np.maximum(n - 1, 0)[:, None])
        draw = np.take_along_axis(order, pick, axis=1)
        column = np.arange(self.mean_H.shape[1])[None, :]
        return np.where(column < n[:, None], draw, order)

    def _drawn(self, index):
        if index is None:
            return self.mean_H
        h = np.take_along_axis(self._runs(), index, axis=1)
        return np.where((np.isfinite(h).sum(axis=1) < self.min_included)[:, None], np.nan, h)

    def statistic(self, how, index=None):
        """Per-point mean or median over the included runs; with ``index`` (``resample``),
        over the included runs it draws, NaN where it draws fewer than ``min_included``."""
        h = self._drawn(index)
        with warnings.catch_warnings():  # all-NaN points (every run excluded) stay NaN
            warnings.simplefilter("ignore", RuntimeWarning)
            return np.nanmedian(h, axis=1) if how == "median" else np.nanmean(h, axis=1)

    def counts(self, index=None):
        """Per point, the included runs that ``statistic`` takes (with ``index``, the ones it
        draws), 0 where it takes none."""
        return np.isfinite(self._drawn(index)).sum(axis=1)

    def weights(self, choices, index=None):
        """The weight of each point in a fit under ``choices.point_weights`` (with ``index``,
        in that resample): its included runs over the most that any point has ('runs'), or
        None, every point alike ('points'). Where every point has as many, each weight is 1.0
        exactly, and a weighted fit is the unweighted one to the bit."""
        if choices.point_weights == "points":
            return None
        n = self.counts(index).astype(float)
        top = n.max() if n.size else 0.0
        return n / top if top > 0 else n

    def spread(self):
        """Per-point standard error of the mean over replicates, and the replicate count."""
        n = np.sum(np.isfinite(self.mean_H), axis=1)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            sd = np.nanstd(self.mean_H, axis=1, ddof=1)
        return np.where(n > 1, sd / np.sqrt(np.maximum(n, 1)), np.nan), n


def denominator(eps, b):
    """D(eps) = (1 - eps) + b (1 - eps)^2 of Eq. (3)."""
    x = 1.0 - np.asarray(eps, dtype=float)
    return x + b * x * x


def eq3_height(gamma, eps, a, b, gamma_s):
    """<H_b> of Eq. (3) in units of A: a (Gamma - Gamma_s) / D(eps)."""
    return a * (np.asarray(gamma) - gamma_s) / denominator(eps, b)


def eq3_energy(gamma, eps, a, b, gamma_s):
    """<E> of Eq. (3) in units of m g^2 / omega^2: Gamma <H_b> (since A omega^2 = Gamma g)."""
    return np.asarray(gamma, dtype=float) * eq3_height(gamma, eps, a, b, gamma_s)


def eq7_gamma_s(nu_c, gamma_s0, nu_c_star):
    """Eq. (7): Gamma_s = Gamma_s0 exp(-nu_c / nu_c*)."""
    return gamma_s0 * np.exp(-np.asarray(nu_c) / nu_c_star)


def eq8_a(nu_c, a0, a_star, nu_c_star):
    """Eq. (8): a = a* + (a0 - a*) exp(-nu_c / nu_c*)."""
    return a_star + (a0 - a_star) * np.exp(-np.asarray(nu_c) / nu_c_star)


# ------------------------------------------------------------------------------------------
# Line fits, one per (eps, nu_c)
# ------------------------------------------------------------------------------------------
def line_fits(eps, nu_c, gamma, height, gamma_range, weight=None):
    """Least-squares line <H_b> = -alpha + beta Gamma per (eps, nu_c) inside gamma_range,
    each point weighted by ``weight`` (``Ensemble.weights``; None: alike).

    Returns a dict of arrays (one entry per line): eps, nu_c, n, alpha, beta, gamma_s and the
    standard errors se_beta, se_gamma_s (from the residual scatter, the weights taken as
    inverse variances up to one scale; NaN with fewer than 3 points)."""
    lo, hi = gamma_range
    keep = (gamma >= lo - 1e-9) & (gamma <= hi + 1e-9) & np.isfinite(height)
    w_all = np.ones(len(gamma)) if weight is None else np.asarray(weight, dtype=float)
    keep &= w_all > 0
    keys = np.unique(np.stack([eps, nu_c], axis=1), axis=0)
    out = {k: np.full(len(keys), np.nan) for k in ("n", "alpha", "beta", "gamma_s", "se_beta",
                                                   "se_gamma_s")}
    out["eps"], out["nu_c"] = keys[:, 0], keys[:, 1]
    for j, (e, nu) in enumerate(keys):
        sel = keep & (eps == e) & (nu_c == nu)
        x, y, w = gamma[sel], height[sel], w_all[sel]
        out["n"][j] = len(x)
        if len(x) < 2:
            continue
        sw = np.sum(w)
        xm, ym = np.sum(w * x) / sw, np.sum(w * y) / sw
        sxx = np.sum(w * (x - xm) ** 2)
        if sxx <= 0:
            continue
        beta = np.sum(w * (x - xm) * (y - ym)) / sxx
        intercept = ym - beta * xm
        out["alpha"][j], out["beta"][j] = -intercept, beta
        out["gamma_s"][j] = -intercept / beta
        if len(x) > 2:
            s2 = np.sum(w * (y - intercept - beta * x) ** 2) / (len(x) - 2)
            var_b = s2 / sxx
            var_i = s2 * (1 / sw + xm * xm / sxx)
            cov = -xm * s2 / sxx
            g = -intercept / beta  # gradient of -i/b: (-1/b, i/b^2)
            var_g = (var_i + g * g * var_b + 2 * g * cov) / beta**2
            out["se_beta"][j] = math.sqrt(var_b)
            out["se_gamma_s"][j] = math.sqrt(max(var_g, 0.0))
    return out


# ------------------------------------------------------------------------------------------
# Eq. (3), Eq. (7), Eq. (8)
# ------------------------------------------------------------------------------------------
def eq3_points(eps, gamma, height, gamma_range, point_weight=None):
    """The points a fit of Eq. (3) takes: inside gamma_range, of a finite positive height, of
    a positive weight. Returns (eps, gamma, height, the square roots of their weights or
    None), the roots being what multiplies each residual."""
    lo, hi = gamma_range
    sel = (gamma >= lo - 1e-9) & (gamma <= hi + 1e-9) & np.isfinite(height) & (height > 0)
    if point_weight is not None:
        sel &= np.asarray(point_weight) > 0
    root_w = None if point_weight is None else np.sqrt(np.asarray(point_weight, float)[sel])
    return eps[sel], gamma[sel], height[sel], root_w


def fit_eq3(eps, gamma, height, gamma_range, weights="relative", point_weight=None):
    """Global fit of Eq. (3) to the nu_c = 0 points: returns (a, b, gamma_s). ``weights``:
    the residuals' form (relative or absolute); ``point_weight``: each point's weight in the
    sum of squares (``Ensemble.weights``; None: alike).

    The start is taken from the data, not from the paper: Gamma_s from the median of the per-eps
    lines, and a, b from the linear regression 1/beta = (1-eps)/a + (b/a)(1-eps)^2."""
    e, g, h, root_w = eq3_points(eps, gamma, height, gamma_range, point_weight)
    if len(np.unique(e)) < 2 or len(h) < 4:
        raise ValueError(f"Eq. (3) needs points at >= 2 eps values inside gamma_range "
                         f"{gamma_range}; got {len(h)} points at eps {sorted(set(e))}")
    lines = line_fits(e, np.zeros_like(e), g, h, gamma_range,
                      None if root_w is None else root_w**2)
    ok = np.isfinite(lines["beta"]) & (lines["beta"] > 0)
    x = 1.0 - lines["eps"][ok]
    coef, *_ = np.linalg.lstsq(np.stack([x, x * x], axis=1), 1.0 / lines["beta"][ok], rcond=None)
    a0 = 1.0 / coef[0] if coef[0] > 0 else 1.0
    b0 = max(coef[1] * a0, 0.0)
    gs0 = float(np.nanmedian(lines["gamma_s"][ok])) if ok.any() else 0.5

    def resid(p):
        m = eq3_height(g, e, *p)
        r = (m - h) / h if weights == "relative" else m - h
        return r if root_w is None else r * root_w

    sol = optimize.least_squares(resid, [a0, b0, gs0], method="lm", x_scale="jac")
    return tuple(float(v) for v in sol.x)


def fit_eq7(nu_c, gamma_s):
    """Fit Eq. (7) to one eps: returns (gamma_s0, nu_c_star). Start: Gamma_s(0) and the
    nu_c at which Gamma_s first falls below Gamma_s(0)/e."""
    ok = np.isfinite(gamma_s)
    nu, gs = nu_c[ok], gamma_s[ok]
    order = np.argsort(nu)
    nu, gs = nu[order], gs[order]
    if len(nu) < 3 or nu.max() <= 0:
        return math.nan, math.nan
    g0 = gs[0]
    below = np.flatnonzero(gs < g0 / math.e)
    star0 = nu[below[0]] if len(below) else nu.max()
    star0 = max(star0, nu[nu > 0].min())

    def resid(p):
        return eq7_gamma_s(nu, p[0], math.exp(p[1])) - gs

    sol = optimize.least_squares(resid, [g0, math.log(star0)], method="lm")
    return float(sol.x[0]), float(math.exp(sol.x[1]))


def fit_power_law(one_minus_eps, nu_c_star):
    """nu_c* = c (1 - eps)^p by a straight line in log-log: returns (c, p)."""
    ok = np.isfinite(nu_c_star) & (nu_c_star > 0)
    if ok.sum() < 2:
        return math.nan, math.nan
    p, logc = np.polyfit(np.log(one_minus_eps[ok]), np.log(nu_c_star[ok]), 1)
    return float(math.exp(logc)), float(p)


def fit_a_star(nu_c, a, a0, nu_c_star):
    """Eq. (8) with a0 and nu_c* known: a - a0 e = a* (1 - e), e = exp(-nu_c/nu_c*), solved by
    linear least squares for the single unknown a*."""
    e = np.exp(-nu_c / nu_c_star)
    ok = np.isfinite(a) & np.isfinite(e)
    w = 1.0 - e[ok]
    if not np.any(w > 0):
        return math.nan
    return float(np.sum(w * (a[ok] - a0 * e[ok])) / np.sum(w * w))


# ------------------------------------------------------------------------------------------
# All constants from the two sweeps
# ------------------------------------------------------------------------------------------
FREE_CONSTANTS = ["a0", "b", "Gamma_s0"]


def free_constants(free: Ensemble, choices: FitChoices, index=None):
    """a0, b, Gamma_s0 of Eq. (3) from the nu_c = 0 sweep, and its per-eps lines (points
    with fewer than ``choices.min_included`` included runs left out, see ``Ensemble.fitted``;
    each weighted as ``choices.point_weights`` says, see ``Ensemble.weights``)."""
    free = free.fitted(choices.min_included)
    h_free = free.statistic(choices.ensemble, index)
    w_free = free.weights(choices, index)
    a0, b, gs0 = fit_eq3(free.eps, free.gamma, h_free, choices.gamma_range, choices.weights,
                         w_free)
    lines_free = line_fits(free.eps, free.nu_c, free.gamma, h_free, choices.gamma_range, w_free)
    return {"a0": a0, "b": b, "Gamma_s0": gs0}, lines_free


def constants(free: Ensemble, coll: Ensemble, choices: FitChoices, index_free=None,
              index_coll=None):
    """The six constants (dict) and the intermediate tables (dict of dicts of arrays).

    index_free / index_coll resample the replicates (bootstrap); None uses them as they are.
    """
    values, lines_free = free_constants(free, choices, index_free)
    coll = coll.fitted(choices.min_included)
    h_coll = coll.statistic(choices.ensemble, index_coll)
    lines = line_fits(coll.eps, coll.nu_c, coll.gamma, h_coll, choices.gamma_range,
                      coll.weights(choices, index_coll))
    lines["a"] = lines["beta"] * denominator(lines["eps"], values["b"])
    per_eps = {"eps": np.unique(lines["eps"])}
    per_eps["gamma_s0"] = np.full(len(per_eps["eps"]), np.nan)
    per_eps["nu_c_star"] = np.full(len(per_eps["eps"]), np.nan)
    for j, e in enumerate(per_eps["eps"]):
        sel = lines["eps"] == e
        per_eps["gamma_s0"][j], per_eps["nu_c_star"][j] = fit_eq7(lines["nu_c"][sel],
                                                                  lines["gamma_s"][sel])
    c, p = fit_power_law(1.0 - per_eps["eps"], per_eps["nu_c_star"])
    star_of_line = np.interp(lines["eps"], per_eps["eps"], per_eps["nu_c_star"])
    a_star = fit_a_star(lines["nu_c"], lines["a"], values["a0"], star_of_line)
    values.update({"nu_c_star_prefactor": c, "nu_c_star_exponent": p, "a_star": a_star})
    return values, {"lines_free": lines_free, "lines_collisions": lines, "per_eps": per_eps}


def bootstrap(free: Ensemble, coll: Ensemble | None, choices: FitChoices, n_boot, seed):
    """Constants refitted on ``n_boot`` resamples of the replicates: each point redraws its
    runs, whichever attractor they end on (``Ensemble.resample``), and each resample is fitted
    as the sample is (the exclusion, the thin points left out), so the statistical error is
    that of the whole estimator over independent initial conditions.

    The free sweep's draws come from their own stream, so that the free constants of a joint
    bootstrap (coll given) are the same numbers as those of the free-only one (coll None)."""
    rng_f = np.random.default_rng(np.random.SeedSequence([int(seed), 3]))
    rng_c = np.random.default_rng(np.random.SeedSequence([int(seed), 4]))
    names = FREE_CONSTANTS if coll is None else CONSTANTS
    out = {k: np.full(n_boot, np.nan) for k in names}
    free = free.fitted(choices.min_included)
    coll = None if coll is None else coll.fitted(choices.min_included)
    for i in range(n_boot):
        idx_f = free.resample(rng_f)
        try:
            if coll is None:
                values, _ = free_constants(free, choices, idx_f)
            else:
                idx_c = coll.resample(rng_c)
                values, _ = constants(free, coll, choices, idx_f, idx_c)
        except (ValueError, np.linalg.LinAlgError):
            continue
        for k in names:
            out[k][i] = values[k]
    return out


VERDICTS = ("agrees", "agrees within systematics", "disagrees", "undetermined")
"""The verdicts of ``verdict_table``."""


def verdict_table(values, boot, confidence=0.95, sigmas=2.0, syst=None, notes=None):
    """One row per constant: value; the statistical error (se, the bootstrap std, and the
    central ``confidence`` interval ci_low, ci_high; percentile, the share of the bootstrap
    values below the estimate, ~0.5 for a centred distribution); the systematic range
    syst_low, syst_high over the analysis choices and the variants that set each bound
    (``syst``: constant -> (low, high, low_variant, high_variant), NaN without); the paper's
    value and error, difference, n_sigma = |value - paper| / sqrt(se^2 + paper_error^2);
    notes (``notes``: constant -> text); and the verdict:

    - 'agrees': n_sigma <= ``sigmas``;
    - 'agrees within systematics': the paper's value inside [syst_low, syst_high] widened by
      ``sigmas`` combined errors on each side;
    - 'disagrees': neither; 'undetermined': no value."""
    rows = []
    q = (1 - confidence) / 2
    for k in values:
        v = values[k]
        bk = boot[k][np.isfinite(boot[k])]
        se = float(np.std(bk, ddof=1)) if len(bk) > 1 else math.nan
        lo, hi = (np.quantile(bk, [q, 1 - q]) if len(bk) > 1 else (math.nan, math.nan))
        pct = float(np.mean(bk < v) + 0.5 * np.mean(bk == v)) if len(bk) else math.nan
        pv, pe = PAPER[k]
        comb = math.sqrt((se if math.isfinite(se) else 0.0) ** 2 + pe**2)
        n_sig = abs(v - pv) / comb if math.isfinite(v) else math.nan
        s_lo, s_hi, s_lo_by, s_hi_by = (syst or {}).get(k, (math.nan, math.nan, "", ""))
        if not math.isfinite(v):
            verdict = "undetermined"
        elif n_sig <= sigmas:
            verdict = "agrees"
        elif (math.isfinite(s_lo) and math.isfinite(s_hi)
              and s_lo - sigmas * comb <= pv <= s_hi + sigmas * comb):
            verdict = "agrees within systematics"
        else:
            verdict = "disagrees"
        rows.append(dict(constant=k, value=v, se=se, ci_low=float(lo), ci_high=float(hi),
                         percentile=pct, syst_low=s_lo, syst_high=s_hi,
                         syst_low_variant=s_lo_by, syst_high_variant=s_hi_by,
                         paper_value=pv, paper_error=pe, difference=v - pv, n_sigma=n_sig,
                         verdict=verdict, n_bootstrap=len(bk),
                         notes=(notes or {}).get(k, "")))
    return rows
