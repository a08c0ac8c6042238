"""The regularised release: convergence of <H_b> as the noise goes to zero (both forms), and
the deterministic release (the paper's model) beside it, with its sticking cycles
(``bouncing_bead.analysis.cycles``)."""

from __future__ import annotations

import numpy as np

from ._common import plt

FORMS = {"release_noise": ("o-", "release delay U[0, x] (rad)"),
         "eps_noise": ("s--", r"impact $\epsilon \pm x$")}


def convergence(convergence, deterministic, params=None, **_):
    """(H - plateau) / plateau vs the noise level x for every point of the study, for both
    regularisations; at the left, the deterministic release (its bars are the scatter of
    replicates on one cycle, not an error)."""
    conv = convergence
    points = conv[["eps", "gamma"]].drop_duplicates().sort_values(["eps", "gamma"])
    fig, ax = plt.subplots(figsize=(7.5, 4.8))
    colors = plt.cm.viridis(np.linspace(0.0, 0.9, max(len(points), 1)))
    levels = conv.loc[conv["form"] != "deterministic", "level"]
    x_det = levels.min() / 30 if len(levels) else 1e-10
    for color, (eps, gamma) in zip(colors, points.itertuples(index=False), strict=True):
        p = conv[(conv["eps"] == eps) & (conv["gamma"] == gamma)]
        for form, (style, _) in FORMS.items():
            q = p[p["form"] == form].sort_values("level")
            ax.errorbar(q["level"], 100 * q["rel_shift"], yerr=100 * q["sem"] / q["reference"],
                        fmt=style, ms=4, lw=1, color=color, capsize=2,
                        label=f"$\\epsilon$ = {eps:g}, $\\Gamma$ = {gamma:g}"
                        if form == "release_noise" else None)
        d = p[p["form"] == "deterministic"]
        ax.errorbar(np.full(len(d), x_det), 100 * d["rel_shift"],
                    yerr=100 * d["sem"] / d["reference"], fmt="D", ms=4, color=color,
                    mfc="none")
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_xscale("log")
    ax.set_xlabel("noise level x (circles: release delay in rad; squares: impact eps +- x); "
                  "open diamonds: deterministic", fontsize=8)
    ax.set_ylabel(r"$(\langle H_b\rangle - \mathrm{plateau}) / \mathrm{plateau}$ (%)")
    ax.legend(fontsize=7)
    n = int(conv["n"].median()) if len(conv) else 0
    ax.set_title(f"Convergence of the regularised release (nu_c = 0; {n} replicates per level "
                 "and point)", fontsize=9)
    fig.tight_layout()
    return fig


def deterministic(convergence, deterministic, params=None, **_):
    """Left: the relative shift of <H_b> from the regularised to the deterministic release, per
    eps (%; points where every regularised run sits on one orbit have no scatter, so a shift in
    units of their error would say little). Right: the length of the sticking cycles the
    deterministic runs end on (median over the runs on one)."""
    det = deterministic
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(10.5, 4.2))
    eps_values = sorted(det["eps"].unique())
    colors = plt.cm.viridis(np.linspace(0.0, 0.9, max(len(eps_values), 1)))
    for color, e in zip(colors, eps_values, strict=True):
        d = det[det["eps"] == e]
        ax.plot(d["gamma"], 100 * d["rel_shift"], "o-", ms=3, lw=1, color=color,
                label=f"$\\epsilon$ = {e:g}")
        bx.semilogy(d["gamma"], d["median_cycle_periods"], "o", ms=3, color=color)
    ax.axhline(0.0, color="k", lw=0.6, ls=":")
    ax.set_xlabel(r"$\Gamma$")
    ax.set_ylabel(r"$(H_{det} - H_{reg}) / H_{reg}$ (%)")
    ax.legend(fontsize=7)
    bx.set_xlabel(r"$\Gamma$")
    bx.set_ylabel("sticking cycle length (plate periods)")
    fig.suptitle("Deterministic release (the paper's model) vs the regularised release",
                 fontsize=9)
    fig.tight_layout()
    return fig
