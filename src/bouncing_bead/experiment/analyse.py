"""The analysis of a set of recordings, as a lab analyses real ones: for each recording of a
manifest, read and check it (``recordings``), calibrate the sensor's ringing from it
(``calibrate``, unless the config sets the template), detect the collisions (``detect``),
measure the detector's efficiency on it (``efficiency``), and compute the energies of its
flights by Eq. (4), their time average by Eq. (5) and the plate-corrected variant, the mode it
is locked on and that mode's E_k of Eq. (6), the flights that hide a missed collision and <E>
with those put back (``energy``); then say how far the result can be trusted: ``quality`` is
'ok', or 'warn: <reasons>' when the efficiency at the median detected amplitude is below
98 %, or the false-detection rate or the fraction of lost collisions above 1 %
(``quality_verdict``), or because candidates were rejected as spurious or pulses are clipped
(``screen``: every candidate passes the shape test and the impact law before its flights are
used; the rejected stay in the events table, flagged).

The lost fraction is the larger of two estimates: the collisions the impact law says are
missing (``energy.lost_impacts``: those put back in the flights and in the tail after the last
detected collision, and one for each flight found to hide one where nothing is put back, as in
a flight that held a spurious detection; the locked mode), and 1 - n / sum_i 1 / eff(A_i) over
the detected amplitudes A_i with the measured efficiency curve eff. A bead that chatters to a
stop after its last detected collision is seen by the tail: the law's next landing falls
inside the recording. Collisions that change no flight measurably (bounces inside the dead
time of a detected one, or too weak to alter the take-off) are in neither estimate.

Reads no ground truth: the comparison with it is ``score``, which takes these tables.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from ..sim.orbits import energy_k, gamma_k
from ..units import G, amplitude, energy_unit
from .calibrate import calibrate_in_chunks, failure_message
from .detect import detect_in_chunks
from .efficiency import efficiency_at, inject_and_recover, injection_seed, threshold_amplitude
from .energy import (
    flight_energies,
    locked_mode,
    lost_impacts,
    mean_energy,
    plate_corrected_energies,
    plate_phase,
    plate_position,
    time_average,
)
from .recordings import CHUNK_ROWS, TIME_TOLERANCE, open_recording, setting_mass, write_table
from .screen import (
    SPURIOUS_LAW,
    SPURIOUS_NONE,
    SPURIOUS_SHAPE,
    check_params,
    flights_holding,
    law_screen,
    rails_of,
    screen_detections,
)

QUALITY_LIMITS = {"efficiency": 0.98, "false_rate": 0.01, "lost_fraction": 0.01}
"""The quality verdict: 'warn' when the efficiency at the median amplitude is below 98 %, or
the false-detection rate or the lost fraction above 1 %."""
MIN_FOR_MEDIAN = 10
"""Fewest detections for an efficiency at the median amplitude (else NaN, no verdict on it)."""


def _template_known(params):
    return params.get("template_frequency") is not None and \
        params.get("template_decay") is not None


def calibrate_recording(row, params, *, chunk_rows=CHUNK_ROWS, opened=None):
    """The ringing calibrated from the recording of a manifest ``row``
    (``calibrate.calibrate_in_chunks``), None if it has too few strong isolated pulses.
    ``opened``: the recording and its rails (``open_checked``), else opened here."""
    rec, rails = opened or open_checked(row, params, chunk_rows=chunk_rows)
    try:
        return calibrate_in_chunks(rec, float(row["nu"]), params, exclude=rails[2])
    except ValueError as err:
        raise _named(err, rec) from None


def open_checked(row, params, *, chunk_rows=CHUNK_ROWS):
    """The recording of a manifest ``row``, opened and checked
    (``recordings.open_recording``), with the screening's keys checked and the converter's
    rails found (``screen.rails_of``: a pass over it): (recording, rails)."""
    rec = _open(row, params, chunk_rows)
    try:
        check_params(params)
        return rec, rails_of(rec, params)
    except ValueError as err:
        raise _named(err, rec) from None


def _open(row, params, chunk_rows):
    return open_recording(row["file"], float(row["nu"]),
                          min_samples_per_period=params["min_samples_per_period"],
                          time_tolerance=params.get("time_tolerance", TIME_TOLERANCE),
                          chunk_rows=chunk_rows)


def _named(err, rec):
    """The reader's errors name the file, the detector's do not."""
    return err if rec.where in str(err) else ValueError(f"{rec.where}: {err}")


def quality_verdict(efficiency, false_rate, lost_fraction, limits=QUALITY_LIMITS, *,
                    n_spurious=0, n_candidates=0, n_clipped=0, n_accepted=0,
                    spurious_limit=0.01, clipped_limit=0.01, untrusted=None):
    """'ok', or 'warn: <reasons>' (efficiency at the median amplitude below its limit, false
    rate or lost fraction above theirs; spurious detections rejected above ``spurious_limit``
    of the candidates, clipped pulses above ``clipped_limit`` of the accepted ones; a NaN is no
    reason; ``untrusted``: a reason that applies whatever the numbers)."""
    why = [] if untrusted is None else [untrusted]
    if n_spurious > spurious_limit * max(n_candidates, 1):
        why.append(f"spurious {n_spurious} detections rejected "
                   f"({100 * n_spurious / max(n_candidates, 1):.2f} % > "
                   f"{100 * spurious_limit:g} %)")
    if n_clipped > clipped_limit * max(n_accepted, 1):
        why.append(f"clipped {n_clipped} pulses "
                   f"({100 * n_clipped / max(n_accepted, 1):.2f} % > {100 * clipped_limit:g} %)")
    if efficiency < limits["efficiency"]:
        why.append(f"efficiency at the median amplitude {100 * efficiency:.2f} % < "
                   f"{100 * limits['efficiency']:g} %")
    if false_rate > limits["false_rate"]:
        why.append(f"false rate {100 * false_rate:.2f} % > {100 * limits['false_rate']:g} %")
    if lost_fraction > limits["lost_fraction"]:
        why.append(f"lost fraction {100 * lost_fraction:.2f} % > "
                   f"{100 * limits['lost_fraction']:g} %")
    return "warn: " + "; ".join(why) if why else "ok"


def analyse_recording(row, step, params, eps, g=G, *, chunk_rows=CHUNK_ROWS, calibration=None,
                      calibration_source=None, seed=0, injections=None, opened=None):
    """Analyse the recording of one manifest ``row`` (a dict); return (events, setting): the
    detected collisions with their flights, and the setting's row (see
    ``analyse_recordings``). The recording is read in chunks of ``chunk_rows`` rows
    (``recordings.open_recording``, ``detect.detect_in_chunks``): the memory this takes does
    not grow with its length.

    The template: the config's ``template_frequency`` and ``template_decay`` when both are
    set; else ``calibration`` (a dict of ``calibrate.calibrate_in_chunks``, labelled
    ``calibration_source``), else the recording's own calibration. ``seed``: the config seed
    of the injections (``efficiency.injection_seed``). ``injections``: a list to which the
    table of this recording's injections is appended. ``opened``: the recording and its rails
    as ``open_checked`` gave them (to the calibration), else opened here."""
    where = f"recording {str(row['file'])!r}"
    nu, gamma = float(row["nu"]), float(row["gamma"])
    mass = setting_mass(row, where)
    rec, rails = opened or open_checked(row, params, chunk_rows=chunk_rows)
    if _template_known(params):
        cal, source_label = None, "config"
        f_t, tau_t = float(params["template_frequency"]), float(params["template_decay"])
    else:
        why = {}
        if calibration is None:
            try:
                calibration = calibrate_in_chunks(rec, nu, params, exclude=rails[2],
                                                  report=why)
            except ValueError as err:
                raise _named(err, rec) from None
            calibration_source = "recording"
        if calibration is None:
            raise ValueError(f"{where}: {failure_message(why)}")
        cal, source_label = calibration, calibration_source or "recording"
        f_t, tau_t = cal["ring_frequency"], cal["ring_decay"]
    dparams = {**params, "template_frequency": f_t, "template_decay": tau_t}
    try:
        ev, info = detect_in_chunks(rec, nu, dparams)
        scr = screen_detections(info["detector"], info, rails, params)
    except ValueError as err:
        raise _named(err, rec) from None
    fs = rec.fs
    unit = energy_unit(mass, nu, g)
    amp_m = amplitude(gamma, nu, g)
    polarity = params["pickup_polarity"]
    r1 = math.hypot(info["pickup_a1"], info["pickup_b1"])
    phase = ((-polarity * info["pickup_a1"] / r1, -polarity * info["pickup_b1"] / r1)
             if r1 > 0 else (1.0, 0.0))
    # the screening (issue 17): the shape test, then the impact law on what passed it
    all_times = ev["time_s"].to_numpy()
    shape_ok = scr["shape_ok"]
    if r1 > 0:
        law, law_full, reinstated, out_full = law_screen(all_times - info["t0"], shape_ok, nu,
                                                         amp_m, *phase, eps, params, g)
    else:
        law, law_full, reinstated, out_full = (None, *(np.zeros(len(all_times), bool),) * 3)
    spurious = np.where(shape_ok | reinstated, SPURIOUS_NONE, SPURIOUS_SHAPE).astype(object)
    spurious[law_full] = SPURIOUS_LAW
    accepted = (shape_ok | reinstated) & ~law_full
    eps_fit = law.eps if law is not None else np.nan
    eps_law = law.eps if law is not None else eps
    clip = scr["clipped"]
    times = all_times[accepted]
    z = plate_position(times - info["t0"], nu, amp_m, info["pickup_a1"], info["pickup_b1"],
                       polarity)
    theta = plate_phase(times - info["t0"], nu, info["pickup_a1"], info["pickup_b1"], polarity)
    dtau = np.diff(times)
    e4 = flight_energies(dtau, mass, g)
    _, ep = plate_corrected_energies(times, z, mass, g) if len(times) > 1 else (dtau, dtau)
    k, frac, locked = locked_mode(dtau, nu, params["lock_tolerance"], params["lock_fraction"])
    # lost impacts: flights that hide a collision, and the tail after the last one until a
    # pulse could still be detected (a dead time and a ringing before the end), put back
    # (energy.lost_impacts), with the recording's own restitution; never put back in a flight
    # that held a spurious detection, only counted there
    det = info["detector"]
    if r1 > 0 and len(times) > 1:
        local = times - info["t0"]
        held = flights_holding(np.append(times, np.inf), all_times[~accepted])
        end = rec.duration - (det.dead + det.length) / fs
        flagged, n_ins, new_times = lost_impacts(
            local, nu, amp_m, *phase, eps_law, g, locked_k=k,
            lock_tolerance=params["lock_tolerance"], allowed=~held[:-1], end=end,
            end_allowed=not held[-1])
        # a flight found to hide a collision where none was put back (it held a spurious
        # detection, or the predicted landing was not found) counts as one
        put_back = np.diff(np.searchsorted(new_times, np.append(local, np.inf))) - 1
        n_unrepaired = int(np.sum(flagged & (put_back == 0)))
        flagged, tail = flagged[:-1], bool(flagged[-1])
    else:
        flagged, n_ins, new_times = np.zeros(len(dtau), bool), 0, times
        n_unrepaired, tail = 0, False
    # inject and recover (efficiency), with the unclipped pulses' amplitudes: a clipped
    # pulse's amplitude is biased low
    a_thr = threshold_amplitude(det, info["threshold"])
    amps_all = ev["amplitude"].to_numpy()
    amps = amps_all[accepted & ~clip]
    inj = inject_and_recover(det, info, amps, params, injection_seed(seed, row["file"], rec.n))
    med = inj["group"] == "median"
    eff_median = (float(inj["recovered"][med].mean())
                  if med.any() and len(times) >= MIN_FOR_MEDIAN else np.nan)
    obs = inj["group"] == "observed"
    eff_observed = float(inj["recovered"][obs].mean()) if obs.any() else np.nan
    terr = inj["timing_error_s"][inj["recovered"]]
    n_clip = int(np.sum(clip & accepted))
    if len(amps) and len(inj["amplitude"]):
        eff_each = efficiency_at(amps, inj["amplitude"], inj["recovered"], a_thr)
        # a clipped pulse is strong: found with certainty
        n_est = float(np.sum(1.0 / np.maximum(eff_each, 0.05))) + n_clip
        lost_eff = max(0.0, 1.0 - (len(amps) + n_clip) / n_est)
    else:
        lost_eff = np.nan if not len(inj["amplitude"]) else 0.0
    n_lost = n_ins + n_unrepaired
    lost_flights = n_lost / (len(times) + n_lost) if len(times) else 0.0
    lost = float(np.nanmax([lost_eff, lost_flights]))
    if injections is not None:
        injections.append(pd.DataFrame({"step": step, "file": str(row["file"]), **inj,
                                        "amplitude_over_threshold": inj["amplitude"] / a_thr}))
    # one row per candidate; the flights (from each accepted one to the next) on the accepted
    nan_all = np.full(len(all_times), np.nan)

    def per_accepted(values, fill=np.nan, dtype=float):
        out = np.full(len(all_times), fill, dtype=dtype)
        vals = np.asarray(values, dtype=dtype)
        out[np.flatnonzero(accepted)[:len(vals)]] = vals
        return out

    shift = (scr["onset_unclipped"] - info["onset_samples"]) / fs
    events = ev.assign(step=step, accepted=accepted, spurious=spurious.astype(str),
                       clipped=clip, shape_chi2=scr["shape_chi2"], shape_dof=scr["shape_dof"],
                       shape_limit=scr["shape_limit"], law_outlier=out_full,
                       shape_overruled=reinstated, shape_chatter=scr["shape_chatter"],
                       clip_timing_shift_s=shift,
                       plate_z=per_accepted(z) if len(z) else nan_all,
                       plate_phase=per_accepted(theta) if len(theta) else nan_all,
                       delta_tau_s=per_accepted(dtau), E_eq4=per_accepted(e4),
                       E_plate=per_accepted(ep),
                       locked=per_accepted(locked, False, bool),
                       hides_collision=per_accepted(flagged, False, bool))
    e5, e5p = mean_energy(dtau, mass, g), time_average(ep, dtau)
    e5c = mean_energy(np.diff(new_times), mass, g)
    n_out = int(out_full.sum())
    false_rate = (info["n_wrong_sign"] + n_out) / max(len(times), 1)
    n_spur = int((~accepted).sum())
    duration = rec.duration
    shifts = np.abs(shift[clip & accepted])
    setting = {
        "step": step, "file": str(row["file"]), "direction": row.get("direction", "none"),
        "nu": nu, "gamma": gamma, "mass": mass, "energy_unit": unit,
        "sampling_rate": fs, "duration_s": duration, "noise_sigma": info["sigma"],
        "threshold": info["threshold"], "n_candidates": len(all_times),
        "n_detected": len(times), "n_flights": len(dtau),
        "covered_fraction": float(dtau.sum() / duration),
        "mean_E_eq5": e5, "mean_E_plate": e5p, "mean_E_eq5_u": e5 / unit,
        "mean_E_plate_u": e5p / unit,
        "locked_k": k, "locked_fraction": frac,
        "E_locked_eq5_u": (mean_energy(dtau[locked], mass, g) / unit if k else np.nan),
        "E_locked_plate_u": (time_average(ep[locked], dtau[locked]) / unit if k else np.nan),
        "E_k_u": energy_k(k, eps, gamma) if k else np.nan,
        "gamma_k": gamma_k(k, eps) if k else np.nan,
        "pulse_polarity": info["polarity"], "n_harmonics": info["n_harmonics"],
        "harmonics": ",".join(str(h) for h in info["harmonics"]),
        "ring_frequency": f_t, "ring_decay": tau_t, "calibration": source_label,
        "calibration_pulses": (cal or {}).get("n_pulses", 0),
        "threshold_amplitude": a_thr, "median_amplitude": float(np.median(amps)) if len(amps)
        else np.nan,
        "n_injected": len(inj["amplitude"]), "detection_efficiency": eff_median,
        "efficiency_observed": eff_observed,
        "injection_timing_mean_s": float(terr.mean()) if len(terr) else np.nan,
        "injection_timing_std_s": float(terr.std()) if len(terr) else np.nan,
        "false_rate": false_rate, "n_wrong_sign": info["n_wrong_sign"],
        "n_spurious": n_spur, "n_spurious_shape": int((spurious == SPURIOUS_SHAPE).sum()),
        "n_spurious_law": int(law_full.sum()), "n_law_outliers": n_out,
        "n_shape_overruled": int(reinstated.sum()),
        "eps_fit": eps_fit,
        "n_rail_samples": len(rails[2]), "n_clipped_pulses": n_clip,
        "clip_timing_shift_max_s": float(shifts.max()) if len(shifts) else np.nan,
        "lost_fraction": lost, "lost_fraction_efficiency": lost_eff,
        "lost_fraction_flights": lost_flights, "n_flights_hiding": int(flagged.sum()),
        "lost_after_last": tail, "n_collisions_put_back": int(n_ins),
        "n_hiding_not_put_back": n_unrepaired,
        "mean_E_eq5_corrected": e5c, "mean_E_eq5_corrected_u": e5c / unit,
        "quality": quality_verdict(
            eff_median, false_rate, lost, n_spurious=n_spur, n_candidates=len(all_times),
            n_clipped=n_clip, n_accepted=len(times),
            spurious_limit=float(params.get("spurious_limit", 0.01)),
            clipped_limit=float(params.get("clipped_limit", 0.01))),
    }
    return events, setting


def pooled_calibration(calibrations):
    """The median ring frequency and decay of the recordings that calibrated (None if none
    did), for the recordings that could not (too few pulses)."""
    ok = [c for c in calibrations if c is not None]
    if not ok:
        return None
    return {"ring_frequency": float(np.median([c["ring_frequency"] for c in ok])),
            "ring_decay": float(np.median([c["ring_decay"] for c in ok])),
            "n_pulses": int(sum(c["n_pulses"] for c in ok))}


def analyse_recordings(manifest, params, eps, g=G, *, seed=0, injections=None):
    """Detect the collisions of every recording of ``manifest`` and compute the energies.

    Parameters
    ----------
    manifest : DataFrame
        One row per recording: file, nu (Hz), gamma, the bead's mass (kg) or diameter (m) and
        density (kg/m^3), optionally direction ('down'/'up') and step (ramp order).
    params : mapping
        The config's ``detect`` section (see ``detect.detect_collisions`` and
        ``recordings.open_recording``: min_samples_per_period, time_tolerance; also
        pickup_polarity, lock_tolerance, lock_fraction, inject_pulses, match_tolerance).
    eps : float
        Restitution coefficient: E_k and Gamma_k of Eq. (6), the impact law of the lost-impact
        test (``energy.lost_impacts``).
    seed : int
        The config seed of the injections.
    injections : list or None
        Receives one table of injections per recording.

    Without ``template_frequency`` and ``template_decay`` in ``params``, each recording is
    calibrated from its own pulses (``calibrate``); those with too few take the median of the
    others' calibrations (column calibration = 'pooled').

    Returns
    -------
    (events, settings) : DataFrames. ``events``: one row per detected collision with the flight
    that follows it (delta_tau_s, E_eq4 by Eq. (4), E_plate with the plate position,
    hides_collision). ``settings``: one row per recording with <E> by Eq. (5) (mean_E_eq5),
    with the plate position (mean_E_plate), both also in units of m g^2 / omega^2 (suffix
    _u), the locked mode and E_k of Eq. (6), the calibration, the measured efficiency, false
    rate and lost fraction, <E> with the lost collisions put back, and the quality verdict.
    """
    rows_in = manifest.to_dict("records")
    cals, opened = [None] * len(rows_in), [None] * len(rows_in)
    if not _template_known(params):  # the analysis reads the recordings as opened here
        for i, row in enumerate(rows_in):
            opened[i] = open_checked(row, params)
            cals[i] = calibrate_recording(row, params, opened=opened[i])
    pooled = pooled_calibration(cals)
    all_events, rows = [], []
    for i, row in enumerate(rows_in):
        cal, label = (cals[i], "recording") if cals[i] is not None else (pooled, "pooled")
        ev, setting = analyse_recording(row, int(row.get("step", i)), params, eps, g,
                                        calibration=cal, calibration_source=label, seed=seed,
                                        injections=injections, opened=opened[i])
        all_events.append(ev)
        rows.append(setting)
    events = pd.concat(all_events, ignore_index=True) if all_events else pd.DataFrame()
    cols = ["step"] + [c for c in events.columns if c != "step"]
    return events[cols], pd.DataFrame(rows)


def run_analysis(*, manifest, params, eps, g, events, settings, seed=0, injections=None):
    """Analyse the recordings listed in the ``manifest`` CSV; write the ``events`` and
    per-setting ``settings`` tables (Parquet) and, given a path, the ``injections`` table.
    Reads no ground truth."""
    inj = []
    ev, st = analyse_recordings(pd.read_csv(manifest), params, eps, g, seed=seed,
                                injections=inj)
    write_table(ev, events)
    write_table(st, settings)
    if injections is not None:
        write_table(pd.concat(inj, ignore_index=True) if inj else pd.DataFrame(), injections)
