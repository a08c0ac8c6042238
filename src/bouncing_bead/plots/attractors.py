"""The attractor atlas (the share of each attractor over the free sweep's runs in the
(Gamma, eps) plane, the period-k orbits' bounds overlaid) and the bifurcation diagram (impact
phases of settled runs against Gamma, the period-1 and period-2 orbits overlaid); see
``bouncing_bead.analysis.attractors`` and ``bouncing_bead.analysis.bifurcation``."""

from __future__ import annotations

import math

import matplotlib.colors as mcolors  # colours only: the backend is picked by _common
import numpy as np

from ..analysis.attractors import CATEGORIES, attractor_shares, orbit_bounds, orbit_phases
from ..analysis.attractors import share_grid as _share_grid
from ._common import figsize, plt, styled, words

COLORS = {"stuck": "#7f7f7f", "periodic k=1": "#1f77b4", "periodic k=2": "#2ca02c",
          "periodic k>=3": "#17becf", "sticking_cycle": "#ff7f0e", "chaotic": "#d62728",
          "no_collision": "#9467bd"}
K_MAX = 3
BOUND_STYLES = {1: "-", 2: "--", 3: ":"}


def _edges(values):
    """Cell edges around sorted centres (midpoints; the end cells as wide as their neighbour)."""
    v = np.asarray(values, dtype=float)
    if len(v) == 1:
        return np.array([v[0] - 0.025, v[0] + 0.025])
    mid = 0.5 * (v[1:] + v[:-1])
    return np.concatenate([[2 * v[0] - mid[0]], mid, [2 * v[-1] - mid[-1]]])


def _overlay_bounds(ax, eps_lo, eps_hi, gamma_hi, legend=False):
    eps = np.linspace(eps_lo, eps_hi, 200)
    for k in range(1, K_MAX + 1):
        b = orbit_bounds(eps, k_max=K_MAX)
        b = b[b["k"] == k]
        ax.plot(b["gamma_k"], b["eps"], BOUND_STYLES[k], color="k", lw=1.1,
                label=rf"$\Gamma_{k}$ (period {k} exists)" if legend else None)
        ax.plot(b["stability_bound"], b["eps"], BOUND_STYLES[k], color="w", lw=1.6)
        ax.plot(b["stability_bound"], b["eps"], BOUND_STYLES[k], color="m", lw=1.0,
                label=f"period {k} loses stability" if legend else None)
    ax.set_xlim(right=gamma_hi)


@styled
def atlas(simulations, params=None, sweep="free", **_):
    """A first panel shows the dominant category at each (Gamma, eps) cell, shaded by its
    share; then one panel per attractor category that some run of ``sweep`` ends on: its share
    over the runs at each cell. The categories no run ends on get no panel: the title names
    them. Overlaid on each: Gamma_k(eps) (black) and the upper stability bound (magenta) of the
    period-k orbits, k = 1 (solid), 2 (dashed), 3 (dotted)."""
    shares = attractor_shares(simulations, sweep=sweep)
    eps_v = np.sort(shares["eps"].unique())
    gam_v = np.sort(shares["gamma"].unique())
    ge, ee = _edges(gam_v), _edges(eps_v)
    totals = {name: int(shares.loc[shares["category"] == name, "count"].sum())
              for name in CATEGORIES}
    shown = [name for name in CATEGORIES if totals[name] > 0]
    absent = [name for name in CATEGORIES if totals[name] == 0]
    n = len(shown) + 1
    rows = 1 if n <= 4 else 2
    cols = math.ceil(n / rows)
    spare = rows * cols - n  # a slot left over at the end holds the key
    fig, axes = plt.subplots(rows, cols, sharex=True, sharey=True, squeeze=False,
                             figsize=figsize("double", height=2.3 * rows + 1.0 + 0.8 * (
                                 not spare)))
    flat = list(axes.flat)
    panels, key_axes = flat[:n], flat[n:]
    mesh = None
    for ax, name in zip(panels[1:], shown, strict=True):
        _, _, m = _share_grid(shares, name)
        mesh = ax.pcolormesh(ge, ee, m, vmin=0, vmax=1, cmap="viridis", shading="flat")
        _overlay_bounds(ax, ee[0], ee[-1], ge[-1], legend=False)
        ax.set_xlim(ge[0], ge[-1])
        ax.set_ylim(ee[0], ee[-1])
        ax.set_title(f"{words(name)}\n({totals[name]} run{'s' if totals[name] != 1 else ''})")
    # the dominant category, its share as the opacity
    ax = panels[0]
    rgba = np.ones((len(eps_v), len(gam_v), 4))
    best = np.full((len(eps_v), len(gam_v)), -1.0)
    for name in CATEGORIES:
        _, _, m = _share_grid(shares, name)
        m = np.nan_to_num(m, nan=-1.0)
        take = m > best
        best[take] = m[take]
        rgba[take, :3] = mcolors.to_rgb(COLORS[name])
    rgba[..., 3] = np.clip(best, 0.15, 1.0)
    # a rectangle per cell: the eps grid need not be uniform
    for i in range(len(eps_v)):
        for j in range(len(gam_v)):
            ax.add_patch(plt.Rectangle((ge[j], ee[i]), ge[j + 1] - ge[j], ee[i + 1] - ee[i],
                                       color=rgba[i, j], lw=0))
    _overlay_bounds(ax, ee[0], ee[-1], ge[-1], legend=True)
    ax.set_xlim(ge[0], ge[-1])
    ax.set_ylim(ee[0], ee[-1])
    ax.set_title("dominant attractor\n(opacity: its share)")
    if mesh is not None:
        fig.colorbar(mesh, ax=panels, label=r"share of the runs at ($\Gamma$, $\varepsilon$)",
                     aspect=25, pad=0.02)
    handles = [plt.Rectangle((0, 0), 1, 1, color=COLORS[name]) for name in shown]
    lines, labels = ax.get_legend_handles_labels()
    key = (handles + lines, [words(name) for name in shown] + labels)
    for a in key_axes:
        a.set_axis_off()
    if key_axes:
        key_axes[0].legend(*key, loc="center", frameon=False, title="dominant attractor; lines")
    else:
        fig.legend(*key, loc="outside lower center", ncol=4, frameon=False)
    for r in range(rows):
        for c in range(cols):
            a = axes[r, c]
            below = r + 1 < rows and axes[r + 1, c] in key_axes
            if a in panels and (r == rows - 1 or below):
                a.set_xlabel(r"$\Gamma$")
                a.xaxis.set_tick_params(labelbottom=True)
    for a in axes[:, 0]:
        a.set_ylabel(r"$\varepsilon$")
    n_runs = int(shares.groupby(["eps", "gamma"])["n_runs"].first().median())
    title = (f"Attractor atlas: what the runs of the {sweep} sweep end on ({n_runs} runs per "
             r"point, $\nu_c$ = 0)")
    if absent:
        title += "\nno run ends " + ", ".join(ABSENT.get(name, words(name)) for name in absent)
    fig.suptitle(title)
    return fig


