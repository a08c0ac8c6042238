"""The distributions and correlations at impact (``bouncing_bead.analysis.impacts``): the laws
of the impact phase and of the plate's velocity at impact against nu_c beside the
nu_c -> infinity chain's, the correlation of the velocity after impact against the lag, and
the phase memory against nu_c."""

from __future__ import annotations

import numpy as np

from ..analysis.impacts import memory_table
from ..sim import impact_stats
from ._common import colors, figsize, plt, styled


def _nearest(values, x):
    values = np.unique(np.asarray(values, dtype=float))
    return float(values[np.argmin(np.abs(values - x))])


def _point(impacts, eps, gamma, nu_c):
    """The row of the point nearest (eps, gamma) at nu_c (nu_c = 0: the free sweep's), or None."""
    sweeps = ["free"] if nu_c == 0 else ["collisions", "limit"]
    t = impacts[impacts["sweep"].isin(sweeps)]
    t = t[np.isclose(t["eps"], eps)]
    if not len(t):
        return None
    t = t[np.isclose(t["nu_c"], _nearest(t["nu_c"], nu_c))]
    t = t[np.isclose(t["gamma"], _nearest(t["gamma"], gamma))]
    return t.iloc[0] if len(t) else None


def _nu_label(nu_c):
    return r"$\nu_c/\nu = 0$" if nu_c == 0 else rf"$\nu_c/\nu = {nu_c:g}$"


@styled
def impact_pdfs(impacts, limit, params, **_):
    """P(theta) and P(U) at impact at one (eps, Gamma) for a few nu_c (the sweeps' runs
    pooled), beside the nu_c -> oo chain's laws (the random-phase prediction of the renewal
    model: impacts weighted by the approach speed on the plate's upper half-cycle, given the
    chain's stationary energy) and a uniform phase's."""
    cfg = params["impacts"]
    eps = _nearest(impacts["eps"], cfg["eps"])
    fig, (ax, bx) = plt.subplots(1, 2, figsize=figsize("double", aspect=0.42))
    th_edges = impact_stats.phase_edges()
    u_edges = impact_stats.velocity_edges()
    th_mid = 0.5 * (th_edges[1:] + th_edges[:-1])
    u_mid = 0.5 * (u_edges[1:] + u_edges[:-1])
    shown = []
    nus = sorted(set(float(x) for x in cfg["pdf_nu_c"]))
    for color, nu in zip(colors(len(nus)), nus, strict=True):
        row = _point(impacts, eps, cfg["gamma"], nu)
        if row is None or (nu > 0 and not np.isclose(row["nu_c"], nu)):
            continue
        for axis, key, edges, mid in ((ax, "phase_hist", th_edges, th_mid),
                                      (bx, "velocity_hist", u_edges, u_mid)):
            h = np.asarray(row[key], dtype=float)
            axis.step(mid, h / h.sum() / np.diff(edges), where="mid", color=color,
                      label=_nu_label(row["nu_c"]))
        shown.append(row)
    if not shown:
        raise ValueError(f"impact_pdfs: no point at eps = {eps:g} for the nu_c of "
                         f"impacts.pdf_nu_c = {cfg['pdf_nu_c']}")
    gamma = float(shown[0]["gamma"])
    lim = limit[np.isclose(limit["eps"], eps) & np.isclose(limit["gamma"], gamma)]
    if len(lim):
        for axis, key, edges, mid in ((ax, "phase_hist", th_edges, th_mid),
                                      (bx, "velocity_hist", u_edges, u_mid)):
            p = np.asarray(lim.iloc[0][key], dtype=float)
            axis.plot(mid, p / np.diff(edges), "k--",
                      label=r"$\nu_c\to\infty$ (Markov chain)")
    ax.axhline(1 / (2 * np.pi), color="0.5", ls=":", label="uniform phase")
    u = np.linspace(-0.995, 0.995, 200)
    bx.plot(u, 1 / (np.pi * np.sqrt(1 - u**2)), color="0.5", ls=":", label="uniform phase")
    ax.set_xlabel(r"plate phase at impact $\theta$ (rad; plate at $z = \cos\theta$)")
    ax.set_ylabel(r"$P(\theta)$")
    ax.set_xlim(0, 2 * np.pi)
    bx.set_xlabel(r"plate velocity at impact $U = \dot z / A\omega$")
    bx.set_ylabel(r"$P(U)$")
    bx.set_ylim(0, None)
    ax.set_title(rf"$\varepsilon = {eps:g}$, $\Gamma = {gamma:g}$")
    ax.legend(loc="upper center")
    return fig


