"""Figures of the detection's own checks (issue 17): the efficiency measured by inject and
recover, and the raw signal about each recording's worst flights (a rejected or repaired
impact).

``efficiency_figure`` draws, per recording, the fraction of injected pulses recovered (the
shape test included) against the injected amplitude over the amplitude at the detection
threshold, with the threshold (1) marked. ``worst_flights_figure`` draws up to ``n_panels``
stretches of raw signal, each about a candidate that the screening rejected (spurious) or a
flight into which the lost-impact correction put a collision back, the worst first (rejected
before repaired, then by the shape test's chi^2 over its limit).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from ..experiment import read_recording
from ..experiment.efficiency import EFFICIENCY_BINS
from ._common import figsize, plt, styled, words


def _efficiency_curve(d):
    """(bin centres, recovered fraction) of one recording's injections, the empty bins out."""
    centres = np.sqrt(EFFICIENCY_BINS[:-1] * EFFICIENCY_BINS[1:])
    x = d["amplitude_over_threshold"].to_numpy()
    rec = d["recovered"].to_numpy(bool)
    idx = np.digitize(x, EFFICIENCY_BINS) - 1
    ok = (idx >= 0) & (idx < len(centres))
    n = np.bincount(idx[ok], minlength=len(centres))
    k = np.bincount(idx[ok], weights=rec[ok].astype(float), minlength=len(centres))
    use = n > 0
    return centres[use], k[use] / n[use]


@styled
def efficiency_figure(injections, energy):
    """Efficiency vs amplitude / threshold amplitude, one line per recording (``injections``:
    the analysis' injections table; ``energy``: the per-setting table, for its Gamma and sweep
    direction): one panel per sweep direction, each line coloured by its Gamma (colour bar)."""
    from matplotlib.colors import Normalize
    from matplotlib.lines import Line2D

    have = len(injections) and "amplitude_over_threshold" in injections
    files = list(dict.fromkeys(injections["file"])) if have else []
    meta = energy.drop_duplicates("file").set_index("file") if "file" in energy else None

    def about(f):
        if meta is None or f not in meta.index:
            return np.nan, ""
        r = meta.loc[f]
        return float(r["gamma"]), str(r["direction"]) if "direction" in meta else ""

    info = {f: about(f) for f in files}
    directions = list(dict.fromkeys(d for _, d in info.values())) or [""]
    gammas = np.array([g for g, _ in info.values()], dtype=float)
    norm = Normalize(*(np.nanmin(gammas), np.nanmax(gammas))) if np.isfinite(gammas).any() \
        else Normalize(0.0, 1.0)
    if norm.vmin == norm.vmax:
        norm = Normalize(norm.vmin - 0.5, norm.vmax + 0.5)
    cmap = plt.get_cmap("viridis")
    fig, axes = plt.subplots(1, len(directions), sharey=True, squeeze=False,
                             figsize=figsize("double" if len(directions) > 1 else "wide",
                                             height=3.0))
    for ax, direction in zip(axes[0], directions, strict=True):
        mine = [f for f in files if info[f][1] == direction]
        for f in mine:
            x, y = _efficiency_curve(injections[injections["file"] == f])
            g = info[f][0]
            ax.plot(x, y, "-", color=cmap(norm(g)) if np.isfinite(g) else "0.4", lw=0.8,
                    alpha=0.8, label=f"$\\Gamma$ = {g:.2f} {words(direction)}"
                    if np.isfinite(g) else Path(f).stem.replace("_", " "))
        ax.axvline(1.0, color="#C00000", ls="--", lw=1.0, label="detection threshold")
        ax.set_xscale("log")
        ax.set_ylim(-0.03, 1.05)
        ax.set_title(f"{words(direction)}: {len(mine)} recordings" if direction
                     else f"{len(mine)} recordings")
        ax.legend([Line2D([], [], color="0.4", lw=0.8), Line2D([], [], color="#C00000", ls="--")],
                  ["one recording", "detection threshold"], loc="lower right")
    axes[0, 0].set_ylabel("fraction recovered (shape test included)")
    fig.supxlabel("injected amplitude / amplitude at the threshold",
                  fontsize=plt.rcParams["axes.labelsize"])
    if files:
        fig.colorbar(plt.cm.ScalarMappable(norm=norm, cmap=cmap), ax=axes[0].tolist(),
                     label=r"$\Gamma$ of the recording", aspect=30)
    return fig


