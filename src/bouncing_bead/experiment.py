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
import os
from pathlib import Path

import numpy as np
import pandas as pd

from .simulate import State, simulate, trajectory

SAMPLES_PER_SETTING_NAME = "{step:03d}_{direction}_G{gamma:.3f}"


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
def write_table(df, path):
    """Write ``df`` atomically (temporary name in the same directory, then os.replace):
    Parquet via pyarrow, or CSV when the name ends in .csv."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    if path.suffix == ".csv":
        df.to_csv(tmp, index=False)
    else:
        df.to_parquet(tmp, engine="pyarrow", index=False)
    os.replace(tmp, path)


def recording_name(step, direction, gamma):
    """File stem of a setting's recording, e.g. ``007_down_G2.300``."""
    return SAMPLES_PER_SETTING_NAME.format(step=step, direction=direction, gamma=gamma)


def run_ramp(cfg, recording_paths, manifest_path, truth_collisions_path, truth_settings_path):
    """Run the whole synthetic experiment of the ``experiment`` config section.

    The bead is dropped from rest at ``ramp.h0`` (m above the plate's mean position) and
    settles for ``ramp.settle`` s at the first Gamma; then each setting of ``gamma_ramp`` is
    held for ``ramp.duration`` s, its state carried over to the next (``carry_state``).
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
    for row, path in zip(settings.itertuples(index=False), recording_paths, strict=True):
        state = carry_state(state, gamma_prev, row.gamma, eps)
        if state.stuck and kick > 0.0:
            state = tap(state, kick / (amplitude(row.gamma, nu, g) * omega))
        phase0 = state.phase
        coll, truth, state = simulate_setting(row.gamma, eps, nu, ramp["duration"], state,
                                              mass, g)
        gamma_prev = row.gamma
        rng = np.random.default_rng(setting_seed(cfg["seed"], row.step, row.gamma))
        t, x = sensor_signal(coll["time_s"], coll["impulse_Ns"], row.gamma, nu, phase0,
                             sensor, ramp["duration"], rng)
        rec = pd.DataFrame({"time_s": t, "signal": x.astype(np.float32)})
        write_table(rec, path)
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
