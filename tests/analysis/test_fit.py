"""Fits recover known constants from synthetic data built with the paper's equations."""

import numpy as np
import pytest
from scipy import stats

from bouncing_bead import defaults
from bouncing_bead.analysis import fit

TRUE = dict(a0=3.1, b=5.0, Gamma_s0=0.7, nu_c_star_prefactor=2.0, nu_c_star_exponent=1.3,
            a_star=1.2)


def synthetic(noise=0.0, n_rep=6, seed=0):
    """Ensembles of both sweeps generated from Eqs. (3), (7), (8) with the TRUE constants,
    with multiplicative noise per replicate."""
    rng = np.random.default_rng(seed)
    gam = np.round(np.arange(1.0, 2.51, 0.1), 6)

    def ens(eps_list, nu_list):
        e, n, g = (a.ravel() for a in np.meshgrid(eps_list, nu_list, gam, indexing="ij"))
        star = TRUE["nu_c_star_prefactor"] * (1 - e) ** TRUE["nu_c_star_exponent"]
        gs = fit.eq7_gamma_s(n, TRUE["Gamma_s0"], star)
        a = fit.eq8_a(n, TRUE["a0"], TRUE["a_star"], star)
        h = fit.eq3_height(g, e, a, TRUE["b"], gs)
        reps = h[:, None] * (1 + noise * rng.standard_normal((len(h), n_rep)))
        return fit.Ensemble(e, n, g, reps)

    free = ens([0.7, 0.8, 0.88, 0.95], [0.0])
    coll = ens([0.7, 0.8, 0.88, 0.95], [0.0, 0.003, 0.01, 0.03, 0.1, 0.3, 1.0, 3.0])
    return free, coll


def test_line_fits_match_scipy_linregress():
    rng = np.random.default_rng(1)
    g = np.linspace(1, 2.5, 16)
    h = -4.0 + 6.0 * g + rng.normal(0, 0.3, g.size)
    out = fit.line_fits(np.full(16, 0.8), np.zeros(16), g, h, (1.0, 2.5))
    ref = stats.linregress(g, h)
    assert out["beta"][0] == pytest.approx(ref.slope, rel=1e-12)
    assert out["alpha"][0] == pytest.approx(-ref.intercept, rel=1e-12)
    assert out["se_beta"][0] == pytest.approx(ref.stderr, rel=1e-9)
    assert out["gamma_s"][0] == pytest.approx(-ref.intercept / ref.slope, rel=1e-12)
    # the range restriction drops the points outside it
    out = fit.line_fits(np.full(16, 0.8), np.zeros(16), g, h, (1.5, 2.0))
    assert out["n"][0] == np.sum((g >= 1.5 - 1e-9) & (g <= 2.0 + 1e-9))


def test_constants_recovered_exactly_without_noise():
    free, coll = synthetic(noise=0.0)
    values, inter = fit.constants(free, coll, fit.FitChoices())
    for k, v in TRUE.items():
        assert values[k] == pytest.approx(v, rel=1e-6), k
    np.testing.assert_allclose(inter["per_eps"]["nu_c_star"],
                               2.0 * (1 - inter["per_eps"]["eps"]) ** 1.3, rtol=1e-6)


def test_constants_recovered_with_noise_and_bootstrap_covers_truth():
    free, coll = synthetic(noise=0.03, n_rep=8, seed=2)
    choices = fit.FitChoices()
    values, _ = fit.constants(free, coll, choices)
    boot = fit.bootstrap(free, coll, choices, n_boot=60, seed=5)
    rows = {r["constant"]: r for r in fit.verdict_table(values, boot)}
    for k, v in TRUE.items():
        r = rows[k]
        assert r["se"] > 0
        # the truth lies within 4 bootstrap standard errors of the estimate
        assert abs(r["value"] - v) < 4 * r["se"] + 1e-9, (k, r["value"], r["se"])


