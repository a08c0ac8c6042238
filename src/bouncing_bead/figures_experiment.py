"""Figures of the (synthetic or real) experiment: Fig. 2 (P(Delta_tau)), Fig. 3 (<E> vs Gamma)
and a detection figure (raw signal with detected and true collision times).

Each function takes tables (pandas DataFrames) and an output stem, and writes stem.png and
stem.pdf with matplotlib's Agg backend.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from .io import atomic_path  # noqa: E402
from .sim.orbits import energy_k, gamma_k  # noqa: E402

PAPER_CONSTANTS = {"a0": 3.8, "b": 4.45, "Gamma_s0": 0.85}


def _save(fig, stem):
    """Write stem.png and stem.pdf atomically."""
    for ext in ("png", "pdf"):
        with atomic_path(Path(stem).with_suffix(f".{ext}")) as tmp:
            fig.savefig(tmp, format=ext, dpi=150, bbox_inches="tight")
    plt.close(fig)


def nearest_setting(settings, gamma, direction):
    """Row of ``settings`` in ``direction`` whose Gamma is nearest to ``gamma`` (None if no row
    has that direction)."""
    d = settings[settings["direction"] == direction]
    if d.empty:
        return None
    return d.iloc[int(np.argmin(np.abs(d["gamma"].to_numpy() - gamma)))]


def eq3_energy(gamma, eps, a, b, gamma_s):
    """Eq. (3) in units of m g^2 / omega^2: a (Gamma - Gamma_s) Gamma / ((1-eps) + b (1-eps)^2),
    NaN below Gamma_s."""
    gamma = np.asarray(gamma, dtype=float)
    e = a * (gamma - gamma_s) * gamma / ((1.0 - eps) + b * (1.0 - eps) ** 2)
    return np.where(gamma >= gamma_s, e, np.nan)


def fig2(events, settings, choices, stem, max_delta_tau=0.1, bin_width=5e-4):
    """P(Delta_tau) vs Delta_tau at the settings nearest to ``choices`` (list of
    {gamma, direction}), each rescaled to a peak of 1 and shifted up by 1.2, as in Fig. 2.
    Dotted lines mark Delta_tau = k / nu."""
    fig, ax = plt.subplots(figsize=(6, 4.5))
    bins = np.arange(0.0, max_delta_tau + bin_width, bin_width)
    nu = None
    shown = 0
    for choice in choices:
        row = nearest_setting(settings, choice["gamma"], choice["direction"])
        if row is None:
            continue
        nu = row["nu"]
        dtau = events.loc[events["step"] == row["step"], "delta_tau_s"].dropna().to_numpy()
        hist, _ = np.histogram(dtau, bins=bins, density=True)
        if hist.max() > 0:
            hist = hist / hist.max()
        off = 1.2 * shown
        arrow = {"down": "from above", "up": "from below"}.get(row["direction"], "")
        ax.step(1e3 * bins[:-1], hist + off, where="post", lw=1.0)
        ax.text(1e3 * max_delta_tau * 0.98, off + 0.45,
                f"$\\Gamma$ = {row['gamma']:.2f} {arrow}, n = {len(dtau)}", ha="right",
                fontsize=8)
        shown += 1
    if nu:
        for k in range(1, int(max_delta_tau * nu) + 1):
            ax.axvline(1e3 * k / nu, color="0.6", ls=":", lw=0.8)
    ax.set_xlabel(r"$\Delta\tau$ (ms)")
    ax.set_ylabel(r"$P(\Delta\tau)$ (rescaled and shifted)")
    ax.set_xlim(0, 1e3 * max_delta_tau)
    ax.set_yticks([])
    _save(fig, stem)


def fig3(energy, constants, eps, stem, gamma_max=3.0, k_max=3):
    """<E> (units m g^2/omega^2) vs Gamma from the analysed recordings, down- and up-sweeps
    with distinct symbols; the true <E> of the simulation (small dots, when known); E_k of
    Eq. (6) dashed; Gamma_k as vertical dashes; Eq. (3) with the workflow's fitted constants
    (solid) and the paper's (dotted)."""
    fig, ax = plt.subplots(figsize=(6, 4.5))
    g = np.linspace(0.0, gamma_max, 400)
    for k in range(1, k_max + 1):
        gk = gamma_k(k, eps)
        if gk >= gamma_max:
            continue
        gg = np.linspace(gk, gamma_max, 200)
        ax.plot(gg, [energy_k(k, eps, x) for x in gg], "k--", lw=0.8,
                label="$E_k$, Eq. (6)" if k == 1 else None)
        ax.axvline(gk, ymax=0.04, color="k", lw=1.2)
        ax.text(gk, 0.05, f"$\\Gamma_{k}$", transform=ax.get_xaxis_transform(), fontsize=8,
                ha="center")
    cst = dict(zip(constants["constant"], constants["value"], strict=True))
    if {"a0", "b", "Gamma_s0"} <= cst.keys():
        ax.plot(g, eq3_energy(g, eps, cst["a0"], cst["b"], cst["Gamma_s0"]), "C3-", lw=1.2,
                label=f"Eq. (3), fitted: a={cst['a0']:.2f}, b={cst['b']:.2f}, "
                      f"$\\Gamma_s$={cst['Gamma_s0']:.2f}")
    p = PAPER_CONSTANTS
    ax.plot(g, eq3_energy(g, eps, p["a0"], p["b"], p["Gamma_s0"]), "C7:", lw=1.2,
            label="Eq. (3), paper's constants")
    marks = {"down": ("v", "C0", "down-sweep"), "up": ("^", "C1", "up-sweep")}
    for direction, (m, c, lab) in marks.items():
        d = energy[energy["direction"] == direction]
        ax.plot(d["gamma"], d["mean_E_eq5_u"], m, color=c, mfc="none", ms=6,
                label=f"Eq. (5), {lab}")
    rest = energy[~energy["direction"].isin(list(marks))]
    if len(rest):
        ax.plot(rest["gamma"], rest["mean_E_eq5_u"], "D", mfc="none", label="Eq. (5)")
    if "true_mean_E_u" in energy:
        ax.plot(energy["gamma"], energy["true_mean_E_u"], ".", color="0.3", ms=3,
                label="true $\\langle E\\rangle$ (simulation)")
    ax.set_xlabel(r"$\Gamma$")
    ax.set_ylabel(r"$\langle E\rangle$ / ($m g^2/\omega^2$)")
    ax.set_xlim(0, gamma_max)
    top = np.nanmax(energy["mean_E_eq5_u"].to_numpy()) if len(energy) else 1.0
    ax.set_ylim(0, 1.15 * max(top, 1.0))
    ax.legend(fontsize=7, loc="upper left")
    _save(fig, stem)


