"""The regularised release: convergence of <H_b> as the noise goes to zero (both forms), and
the deterministic release (the paper's model) beside it, with its sticking cycles
(``bouncing_bead.analysis.cycles``)."""

from __future__ import annotations

import numpy as np

from ._common import colors as _colors
from ._common import figsize, plt, styled

FORMS = {"release_noise": ("o-", r"release delay drawn in $[0, x]$ (rad)"),
         "eps_noise": ("s--", r"restitution $\varepsilon \pm x$ at each impact")}


@styled
def convergence(convergence, deterministic, params=None, **_):
    """(H - plateau) / plateau vs the noise level x for every point of the study, for both
    regularisations; at the left, the deterministic release (its bars are the scatter of
    replicates on one cycle, not an error)."""
    conv = convergence
    points = conv[["eps", "gamma"]].drop_duplicates().sort_values(["eps", "gamma"])
    from matplotlib.lines import Line2D

    fig, ax = plt.subplots(figsize=figsize("double", aspect=0.55))
    colors = _colors(len(points))
    levels = conv.loc[conv["form"] != "deterministic", "level"]
    x_det = levels.min() / 30 if len(levels) else 1e-10
    for color, (eps, gamma) in zip(colors, points.itertuples(index=False), strict=True):
        p = conv[(conv["eps"] == eps) & (conv["gamma"] == gamma)]
        for form, (style, _) in FORMS.items():
            q = p[p["form"] == form].sort_values("level")
            ax.errorbar(q["level"], 100 * q["rel_shift"], yerr=100 * q["sem"] / q["reference"],
                        fmt=style, ms=4, lw=1, color=color, capsize=2,
                        label=f"$\\varepsilon$ = {eps:g}, $\\Gamma$ = {gamma:g}"
                        if form == "release_noise" else None)
        d = p[p["form"] == "deterministic"]
        ax.errorbar(np.full(len(d), x_det), 100 * d["rel_shift"],
                    yerr=100 * d["sem"] / d["reference"], fmt="D", ms=4, color=color,
                    mfc="none")
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_xscale("log")
    ax.set_xlabel("noise level $x$")
    ax.set_ylabel(r"$(\langle H_b\rangle - \mathrm{plateau}) / \mathrm{plateau}$ (%)")
    grey = "0.35"
    handles, labels = ax.get_legend_handles_labels()
    ax.legend(handles + [Line2D([], [], ls="-", marker="o", ms=4, color=grey),
                          Line2D([], [], ls="--", marker="s", ms=4, color=grey),
                          Line2D([], [], ls="", marker="D", ms=4, color=grey, mfc="none")],
               labels + [FORMS["release_noise"][1], FORMS["eps_noise"][1],
                         "deterministic release (at the left)"],
              loc="center left", bbox_to_anchor=(1.02, 0.5),
              title="colour: point; symbol: release")
    n = int(conv["n"].median()) if len(conv) else 0
    fig.suptitle(rf"Convergence of the regularised release ($\nu_c$ = 0; {n} replicates per "
                 "level and point)")
    return fig


@styled
def deterministic(convergence, deterministic, params=None, **_):
    """Left: the relative shift of <H_b> from the regularised to the deterministic release, per
    eps (%; points where every regularised run sits on one orbit have no scatter, so a shift in
    units of their error would say little). Right: the length of the sticking cycles the
    deterministic runs end on (median over the runs on one)."""
    det = deterministic
    fig, (ax, bx) = plt.subplots(1, 2, figsize=figsize("double", aspect=0.42))
    eps_values = sorted(det["eps"].unique())
    colors = _colors(len(eps_values))
    for color, e in zip(colors, eps_values, strict=True):
        d = det[det["eps"] == e]
        ax.plot(d["gamma"], 100 * d["rel_shift"], "o-", ms=3, lw=1, color=color,
                label=f"$\\varepsilon$ = {e:g}")
        bx.semilogy(d["gamma"], d["median_cycle_periods"], "o", ms=3, color=color)
    ax.axhline(0.0, color="k", lw=0.6, ls=":")
    ax.set_xlabel(r"$\Gamma$")
    ax.set_ylabel(r"$(H_\mathrm{det} - H_\mathrm{reg}) / H_\mathrm{reg}$ (%)")
    ax.legend()
    bx.set_xlabel(r"$\Gamma$")
    bx.set_ylabel("sticking cycle length (plate periods)")
    bx.set_title("colours as at the left")
    fig.suptitle("Deterministic release (the paper's model) against the regularised release")
    return fig
