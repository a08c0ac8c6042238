"""Scoring the analysis of the synthetic recordings against their ground truth, and the ramp's
transitions against the paper's (Fig. 3).

* ``match_times``/``score_detection``: per event, the true collision each detection matches;
  per setting, the matched, missed (and why) and false detections, the timing errors, and the
  biases of <E> by Eq. (5) (and of its plate-corrected variant) against the true
  <E> = m g A <H_b>, with the bias of Eq. (5) on the *true* collision times (that of a perfect
  detector: what Eq. (4) neglects, the plate's position, cf. Eq. (6));
* ``ramp_thresholds``: the Gamma at which the ramp locks on k = 2, k = 1, comes to rest and
  leaves k = 1, next to the paper's;
* ``run_scoring``: the experiment's tables, each written once (scores only with a truth).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from .. import paper
from ..units import G
from .energy import mean_energy
from .recordings import write_table


def match_times(detected, true, tolerance):
    """One-to-one matching of sorted ``detected`` to sorted ``true`` times within
    ``tolerance`` (s), nearest first. Returns (i_detected, i_true) of the matched pairs."""
    detected, true = np.asarray(detected, float), np.asarray(true, float)
    if len(detected) == 0 or len(true) == 0:
        return np.empty(0, int), np.empty(0, int)
    j = np.clip(np.searchsorted(true, detected), 1, len(true) - 1) if len(true) > 1 else \
        np.zeros(len(detected), int)
    if len(true) > 1:
        j = np.where(np.abs(true[j - 1] - detected) <= np.abs(true[j] - detected), j - 1, j)
    err = np.abs(true[j] - detected)
    order = np.argsort(err, kind="stable")
    used_t, pairs = set(), []
    for i in order:
        if err[i] > tolerance:
            break
        if j[i] not in used_t:
            used_t.add(int(j[i]))
            pairs.append((int(i), int(j[i])))
    pairs.sort()
    if not pairs:
        return np.empty(0, int), np.empty(0, int)
    a, b = np.array(pairs).T
    return a, b


def score_detection(events, settings, truth_collisions, truth_settings, params, gain, g=G):
    """Join the analysis with the ground truth: per-event matches, per-setting scores.

    A detection matches a true collision within ``params['match_tolerance']`` (s). Missed
    collisions are split into ``missed_close`` (less than ``params['dead_time']`` from the
    previous or the next true collision: chattering micro-bounces inside the ringing, where the
    detector keeps the larger of two maxima closer than that), ``missed_weak``
    (pulse amplitude gain x impulse below the amplitude at the detection threshold,
    ``threshold_amplitude``; a sensor with ``contact_time`` weakens slow impacts further, so
    some of its weak ones count as other) and ``missed_other``.
    Adds the true <E>, the energy of Eq. (5) from the *true* collision times (what a perfect
    detector would give), and the relative biases. Returns (events, settings).
    """
    tol, dead = float(params["match_tolerance"]), float(params["dead_time"])
    ev_out, rows = [], []
    truth_by_step = dict(tuple(truth_collisions.groupby("step")))
    tset = truth_settings.set_index("step")
    for s in settings.to_dict("records"):
        step = s["step"]
        ev = events[events["step"] == step].copy()
        tc = truth_by_step.get(step, truth_collisions.iloc[0:0])
        tt = tc["time_s"].to_numpy()
        # the candidates that the screening rejected (issue 17) are scored apart: how many
        # were true collisions
        acc = ev["accepted"].to_numpy(bool) if "accepted" in ev else np.ones(len(ev), bool)
        rej_d, _ = match_times(ev["time_s"].to_numpy()[~acc], tt, tol)
        n_rejected_true = len(rej_d)
        ev_all = ev
        ev = ev[acc]
        i_d, i_t = match_times(ev["time_s"].to_numpy(), tt, tol)
        ev_all["true_time_s"] = np.nan
        ev_all.iloc[np.flatnonzero(acc)[i_d], ev_all.columns.get_loc("true_time_s")] = tt[i_t]
        ev_all["timing_error_s"] = ev_all["time_s"] - ev_all["true_time_s"]
        ev_out.append(ev_all)
        ev = ev_all[acc]
        missed = np.ones(len(tt), bool)
        missed[i_t] = False
        gap = np.diff(tt, prepend=-np.inf, append=np.inf)
        close = missed & (np.minimum(gap[:-1], gap[1:]) < dead)
        # the amplitude at the threshold (analysis tables before issue 13: the threshold)
        a_thr = s.get("threshold_amplitude", s["threshold"])
        weak = missed & ~close & (gain * tc["impulse_Ns"].to_numpy() < a_thr)
        err = ev["timing_error_s"].to_numpy()[i_d]
        tr = tset.loc[step]
        e_true = float(tr["true_mean_E"])
        e_perfect = mean_energy(np.diff(tt), s["mass"], g)
        rows.append({
            **s, "true_mean_E": e_true, "true_mean_E_u": e_true / s["energy_unit"],
            "mean_E_eq5_true_times_u": e_perfect / s["energy_unit"],
            "bias_eq5": s["mean_E_eq5"] / e_true - 1.0 if e_true > 0 else np.nan,
            "bias_eq5_true_times": e_perfect / e_true - 1.0 if e_true > 0 else np.nan,
            "bias_plate": s["mean_E_plate"] / e_true - 1.0 if e_true > 0 else np.nan,
            "true_attractor": tr["attractor"], "true_period": int(tr["period"]),
            "true_orbit_k": int(tr["orbit_k"]), "true_stuck_fraction": tr["stuck_fraction"],
            "n_true": len(tt), "n_matched": len(i_d), "n_missed": int(missed.sum()),
            "n_false": len(ev) - len(i_d), "n_rejected_true": n_rejected_true,
            "n_rejected_false": int((~acc).sum()) - n_rejected_true,
            "missed_close": int(close.sum()),
            "missed_weak": int(weak.sum()), "missed_other": int((missed & ~close & ~weak).sum()),
            "timing_error_mean_s": float(err.mean()) if len(err) else np.nan,
            "timing_error_std_s": float(err.std()) if len(err) > 1 else np.nan,
            "timing_error_max_s": float(np.abs(err).max()) if len(err) else np.nan,
        })
    return pd.concat(ev_out, ignore_index=True), pd.DataFrame(rows)


# What is looked for in the ramp for each of the paper's thresholds (paper.THRESHOLDS).
CRITERIA = {
    "lock_k2": "first setting locked on k = 2 on the way down",
    "lock_k1": "first setting locked on k = 1 on the way down",
    "stick": "first setting at rest (fewer flights than 1 per 10 periods)",
    "leave_k1": "first setting not locked on k = 1 after being locked on the way up",
}
PAPER_THRESHOLDS = [(name, t.direction, t.gamma, CRITERIA[name])
                    for name, t in paper.THRESHOLDS.items()]


def ramp_thresholds(settings):
    """The transitions seen in the ramp vs the paper's (Fig. 3). ``settings`` is the energy
    table (step, direction, gamma, locked_k, n_flights, nu, duration_s), in ramp order.
    Columns: transition, direction, paper_gamma, observed_gamma (NaN: not seen),
    previous_gamma (the setting before, so the threshold lies between the two), description."""
    s = settings.sort_values("step")
    rest = s["n_flights"] < 0.1 * s["nu"] * s["duration_s"]
    out = []
    for name, direction, published, desc in PAPER_THRESHOLDS:
        d = s[s["direction"] == direction]
        r = rest[s["direction"] == direction]
        if name == "lock_k2":
            hit = d["locked_k"] == 2
        elif name == "lock_k1":
            hit = d["locked_k"] == 1
        elif name == "stick":
            hit = r
        else:
            was = (d["locked_k"] == 1).cummax().shift(fill_value=False)
            hit = was & (d["locked_k"] != 1)
        idx = np.flatnonzero(hit.to_numpy())
        obs = prev = np.nan
        if len(idx):
            obs = float(d["gamma"].iloc[idx[0]])
            prev = float(d["gamma"].iloc[idx[0] - 1]) if idx[0] > 0 else np.nan
        out.append({"transition": name, "direction": direction, "paper_gamma": published,
                    "observed_gamma": obs, "previous_gamma": prev, "description": desc})
    return pd.DataFrame(out)



def run_scoring(*, events, settings, truth_collisions, truth_settings, params, gain, g,
                events_out, energy_out, thresholds_out, provenance=None):
    """Write the experiment's tables, each once: per-event (``events_out``), per-setting
    energy and scores (``energy_out``, Parquet, both with ``provenance`` in their key-value
    metadata) and the thresholds (``thresholds_out``, CSV).

    ``events`` and ``settings`` are the analysis tables (``analyse.run_analysis``). Without
    ground truth (``truth_collisions`` and ``truth_settings`` None: real recordings) the score
    and true-energy columns are left out. Both Parquet tables also record the recordings they
    were computed from, with the SHA-256 of each (metadata key ``recordings``, JSON), and the
    energy table has a column ``sha256``."""
    import json

    from ..io import file_sha256

    ev = pd.read_parquet(events)
    st = pd.read_parquet(settings)
    st["sha256"] = [file_sha256(f) for f in st["file"]]
    inputs = json.dumps([{"file": f, "sha256": h}
                         for f, h in zip(st["file"], st["sha256"], strict=True)])
    provenance = {**(provenance or {}), "recordings": inputs}
    if truth_collisions is not None:
        ev, st = score_detection(ev, st, pd.read_parquet(truth_collisions),
                                 pd.read_parquet(truth_settings), params, gain, g)
    write_table(ev, events_out, metadata=provenance)
    write_table(st, energy_out, metadata=provenance)
    write_table(ramp_thresholds(st), thresholds_out)
