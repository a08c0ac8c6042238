"""The analysis of a set of recordings, as a lab analyses real ones: for each recording of a
manifest, read and check it (``recordings``), detect the collisions (``detect``), and compute
the energies of its flights by Eq. (4), their time average by Eq. (5) and the plate-corrected
variant, the mode it is locked on and that mode's E_k of Eq. (6) (``energy``).

Reads no ground truth: the comparison with it is ``score``, which takes these tables.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..sim.orbits import energy_k, gamma_k
from ..units import G, amplitude, energy_unit
from .detect import detect_in_chunks
from .energy import (
    flight_energies,
    locked_mode,
    mean_energy,
    plate_corrected_energies,
    plate_position,
    time_average,
)
from .recordings import CHUNK_ROWS, TIME_TOLERANCE, open_recording, setting_mass, write_table


def analyse_recording(row, step, params, eps, g=G, *, chunk_rows=CHUNK_ROWS):
    """Analyse the recording of one manifest ``row`` (a dict); return (events, setting): the
    detected collisions with their flights, and the setting's row (see
    ``analyse_recordings``). The recording is read in chunks of ``chunk_rows`` rows
    (``recordings.open_recording``, ``detect.detect_in_chunks``): the memory this takes does
    not grow with its length."""
    where = f"recording {str(row['file'])!r}"
    nu, gamma = float(row["nu"]), float(row["gamma"])
    mass = setting_mass(row, where)
    rec = open_recording(row["file"], nu,
                         min_samples_per_period=params["min_samples_per_period"],
                         time_tolerance=params.get("time_tolerance", TIME_TOLERANCE),
                         chunk_rows=chunk_rows)
    try:
        ev, info = detect_in_chunks(rec, nu, params)
    except ValueError as err:  # the reader's errors name the file, the detector's do not
        if rec.where in str(err):
            raise
        raise ValueError(f"{rec.where}: {err}") from None
    fs = rec.fs
    unit = energy_unit(mass, nu, g)
    times = ev["time_s"].to_numpy()
    z = plate_position(times - info["t0"], nu, amplitude(gamma, nu, g), info["pickup_a1"],
                       info["pickup_b1"], params["pickup_polarity"])
    dtau = np.diff(times)
    e4 = flight_energies(dtau, mass, g)
    _, ep = plate_corrected_energies(times, z, mass, g) if len(times) > 1 else (dtau, dtau)
    k, frac, locked = locked_mode(dtau, nu, params["lock_tolerance"], params["lock_fraction"])
    pad = np.full(1, np.nan) if len(times) else np.empty(0)
    events = ev.assign(step=step, plate_z=z,
                       delta_tau_s=np.concatenate([dtau, pad]),
                       E_eq4=np.concatenate([e4, pad]),
                       E_plate=np.concatenate([ep, pad]),
                       locked=np.concatenate([locked, np.zeros(len(pad), bool)]))
    e5, e5p = mean_energy(dtau, mass, g), time_average(ep, dtau)
    duration = rec.duration
    setting = {
        "step": step, "file": str(row["file"]), "direction": row.get("direction", "none"),
        "nu": nu, "gamma": gamma, "mass": mass, "energy_unit": unit,
        "sampling_rate": fs, "duration_s": duration, "noise_sigma": info["sigma"],
        "threshold": info["threshold"], "n_detected": len(times), "n_flights": len(dtau),
        "covered_fraction": float(dtau.sum() / duration),
        "mean_E_eq5": e5, "mean_E_plate": e5p, "mean_E_eq5_u": e5 / unit,
        "mean_E_plate_u": e5p / unit,
        "locked_k": k, "locked_fraction": frac,
        "E_locked_eq5_u": (mean_energy(dtau[locked], mass, g) / unit if k else np.nan),
        "E_locked_plate_u": (time_average(ep[locked], dtau[locked]) / unit if k else np.nan),
        "E_k_u": energy_k(k, eps, gamma) if k else np.nan,
        "gamma_k": gamma_k(k, eps) if k else np.nan,
    }
    return events, setting


def analyse_recordings(manifest, params, eps, g=G):
    """Detect the collisions of every recording of ``manifest`` and compute the energies.

    Parameters
    ----------
    manifest : DataFrame
        One row per recording: file, nu (Hz), gamma, the bead's mass (kg) or diameter (m) and
        density (kg/m^3), optionally direction ('down'/'up') and step (ramp order).
    params : mapping
        The config's ``detect`` section (see ``detect.detect_collisions`` and
        ``recordings.open_recording``: min_samples_per_period, time_tolerance; also
        pickup_polarity, lock_tolerance, lock_fraction).
    eps : float
        Restitution coefficient, for E_k and Gamma_k of Eq. (6) only.

    Returns
    -------
    (events, settings) : DataFrames. ``events``: one row per detected collision with the flight
    that follows it (delta_tau_s, E_eq4 by Eq. (4), E_plate with the plate position).
    ``settings``: one row per recording with <E> by Eq. (5) (mean_E_eq5), with the plate
    position (mean_E_plate), both also in units of m g^2 / omega^2 (suffix _u), the locked
    mode and E_k of Eq. (6).
    """
    all_events, rows = [], []
    for i, row in enumerate(manifest.to_dict("records")):
        ev, setting = analyse_recording(row, int(row.get("step", i)), params, eps, g)
        all_events.append(ev)
        rows.append(setting)
    events = pd.concat(all_events, ignore_index=True) if all_events else pd.DataFrame()
    cols = ["step"] + [c for c in events.columns if c != "step"]
    return events[cols], pd.DataFrame(rows)


def run_analysis(*, manifest, params, eps, g, events, settings):
    """Analyse the recordings listed in the ``manifest`` CSV; write the ``events`` and
    per-setting ``settings`` tables (Parquet). Reads no ground truth."""
    ev, st = analyse_recordings(pd.read_csv(manifest), params, eps, g)
    write_table(ev, events)
    write_table(st, settings)
