"""Figures of the (synthetic or real) experiment: Fig. 2 (P(Delta_tau) of the flights), Fig. 3
(<E> of Eq. (5) vs Gamma, with E_k and Gamma_k of Eq. (6) and Eq. (3), fitted and the paper's)
and a detection figure (raw signal with detected and true collision times).

Each drawing function takes tables (pandas DataFrames) and returns a matplotlib Figure;
``make_figures`` reads the experiment's tables and saves the three (PNG and PDF, atomically).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from .. import paper
from ..analysis.fit import eq3_energy
from ..experiment import read_recording
from ..sim.orbits import energy_k, gamma_k
from ._common import colors, constants_of, figsize, plt, save, style, styled, words

EPS = r"$\varepsilon$"


def nearest_setting(settings, gamma, direction):
    """Row of ``settings`` in ``direction`` whose Gamma is nearest to ``gamma`` (None if no row
    has that direction)."""
    d = settings[settings["direction"] == direction]
    if d.empty:
        return None
    return d.iloc[int(np.argmin(np.abs(d["gamma"].to_numpy() - gamma)))]


def _above_threshold(gamma, eps, a, b, gamma_s):
    """<E> of Eq. (3) (units m g^2/omega^2), NaN below Gamma_s where it does not apply."""
    return np.where(gamma >= gamma_s, eq3_energy(gamma, eps, a, b, gamma_s), np.nan)


@styled
def fig2(events, settings, choices, max_delta_tau=0.1, bin_width=5e-4):
    """P(Delta_tau) vs Delta_tau at the settings nearest to ``choices`` (list of
    {gamma, direction}), each rescaled to a peak of 1 and shifted up by 1.2, as in Fig. 2, and
    named at the right in its colour. Dotted lines mark Delta_tau = k / nu, labelled on the top
    axis."""
    from matplotlib.transforms import blended_transform_factory

    fig, ax = plt.subplots(figsize=figsize("wide", aspect=0.8))
    right = blended_transform_factory(ax.transAxes, ax.transData)
    palette = colors(len(choices), "plasma", stop=0.8)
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
        color = palette[shown]
        ax.step(1e3 * bins[:-1], hist + off, where="post", lw=1.0, color=color)
        ax.text(1.02, off + 0.15, f"$\\Gamma$ = {row['gamma']:.2f} {arrow}\n"
                f"$n$ = {len(dtau)} flights", transform=right, ha="left", va="bottom",
                color=color)
        shown += 1
    if nu:
        ks = range(1, int(max_delta_tau * nu) + 1)
        for k in ks:
            ax.axvline(1e3 * k / nu, color="0.6", ls=":", lw=0.8)
        top = ax.secondary_xaxis("top")
        top.set_xticks([1e3 * k / nu for k in ks],
                       [r"$1/\nu$" if k == 1 else f"${k}/\\nu$" for k in ks])
        top.tick_params(direction="in", length=0)
    ax.set_xlabel(r"$\Delta\tau$ (ms)")
    ax.set_ylabel(r"$P(\Delta\tau)$ (rescaled and shifted)")
    ax.set_xlim(0, 1e3 * max_delta_tau)
    ax.set_yticks([])
    if {"sampling_rate", "duration_s", "nu"} <= set(settings.columns) and len(settings):
        # the run's own recording parameters, so that no caption has to state them
        fs = settings["sampling_rate"].median()
        ax.set_title(f"Fig. 2: recordings at {fs / 1e3:.4g} kHz, "
                     f"{settings['duration_s'].median():g} s per setting, "
                     rf"$\nu$ = {settings['nu'].median():g} Hz")
    else:
        ax.set_title("Fig. 2")
    return fig


MODEL_LINES = ("fit", "paper", "none")
"""What Fig. 3 draws beside the data (config experiment.model_line)."""


@styled
def fig3(energy, constants, eps, gamma_max=3.0, k_max=3, model_line="fit"):
    """<E> (units m g^2/omega^2) vs Gamma from the analysed recordings, down- and up-sweeps
    with distinct symbols; the settings whose quality verdict is not 'ok' crossed (red x,
    when the table has a ``quality`` column); the true <E> of the simulation (small dots,
    when known); E_k of Eq. (6) dashed; Gamma_k as vertical dashes; and, by ``model_line``,
    Eq. (3) with the constants fitted to the simulations (``constants``, a DataFrame: solid)
    and the paper's (dotted) ('fit'), the paper's only ('paper'), or neither ('none')."""
    if model_line not in MODEL_LINES:
        raise ValueError(f"experiment.model_line must be one of {MODEL_LINES}, got "
                         f"{model_line!r}")
    if model_line == "fit" and constants is None:
        raise ValueError("experiment.model_line = fit needs the fitted constants "
                         "(results/tables/constants_free.csv)")
    fig, ax = plt.subplots(figsize=figsize("wide", aspect=0.8))
    g = np.linspace(0.0, gamma_max, 400)
    marked = []
    for k in range(1, k_max + 1):
        gk = gamma_k(k, eps)
        if gk >= gamma_max:
            continue
        gg = np.linspace(gk, gamma_max, 200)
        ax.plot(gg, [energy_k(k, eps, x) for x in gg], "k--", lw=0.8,
                label="$E_k$, Eq. (6)" if k == 1 else None)
        ax.axvline(gk, ymax=0.04, color="k", lw=1.2)
        marked.append((gk, f"$\\Gamma_{k}$"))
    if marked:  # Gamma_k of Eq. (6) on the top axis, clear of the data
        top = ax.secondary_xaxis("top")
        top.set_xticks([m[0] for m in marked], [m[1] for m in marked])
        top.tick_params(direction="in", length=3)
    cst = constants_of(constants) if model_line == "fit" else {}
    if {"a0", "b", "Gamma_s0"} <= cst.keys():
        ax.plot(g, _above_threshold(g, eps, cst["a0"], cst["b"], cst["Gamma_s0"]), "-",
                color="#009E73", lw=1.2,
                label=f"Eq. (3), fitted to the simulations: $a$ = {cst['a0']:.2f}, "
                      f"$b$ = {cst['b']:.2f}, $\\Gamma_s$ = {cst['Gamma_s0']:.2f}")
    if model_line in ("fit", "paper"):
        ax.plot(g, _above_threshold(g, eps, *(paper.value(k) for k in ("a0", "b", "Gamma_s0"))),
                ":", color="0.45", lw=1.3, label="Eq. (3), paper's constants")
    marks = {"down": ("v", "C0", "down-sweep"), "up": ("^", "C1", "up-sweep")}
    for direction, (m, c, lab) in marks.items():
        d = energy[energy["direction"] == direction]
        ax.plot(d["gamma"], d["mean_E_eq5_u"], m, color=c, mfc="none", ms=5,
                label=f"Eq. (5), {lab}")
    rest = energy[~energy["direction"].isin(list(marks))]
    if len(rest):
        ax.plot(rest["gamma"], rest["mean_E_eq5_u"], "D", mfc="none", label="Eq. (5)")
    if "quality" in energy:  # the settings whose analysis warns (efficiency, false rate, lost)
        bad = energy[energy["quality"].astype(str) != "ok"]
        if len(bad):
            ax.plot(bad["gamma"], bad["mean_E_eq5_u"], "x", color="#C00000", ms=7, mew=1.2,
                    label=f"quality: warn ({len(bad)} of {len(energy)})")
    if "true_mean_E_u" in energy:
        ax.plot(energy["gamma"], energy["true_mean_E_u"], ".", color="0.3", ms=3,
                label="true $\\langle E\\rangle$ (simulation)")
    ax.set_xlabel(r"$\Gamma$")
    ax.set_ylabel(r"$\langle E\rangle \,/\, (m g^2/\omega^2)$")
    ax.set_xlim(0, gamma_max)
    # no tick label at Gamma = 0: it would sit on the y axis' 0
    ax.set_xticks(np.arange(0.5, gamma_max + 1e-9, 0.5))
    top = np.nanmax(energy["mean_E_eq5_u"].to_numpy()) if len(energy) else 1.0
    ax.set_ylim(0, 1.15 * max(top, 1.0))
    ax.legend(loc="upper left")
    ax.set_title(f"Fig. 3: {EPS} = {eps:g}")
    return fig


@styled
def detection_figure(recording, events, true_times, start, duration, title=""):
    """A stretch [start, start + duration] s of the raw signal, with the detected onsets
    (triangles) and the true collision times (vertical lines, when known); the lower panel
    zooms on the first detected pulse of the stretch."""
    t, x = recording["time_s"].to_numpy(), recording["signal"].to_numpy()
    sel = (t >= start) & (t <= start + duration)
    acc = events["accepted"].to_numpy(bool) if "accepted" in events else \
        np.ones(len(events), bool)
    det = events["time_s"].to_numpy()[acc]  # the rejected candidates are not collisions
    det = det[(det >= start) & (det <= start + duration)]
    tru = np.asarray(true_times, dtype=float)
    tru = tru[(tru >= start) & (tru <= start + duration)]
    fig, (a1, a2) = plt.subplots(2, 1, figsize=figsize("double", aspect=0.62))
    for ax, (lo, hi) in ((a1, (start, start + duration)),
                         (a2, ((det[0] - 3e-4, det[0] + 1.2e-3) if len(det)
                               else (start, start + 1.5e-3)))):
        s = sel & (t >= lo) & (t <= hi)
        ax.plot(1e3 * t[s], x[s], "-", color="0.3", lw=0.6,
                marker="." if ax is a2 else None, ms=3, label="signal")
        for i, tt in enumerate(tru[(tru >= lo) & (tru <= hi)]):
            ax.axvline(1e3 * tt, color="C2", lw=0.8, label="true collision" if i == 0 else None)
        d = det[(det >= lo) & (det <= hi)]
        ax.plot(1e3 * d, np.full(len(d), np.max(x[s]) if s.any() else 0.0), "v", color="#C00000",
                ms=6, label="detected onset")
        ax.set_xlim(1e3 * lo, 1e3 * hi)
        ax.set_ylabel("signal (V)")
    a2.set_xlabel("time (ms)")
    a1.legend(loc="upper right", ncol=3)
    a1.set_title(title)
    a2.set_title("the first detected pulse of the stretch")
    return fig


def draw_figures(events, energy, constants, truth, eps, figures, injections=None,
                 model_line="fit", worst=True):
    """The experiment's figures from its tables (DataFrames; ``constants`` the fit rule's or
    None; ``truth`` the true collisions or None): {registered name: Figure} of fig2, fig3,
    experiment_detection, experiment_efficiency (given ``injections``) and
    experiment_worst_flights (if ``worst``). ``figures``: as ``make_figures``."""
    out = {"fig2": fig2(events, energy, figures["fig2"]),
           "fig3": fig3(energy, constants, eps, model_line=model_line)}
    det = figures["detection"]
    row = nearest_setting(energy, det["gamma"], det["direction"])
    if row is None:
        row = energy.iloc[0]
    true_times = []
    if truth is not None:
        true_times = truth.loc[truth["step"] == row["step"], "time_s"].to_numpy()
    t, x, _ = read_recording(row["file"], row["nu"], min_samples_per_period=1)
    out["experiment_detection"] = detection_figure(
        pd.DataFrame({"time_s": t, "signal": x}), events[events["step"] == row["step"]],
        true_times, det["start"], det["duration"],
        title=f"setting {int(row['step'])}: $\\Gamma$ = {row['gamma']:.2f}, "
              f"{words(row['direction'])}")
    from .screening import efficiency_figure, worst_flights_figure

    if injections is not None:
        out["experiment_efficiency"] = efficiency_figure(injections, energy)
    if worst:
        out["experiment_worst_flights"] = worst_flights_figure(events, energy)
    return out


def make_figures(events, energy, constants, truth, eps, figures, fig2_out, fig3_out,
                 detection_out, injections=None, efficiency_out=None, worst_out=None,
                 model_line="fit"):
    """The experiment_figures rule: read the experiment's tables (paths ``events``, ``energy``;
    ``constants`` of the fit rule; ``truth``, the true collisions, or a false value for real
    recordings, which have no true times to draw) and save Fig. 2, Fig. 3 and the detection
    figure to the paths ``fig2_out``, ``fig3_out``, ``detection_out`` (each a sequence of
    paths, format from the extension); given ``injections`` (the analysis' injections table)
    and ``efficiency_out``, the efficiency figure; given ``worst_out``, the worst flights
    (``plots.screening``).

    ``figures``: the config's {fig2: list of {gamma, direction}, detection: {gamma, direction,
    start, duration}}; the detection figure shows the recording of the setting nearest to gamma
    in that direction, over the stretch [start, start + duration] s."""
    drawn = draw_figures(
        pd.read_parquet(events), pd.read_parquet(energy),
        None if constants is None else pd.read_csv(constants), eps=eps, figures=figures,
        truth=pd.read_parquet(truth) if truth else None,
        injections=pd.read_parquet(injections) if injections and efficiency_out else None,
        model_line=model_line, worst=bool(worst_out))
    paths = {"fig2": fig2_out, "fig3": fig3_out, "experiment_detection": detection_out,
             "experiment_efficiency": efficiency_out, "experiment_worst_flights": worst_out}
    for name, fig in drawn.items():
        _save(fig, paths[name])


def variant_fig3(energy, constants, eps, outputs):
    """Fig. 3 of a variant of the synthetic experiment (experiment_threshold_variant rule):
    the energy table at ``energy`` and the fit rule's ``constants`` (paths), drawn at ``eps``
    and saved to every path of ``outputs``."""
    fig = fig3(pd.read_parquet(energy), None if constants is None else pd.read_csv(constants),
               eps, model_line="paper" if constants is None else "fit")
    variant_title(fig, eps)
    _save(fig, outputs)


def variant_title(fig, eps):
    """The title of Fig. 3 drawn for the threshold variant at ``eps``."""
    with style():
        fig.axes[0].set_title(f"Fig. 3 at the {EPS} = {eps:g} that reproduces the most of "
                              "its thresholds")


def _save(fig, paths):
    save(fig, paths)
