"""The model-variant study (``analysis.model_variants``): the Fig. 3 thresholds as orbit bounds
of a plate with one drive harmonic, of the viscoelastic eps(u), and of both, against the
paper's thresholds."""

from __future__ import annotations

import numpy as np

from .. import paper
from ._common import colors, figsize, plt, save, styled

NAMES = {"lock_k2": "lock on k=2 (stability of k=2)", "lock_k1": "k=2 down to (existence of k=2)",
         "stick": "k=1 down to (existence of k=1)", "leave_k1": "leave k=1 (stability of k=1)"}
FAMILY_STYLE = {"both": ("tab:green", ".", 10), "harmonic": ("tab:blue", "o", 14),
                "viscoelastic": ("tab:red", "s", 40), "sinusoid": ("k", "*", 120)}
"""Colour, marker, size of each family in panel (d), drawn in this order (the few on top)."""


@styled
def draw(table, tolerance):
    """(a, b) the k = 2 bounds against the harmonic's phase, for each order and amplitude
    (constant eps); (c) the four bounds against the anchor of the viscoelastic law (sinusoid);
    (d) every candidate in the plane (existence of k = 2, stability of k = 2), the paper's
    (0.7, 1.5) with its tolerance box."""
    th = paper.THRESHOLDS
    fig, axes = plt.subplots(2, 2, figsize=figsize("double", aspect=0.85))
    harm = table[table["family"] == "harmonic"]
    for ax, order in zip(axes[0], (2, 3), strict=True):
        sub = harm[harm["harmonic"] == order]
        for i, (key, grp) in enumerate(sub.groupby(["eps", "amplitude"])):
            g = grp.sort_values("phase")
            c = colors(sub.groupby(["eps", "amplitude"]).ngroups)[i]
            ax.plot(g["phase"], g["lock_k2"], "-o", ms=3, color=c,
                    label=f"$\\varepsilon$ = {key[0]:.2f}, $a_{order}$ = {key[1]:.3g}")
            ax.plot(g["phase"], g["lock_k1"], "--", color=c)
        for name in ("lock_k2", "lock_k1"):
            ax.axhspan(th[name].gamma - tolerance, th[name].gamma + tolerance, color="0.85")
        ax.set_xlabel(rf"phase $\phi_{order}$ (rad)")
        ax.set_ylabel(r"$\Gamma$ of the period-2 orbit's bound")
        ax.set_title(f"({'ab'[order - 2]}) harmonic $k$ = {order}")
        if len(sub):
            from matplotlib.lines import Line2D

            handles, labels = ax.get_legend_handles_labels()
            ax.legend(handles + [Line2D([], [], color="0.3", marker="o", ms=3),
                                 Line2D([], [], color="0.3", ls="--"),
                                 plt.Rectangle((0, 0), 1, 1, color="0.85")],
                      labels + ["stability of period 2", "existence of period 2",
                                "the paper's thresholds, $\\pm$ tolerance"])
    ax = axes[1, 0]
    vis = table[table["family"] == "viscoelastic"].sort_values("eps_ref")
    for name, marker in zip(NAMES, "os^v", strict=True):
        line, = ax.plot(vis["eps_ref"], vis[name], "-" + marker, label=NAMES[name])
        ax.axhline(th[name].gamma, color=line.get_color(), lw=0.8, ls=":")
    ax.set_xlabel(r"$\varepsilon_\mathrm{ref}$ at the period-1 impact speed (viscoelastic law)")
    ax.set_ylabel(r"orbit bound $\Gamma$ (dotted: the paper's thresholds)")
    ax.set_title("(c) viscoelastic restitution, sinusoid")
    ax.legend()
    ax = axes[1, 1]
    for fam, (color, marker, size) in FAMILY_STYLE.items():
        sub = table[table["family"] == fam]
        if len(sub):
            ax.scatter(sub["lock_k1"], sub["lock_k2"], c=color, marker=marker, s=size, label=fam,
                       zorder=3 if fam in ("viscoelastic", "sinusoid") else 2)
    x0, y0 = th["lock_k1"].gamma, th["lock_k2"].gamma
    ax.add_patch(plt.Rectangle((x0 - tolerance, y0 - tolerance), 2 * tolerance, 2 * tolerance,
                               fill=False, ec="k"))
    ax.plot([x0], [y0], "k+", ms=12)
    ax.set_xlabel(r"existence bound of k=2 ($\Gamma$)")
    ax.set_ylabel(r"stability bound of k=2 ($\Gamma$)")
    n = int(np.nanmax(table["n_reproduced"])) if len(table) else 0
    ax.set_title(f"(d) all candidates; box: the paper (best: {n} of 4)")
    ax.legend()
    return fig


def save_figure(table, tolerance, paths):
    """``draw`` written to each of ``paths``."""
    save(draw(table, tolerance), paths)