def test_free_bootstrap_is_the_same_inside_the_joint_one():
    free, coll = synthetic(noise=0.02, n_rep=4, seed=3)
    ch = fit.FitChoices()
    only = fit.bootstrap(free, None, ch, 10, seed=9)
    joint = fit.bootstrap(free, coll, ch, 10, seed=9)
    for k in fit.FREE_CONSTANTS:
        np.testing.assert_array_equal(only[k], joint[k])


def test_median_and_exclusion_choices():
    free, coll = synthetic(noise=0.0, n_rep=5)
    h = free.mean_H.copy()
    h[:, 0] = 1e6  # one wild replicate everywhere: the median ignores it, the mean does not
    wild = fit.Ensemble(free.eps, free.nu_c, free.gamma, h)
    v_med, _ = fit.free_constants(wild, fit.FitChoices(ensemble="median"))
    v_mean, _ = fit.free_constants(wild, fit.FitChoices(ensemble="mean"))
    assert v_med["a0"] == pytest.approx(TRUE["a0"], rel=1e-6)
    assert abs(v_mean["a0"] - TRUE["a0"]) > 1.0


def test_verdict_uses_the_combined_uncertainty():
    boot = {k: np.array([v - 0.01, v, v + 0.01]) for k, v in TRUE.items()}
    values = dict(TRUE)
    values["a0"] = fit.PAPER["a0"][0] + 0.05  # within 2 sigma of the paper's 3.8 +- 0.1
    values["b"] = fit.PAPER["b"][0] + 1.0  # far off the paper's 4.45 +- 0.02
    rows = {r["constant"]: r for r in fit.verdict_table(values, boot, sigmas=2.0)}
    assert rows["a0"]["verdict"] == "agrees"
    assert rows["b"]["verdict"] == "disagrees"


def test_bad_fit_choices_name_the_key():
    with pytest.raises(ValueError, match="gamma_range"):
        fit.FitChoices.from_config({"gamma_range": [2.0, 1.0]})
    with pytest.raises(ValueError, match="ensemble"):
        fit.FitChoices.from_config({"ensemble": "mode"})


def test_eq3_energy_is_the_papers_form():
    # Eq. (3): <E> = a (m g^2/omega^2) (Gamma - Gamma_s) Gamma / ((1-eps) + b (1-eps)^2)
    d = (1 - 0.88) + 4.45 * (1 - 0.88) ** 2
    assert fit.eq3_energy(2.0, 0.88, 3.8, 4.45, 0.85) == pytest.approx(3.8 * 1.15 * 2.0 / d)
    g = np.array([1.0, 1.5, 2.5])
    np.testing.assert_allclose(fit.eq3_energy(g, 0.7, 3.1, 5.0, 0.7),
                               g * fit.eq3_height(g, 0.7, 3.1, 5.0, 0.7), rtol=1e-15)


def test_the_verdict_compares_with_the_printed_values():
    # below Eqs. (3), (7), (8) of the paper, in the order of the constants table
    assert fit.PAPER == {"a0": (3.8, 0.1), "b": (4.45, 0.02), "Gamma_s0": (0.85, 0.01),
                         "nu_c_star_prefactor": (1.4, 0.3), "nu_c_star_exponent": (1.5, 0.1),
                         "a_star": (1.7, 0.1)}
    assert fit.CONSTANTS == list(fit.PAPER)
    assert fit.FitChoices().gamma_range == (1.0, 2.5)  # the paper's range of Eq. (3)


