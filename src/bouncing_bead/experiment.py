"""The paper's experiment in silico: a Gamma ramp at fixed nu, the bead simulated with the
package (nu_c = 0), and the impact sensor's recording of every setting.

Physical units (SI) throughout this module; the simulator's dimensionless units (lengths in A,
times in 1/omega) are converted at its edge. Each setting of the ramp writes

* a *recording* (``time_s``, ``signal``), the format a data acquisition gives a user, analysed
  by ``detect.py`` exactly as a real one would be, and
* its *ground truth*, kept apart: the true collision times and impulses, and the true
  time-averaged energy <E> = m g A <H_b> (plate position included, which Eq. (4) neglects).

Sensor model (the PCB-200B under the plate, digitised at 60 kHz by a 16-bit converter): the
signal is the pickup of the plate's own vibration (proportional to the plate acceleration,
i.e. to Gamma, with a small second harmonic), plus one ringing pulse per collision, a damped sine
a_n exp(-u / tau_r) sin(2 pi f_r u) for u = t - tau_n >= 0 with a_n = gain x impulse, plus white
noise, quantised by the converter (and clipped at its range).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd

from .sim.simulate import State, simulate, trajectory

RECORDING_PARQUET = {"compression": "zstd", "use_dictionary": ["signal"],
                     "column_encoding": {"time_s": "BYTE_STREAM_SPLIT"}}
"""Parquet options of the recordings: ~1 MB per 8 s at 60 kHz (the 16-bit codes take a
dictionary; the uniform times compress once their bytes are split)."""
RECORDING_NAME = "{step:03d}_{direction}_G{gamma:.3f}"


# ------------------------------------------------------------------------------------------
# Physical units
# ------------------------------------------------------------------------------------------
def bead_mass(diameter, density):
    """Mass (kg) of a sphere of ``diameter`` (m) and ``density`` (kg/m^3)."""
    if diameter <= 0 or density <= 0:
        raise ValueError(f"diameter and density must be > 0, got {diameter!r}, {density!r}")
    return density * math.pi * diameter**3 / 6.0


def amplitude(gamma, nu, g=9.81):
    """Vibration amplitude A = Gamma g / omega^2 (m) at frequency ``nu`` (Hz)."""
    return gamma * g / (2.0 * math.pi * nu) ** 2


def energy_unit(mass, nu, g=9.81):
    """m g^2 / omega^2 (J), the unit of Eqs. (3) and (6)."""
    return mass * g**2 / (2.0 * math.pi * nu) ** 2


# ------------------------------------------------------------------------------------------
# The Gamma ramp
# ------------------------------------------------------------------------------------------
def gamma_ramp(gamma_max, gamma_min, step, gamma_floor):
    """Settings of Fig. 3's ramp: a down-sweep gamma_max -> gamma_min then an up-sweep back.

    The model is undefined at Gamma = 0 (the bead would never leave a plate at rest), so every
    Gamma is raised to at least ``gamma_floor`` (> 0). The turning point belongs to the
    down-sweep only. Returns a DataFrame with columns step (0, 1, ...), direction
    ('down'/'up') and gamma, in the order the settings are run.
    """
    if not gamma_floor > 0:
        raise ValueError(f"gamma_floor must be > 0, got {gamma_floor!r}")
    if not (step > 0 and gamma_max > gamma_min >= 0):
        raise ValueError("need step > 0 and gamma_max > gamma_min >= 0, got "
                         f"{gamma_max!r}, {gamma_min!r}, {step!r}")
    n = int(math.floor((gamma_max - gamma_min) / step + 1e-9))
    down = [gamma_max - i * step for i in range(n + 1)]
    if down[-1] - gamma_min > 1e-9:
        down.append(gamma_min)
    up = down[-2::-1]
    gam = np.maximum(np.round(down + up, 9), gamma_floor)
    return pd.DataFrame({
        "step": np.arange(len(gam)),
        "direction": ["down"] * len(down) + ["up"] * len(up),
        "gamma": gam,
    })


def carry_state(state, gamma_old, gamma_new, eps):
    """The dimensionless state at the start of the next setting (same nu, new amplitude).

    The bead's physical height and velocity are kept: h_new = h A_old / A_new and
    v_new = v A_old / A_new (A is proportional to Gamma). A stuck bead stays stuck (it rides the
    plate whatever A). A flying bead that the rescaled plate now overlaps (h_new < cos(phase))
    is put on the plate and, if it moves into it, bounces by Eq. (2): the plate would have hit
    it while the amplitude changed. This collision is not recorded (it belongs to the change
    of amplitude, between two recordings).
    """
    if state.stuck:
        return State(phase=state.phase, h=math.cos(state.phase), v=-math.sin(state.phase),
                     stuck=True)
    r = gamma_old / gamma_new
    h, v = state.h * r, state.v * r
    z, vp = math.cos(state.phase), -math.sin(state.phase)
    if h < z:
        h = z
        if v < vp:
            v = (1.0 + eps) * vp - eps * v
        if v - vp < 1e-9:  # moving with the plate: lift it off the plate infinitesimally
            v = vp + 1e-9
    return State(phase=state.phase, h=h, v=v)


def tap(state, kick):
    """A stuck bead given the upward velocity ``kick`` (units A omega) relative to the plate.

    The model's stuck bead never leaves a plate with Gamma <= 1; a real one is never perfectly
    at rest (the paper's bead, stuck below Gamma_1, is on the k = 1 orbit when Gamma rises
    again). ``run_ramp`` taps a stuck bead at the start of each setting when the config's
    ``ramp.kick_velocity`` > 0 (0: the pure model).
    """
    return State(phase=state.phase, h=math.cos(state.phase), v=-math.sin(state.phase) + kick)


# ------------------------------------------------------------------------------------------
# One setting: simulation and ground truth
# ------------------------------------------------------------------------------------------
def simulate_setting(gamma, eps, nu, duration, state, mass, g=9.81, cutoff=1e-4):
    """Simulate one setting of ``duration`` s from ``state``; return (collisions, truth, final).

    ``collisions``: DataFrame of the true collisions (time_s from the start of the setting,
    impulse_Ns = m (v_after - v_before), v_before and v_after in m/s, event 'collision' or
    'stick'). ``truth``: dict with mean_H (exact time average of H_b, stuck intervals included),
    true_mean_E = m g A mean_H (J), stuck_fraction, attractor, period. ``final``: the State at
    the end, for the next setting.
    """
    omega = 2.0 * math.pi * nu
    n_periods = int(round(duration * nu))
    if n_periods < 1 or abs(n_periods - duration * nu) > 1e-6:
        raise ValueError(f"duration * nu must be a whole number of periods >= 1, got "
                         f"{duration!r} s x {nu!r} Hz")
    res = simulate(gamma, eps, n_periods=n_periods, n_transient=0, state=state, cutoff=cutoff,
                   max_events_per_period=400)
    ev = trajectory(gamma, eps, h0=state.h, v0=state.v, phase0=state.phase, stuck=state.stuck,
                    n_collisions=200 * n_periods + 1000, t_max=2.0 * math.pi * n_periods,
                    cutoff=cutoff)
    ev = ev[ev["event"] != "release"]
    a_omega = amplitude(gamma, nu, g) * omega
    v_b = ev["v_before"].to_numpy() * a_omega
    v_a = ev["v_after"].to_numpy() * a_omega
    collisions = pd.DataFrame({
        "time_s": ev["time"].to_numpy() / omega,
        "impulse_Ns": mass * (v_a - v_b),
        "v_before": v_b,
        "v_after": v_a,
        "plate_phase": ev["phase"].to_numpy(),
        "event": ev["event"].astype(str).to_numpy(),
    })
    truth = {
        "mean_H": res.mean_H,
        "true_mean_E": mass * g * amplitude(gamma, nu, g) * res.mean_H,
        "stuck_fraction": res.stuck_fraction,
        "attractor": res.attractor,
        "period": res.period,
        "n_true_collisions": len(collisions),
    }
    return collisions, truth, res.final_state


# ------------------------------------------------------------------------------------------
# The sensor
# ------------------------------------------------------------------------------------------
def sensor_signal(collision_times, impulses, gamma, nu, phase0, sensor, duration, rng):
    """The digitised sensor signal (V) of one setting, sampled at sensor['sampling_rate'].

    Parameters
    ----------
    collision_times, impulses : array_like
        True collision times (s, from the start) and impulses (N s, > 0).
    gamma, nu : float
        Setting; the plate is at A cos(2 pi nu t + phase0).
    sensor : mapping
        sampling_rate (Hz), ring_frequency (Hz), ring_decay (s), gain (V per N s),
        pickup_per_gamma (V: amplitude of the vibration pickup per unit Gamma),
        pickup_harmonic2 (relative amplitude of its second harmonic), noise_rms (V),
        adc_bits, adc_range (V: the converter spans [-range, +range)).
    rng : numpy.random.Generator
        Source of the noise (seeded from the setting by the caller).

    Returns
    -------
    (time_s, signal) : numpy arrays.
    """
    fs = float(sensor["sampling_rate"])
    n = int(round(duration * fs))
    t = np.arange(n) / fs
    theta = 2.0 * math.pi * nu * t + phase0
    # pickup proportional to the plate acceleration z'' = -A omega^2 cos(theta)
    x = sensor["pickup_per_gamma"] * gamma * (
        -np.cos(theta) + sensor["pickup_harmonic2"] * np.cos(2.0 * theta + 0.3))
    tau_r, f_r = float(sensor["ring_decay"]), float(sensor["ring_frequency"])
    length = int(math.ceil(12.0 * tau_r * fs))
    times = np.asarray(collision_times, dtype=float)
    amps = sensor["gain"] * np.asarray(impulses, dtype=float)
    first = np.ceil(times * fs).astype(np.int64)
    idx = first[:, None] + np.arange(length)[None, :]
    u = idx / fs - times[:, None]
    pulse = amps[:, None] * np.exp(-u / tau_r) * np.sin(2.0 * math.pi * f_r * u)
    keep = idx < n
    np.add.at(x, idx[keep], pulse[keep])
    x += rng.normal(0.0, sensor["noise_rms"], n)
    lsb = 2.0 * sensor["adc_range"] / 2 ** int(sensor["adc_bits"])
    half = 2 ** (int(sensor["adc_bits"]) - 1)
    code = np.clip(np.round(x / lsb), -half, half - 1)
    return t, code * lsb


def setting_seed(base, step, gamma):
    """Seed of a setting's sensor noise: SeedSequence over (base, step, round(1e6 Gamma))."""
    ss = np.random.SeedSequence([int(base), int(step), int(round(gamma * 1e6))])
    return int(ss.generate_state(1, dtype=np.uint64)[0])


