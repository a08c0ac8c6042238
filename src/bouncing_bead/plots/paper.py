"""Figs. 1, 4, 5 of the paper and the supporting figures of the simulations' fits: Eq. (3)
(<H_b> vs Gamma, rescaled by D(eps)), Eqs. (7)-(8) (Gamma_s and a vs nu_c / nu_c*), the power
law of nu_c*, Gamma_s per eps; the fitted curves beside the paper's (``bouncing_bead.paper``).

Every function takes the tables written by the fit rules and returns a matplotlib Figure;
``draw`` reads the tables of one registered figure (``bouncing_bead.plots.FIGURES``) and saves
it atomically.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from .. import paper
from ..analysis import fit
from . import FIGURES, INPUTS, SIMULATION_INPUTS
from ._common import colors, constants_of, figsize, plt, save, styled

EPS = r"$\varepsilon$"


def _colors(n):
    return colors(n)


def _ensemble_key(ax, **kw):
    """The legend of what each marker of Fig. 1 is, in grey (the colours are the eps)."""
    from matplotlib.lines import Line2D

    grey = "0.35"
    handles = [Line2D([], [], ls="", marker="o", ms=4, color=grey),
               Line2D([], [], ls="", marker=".", ms=4, color=grey, alpha=0.6),
               Line2D([], [], ls="", marker="x", ms=4, color=grey, alpha=0.6),
               Line2D([], [], ls="", marker="^", ms=4, color=grey, mfc="none")]
    labels = ["ensemble mean (fitted)", "one run, chaotic", "one run, periodic or stuck",
              "one run, sticking cycle"]
    return ax.legend(handles, labels, **kw)


@styled
def fig1(points, runs, constants, **_):
    """<H_b> vs Gamma for each eps (nu_c = 0): every run as a dot (crosses: runs locked on a
    periodic orbit or stuck), the fitted ensemble as symbols, Eq. (3) as lines; right, the same
    rescaled by D(eps) = (1 - eps) + b (1 - eps)^2, on which Eq. (3) is one line a (Gamma -
    Gamma_s) for every eps."""
    c = constants_of(constants)
    pts = points[points["sweep"] == "free"]
    raw = runs[runs["sweep"] == "free"]
    fig, (ax, bx) = plt.subplots(1, 2, figsize=figsize("double", aspect=0.46))
    eps_values = sorted(pts["eps"].unique())
    for color, e in zip(_colors(len(eps_values)), eps_values, strict=True):
        d = float(fit.denominator(e, c["b"]))
        r = raw[raw["eps"] == e]
        cycle = r["attractor"] == "sticking_cycle"
        locked = (r["attractor"] != "chaotic") & ~cycle
        chaotic = ~locked & ~cycle
        for axis, scale in ((ax, 1.0), (bx, d)):
            axis.plot(r.loc[chaotic, "gamma"], scale * r.loc[chaotic, "mean_H"], ".", ms=2,
                      color=color, alpha=0.4)
            axis.plot(r.loc[locked, "gamma"], scale * r.loc[locked, "mean_H"], "x", ms=2.5,
                      color=color, alpha=0.5)
            axis.plot(r.loc[cycle, "gamma"], scale * r.loc[cycle, "mean_H"], "^", ms=3,
                      color=color, mfc="none", alpha=0.7)
        p = pts[pts["eps"] == e]
        ax.errorbar(p["gamma"], p["H"], yerr=p["sem"], fmt="o", ms=3, color=color,
                    label=f"{EPS} = {e:g}")
        bx.errorbar(p["gamma"], d * p["H"], yerr=d * p["sem"], fmt="o", ms=3, color=color)
        g = np.linspace(c["Gamma_s0"], p["gamma"].max(), 100)
        ax.plot(g, fit.eq3_height(g, e, c["a0"], c["b"], c["Gamma_s0"]), "-", lw=1,
                color=color)
    g = np.linspace(c["Gamma_s0"], raw["gamma"].max(), 100)
    bx.plot(g, c["a0"] * (g - c["Gamma_s0"]), "k-", lw=1.2, label="Eq. (3), fitted")
    bx.plot(g, paper.value("a0") * (g - paper.value("Gamma_s0")), "k:", lw=1.2,
            label=r"Eq. (3), the paper's $a$ and $\Gamma_s$")
    ax.set_xlabel(r"$\Gamma$")
    ax.set_ylabel(r"$\langle H_b \rangle / A$")
    ax.set_ylim(0, None)
    bx.set_xlabel(r"$\Gamma$")
    bx.set_ylabel(r"$(\langle H_b \rangle / A)\,[(1-\varepsilon) + b(1-\varepsilon)^2]$")
    bx.set_ylim(0, None)
    ax.legend(ncol=2, loc="upper left", title="lines: Eq. (3)")
    lines = bx.legend(loc="upper left")
    bx.add_artist(lines)
    _ensemble_key(bx, loc="lower right")
    fig.suptitle(f"Fig. 1: $a$ = {c['a0']:.2f}, $b$ = {c['b']:.2f}, $\\Gamma_s$ = "
                 f"{c['Gamma_s0']:.3f} ($\\nu_c$ = 0)")
    return fig


DASHED_LABEL = "Eq. (3) with $\\Gamma_s$ of Eq. (7), $a$ of Eq. (8)"


def _collision_axes(ax, pts, eps, nu_values, c, dashed):
    for color, nu in zip(_colors(len(nu_values)), nu_values, strict=True):
        p = pts[(pts["eps"] == eps) & (pts["nu_c"] == nu)]
        ax.errorbar(p["gamma"], p["H"], yerr=p["sem"], fmt="o", ms=3.5, color=color,
                    label=f"$\\nu_c/\\nu$ = {nu:g}")
        if dashed:
            star = c["nu_c_star_prefactor"] * (1 - eps) ** c["nu_c_star_exponent"]
            gs = fit.eq7_gamma_s(nu, c["Gamma_s0"], star)
            a = fit.eq8_a(nu, c["a0"], c["a_star"], star)
            g = np.linspace(p["gamma"].min(), p["gamma"].max(), 50)
            ax.plot(g, fit.eq3_height(g, eps, a, c["b"], gs), "--", lw=1, color=color)
    ax.set_xlabel(r"$\Gamma$")
    ax.set_ylabel(r"$\langle H_b \rangle / A$")


@styled
def fig4(points, constants, params, **_):
    """<H_b> vs Gamma at one eps for every nu_c of the sweep."""
    pts = points[points["sweep"] == "collisions"]
    eps = params["fig4_eps"]
    nus = sorted(pts.loc[np.isclose(pts["eps"], eps), "nu_c"].unique())
    fig, ax = plt.subplots(figsize=figsize("wide", aspect=0.72))
    _collision_axes(ax, pts, eps, nus, constants_of(constants), dashed=False)
    ax.set_title(f"Fig. 4: {EPS} = {eps:g}")
    ax.set_ylim(0, None)
    ax.legend(loc="upper left", title="collision rate")
    return fig


@styled
def fig5(points, constants, params, **_):
    """Simulations (symbols) and Eq. (3) with Gamma_s from Eq. (7) and a from Eq. (8), with the
    fitted nu_c* power law (dashed), one panel per eps; one key below the panels."""
    from matplotlib.lines import Line2D

    pts = points[points["sweep"] == "collisions"]
    c = constants_of(constants)
    eps_values = params["fig5_eps"]
    fig, axes = plt.subplots(1, len(eps_values), squeeze=False,
                             figsize=figsize("double", height=3.2))
    for ax, e in zip(axes[0], eps_values, strict=True):
        _collision_axes(ax, pts, e, params["fig5_nu_c"], c, dashed=True)
        ax.set_title(f"{EPS} = {e:g}")
    handles, labels = axes[0][0].get_legend_handles_labels()
    handles.append(Line2D([], [], ls="--", lw=1, color="0.3"))
    labels.append(DASHED_LABEL)
    fig.legend(handles, labels, loc="outside lower center",
               ncol=len(labels) if len(labels) <= 3 else math.ceil(len(labels) / 2),
               title=r"symbols: simulations; dashed: the model at the same $\nu_c$")
    fig.suptitle("Fig. 5: simulations and Eqs. (3), (7), (8)")
    return fig


@styled
def gamma_s_nu_c(lines, constants, per_eps, **_):
    """Gamma_s / Gamma_s0 and (a - a*) / (a0 - a*) against nu_c / nu_c*, with Eqs. (7)-(8)."""
    c = constants_of(constants)
    li = lines[lines["sweep"] == "collisions"].merge(per_eps, on="eps")
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=figsize("double", aspect=0.42))
    for color, e in zip(_colors(per_eps["eps"].nunique()), sorted(per_eps["eps"]), strict=True):
        sel = li[li["eps"] == e]
        x = sel["nu_c"] / sel["nu_c_star"]
        ax1.plot(x, sel["gamma_s"] / sel["gamma_s0"], "o", color=color, label=f"{e:g}")
        ax2.plot(x, (sel["a"] - c["a_star"]) / (c["a0"] - c["a_star"]), "o", color=color)
    xx = np.logspace(-3, 3, 200)
    for ax in (ax1, ax2):
        ax.plot(xx, np.exp(-xx), "k-", lw=1, label=r"$e^{-x}$")
        ax.set_xscale("symlog", linthresh=1e-2)
        ax.set_xlabel(r"$x = \nu_c / \nu_c^*(\varepsilon)$")
    ax1.set_ylabel(r"$\Gamma_s / \Gamma_s^0$ (Eq. 7)")
    ax2.set_ylabel(r"$(a - a^*) / (a^0 - a^*)$ (Eq. 8)")
    ax1.legend(title=f"fit per {EPS}", loc="upper right")
    ax2.legend(loc="upper right")
    return fig


@styled
def nu_c_star(per_eps, constants, **_):
    """nu_c* per eps (fits of Eq. 7) against 1 - eps, log axes, with the fitted power law and
    the paper's c (1 - eps)^p."""
    c = constants_of(constants)
    fig, ax = plt.subplots(figsize=figsize("wide", aspect=0.75))
    x = 1 - per_eps["eps"]
    ax.loglog(x, per_eps["nu_c_star"], "o", label=f"fit of Eq. (7) per {EPS}")
    xx = np.logspace(math.log10(x.min() / 1.5), math.log10(x.max() * 1.5), 50)
    ax.loglog(xx, c["nu_c_star_prefactor"] * xx ** c["nu_c_star_exponent"], "-",
              label=f"{c['nu_c_star_prefactor']:.2f} $(1-\\varepsilon)^{{"
                    f"{c['nu_c_star_exponent']:.2f}}}$ (ours)")
    pc, pp = paper.value("nu_c_star_prefactor"), paper.value("nu_c_star_exponent")
    ax.loglog(xx, pc * xx**pp, "k:", label=f"{pc:g} $(1-\\varepsilon)^{{{pp:g}}}$ (paper)")
    ax.set_xlabel(r"$1 - \varepsilon$")
    ax.set_ylabel(r"$\nu_c^* / \nu$")
    for axis in (ax.xaxis, ax.yaxis):
        _decimal_log_ticks(axis)
    ax.legend(loc="upper left")
    return fig