def test_a_resample_draws_among_all_runs_and_is_fitted_as_the_sample_is():
    """A point's runs of an excluded attractor (NaN in mean_H, present) are drawn like the
    others; each draw keeps only the included ones, and a point that draws fewer than 2 is
    left out of that resample's fit, as the sample leaves out its thin points."""
    free, _ = synthetic(noise=0.02, n_rep=8, seed=3)
    rng = np.random.default_rng(0)
    h = free.mean_H.copy()
    # a third of the points keep 1 to 3 included runs, as chaotic runs among locked ones
    for p in rng.choice(len(h), size=len(h) // 3, replace=False):
        h[p, rng.permutation(8)[: 8 - rng.integers(1, 4)]] = np.nan
    ens = fit.Ensemble(free.eps, free.nu_c, free.gamma, h, present=np.ones(h.shape, bool))
    fitted = ens.fitted(2)
    n_in = np.sum(np.isfinite(h), axis=1)
    assert np.all(np.isnan(fitted.mean_H[n_in < 2]))
    np.testing.assert_array_equal(fitted.mean_H[n_in >= 2], h[n_in >= 2])
    draws = np.random.default_rng(5)
    counts = []
    for _ in range(50):
        idx = fitted.resample(draws)
        stat = fitted.statistic("mean", idx)
        drawn = np.take_along_axis(h, idx, axis=1)
        k = np.isfinite(drawn).sum(axis=1)
        counts.append(k)
        # the mean of the included runs drawn, NaN where fewer than 2 are
        with np.errstate(invalid="ignore"):
            expect = np.where(k >= 2, np.nansum(drawn, axis=1) / np.maximum(k, 1), np.nan)
        np.testing.assert_allclose(stat, expect, rtol=1e-12, equal_nan=True)
    counts = np.array(counts)
    partial = (n_in > 0) & (n_in < 8)
    # the included count varies where the sample's is partial, and only there; a point with
    # a single included run enters some resamples (drawn twice)
    assert (counts[:, partial].std(axis=0) > 0).all()
    assert (counts[:, ~partial].std(axis=0) == 0).all()
    single = n_in == 1
    assert single.any() and (counts[:, single] >= 2).any()


def _coexistence(where, chaotic, height, seed):
    """A sampler of free-sweep ensembles (4 eps, Gamma 1.0-2.5, 8 runs, 2 % scatter about
    Eq. (3)) in which the points ``where(eps, gamma)`` selects are coexistence points: each
    run there is chaotic (included) with probability ``chaotic`` and sits at ``height`` times
    Eq. (3) (a transient of lower height); every other run is chaotic."""
    gam = np.round(np.arange(1.0, 2.51, 0.1), 6)
    e, g = (a.ravel() for a in np.meshgrid([0.7, 0.8, 0.88, 0.95], gam, indexing="ij"))
    model = fit.eq3_height(g, e, TRUE["a0"], TRUE["b"], TRUE["Gamma_s0"])
    mixed = where(e, g)
    rng = np.random.default_rng(seed)

    def sample():
        runs = rng.random((len(g), 8)) < np.where(mixed, chaotic, 1.0)[:, None]
        h = (model * np.where(mixed, height, 1.0))[:, None] * (
            1 + 0.02 * rng.standard_normal((len(g), 8)))
        return fit.Ensemble(e, np.zeros_like(g), g, np.where(runs, h, np.nan),
                            present=np.ones(h.shape, bool))

    return sample


def _spread(samples, choices):
    """The standard deviation of a0, b, Gamma_s0 over independent samples: the truth."""
    return np.array([[fit.free_constants(s, choices)[0][k] for k in fit.FREE_CONSTANTS]
                     for s in samples]).std(axis=0)


def _bootstrap_se(sample, choices):
    """The bootstrap error of a0, b, Gamma_s0, the mean over 4 samples: the error of one
    sample varies with what that sample drew."""
    return np.mean([[np.nanstd(b[k]) for k in fit.FREE_CONSTANTS]
                    for b in (fit.bootstrap(sample(), None, choices, 150, s) for s in range(4))],
                   axis=0)


def test_the_bootstrap_error_is_the_estimators_over_independent_samples():
    """At coexistence points few runs end chaotic, and those sit far off Eq. (3) (transients
    of lower height): which and how many enter the fit varies with the initial conditions, and
    moves the constants. Against the spread of the estimate over independent samples (the
    truth), the bootstrap's standard error must be neither much smaller nor much larger.
    Drawing among the included runs only (holding each point's count) gives 5-9 times too
    small an error here."""
    sample = _coexistence(lambda e, g: g <= 1.15, chaotic=0.3, height=0.5, seed=1)
    choices = fit.FitChoices()
    spread = _spread([sample() for _ in range(120)], choices)
    ratio = _bootstrap_se(sample, choices) / spread
    assert ((0.6 < ratio) & (ratio < 1.6)).all(), dict(zip(fit.FREE_CONSTANTS, ratio, strict=True))


def test_the_verdict_counts_the_systematic_range_only_when_the_statistics_fail():
    pv, pe = fit.PAPER["b"]  # 4.45 +- 0.02
    boot = {"b": np.array([-0.01, 0.0, 0.01]) + 4.9}
    syst_in = {"b": (4.46, 5.0, "Gamma in [1.0, 2.0]", "default")}  # within 2 errors of 4.45
    syst_out = {"b": (4.7, 5.0, "x", "default")}
    within = fit.verdict_table({"b": 4.9}, boot, sigmas=2.0, syst=syst_in)[0]
    assert within["verdict"] == "agrees within systematics"
    assert (within["syst_low"], within["syst_low_variant"]) == (4.46, "Gamma in [1.0, 2.0]")
    assert fit.verdict_table({"b": 4.9}, boot, sigmas=2.0, syst=syst_out)[0]["verdict"] == (
        "disagrees")
    assert fit.verdict_table({"b": 4.9}, boot, sigmas=2.0)[0]["verdict"] == "disagrees"
    close = fit.verdict_table({"b": pv + 0.01}, {"b": boot["b"] - 4.9 + pv}, syst=syst_out)[0]
    assert close["verdict"] == "agrees"


# ------------------------------------------------------------------------------------------
# How the points count: each included run alike (point_weights 'runs') or each point alike
# ------------------------------------------------------------------------------------------
def _scattered(seed=4):
    """Points of Eq. (3) at 4 eps with 3 % scatter, and an included-run count per point from
    1 to 8."""
    rng = np.random.default_rng(seed)
    gam = np.round(np.arange(1.0, 2.51, 0.1), 6)
    e, g = (a.ravel() for a in np.meshgrid([0.7, 0.8, 0.88, 0.95], gam, indexing="ij"))
    h = fit.eq3_height(g, e, TRUE["a0"], TRUE["b"], TRUE["Gamma_s0"])
    h = h * (1 + 0.03 * rng.standard_normal(h.size))
    return e, g, h, rng.integers(1, 9, size=h.size)


def test_a_point_weighted_by_its_runs_counts_as_that_many_copies_of_it():
    """Brute force: the fits weighted by the counts are the unweighted fits of the points
    repeated as many times, for Eq. (3) and for each line."""
    e, g, h, n = _scattered()
    w = n / n.max()
    rep = np.repeat(np.arange(h.size), n)
    weighted = fit.fit_eq3(e, g, h, (1.0, 2.5), "relative", w)
    copies = fit.fit_eq3(e[rep], g[rep], h[rep], (1.0, 2.5), "relative")
    np.testing.assert_allclose(weighted, copies, rtol=1e-7)
    zeros = np.zeros(h.size)
    lw = fit.line_fits(e, zeros, g, h, (1.0, 2.5), w)
    lc = fit.line_fits(e[rep], zeros[rep], g[rep], h[rep], (1.0, 2.5))
    for key in ("alpha", "beta", "gamma_s"):
        np.testing.assert_allclose(lw[key], lc[key], rtol=1e-10)


def test_the_weighted_line_errors_are_weighted_least_squares():
    """se_beta against a second method: the covariance s^2 (X^T W X)^-1 of the weighted least
    squares with an unknown scale, s^2 the weighted residuals' sum of squares over n - 2."""
    e, g, h, n = _scattered(seed=7)
    w = n / n.max()
    out = fit.line_fits(e, np.zeros(h.size), g, h, (1.0, 2.5), w)
    for j, eps in enumerate(out["eps"]):
        sel = e == eps
        x = np.stack([np.ones(sel.sum()), g[sel]], axis=1)
        ww = w[sel]
        xtwx = x.T @ (ww[:, None] * x)
        coef = np.linalg.solve(xtwx, x.T @ (ww * h[sel]))
        s2 = np.sum(ww * (h[sel] - x @ coef) ** 2) / (sel.sum() - 2)
        cov = s2 * np.linalg.inv(xtwx)
        assert out["beta"][j] == pytest.approx(coef[1], rel=1e-10)
        assert out["se_beta"][j] == pytest.approx(np.sqrt(cov[1, 1]), rel=1e-8)


def test_equal_weights_give_the_unweighted_fits_bit_for_bit():
    """Where every point has as many included runs (every point of a sweep with bead-bead
    collisions), 'runs' computes what 'points' does, to the last bit."""
    free, coll = synthetic(noise=0.02, n_rep=8, seed=6)
    ens = coll.fitted(1)
    w = ens.weights(fit.FitChoices(point_weights="runs"))
    assert np.array_equal(w, np.ones(len(w)))
    h = ens.statistic("mean")
    a = fit.line_fits(coll.eps, coll.nu_c, coll.gamma, h, (1.0, 2.5), w)
    b = fit.line_fits(coll.eps, coll.nu_c, coll.gamma, h, (1.0, 2.5))
    for key in a:
        np.testing.assert_array_equal(a[key], b[key])
    hf = free.fitted(1).statistic("mean")
    assert (fit.fit_eq3(free.eps, free.gamma, hf, (1.0, 2.5), "relative", np.ones(len(hf)))
            == fit.fit_eq3(free.eps, free.gamma, hf, (1.0, 2.5), "relative"))


def test_a_point_of_one_included_run_enters_with_runs_and_not_with_points():
    free, _ = synthetic(noise=0.02, n_rep=8, seed=3)
    h = free.mean_H.copy()
    h[5, 1:] = np.nan  # one included run left at point 5
    ens = fit.Ensemble(free.eps, free.nu_c, free.gamma, h, present=np.ones(h.shape, bool))
    runs, points = fit.FitChoices(point_weights="runs"), fit.FitChoices(point_weights="points")
    assert (runs.min_included, points.min_included) == (1, 2)
    assert np.isfinite(ens.fitted(runs.min_included).statistic("mean")[5])
    assert np.isnan(ens.fitted(points.min_included).statistic("mean")[5])
    w = ens.fitted(1).weights(runs)
    assert w[5] == pytest.approx(1 / 8) and w[4] == 1.0
    assert ens.fitted(2).weights(points) is None


def test_the_default_counts_runs_and_bad_point_weights_name_the_key():
    assert fit.FitChoices().point_weights == "runs"  # the schema's default
    # the API's choices left open are the workflow's: the schema's defaults, one home
    assert fit.FitChoices() == fit.FitChoices.from_config(defaults.block("fit"))
    assert fit.FitChoices().exclude_attractors == ("periodic", "stuck", "sticking_cycle")
    with pytest.raises(ValueError, match="point_weights"):
        fit.FitChoices.from_config({"point_weights": "seeds"})


def test_weighting_by_runs_makes_the_estimate_smooth_at_a_switch_point():
    """A point of high leverage (the lowest Gamma of the smallest eps) where few runs end
    chaotic, and those sit off Eq. (3) (a transient of lower height), as at the coexistence
    points near Gamma_s. Each point alike, the point enters the fit whole once it has two
    included runs and is out below: the constants jump between two values from one sample
    of initial conditions to the next. Each run alike, its weight follows its count. Over
    independent samples the spread of the estimate must then be at least twice smaller (2.4x
    here; 4.4-5.4x for a0, b and Gamma_s0 over four seeds of the full config), and
    the bootstrap's error must still match it."""
    sample = _coexistence(lambda e, g: (e == 0.7) & (g == 1.0), chaotic=0.2, height=0.4,
                          seed=11)
    samples = [sample() for _ in range(150)]
    spread = {how: _spread(samples, fit.FitChoices(point_weights=how))
              for how in fit.POINT_WEIGHTS}
    assert (spread["runs"] < spread["points"] / 2).all(), spread
    ratio = _bootstrap_se(sample, fit.FitChoices(point_weights="runs")) / spread["runs"]
    assert ((0.6 < ratio) & (ratio < 1.6)).all(), dict(zip(fit.FREE_CONSTANTS, ratio,
                                                           strict=True))