def detection_figure(recording, events, true_times, stem, start, duration, title=""):
    """A stretch [start, start + duration] s of the raw signal, with the detected onsets
    (triangles) and the true collision times (vertical lines, when known); the lower panel
    zooms on the first detected pulse of the stretch."""
    t, x = recording["time_s"].to_numpy(), recording["signal"].to_numpy()
    sel = (t >= start) & (t <= start + duration)
    det = events["time_s"].to_numpy()
    det = det[(det >= start) & (det <= start + duration)]
    tru = np.asarray(true_times, dtype=float)
    tru = tru[(tru >= start) & (tru <= start + duration)]
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7, 5.5))
    for ax, (lo, hi) in ((a1, (start, start + duration)),
                         (a2, ((det[0] - 3e-4, det[0] + 1.2e-3) if len(det)
                               else (start, start + 1.5e-3)))):
        s = sel & (t >= lo) & (t <= hi)
        ax.plot(1e3 * t[s], x[s], "-", color="0.3", lw=0.6,
                marker="." if ax is a2 else None, ms=3, label="signal")
        for i, tt in enumerate(tru[(tru >= lo) & (tru <= hi)]):
            ax.axvline(1e3 * tt, color="C2", lw=0.8, label="true collision" if i == 0 else None)
        d = det[(det >= lo) & (det <= hi)]
        ax.plot(1e3 * d, np.full(len(d), np.max(x[s]) if s.any() else 0.0), "v", color="C3",
                ms=6, label="detected onset")
        ax.set_xlim(1e3 * lo, 1e3 * hi)
        ax.set_ylabel("signal (V)")
    a2.set_xlabel("time (ms)")
    a1.legend(fontsize=7, loc="upper right")
    a1.set_title(title, fontsize=9)
    _save(fig, stem)


def make_figures(events_path, energy_path, constants_path, truth_collisions_path, eps,
                 fig2_choices, detection, stems):
    """Read the experiment tables and write fig2, fig3 and the detection figure.

    ``truth_collisions_path`` may be None (real recordings: no true times to draw).
    ``detection``: {gamma, direction, start, duration} picks the setting nearest to gamma in
    that direction and the stretch (s) shown. ``stems``: dict with keys fig2, fig3, detection.
    """
    events = pd.read_parquet(events_path)
    energy = pd.read_parquet(energy_path)
    constants = pd.read_csv(constants_path)
    fig2(events, energy, fig2_choices, stems["fig2"])
    fig3(energy, constants, eps, stems["fig3"])
    row = nearest_setting(energy, detection["gamma"], detection["direction"])
    if row is None:
        row = energy.iloc[0]
    true_times = []
    if truth_collisions_path is not None:
        truth = pd.read_parquet(truth_collisions_path)
        true_times = truth.loc[truth["step"] == row["step"], "time_s"].to_numpy()
    from .detect import read_recording

    t, x, _ = read_recording(row["file"], row["nu"], min_samples_per_period=1)
    detection_figure(pd.DataFrame({"time_s": t, "signal": x}),
                     events[events["step"] == row["step"]], true_times, stems["detection"],
                     detection["start"], detection["duration"],
                     title=f"{Path(row['file']).name}: $\\Gamma$ = {row['gamma']:.2f}, "
                           f"{row['direction']}")
