"""The paper's plan for the recordings: the distributions and correlations at impact from the
impact times alone (with the drive's phase known from the pickup, as in the paper's setup),
set against the ground truth of the synthetic recordings.

Per setting (one recording), from the accepted detections (``analyse``):

* the flight durations Delta tau between successive detections and the take-off speed that
  follows from each on a flat plate, v = g Delta tau / 2 (Eq. 4's);
* the lag-k correlation of successive Delta tau, k = 1..``N_LAGS``;
* the plate phase at each detection (``energy.plate_phase``), hence the mean resultant
  |<e^{i theta}>|, <U> = <-sin theta> and the phase histogram (``N_PHASE_BINS``).

The same statistics of the true collisions (the generator's, ``truth/collisions.parquet``:
their times, their phases and the bead's true take-off velocity) are the truth; the bias of
each estimate is estimate - truth (relative for the speeds), missed and spurious impacts
included, since the estimator sees only what was detected. An estimate is ``warn`` with its
cause where the analysis itself (not the truth) says it cannot be trusted: the recording's own
quality (impacts lost or spurious beyond the detection's limits), too few flights, or a locked
orbit (one flight duration: no spread to correlate).
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

N_LAGS = 3
N_PHASE_BINS = 16
MIN_FLIGHTS = 30
"""Fewer flights than this: the correlations and the histogram are too noisy to report."""
SPREAD_TOL = 1e-9
"""Flight durations that differ by less than this fraction have no spread to correlate."""
LOCKED = 0.9
"""A locked fraction (analysis) at or above this: the bead is on an orbit."""


def _lag_corr(x, k):
    x = np.asarray(x, dtype=float)
    if len(x) <= k + 1:
        return math.nan
    a, b = x[:-k], x[k:]
    scale = np.abs(x).max()
    if np.ptp(a) <= SPREAD_TOL * scale or np.ptp(b) <= SPREAD_TOL * scale:
        return math.nan  # one flight duration, to its rounding: nothing to correlate
    return float(np.corrcoef(a, b)[0, 1])


def statistics(times, phases, speeds):
    """The statistics of one setting from its impact times (s), plate phases (rad) and
    take-off speeds (m/s; NaN where unknown): a dict."""
    times = np.asarray(times, dtype=float)
    dtau = np.diff(times)
    th = np.asarray(phases, dtype=float)
    th = th[np.isfinite(th)]
    out = {"n_impacts": len(times), "mean_dtau_s": float(dtau.mean()) if len(dtau) else math.nan}
    sp = np.asarray(speeds, dtype=float)
    sp = sp[np.isfinite(sp)]
    out["mean_speed"] = float(sp.mean()) if len(sp) else math.nan
    out["rms_speed"] = float(np.sqrt((sp**2).mean())) if len(sp) else math.nan
    for k in range(1, N_LAGS + 1):
        out[f"dtau_corr{k}"] = _lag_corr(dtau, k)
    out["resultant"] = float(abs(np.exp(1j * th).mean())) if len(th) else math.nan
    out["mean_velocity"] = float(-np.sin(th).mean()) if len(th) else math.nan
    hist = np.histogram(th, np.linspace(0, 2 * math.pi, N_PHASE_BINS + 1))[0]
    out["phase_hist"] = hist / max(hist.sum(), 1)
    return out


FIELDS = ("mean_dtau_s", "mean_speed", "rms_speed", *[f"dtau_corr{k}" for k in
                                                      range(1, N_LAGS + 1)],
          "resultant", "mean_velocity")
RELATIVE = ("mean_dtau_s", "mean_speed", "rms_speed")
"""Biases taken relative (estimate / truth - 1); the others as differences."""


def quality(setting, n_flights):
    """'ok', or 'warn: <causes>' from the analysis's own diagnostics of a setting: its quality
    (impacts lost or spurious beyond the detection's limits, ``analyse``), too few flights,
    or a locked orbit."""
    causes = []
    own = str(setting.get("quality", "ok"))
    if own.startswith("warn"):
        causes.append(own.split(":", 1)[1].strip() if ":" in own else own)
    if n_flights < MIN_FLIGHTS:
        causes.append(f"{n_flights} flights (< {MIN_FLIGHTS})")
    if setting.get("locked_fraction", 0.0) >= LOCKED:
        causes.append(f"locked on the period-{int(setting.get('locked_k', 0))} orbit")
    return "ok" if not causes else "warn: " + "; ".join(causes)


def estimate_table(events, settings, truth_collisions=None, truth_settings=None, g=9.81,
                   eps=math.nan):
    """One row per setting: each statistic estimated from the detections, its truth and the
    bias (NaN without a truth: the user's recordings), the phase histograms' total-variation
    distance, and the quality."""
    rows = []
    for _, st in settings.sort_values("step").iterrows():
        step = st["step"]
        ev = events[(events["step"] == step) & events["accepted"]].sort_values("time_s")
        t = ev["time_s"].to_numpy()
        est = statistics(t, ev["plate_phase"], g * np.diff(t) / 2.0)
        row = {"step": step, "direction": st.get("direction", "none"), "gamma": st["gamma"],
               "eps": eps, "n_detected": est["n_impacts"]}
        if truth_collisions is not None:
            tc = truth_collisions[truth_collisions["step"] == step].sort_values("time_s")
            bounce = tc["event"].to_numpy() != "stick"
            true = statistics(tc["time_s"], tc["plate_phase"],
                              np.where(bounce, tc["v_after"], np.nan))
            ts = truth_settings[truth_settings["step"] == step]
            if ts.empty:
                raise ValueError(f"experiment impacts: the truth's settings have no step {step} "
                                 f"(recording {st.get('file', '?')}); regenerate the truth")
            ts = ts.iloc[0]
            row.update(attractor=ts["attractor"], n_true=true["n_impacts"])
        else:
            true = {f: math.nan for f in FIELDS} | {"phase_hist": np.nan}
        for f in FIELDS:
            row[f] = est[f]
            row[f"true_{f}"] = true[f]
            with np.errstate(divide="ignore", invalid="ignore"):
                row[f"bias_{f}"] = (est[f] / true[f] - 1.0 if f in RELATIVE
                                    else est[f] - true[f])
        row["phase_hist_tv"] = 0.5 * float(np.abs(est["phase_hist"]
                                                   - true["phase_hist"]).sum())
        row["quality"] = quality(st.to_dict(), max(est["n_impacts"] - 1, 0))
        rows.append(row)
    return pd.DataFrame(rows)


def write_estimates(events, settings, truth_collisions, truth_settings, g, eps, output):
    """The experiment_impacts rule: ``estimate_table`` of the analysis tables and the truth
    (parquet paths; None for recordings without one), written to the CSV ``output``."""
    from ..io import write_csv

    truth = ((pd.read_parquet(truth_collisions), pd.read_parquet(truth_settings))
             if truth_collisions else (None, None))
    table = estimate_table(pd.read_parquet(events), pd.read_parquet(settings), *truth, g=g,
                           eps=eps)
    write_csv(table, output)
    print(table.to_string(max_rows=80))
    return table