@styled
def velocity_correlation(impacts, params, **_):
    """Left: rho_k of the velocity after impact (pairs without a renewal or a stick between)
    against the lag k on a log axis, at nu_c = 0 for each eps of Fig. 5 at one Gamma (filled)
    and at one nu_c > 0 (open), with eps^k (dotted: U independent of v) and the fast-bead flux
    map (dashed). Right: the fitted decay rate over -ln eps against Gamma at nu_c = 0, with the
flux map's (dashed)."""
    cfg = params["impacts"]
    free = impacts[(impacts["sweep"] == "free") & (impacts["nu_c"] == 0)]
    # the eps of Fig. 5 (figures.fig5_eps) where the free sweep has them, else all of them
    eps_values = sorted(e for e in free["eps"].unique()
                        if np.isclose(e, params.get("fig5_eps", [e])).any()) or sorted(
        free["eps"].unique())
    fig, (ax, bx) = plt.subplots(1, 2, figsize=figsize("double", aspect=0.42))
    k = np.arange(1, impact_stats.N_LAGS + 1)
    gamma = _nearest(free["gamma"], cfg["gamma"])
    nu = float(cfg["correlation_nu_c"])
    for color, eps in zip(colors(len(eps_values)), eps_values, strict=True):
        row = _point(impacts, eps, gamma, 0.0)
        rho = np.asarray(row["rho_clean"], dtype=float)
        good = rho > 0
        ax.plot(k[good], rho[good], "o-", ms=3, color=color, label=rf"$\varepsilon = {eps:g}$")
        ax.plot(k, eps**k, ":", color=color)
        ax.plot(k, np.asarray(row["rho_flux_map"], dtype=float), "--", color=color, lw=0.8)
        other = _point(impacts, eps, gamma, nu)
        if other is not None and np.isclose(other["nu_c"], nu):
            r2 = np.asarray(other["rho_clean"], dtype=float)
            g2 = r2 > 0
            ax.plot(k[g2], r2[g2], "s", ms=3, mfc="none", color=color)
        t = free[np.isclose(free["eps"], eps)].sort_values("gamma")
        bx.axhline(row["flux_map_decay_rate"] / -np.log(eps), color=color, ls="--", lw=0.8)
        bx.errorbar(t["gamma"], t["decay_ratio"], yerr=t["decay_rate_se"] / -np.log(eps),
                    fmt="o-", ms=3, capsize=1.5, color=color, label=rf"$\varepsilon = {eps:g}$")
    ax.plot([], [], "k:", label=r"$\varepsilon^k$ ($U$ independent of $v$)")
    ax.plot([], [], "k--", lw=0.8, label="fast-bead flux map")
    ax.plot([], [], "ks", ms=3, mfc="none", label=rf"$\nu_c/\nu = {nu:g}$")
    ax.set_yscale("log")
    ax.set_ylim(0.01, 1.05)
    ax.set_xlabel("lag $k$ (impacts)")
    ax.set_ylabel(r"$\rho_k$ of $v$ after impact")
    ax.set_title(rf"$\nu_c = 0$ (filled), $\Gamma = {gamma:g}$")
    ax.legend(loc="lower left", ncol=2)
    refs = [bx.axhline(1.0, color="0.5", ls=":", label=r"$-\ln\varepsilon$ ($\varepsilon^k$)"),
            bx.plot([], [], "k--", lw=0.8, label="fast-bead flux map")[0]]
    bx.set_xlabel(r"$\Gamma$")
    bx.set_ylabel(r"decay rate / $(-\ln\varepsilon)$")
    bx.set_title(r"$\nu_c = 0$")
    bx.legend(handles=refs, loc="upper left")
    return fig


@styled
def phase_memory(impacts, per_eps, params, **_):
    """The correlation of the plate velocity at successive impacts, c1 = corr(U_n, U_n+1),
    against nu_c for each eps at one Gamma (nu_c = 0 at the left), with its nu_c -> oo value
    (dashed) and nu_c* of Fig. 5 (dotted)."""
    cfg = params["impacts"]
    memory, curves = memory_table(impacts, per_eps, cfg["gamma"], cfg["memory_level"], 0.95)
    if not len(memory):
        raise ValueError("phase_memory: no eps has runs at nu_c > 0")
    fig, ax = plt.subplots(figsize=figsize("wide", aspect=0.62))
    nz = curves.loc[curves["nu_c"] > 0, "nu_c"]
    zero_at = nz.min() / 5
    for color, row in zip(colors(len(memory)), memory.itertuples(), strict=True):
        c = curves[np.isclose(curves["eps"], row.eps)]
        x = np.where(c["nu_c"] > 0, c["nu_c"], zero_at)
        ax.errorbar(x, c["velocity_corr1"], yerr=c["velocity_corr1_se"], fmt="o-", ms=3,
                    capsize=1.5, color=color, label=rf"$\varepsilon = {row.eps:g}$")
        ax.axhline(row.limit_velocity_corr1, color=color, ls="--", lw=0.8)
        if np.isfinite(row.nu_c_star):
            ax.axvline(row.nu_c_star, color=color, ls=":", lw=0.8)
    ax.axhline(0.0, color="0.5", lw=0.6)
    ax.plot([], [], "k--", lw=0.8, label=r"$\nu_c\to\infty$ (Markov chain)")
    ax.plot([], [], "k:", lw=0.8, label=r"$\nu_c^*$ (Fig. 5)")
    ax.set_xscale("log")
    ax.set_xlabel(r"$\nu_c / \nu$ ($\nu_c$ = 0 at the left)")
    ax.set_ylabel(r"corr$(U_n, U_{n+1})$")
    ax.set_title(rf"$\Gamma = {memory['gamma'].iloc[0]:g}$")
    ax.legend(loc="best", ncol=2)
    return fig
