"""The paper's nu_c > 0 statements put to the test (``bouncing_bead.analysis.claims``): the
constants of Eq. (3) fitted at each nu_c, and the simulations at large nu_c against the
nu_c -> infinity limit of ``analysis.renewal_limit``."""

from __future__ import annotations

import numpy as np

from .. import paper
from ._common import colors, figsize, plt, styled


def _x(nu_c, zero_at):
    """nu_c on a log axis, with nu_c = 0 drawn at ``zero_at``."""
    nu = np.asarray(nu_c, dtype=float)
    return np.where(nu > 0, nu, zero_at)


@styled
def b_nu_c(b_nu_c, constants_limit, **_):
    """b, a and Gamma_s of Eq. (3) fitted with all three free at each nu_c (bootstrap
    intervals), a with b held at its nu_c = 0 value (as in Eq. 8), the nu_c -> oo limit (the
    Markov chain) as dashed lines and the paper's values as grey bands."""
    t = b_nu_c.sort_values("nu_c")
    lim = constants_limit.set_index("quantity")["limit"]
    nz = t.loc[t["nu_c"] > 0, "nu_c"]
    zero_at = nz.min() / 5 if len(nz) else 1e-3
    x = _x(t["nu_c"], zero_at)
    fig, axes = plt.subplots(1, 3, figsize=figsize("double", aspect=0.45))
    panels = (("b", "b (free)", r"$b$", "b"), ("a", "a (b free)", r"$a$", "a_star"),
              ("gamma_s", "Gamma_s (b free)", r"$\Gamma_s$", None))
    for ax, (col, qty, ylabel, pname) in zip(axes, panels, strict=True):
        y = t[col].to_numpy()
        err = np.abs(np.stack([y - t[f"{col}_ci_low"], t[f"{col}_ci_high"] - y]))
        ax.errorbar(x, y, yerr=err, fmt="o-", ms=4, capsize=2, label="$b$ free")
        if col == "a":
            ya = t["a_b0"].to_numpy()
            ea = np.abs(np.stack([ya - t["a_b0_ci_low"], t["a_b0_ci_high"] - ya]))
            ax.errorbar(x, ya, yerr=ea, fmt="s--", ms=4, capsize=2, color="C2",
                        label=r"$b$ held at $b_0$ (Eq. 8)")
        ax.axhline(lim[qty], color="C1", ls="--", label=r"$\nu_c\to\infty$ (Markov chain)")
        if pname is not None:
            c = paper.CONSTANTS[pname]
            ax.axhspan(c.value - c.error, c.value + c.error, color="0.85",
                       label=f"paper's {'$a^*$' if pname == 'a_star' else '$b$'}: {c.value:g}")
        ax.set_xscale("log")
        ax.set_xlabel(r"$\nu_c / \nu$ ($\nu_c$ = 0 at the left)")
        ax.set_ylabel(ylabel)
        ax.legend(loc="best")
    return fig


@styled
def renewal_limit(comparison, limit, plateau, **_):
    """Left: <H_b> (1 - eps) / Gamma of the simulations at the three largest nu_c (symbols,
    shifted apart in Gamma) and of the nu_c -> oo limit (lines), per eps. Right: the relative
    difference simulation / limit - 1 against nu_c, per eps, averaged over Gamma
    (inverse-variance, as the plateau table holds it), with its error."""
    fig, (ax, bx) = plt.subplots(1, 2, figsize=figsize("double", aspect=0.45))
    eps_values = sorted(limit["eps"].unique())
    palette = colors(len(eps_values))
    nu_values = sorted(comparison["nu_c"].unique())
    markers = "os^vDP*X"
    top = ([n for n in nu_values if n >= 10.0] or nu_values)[-3:]  # the three largest nu_c
    dodge = dict(zip(top, 0.025 * (np.arange(len(top)) - (len(top) - 1) / 2), strict=True))
    for color, e in zip(palette, eps_values, strict=True):
        lim = limit[limit["eps"] == e].sort_values("gamma")
        ax.plot(lim["gamma"], lim["mean_H"] * (1 - e) / lim["gamma"], "-", color=color, lw=1.2,
                label=f"$\\varepsilon$ = {e:g}")
        c = comparison[comparison["eps"] == e]
        for m, nu in zip(markers, top, strict=False):
            p = c[c["nu_c"] == nu]
            ax.errorbar(p["gamma"] + dodge[nu], p["mean_H"] * (1 - e) / p["gamma"],
                        yerr=p["sem_H"] * (1 - e) / p["gamma"], fmt=m, ms=3.5, color=color,
                        mfc="none", capsize=1.5, lw=0.8)
        q = plateau[plateau["eps"] == e].sort_values("nu_c")
        bx.errorbar(q["nu_c"], 100 * q["mean_rel_diff"], yerr=100 * q["se_mean_rel_diff"],
                    fmt="o-", color=color, ms=4, capsize=2, label=f"$\\varepsilon$ = {e:g}")
    for m, nu in zip(markers, top, strict=False):
        ax.plot([], [], m, color="0.3", mfc="none", label=f"simulation, $\\nu_c$ = {nu:g} $\\nu$")
    ax.set_xlabel(r"$\Gamma$")
    ax.set_ylabel(r"$(\langle H_b \rangle / A)\,(1-\varepsilon) / \Gamma$")
    ax.plot([], [], "-", color="0.3", lw=1.2, label=r"$\nu_c \to \infty$ (Markov chain)")
    ax.set_title(r"symbols: simulations; lines: $\nu_c \to \infty$")
    ax.legend(ncol=2, loc="best")
    bx.axhline(0.0, color="k", lw=0.8)
    bx.set_xscale("log")
    bx.set_xlabel(r"$\nu_c / \nu$")
    bx.set_ylabel(r"simulation / limit $- 1$ (%), mean over $\Gamma$")
    bx.legend(loc="best")
    return fig
