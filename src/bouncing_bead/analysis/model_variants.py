"""What makes the bead lock on k = 2 at Gamma ~ 1.5 and hold it to 0.7? The Fig. 3 thresholds
as orbit bounds of model variants the paper's model leaves out (issue 18).

The four thresholds are the bounds of ``analysis.thresholds.BOUNDS``: lock_k2 (the stability
bound of k = 2), lock_k1 (its existence bound), stick (the existence bound of k = 1) and
leave_k1 (its stability bound). For the sinusoid with constant eps they are closed forms of
eps alone; here each is computed by ``analysis.periodic.orbit_bounds`` for

- a plate with one drive harmonic (order 2 or 3, a few per cent of displacement, any phase;
  a shaker's usual distortion), eps constant;
- the viscoelastic eps(u) of Ramirez et al. (1999) on the sinusoid, anchored at eps_ref at the
  period-1 impact speed (``ViscoelasticRestitution.from_anchor``), eps_ref scanned;
- both together.

With constant eps the two existence bounds are Gamma_k(eps) / max z' for any plate, so their
ratio lock_k1 / stick is exactly 2 whatever the harmonics, where the paper's is 0.7 / 0.2 = 3.5;
only a rate-dependent eps can change it.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from .. import paper
from ..io import write_csv
from ..sim.plate_motion import PlateMotion
from ..sim.restitution import ViscoelasticRestitution, restitution_law
from . import periodic
from .thresholds import BOUNDS

DEFAULTS = {
    "eps": [0.88],
    "harmonics": {"orders": [2, 3], "amplitudes": [0.01, 0.02, 0.03, 0.05], "n_phases": 12},
    "anchors": [0.80, 0.84, 0.88, 0.92, 0.96],
    "combined": True,
    "gamma_max": 4.0,
}
"""The study's settings (config key ``model_variants``; the schema holds the same defaults)."""


def candidates(cfg):
    """The candidate models of the study: a list of dicts (family, law spec, harmonics).

    ``cfg``: eps (constant-eps values), harmonics {orders, amplitudes, n_phases} (phases
    2 pi j / n_phases), anchors (eps_ref of the viscoelastic law), combined (also every
    harmonic with every anchor)."""
    cfg = {**DEFAULTS, **cfg}
    hcfg = {**DEFAULTS["harmonics"], **cfg["harmonics"]}
    n_ph = int(hcfg["n_phases"])
    if n_ph < 1:
        raise ValueError(f"model_variants.harmonics.n_phases={n_ph!r}: must be >= 1")
    phases = [2.0 * math.pi * j / n_ph for j in range(n_ph)]
    harmonics = [((int(k), float(a), ph),) for k in hcfg["orders"]
                 for a in hcfg["amplitudes"] for ph in phases]
    constant = [{"law": "constant", "eps": float(e)} for e in cfg["eps"]]
    visco = [{"law": "viscoelastic", "eps_ref": float(e)} for e in cfg["anchors"]]
    out = [{"family": "sinusoid", "law": law, "harmonics": ()} for law in constant]
    out += [{"family": "harmonic", "law": law, "harmonics": h}
            for law in constant for h in harmonics]
    out += [{"family": "viscoelastic", "law": law, "harmonics": ()} for law in visco]
    if cfg["combined"]:
        out += [{"family": "both", "law": law, "harmonics": h} for law in visco for h in harmonics]
    return out


def candidate_row(cand, gamma_max, nu, g, tolerance, thresholds=paper.THRESHOLDS):
    """One row of the table: the candidate's parameters, the four bounds, the stability ends,
    grazing, and the thresholds reproduced within ``tolerance``."""
    plate = PlateMotion(cand["harmonics"])
    law = restitution_law(cand["law"])
    (order, amp, phase), = cand["harmonics"] or ((0, 0.0, 0.0),)
    row = {"family": cand["family"], "law": cand["law"]["law"],
           "eps": cand["law"].get("eps", math.nan),
           "eps_ref": cand["law"].get("eps_ref", math.nan),
           "harmonic": order, "amplitude": amp, "phase": phase,
           "acceleration_share": order * order * amp,
           "peak_acceleration_ratio": plate.peak_acceleration_ratio()}
    if isinstance(law, ViscoelasticRestitution):
        row["gamma1_si"] = law.gamma1(nu, g)
        row["eps_at_k2_speed"] = law(law.sinusoid_impact_speed(2))
    else:
        row["gamma1_si"], row["eps_at_k2_speed"] = math.nan, law.eps
    bounds, notes = {}, []
    for k in (1, 2):
        try:
            bounds[k] = periodic.orbit_bounds(plate, law, k, gamma_max)
        except (periodic.PeriodicOrbitError, ValueError) as err:
            bounds[k] = None
            notes.append(f"k={k}: {err}")
    hits = []
    for name, t in thresholds.items():
        k, kind = BOUNDS[name]
        b = bounds[k]
        value = math.nan if b is None else (b.existence if kind == "existence" else b.stability)
        row[name] = value
        if abs(value - t.gamma) <= tolerance:
            hits.append(name)
    for k in (1, 2):
        b = bounds[k]
        row[f"stability_end_k{k}"] = "" if b is None else b.stability_end
        row[f"grazing_k{k}"] = False if b is None else b.grazing
    row["n_reproduced"] = len(hits)
    row["reproduced"] = " ".join(hits)
    row["note"] = "; ".join(notes)
    return row