ABSENT = {"stuck": "stuck", "periodic k=1": "on period 1", "periodic k=2": "on period 2",
          "periodic k>=3": "on a period $\\geq 3$", "sticking_cycle": "on a sticking cycle",
          "chaotic": "chaotic", "no_collision": "without collision"}
"""How the atlas's title says that no run ended on a category."""


@styled
def bifurcation(bifurcation, params=None, eps=None, **_):
    """Impact phase mod 2 pi of the recorded impacts against Gamma, one panel per eps (all of
    the table's unless ``eps``), coloured by the attractor the run settled on; overlaid, the
    period-1 and period-2 orbits' impact phases from the closed forms (solid where stable,
    dashed where the stable branch is unstable, dotted: the always-unstable branch)."""
    table = bifurcation
    eps_values = sorted(table["eps"].unique()) if eps is None else list(np.atleast_1d(eps))
    fig, axes = plt.subplots(1, len(eps_values), squeeze=False,
                             figsize=figsize(min(3.5 * len(eps_values), 7.0)
                                             if len(eps_values) > 1 else "wide", height=3.6))
    g_all = np.sort(table["gamma"].unique())
    for ax, e in zip(axes[0], eps_values, strict=True):
        d = table[np.isclose(table["eps"], e)]
        for name, colour in (("periodic", "#1f77b4"), ("sticking_cycle", "#ff7f0e"),
                             ("chaotic", "#444444"), ("no_collision", "#9467bd")):
            q = d[d["attractor"] == name]
            if len(q):
                ax.plot(q["gamma"], q["phase"], ".", ms=1.2, mew=0, color=colour,
                        alpha=0.7)
                ax.plot([], [], "s", ms=4, color=colour, label=words(name))
        stuck = d[d["phase"].isna()]
        if len(stuck):
            gs = np.unique(stuck["gamma"])
            ax.plot(gs, np.full(len(gs), -0.15), "|", color="#7f7f7f", ms=5,
                    label="stuck for good (no impact)")
        grid = np.linspace(g_all[0], g_all[-1], 800)
        for k, colour in ((1, "r"), (2, "g")):
            stable_phase, other_phase, stable = orbit_phases(k, e, grid)
            ax.plot(grid, np.where(stable, stable_phase, np.nan), "-", color=colour, lw=1.4,
                    label=f"period {k}, stable")
            ax.plot(grid, np.where(stable, np.nan, stable_phase), "--", color=colour, lw=0.9,
                    label=f"period {k}, unstable")
            ax.plot(grid, other_phase, ":", color=colour, lw=0.9,
                    label=f"period {k}, other branch (always unstable)")
        ax.set_ylim(-0.3, 2 * math.pi)
        ax.set_xlim(g_all[0], g_all[-1])
        ax.set_yticks([0, math.pi / 2, math.pi, 3 * math.pi / 2, 2 * math.pi],
                      ["0", r"$\pi/2$", r"$\pi$", r"$3\pi/2$", r"$2\pi$"])
        ax.set_xlabel(r"$\Gamma$")
        ax.set_ylabel(r"impact phase $\theta$ mod $2\pi$")
        n_imp = int(d.groupby(["gamma", "replicate"]).size().max()) if len(d) else 0
        n_rep = int(d["replicate"].nunique()) if len(d) else 0
        ax.set_title(rf"$\varepsilon$ = {e:g}: last {n_imp} impacts of {n_rep} runs "
                     r"per $\Gamma$")
    handles, labels = {}, []
    for ax in axes[0]:
        for h, lab in zip(*ax.get_legend_handles_labels(), strict=True):
            if lab not in handles:
                handles[lab] = h
                labels.append(lab)
    fig.legend([handles[lab] for lab in labels], labels, loc="outside lower center",
               ncol=3 if len(eps_values) > 1 else 2,
               frameon=False, markerscale=1.5)
    fig.suptitle(r"Bifurcation diagram ($\nu_c$ = 0, plate at $\cos\theta$)")
    return fig