def worst_cases(events, n):
    """Up to ``n`` rows of ``events``: the rejected candidates (spurious), then the impacts
    before a flight that hides a collision, the worst first."""
    ev = events.copy()
    if "accepted" not in ev:
        ev["accepted"] = True
    ev["badness"] = ev.get("shape_chi2", 0.0) / ev.get("shape_limit", 1.0)
    rej = ev[~ev["accepted"]].sort_values("badness", ascending=False)
    hides = ev["hides_collision"].fillna(False).astype(bool) if "hides_collision" in ev else \
        pd.Series(False, index=ev.index)
    rep = ev[hides & ev["accepted"]].sort_values("badness", ascending=False)
    return pd.concat([rej, rep]).head(n)


@styled
def worst_flights_figure(events, energy, n_panels=6, half_width=0.012):
    """The raw signal about the worst cases of every recording (``worst_cases``): accepted
    onsets (red triangles), rejected ones (black crosses), keyed above the panels."""
    from matplotlib.lines import Line2D

    cases = worst_cases(events, n_panels)
    n = max(len(cases), 1)
    fig, axes = plt.subplots(n, 1, figsize=figsize("double", height=1.25 * n + 0.9),
                             squeeze=False)
    if not len(cases):
        axes[0, 0].text(0.5, 0.5, "no rejected or repaired impact", ha="center",
                        transform=axes[0, 0].transAxes)
        axes[0, 0].set_axis_off()
        return fig
    cache = {}
    for ax, (_, c) in zip(axes[:, 0], cases.iterrows(), strict=False):
        row = energy[energy["step"] == c["step"]].iloc[0]
        if row["file"] not in cache:
            t, x, _ = read_recording(row["file"], row["nu"], min_samples_per_period=1)
            cache = {row["file"]: (t, x)}
        t, x = cache[row["file"]]
        lo, hi = c["time_s"] - half_width, c["time_s"] + half_width
        s = (t >= lo) & (t <= hi)
        ax.plot(1e3 * t[s], x[s], "-", color="0.3", lw=0.5)
        ev = events[(events["step"] == c["step"]) & (events["time_s"] >= lo)
                    & (events["time_s"] <= hi)]
        acc = ev["accepted"].to_numpy(bool) if "accepted" in ev else np.ones(len(ev), bool)
        top = float(np.max(x[s])) if s.any() else 0.0
        ax.plot(1e3 * ev["time_s"][acc], np.full(acc.sum(), top), "v", color="#C00000", ms=5)
        ax.plot(1e3 * ev["time_s"][~acc], np.full((~acc).sum(), top), "x", color="k", ms=6)
        why = (f"rejected ({words(c['spurious'])})" if not c["accepted"]
               else "a collision put back in the next flight")
        setting = f"setting {int(c['step'])}"
        if "gamma" in row and "direction" in row:
            setting += f" ($\\Gamma$ = {row['gamma']:.2f}, {words(row['direction'])})"
        ax.set_title(f"{setting}, $t$ = {c['time_s']:.4f} s: {why}")
        ax.set_ylabel("signal (V)")
        ax.set_xlim(1e3 * lo, 1e3 * hi)
    axes[-1, 0].set_xlabel("time (ms)")
    fig.legend([Line2D([], [], color="0.3", lw=0.5),
                Line2D([], [], ls="", marker="v", color="#C00000", ms=5),
                Line2D([], [], ls="", marker="x", color="k", ms=6)],
               ["signal", "accepted onset", "rejected candidate"], loc="outside upper center",
               ncol=3)
    return fig