def variant_table(cfg, tolerance, nu, g, thresholds=paper.THRESHOLDS):
    """One row per candidate of ``candidates(cfg)`` (see ``candidate_row``), in order."""
    cfg = {**DEFAULTS, **cfg}
    gamma_max = float(cfg["gamma_max"])
    rows = [candidate_row(c, gamma_max, nu, g, tolerance, thresholds) for c in candidates(cfg)]
    table = pd.DataFrame(rows)
    if table[list(thresholds)].isna().all().all():
        raise periodic.PeriodicOrbitError("model_variants: no candidate gave an orbit bound; "
                                          f"first note: {table['note'].iloc[0]}")
    return table


def summary(table, thresholds=paper.THRESHOLDS):
    """The best candidate of each family (most thresholds reproduced, then the smallest rms
    miss over all four), as text lines."""
    names = list(thresholds)
    paper_g = np.array([thresholds[n].gamma for n in names])
    miss = table[names].to_numpy() - paper_g
    rms = np.sqrt(np.nanmean(miss**2, axis=1))
    lines = []
    for fam, grp in table.assign(rms=rms).groupby("family", sort=False):
        best = grp.sort_values(["n_reproduced", "rms"], ascending=[False, True]).iloc[0]
        params = (f"eps={best['eps']:.3g}" if best["law"] == "constant"
                  else f"eps_ref={best['eps_ref']:.3g}")
        if best["harmonic"]:
            params += (f", k={int(best['harmonic'])} a={best['amplitude']:.3g} "
                       f"phi={best['phase']:.3f}")
        vals = ", ".join(f"{n}={best[n]:.3f}" for n in names)
        lines.append(f"{fam}: best {params}: {vals}; reproduces {int(best['n_reproduced'])}/4"
                     f" ({best['reproduced'] or 'none'}), rms miss {best['rms']:.3f}")
    return lines


def write_tables(cfg, tolerance, nu, g, table, ramp=None, ramp_config=None, release_noise=0.0,
                 seed=0):
    """The model_variants rule's tables: ``variant_table`` written to the CSV ``table`` (its
    summary printed); with ``ramp`` (a CSV path), the best candidate's synthetic ramp
    (``ramp_table``, on the experiment's ``ramp_config``) written there. Returns the variant
    table, which the rule's script then draws (``plots.model_variants.save_figure``)."""
    t = variant_table(cfg, float(tolerance), float(nu), float(g))
    write_csv(t, table)
    print("\n".join(summary(t)))
    if ramp is not None:
        seen, _ = ramp_table(best_candidate(t), ramp_config, float(nu), float(g),
                             float(release_noise), int(seed))
        write_csv(seen, ramp)
        print(seen.to_string(index=False))
    return t


# ----------------------------------------------------------------------------------------
# The synthetic ramp on the best candidate
# ----------------------------------------------------------------------------------------
def best_candidate(table, thresholds=paper.THRESHOLDS):
    """The row of the candidate that reproduces the most thresholds (then the smallest rms miss
    over all four), as ``summary`` ranks each family."""
    names = list(thresholds)
    miss = table[names].to_numpy() - np.array([thresholds[n].gamma for n in names])
    rms = np.sqrt(np.nanmean(miss**2, axis=1))
    order = table.assign(rms=rms).sort_values(["n_reproduced", "rms"], ascending=[False, True])
    return order.iloc[0]


def candidate_model(row, nu, g):
    """(eps, keywords of ``bouncing_bead.simulate``) of a candidate row: its plate harmonics
    and its law (the viscoelastic one anchored at eps_ref, as the orbit bounds were)."""
    harmonics = [] if not row["harmonic"] else [(int(row["harmonic"]), float(row["amplitude"]),
                                                 float(row["phase"]))]
    if row["law"] == "constant":
        return float(row["eps"]), {"plate_harmonics": harmonics}
    return float(row["eps_ref"]), {"plate_harmonics": harmonics, "nu": nu, "g": g,
                                   "restitution": {"law": "viscoelastic"}}


