"""The paper's experiment in silico (Figs. 2-3): a Gamma ramp at fixed nu, the bead simulated
with the package (nu_c = 0), and the impact sensor's recording of every setting.

Physical units (SI) throughout; the simulator's dimensionless units (lengths in A, times in
1/omega) are converted at its edge (``units``). ``run_ramp`` runs the ramp of ``gamma_ramp``,
carrying the bead's state from one setting to the next (``carry_state``, ``tap``), and writes
for each setting

* a *recording* (``time_s``, ``signal``: ``sensor.sensor_signal`` of the true collisions), the
  format a data acquisition gives a user, analysed by ``analyse`` exactly as a real one would
  be, listed in the manifest, and
* its *ground truth*, kept apart (``simulate_setting``): the true collision times and impulses,
  and the true time-averaged energy <E> = m g A <H_b> (plate position included, which Eq. (4)
  neglects), against which ``score`` measures Eqs. (4)-(5).
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from .. import defaults, sim
from ..seeds import RAMP_RECORD_STREAM, RAMP_WAIT_STREAM, substream_seed
from ..sim.orbits import gamma_k, orbit_state, stability_bound
from ..sim.plate_motion import PlateMotion
from ..sim.results import State
from ..units import G, amplitude, bead_mass
from .recordings import write_recording, write_table
from .sensor import sensor_signal

RECORDING_NAME = "{step:03d}_{direction}_G{gamma:.3f}"
MAX_EVENTS_PER_PERIOD = 400
"""Event budget of the simulator per plate period (chattering before the bead sticks)."""
CUTOFF = defaults.simulation("cutoff")
"""The sticking cutoff of the synthetic experiment's runs (1/omega): the simulation's default."""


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
        raise ValueError(f"gamma_floor must be > 0, got {float(gamma_floor):g}")
    if not (step > 0 and gamma_max > gamma_min >= 0):
        raise ValueError("need step > 0 and gamma_max > gamma_min >= 0, got "
                         f"{float(gamma_max):g}, {float(gamma_min):g}, {float(step):g}")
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


def recording_name(step, direction, gamma):
    """File stem of a setting's recording, e.g. ``007_down_G2.300``."""
    return RECORDING_NAME.format(step=step, direction=direction, gamma=gamma)


def recording_paths(config, directory):
    """The synthetic ramp's recording files under ``directory``/recordings, in ramp order, for
    the ``experiment`` config section ``config``."""
    r = config["ramp"]
    ext = config["sensor"]["format"]
    return [f"{directory}/recordings/{recording_name(s.step, s.direction, s.gamma)}.{ext}"
            for s in gamma_ramp(r["gamma_max"], r["gamma_min"], r["step"],
                                r["gamma_floor"]).itertuples()]


def setting_seed(base, step, gamma):
    """Seed of a setting's sensor noise: SeedSequence over (base, step, round(1e6 Gamma))."""
    ss = np.random.SeedSequence([int(base), int(step), int(round(gamma * 1e6))])
    return int(ss.generate_state(1, dtype=np.uint64)[0])


# ------------------------------------------------------------------------------------------
# From one setting to the next
# ------------------------------------------------------------------------------------------
def carry_state(state, gamma_old, gamma_new, eps, plate=None):
    """The dimensionless state at the start of the next setting (same nu, new amplitude).

    The bead's physical height and velocity are kept: h_new = h A_old / A_new and
    v_new = v A_old / A_new (A is proportional to Gamma). A stuck bead stays stuck (it rides the
    plate whatever A). A flying bead that the rescaled plate now overlaps (h_new < cos(phase))
    is put on the plate and, if it moves into it, bounces by Eq. (2): the plate would have hit
    it while the amplitude changed. This collision is not recorded (it belongs to the change
    of amplitude, between two recordings). ``plate``: a ``sim.plate_motion.PlateMotion`` with
    harmonics (default the sinusoid), whose position and velocity replace cos and -sin.
    """
    z, vp = _plate(plate, state.phase)
    if state.stuck:
        return State(phase=state.phase, h=z, v=vp, stuck=True)
    r = gamma_old / gamma_new
    h, v = state.h * r, state.v * r
    if h < z:
        h = z
        if v < vp:
            v = (1.0 + eps) * vp - eps * v
        if v - vp < 1e-9:  # moving with the plate: lift it off the plate infinitesimally
            v = vp + 1e-9
    return State(phase=state.phase, h=h, v=v)


def _plate(plate, phase):
    """(z, z') of the plate (a ``PlateMotion``; None: the sinusoid) at ``phase``."""
    return (plate or PlateMotion()).state(phase)