# ------------------------------------------------------------------------------------------
# Files
# ------------------------------------------------------------------------------------------
def write_table(df, path, **parquet_options):
    """Write ``df`` atomically (``io.atomic_path``): Parquet via pyarrow (``parquet_options``
    go to pyarrow's write_table), or CSV when the name ends in .csv."""
    from .io import atomic_path

    with atomic_path(path) as tmp:
        if Path(path).suffix == ".csv":
            df.to_csv(tmp, index=False, float_format="%.10g")
        else:
            df.to_parquet(tmp, engine="pyarrow", index=False, **parquet_options)


def recording_name(step, direction, gamma):
    """File stem of a setting's recording, e.g. ``007_down_G2.300``."""
    return RECORDING_NAME.format(step=step, direction=direction, gamma=gamma)


def run_ramp(cfg, recording_paths, manifest_path, truth_collisions_path, truth_settings_path):
    """Run the whole synthetic experiment of the ``experiment`` config section.

    The bead is dropped from rest at ``ramp.h0`` (m above the plate's mean position) and
    settles for ``ramp.settle`` s at the first Gamma; then, for each setting of ``gamma_ramp``,
    the state of the previous one is carried over (``carry_state``), a stuck bead is tapped
    (``tap``, if ``ramp.kick_velocity`` > 0), the bead runs unrecorded for ``ramp.wait`` s and
    is then recorded for ``ramp.duration`` s.
    Writes one recording per setting to ``recording_paths`` (in ramp order; CSV or Parquet by
    suffix), the manifest (what a user lists in the config: file, nu, gamma, direction, bead
    diameter and density) and, apart, the ground truth: every true collision and per-setting
    true <E>.
    """
    g, nu, eps = cfg["g"], cfg["nu"], cfg["eps"]
    bead, ramp, sensor = cfg["bead"], cfg["ramp"], cfg["sensor"]
    mass = bead_mass(bead["diameter"], bead["density"])
    omega = 2.0 * math.pi * nu
    settings = gamma_ramp(ramp["gamma_max"], ramp["gamma_min"], ramp["step"],
                          ramp["gamma_floor"])
    if len(recording_paths) != len(settings):
        raise ValueError(f"{len(recording_paths)} recording paths for {len(settings)} settings")
    gamma0 = float(settings["gamma"].iloc[0])
    a0 = amplitude(gamma0, nu, g)
    state = State(phase=0.0, h=ramp["h0"] / a0, v=0.0)
    n_settle = int(round(ramp["settle"] * nu))
    if n_settle > 0:
        state = simulate(gamma0, eps, n_periods=n_settle, n_transient=0, state=state,
                         max_events_per_period=400).final_state
    manifest, truths, all_coll = [], [], []
    gamma_prev = gamma0
    kick = float(ramp.get("kick_velocity", 0.0))
    n_wait = int(round(ramp.get("wait", 0.0) * nu))
    for row, path in zip(settings.itertuples(index=False), recording_paths, strict=True):
        state = carry_state(state, gamma_prev, row.gamma, eps)
        if state.stuck and kick > 0.0:
            state = tap(state, kick / (amplitude(row.gamma, nu, g) * omega))
        if n_wait > 0:  # the lab waits after changing the amplitude, then records
            state = simulate(row.gamma, eps, n_periods=n_wait, n_transient=0, state=state,
                             max_events_per_period=400).final_state
        phase0 = state.phase
        coll, truth, state = simulate_setting(row.gamma, eps, nu, ramp["duration"], state,
                                              mass, g)
        gamma_prev = row.gamma
        rng = np.random.default_rng(setting_seed(cfg["seed"], row.step, row.gamma))
        t, x = sensor_signal(coll["time_s"], coll["impulse_Ns"], row.gamma, nu, phase0,
                             sensor, ramp["duration"], rng)
        rec = pd.DataFrame({"time_s": t, "signal": x.astype(np.float32)})
        write_table(rec, path, **RECORDING_PARQUET)
        common = {"step": row.step, "direction": row.direction, "gamma": row.gamma}
        manifest.append({"file": str(path), "nu": nu, **common,
                         "diameter": bead["diameter"], "density": bead["density"]})
        truths.append({**common, "nu": nu, "amplitude_m": amplitude(row.gamma, nu, g),
                       "plate_phase0": phase0, **truth})
        all_coll.append(coll.assign(step=row.step))
    write_table(pd.DataFrame(manifest), manifest_path)
    coll = pd.concat(all_coll, ignore_index=True)
    write_table(coll[["step"] + [c for c in coll.columns if c != "step"]],
                truth_collisions_path)
    write_table(pd.DataFrame(truths).assign(omega=omega, mass=mass), truth_settings_path)