def _decimal_log_ticks(axis):
    """Ticks of a log axis at 1, 2 and 5 per decade, labelled as decimals (0.05, 0.1, 0.2),
    no minor labels: matplotlib's default labels each minor tick as 4 x 10^-2 on a short range,
    where they overlap."""
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    axis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
    axis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    axis.set_minor_formatter(NullFormatter())


@styled
def gamma_s_eps(lines, constants, **_):
    """Per-eps Gamma_s of the nu_c = 0 lines, against the global fit of Eq. (3) and the paper's
    value and error: does Gamma_s depend on eps?"""
    c = constants_of(constants)
    li = lines[lines["sweep"] == "free"]
    fig, ax = plt.subplots(figsize=figsize("wide", aspect=0.75))
    ax.errorbar(li["eps"], li["gamma_s"], yerr=li["se_gamma_s"], fmt="o",
                label=f"a line fitted at each {EPS}")
    ax.axhline(c["Gamma_s0"], color="C1", label=f"Eq. (3) fit: {c['Gamma_s0']:.3f}")
    gs = paper.CONSTANTS["Gamma_s0"]
    ax.axhspan(gs.value - gs.error, gs.value + gs.error, color="0.85",
               label=f"paper: {gs.value:g} $\\pm$ {gs.error:g}")
    ax.set_xlabel(r"$\varepsilon$")
    ax.set_ylabel(r"$\Gamma_s = \alpha / \beta$")
    ax.legend(loc="best")
    return fig


def figure_of(name, inputs, params):
    """The simulation figure ``name`` of the registry, drawn from the tables of its input set
    in ``inputs`` (paths: CSV, or parquet for the runs; other keys are ignored)."""
    if name not in FIGURES or FIGURES[name].inputs not in SIMULATION_INPUTS:
        known = [n for n, f in FIGURES.items() if f.inputs in SIMULATION_INPUTS]
        raise ValueError(f"unknown figure {name!r}; known: {sorted(known)}")
    figure = FIGURES[name]
    missing = [k for k in INPUTS[figure.inputs] if k not in inputs]
    if missing:
        raise ValueError(f"figure {name!r} needs the tables {missing} ({figure.inputs!r} set)")
    tables = {k: (pd.read_parquet(inputs[k]) if str(inputs[k]).endswith(".parquet")
                  else pd.read_csv(inputs[k]))
              for k in INPUTS[figure.inputs]}
    return figure.drawing_function()(params=params, **tables)


def draw(name, inputs, params, outputs):
    """Draw the simulation figure ``name`` of the registry (``figure_of``) and save it to every
    path in ``outputs`` (format from the extension: the workflow writes PNG and PDF),
    atomically."""
    save(figure_of(name, inputs, params), outputs)