def model_ramp(row, ramp, nu, g, release_noise, seed=0):
    """The Fig. 3 ramp of the synthetic experiment run on the candidate ``row``, without the
    sensor (whose pickup assumes the sinusoid): the truth of each setting.

    ``ramp``: the experiment's ramp settings (gamma_max, gamma_min, step, gamma_floor, duration,
    wait, settle, h0, kick_velocity), run as ``experiment.generate.run_ramp`` runs them: the
    bead dropped from h0, the state carried from setting to setting with the candidate's plate
    (a bounce at the change of amplitude uses eps), a stuck bead tapped, ``wait`` s unrecorded,
    ``duration`` s averaged. Returns the settings table that ``experiment.score.ramp_thresholds``
    reads (locked_k: ``locked_mode`` of the setting's collisions; n_flights 0 for a bead stuck
    more than 90 % of the setting)."""
    from ..experiment.generate import (
        MAX_EVENTS_PER_PERIOD,
        carry_state,
        gamma_ramp,
        setting_seed,
        tap,
    )
    from ..seeds import RAMP_RECORD_STREAM, RAMP_WAIT_STREAM, substream_seed
    from ..sim import State, simulate
    from ..units import amplitude

    eps, model = candidate_model(row, nu, g)
    plate = PlateMotion(tuple(model["plate_harmonics"]))
    omega = 2.0 * math.pi * nu
    settings = gamma_ramp(ramp["gamma_max"], ramp["gamma_min"], ramp["step"],
                          ramp["gamma_floor"])

    def run(gamma, n_periods, state, s, record=False):
        n_periods = max(n_periods, 1)
        return simulate(gamma, eps, n_periods=n_periods, n_transient=0, state=state,
                        max_events_per_period=MAX_EVENTS_PER_PERIOD, seed=s,
                        release_noise=release_noise,
                        record_events=MAX_EVENTS_PER_PERIOD * n_periods + 1000 if record else 0,
                        **model)

    gamma = float(settings["gamma"].iloc[0])
    state = State(phase=0.0, h=ramp["h0"] / amplitude(gamma, nu, g), v=0.0)
    state = run(gamma, int(round(ramp["settle"] * nu)), state, seed).final_state
    rows = []
    for s in settings.itertuples(index=False):
        state = carry_state(state, gamma, s.gamma, eps, plate)
        gamma = s.gamma
        if state.stuck and ramp["kick_velocity"] > 0:
            state = tap(state, ramp["kick_velocity"] / (amplitude(gamma, nu, g) * omega), plate)
        s_seed = setting_seed(seed, s.step, gamma)
        state = run(gamma, int(round(ramp["wait"] * nu)), state,
                    substream_seed(s_seed, RAMP_WAIT_STREAM)).final_state
        r = run(gamma, int(round(ramp["duration"] * nu)), state,
                substream_seed(s_seed, RAMP_RECORD_STREAM), record=True)
        state = r.final_state
        locked = locked_mode(r.events, ramp.get("orbit_tolerance", 1e-3))
        rows.append({"step": s.step, "direction": s.direction, "gamma": gamma,
                     "gamma_peak": r.gamma_peak, "attractor": r.attractor,
                     "period": r.period, "locked_k": locked,
                     "n_flights": 0 if r.stuck_fraction > 0.9 else r.n_collisions,
                     "mean_H": r.mean_H, "nu": nu, "duration_s": ramp["duration"]})
    return pd.DataFrame(rows)


def locked_mode(events, tolerance, min_flights=8):
    """k if the second half of a setting's collisions are one every k plate periods, each
    flight within ``tolerance`` (relative) of k periods and no stick among them; else 0. The
    setting's truth as the experiment's analysis reads a lock (flight times of k periods), at
    the tolerance the experiment labels its k = 1 truth with."""
    hits = events[events["event"] != "release"]
    if len(hits) < 2 * min_flights:
        return 0
    late = hits.iloc[len(hits) // 2:]
    if (late["event"] == "stick").any():
        return 0
    flights = np.diff(late["time"].to_numpy()) / (2.0 * math.pi)
    k = int(round(float(np.median(flights))))
    if k < 1 or not np.all(np.abs(flights / k - 1.0) < tolerance):
        return 0
    return k


def ramp_table(row, ramp, nu, g, release_noise, seed=0, thresholds=paper.THRESHOLDS):
    """The best candidate's thresholds two ways: as orbit bounds (the study's) and as read off
    its synthetic ramp (``model_ramp`` and ``experiment.score.ramp_thresholds``)."""
    from ..experiment.score import ramp_thresholds

    settings = model_ramp(row, ramp, nu, g, release_noise, seed)
    seen = ramp_thresholds(settings)
    seen["orbit_bound"] = [float(row[name]) if name in thresholds else math.nan
                           for name in seen["transition"]]
    seen["candidate"] = describe(row)
    return seen, settings


def describe(row):
    """A candidate in words, e.g. 'harmonic: k=3 a=0.05 phi=5.236, eps=0.8'."""
    law = (f"eps={row['eps']:.3g}" if row["law"] == "constant"
           else f"viscoelastic eps_ref={row['eps_ref']:.3g}")
    if row["harmonic"]:
        return (f"{row['family']}: k={int(row['harmonic'])} a={row['amplitude']:.3g} "
                f"phi={row['phase']:.3f}, {law}")
    return f"{row['family']}: {law}"