# ------------------------------------------------------------------------------------------
# Scoring the analysis against the ground truth
# ------------------------------------------------------------------------------------------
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


def score_detection(events, settings, truth_collisions, truth_settings, params, gain, g=9.81):
    """Join the analysis with the ground truth: per-event matches, per-setting scores.

    A detection matches a true collision within ``params['match_tolerance']`` (s). Missed
    collisions are split into ``missed_close`` (less than ``params['dead_time']`` after the
    previous true collision: chattering micro-bounces inside the ringing), ``missed_weak``
    (pulse amplitude gain x impulse below the detection threshold) and ``missed_other``.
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
        i_d, i_t = match_times(ev["time_s"].to_numpy(), tt, tol)
        ev["true_time_s"] = np.nan
        ev.iloc[i_d, ev.columns.get_loc("true_time_s")] = tt[i_t]
        ev["timing_error_s"] = ev["time_s"] - ev["true_time_s"]
        ev_out.append(ev)
        missed = np.ones(len(tt), bool)
        missed[i_t] = False
        gap = np.diff(tt, prepend=-np.inf)
        close = missed & (gap < dead)
        weak = missed & ~close & (gain * tc["impulse_Ns"].to_numpy() < s["threshold"])
        err = ev["timing_error_s"].to_numpy()[i_d]
        tr = tset.loc[step]
        e_true = float(tr["true_mean_E"])
        e_perfect = detect_mean_energy(tt, s["mass"], g)
        rows.append({
            **s, "true_mean_E": e_true, "true_mean_E_u": e_true / s["energy_unit"],
            "mean_E_eq5_true_times_u": e_perfect / s["energy_unit"],
            "bias_eq5": s["mean_E_eq5"] / e_true - 1.0 if e_true > 0 else np.nan,
            "bias_eq5_true_times": e_perfect / e_true - 1.0 if e_true > 0 else np.nan,
            "bias_plate": s["mean_E_plate"] / e_true - 1.0 if e_true > 0 else np.nan,
            "true_attractor": tr["attractor"], "true_stuck_fraction": tr["stuck_fraction"],
            "n_true": len(tt), "n_matched": len(i_d), "n_missed": int(missed.sum()),
            "n_false": len(ev) - len(i_d), "missed_close": int(close.sum()),
            "missed_weak": int(weak.sum()), "missed_other": int((missed & ~close & ~weak).sum()),
            "timing_error_mean_s": float(err.mean()) if len(err) else np.nan,
            "timing_error_std_s": float(err.std()) if len(err) > 1 else np.nan,
            "timing_error_max_s": float(np.abs(err).max()) if len(err) else np.nan,
        })
    return pd.concat(ev_out, ignore_index=True), pd.DataFrame(rows)


def detect_mean_energy(times, mass, g):
    """Eq. (5) on the flights between consecutive ``times`` (see ``detect.mean_energy``)."""
    from .detect import mean_energy

    return mean_energy(np.diff(np.asarray(times, float)), mass, g)


PAPER_THRESHOLDS = [
    # (transition, direction, paper Gamma, what is looked for)
    ("lock_k2", "down", 1.5, "first setting locked on k = 2 on the way down"),
    ("lock_k1", "down", 0.7, "first setting locked on k = 1 on the way down"),
    ("stick", "down", 0.2, "first setting at rest (fewer flights than 1 per 10 periods)"),
    ("leave_k1", "up", 1.07, "first setting not locked on k = 1 after being locked on the way up"),
]


def ramp_thresholds(settings):
    """The transitions seen in the ramp vs the paper's (Fig. 3). ``settings`` is the energy
    table (step, direction, gamma, locked_k, n_flights, nu, duration_s), in ramp order.
    Columns: transition, direction, paper_gamma, observed_gamma (NaN: not seen),
    previous_gamma (the setting before, so the threshold lies between the two), description."""
    s = settings.sort_values("step")
    rest = s["n_flights"] < 0.1 * s["nu"] * s["duration_s"]
    out = []
    for name, direction, paper, desc in PAPER_THRESHOLDS:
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
        out.append({"transition": name, "direction": direction, "paper_gamma": paper,
                    "observed_gamma": obs, "previous_gamma": prev, "description": desc})
    return pd.DataFrame(out)


def run_scoring(events_path, settings_path, truth_collisions_path, truth_settings_path, params,
                gain, g, events_out, energy_out, thresholds_out):
    """Write the experiment's tables: per-event, per-setting (energy, scores) and thresholds.

    Without ground truth (``truth_*_path`` None: real recordings) the score and true-energy
    columns are left out."""
    events = pd.read_parquet(events_path)
    settings = pd.read_parquet(settings_path)
    if truth_collisions_path is not None:
        events, settings = score_detection(events, settings,
                                           pd.read_parquet(truth_collisions_path),
                                           pd.read_parquet(truth_settings_path), params, gain, g)
    write_table(events, events_out)
    write_table(settings, energy_out)
    write_table(ramp_thresholds(settings), thresholds_out)