def tap(state, kick, plate=None):
    """A stuck bead given the upward velocity ``kick`` (units A omega) relative to the plate.

    The model's stuck bead never leaves a plate with Gamma <= 1; a real one is never perfectly
    at rest (the paper's bead, stuck below Gamma_1, is on the k = 1 orbit when Gamma rises
    again). ``run_ramp`` taps a stuck bead at the start of each setting when the config's
    ``ramp.kick_velocity`` > 0 (0: the pure model). ``plate`` as in ``carry_state``.
    """
    z, vp = _plate(plate, state.phase)
    return State(phase=state.phase, h=z, v=vp + kick)


def run_unrecorded(gamma, eps, n_periods, state, release_noise=0.0, seed=0):
    """The state after ``n_periods`` plate periods from ``state`` (nothing recorded)."""
    return sim.simulate(gamma, eps, n_periods=n_periods, n_transient=0, state=state,
                        max_events_per_period=MAX_EVENTS_PER_PERIOD,
                        release_noise=release_noise, seed=seed).final_state


# ------------------------------------------------------------------------------------------
# One recorded setting: simulation and ground truth
# ------------------------------------------------------------------------------------------
def converged_to_k1(collisions, gamma, eps, amplitude_m, omega, tolerance):
    """Whether the bead's collisions have converged to the k = 1 fixed point of the exact
    map (``sim.orbits.orbit_state``): over the second half of the recording, every collision
    at the orbit's plate phase to ``tolerance`` (rad) and with its take-off velocity to
    ``tolerance`` (relative). The orbit exists above Gamma_1 and is stable below
    ``stability_bound``; outside that range the answer is False whatever the collisions."""
    if not (gamma_k(1, eps) < gamma < stability_bound(1, eps)) or len(collisions) < 8:
        return False
    theta, _, v_star = orbit_state(1, eps, gamma)
    late = collisions.iloc[len(collisions) // 2:]
    dphi = np.angle(np.exp(1j * (late["plate_phase"].to_numpy() - theta)))
    v = late["v_after"].to_numpy() / (amplitude_m * omega)
    return bool(np.all(np.abs(dphi) < tolerance) and np.all(np.abs(v / v_star - 1) < tolerance))


def simulate_setting(gamma, eps, nu, duration, state, mass, g=G, cutoff=CUTOFF, release_noise=0.0,
                     seed=0, orbit_tolerance=1e-3):
    """Simulate one setting of ``duration`` s from ``state``; return (collisions, truth, final).

    ``collisions``: DataFrame of the true collisions (time_s from the start of the setting,
    ... see below). ``truth['attractor']`` is what the bead settles on in the recording: the
    simulator's label over the recording (kept as ``attractor_window``: a period search of its
    last events, the transient after the change of amplitude included), except where that
    finds no repeat and the events of the recording's second half repeat to
    ``orbit_tolerance`` (``sim.api.repeat_since``): the orbit they repeat on. And where the
    collisions have converged to the k = 1 orbit (``converged_to_k1`` to ``orbit_tolerance``):
    'periodic', with ``orbit_k`` = 1 (0 otherwise). ``truth['period']``: the orbit's plate
    periods (0 if chaotic).

    ``collisions``: DataFrame of the true collisions (time_s from the start of the setting,
    impulse_Ns = m (v_after - v_before), v_before and v_after in m/s, event 'collision' or
    'stick'). ``truth``: dict with mean_H (exact time average of H_b, stuck intervals included),
    true_mean_E = m g A mean_H (J), stuck_fraction, attractor, period. ``final``: the State at
    the end, for the next setting. One run of the simulator gives all three
    (``simulate(..., record_events=...)``); ``release_noise`` and ``seed`` are its regularised
    release (see ``bouncing_bead.simulate``).
    """
    from ..sim.api import repeat_since

    omega = 2.0 * math.pi * nu
    n_periods = int(round(duration * nu))
    if n_periods < 1 or abs(n_periods - duration * nu) > 1e-6:
        raise ValueError(f"duration * nu must be a whole number of periods >= 1, got "
                         f"{float(duration):g} s x {float(nu):g} Hz")
    res = sim.simulate(gamma, eps, n_periods=n_periods, n_transient=0, state=state,
                       cutoff=cutoff, max_events_per_period=MAX_EVENTS_PER_PERIOD,
                       release_noise=release_noise, seed=seed,
                       record_events=MAX_EVENTS_PER_PERIOD * n_periods + 1000)
    ev = res.events[res.events["event"] != "release"]
    amp_m = amplitude(gamma, nu, g)
    a_omega = amp_m * omega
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
    k1 = converged_to_k1(collisions, gamma, eps, amp_m, omega, orbit_tolerance)
    attractor, period = res.attractor, res.period
    if attractor == "chaotic":  # or a repeat that the transient hides: the second half's
        attractor, period = repeat_since(res.events, math.pi * n_periods, orbit_tolerance,
                                         release_noise)
    truth = {
        "mean_H": res.mean_H,
        "true_mean_E": mass * g * amp_m * res.mean_H,
        "stuck_fraction": res.stuck_fraction,
        "attractor": "periodic" if k1 else attractor,
        "attractor_window": res.attractor,
        "orbit_k": 1 if k1 else 0,
        "period": 1 if k1 else period,
        "n_true_collisions": len(collisions),
    }
    return collisions, truth, res.final_state


# ------------------------------------------------------------------------------------------
# The whole ramp
# ------------------------------------------------------------------------------------------
def run_ramp(*, config, recordings, manifest, truth_collisions, truth_settings,
             release_noise=0.0):
    """Run the whole synthetic experiment of the ``experiment`` config section (``config``).

    The bead is dropped from rest at ``ramp.h0`` (m above the plate's mean position) and
    settles for ``ramp.settle`` s at the first Gamma; then, for each setting of ``gamma_ramp``,
    the state of the previous one is carried over (``carry_state``), a stuck bead is tapped
    (``tap``, if ``ramp.kick_velocity`` > 0), the bead runs unrecorded for ``ramp.wait`` s and
    is then recorded for ``ramp.duration`` s.
    Writes one recording per setting to the paths ``recordings`` (in ramp order; CSV or
    Parquet by suffix), the ``manifest`` (what a user lists in the config: file, nu, gamma,
    direction, bead diameter and density) and, apart, the ground truth: every true collision
    (``truth_collisions``) and per-setting true <E> (``truth_settings``). ``release_noise`` is
    the simulator's regularised release (config ``simulation.release_noise``), drawn per
    setting from the stream of its ``setting_seed``.
    """
    g, nu, eps = config["g"], config["nu"], config["eps"]
    bead, ramp, sensor = config["bead"], config["ramp"], config["sensor"]
    mass = bead_mass(bead["diameter"], bead["density"])
    omega = 2.0 * math.pi * nu
    settings = gamma_ramp(ramp["gamma_max"], ramp["gamma_min"], ramp["step"],
                          ramp["gamma_floor"])
    if len(recordings) != len(settings):
        raise ValueError(f"{len(recordings)} recording paths for {len(settings)} settings")
    gamma0 = float(settings["gamma"].iloc[0])
    state = State(phase=0.0, h=ramp["h0"] / amplitude(gamma0, nu, g), v=0.0)
    n_settle = int(round(ramp["settle"] * nu))
    if n_settle > 0:
        seed = substream_seed(setting_seed(config["seed"], 0, gamma0), RAMP_WAIT_STREAM)
        state = run_unrecorded(gamma0, eps, n_settle, state, release_noise, seed)
    rows, truths, all_coll = [], [], []
    gamma_prev = gamma0
    kick = float(ramp.get("kick_velocity", 0.0))
    n_wait = int(round(ramp.get("wait", 0.0) * nu))
    for row, path in zip(settings.itertuples(index=False), recordings, strict=True):
        state = carry_state(state, gamma_prev, row.gamma, eps)
        if state.stuck and kick > 0.0:
            state = tap(state, kick / (amplitude(row.gamma, nu, g) * omega))
        seed = setting_seed(config["seed"], row.step, row.gamma)
        if n_wait > 0:  # the lab waits after changing the amplitude, then records
            state = run_unrecorded(row.gamma, eps, n_wait, state, release_noise,
                                   substream_seed(seed, RAMP_WAIT_STREAM))
        phase0 = state.phase
        coll, truth, state = simulate_setting(row.gamma, eps, nu, ramp["duration"], state,
                                              mass, g, release_noise=release_noise,
                                              seed=substream_seed(seed, RAMP_RECORD_STREAM),
                                              orbit_tolerance=ramp.get("orbit_tolerance", 1e-3))
        gamma_prev = row.gamma
        rng = np.random.default_rng(setting_seed(config["seed"], row.step, row.gamma))
        speeds = (coll["v_after"] - coll["v_before"]).to_numpy() / (1.0 + eps)
        t, x = sensor_signal(coll["time_s"], coll["impulse_Ns"], row.gamma, nu, phase0,
                             sensor, ramp["duration"], rng, speeds=speeds)
        write_recording(t, x, path)
        common = {"step": row.step, "direction": row.direction, "gamma": row.gamma}
        rows.append({"file": str(path), "nu": nu, **common,
                     "diameter": bead["diameter"], "density": bead["density"]})
        truths.append({**common, "nu": nu, "amplitude_m": amplitude(row.gamma, nu, g),
                       "plate_phase0": phase0, **truth})
        all_coll.append(coll.assign(step=row.step))
    write_table(pd.DataFrame(rows), manifest)
    coll = pd.concat(all_coll, ignore_index=True)
    write_table(coll[["step"] + [c for c in coll.columns if c != "step"]], truth_collisions)
    write_table(pd.DataFrame(truths).assign(omega=omega, mass=mass), truth_settings)
