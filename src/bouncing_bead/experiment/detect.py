"""Detection of the collisions in an impact-sensor recording, as a lab detects them in a real
one: remove the plate's vibration pickup, find the collision pulses with a matched filter, and
time them to a fraction of a sample. The collision times tau_n give the flight times
Delta_tau_n = tau_{n+1} - tau_n of Eqs. (4) and (5) (``energy``).

Nothing here reads a file or the ground truth of a synthetic experiment: ``analyse`` opens the
recordings (``recordings.open_recording``) and calls ``detect_in_chunks``; ``score`` compares
its output with the truth. ``detect_in_chunks`` reads a recording in chunks, in a few passes
(the pickup fit and the noise sigma need the whole recording), so that its memory does not grow
with the length of the recording; ``detect_collisions`` is the same on arrays in memory.

Detection method
----------------
1. Baseline: the signal less its running mean over ``baseline_periods`` plate periods, taken
   twice (a triangular window of twice that width; ``Detector.baseline_removed``). A window of
   whole periods has a zero response at every harmonic of nu, so the baseline holds no pickup;
   its corner, ~0.3 nu / baseline_periods (19 Hz at 60 Hz), is far below the sensor's ring
   frequency (kHz), whose pulses it leaves untouched, and far above a drift of charge
   amplifiers or temperature (<~1 Hz), which it removes (to 1e-4 at 0.3 Hz). A pulse's area
   spreads over the window as a shallow triangle that the matched filter does not see.
2. The pickup of the plate vibration (harmonics of the known drive frequency nu) is removed by
   linear least squares on [1, cos(h omega t), sin(h omega t)]: h = 1..n_harmonics, or with
   n_harmonics = 'auto' the harmonics of 1..``MAX_HARMONICS`` that the data need, chosen on
   the samples away from the pulses by a Wald test with the fit's covariance (a harmonic
   that the pulses' masks leave undetermined, as a pulse train locked on the drive would, is
   not kept). Refitted once with the samples near pulses left out.
3. A matched filter: the residual is correlated with the sensor's ringing, a damped sine of the
   calibrated frequency and decay (``template_frequency``, ``template_decay``; None:
   calibrated from the recording, ``calibrate``), less its mean (blind to an offset and a slow
   baseline), normalised so that white noise of rms sigma gives an output of rms sigma. sigma
   is estimated robustly from the output, where the decision is taken (1.4826 x median
   absolute deviation; of every output of a recording of up to ``SIGMA_SAMPLE`` samples, of a
   regular subsample of a longer one): a drift or a harmonic that the filter rejects does not
   raise it.
4. Pulses are the local maxima of +c and of -c above ``threshold_sigma`` x sigma, at least
   ``dead_time`` apart (the larger wins); a maximum that the autocorrelation side lobes of a
   larger neighbour could explain is dropped. The pulses' sign (``pulse_polarity``, or 'auto')
   is one; the maxima of the other sign away from every pulse are noise, and their number
   estimates the false detections (the noise has both signs, the sensor's pulses one).
5. Sub-sample timing: the correlation with the continuous template is evaluated on a grid of
   sub-sample shifts about each maximum and refined by a parabola; the onset estimate is the
   best shift. A mismatch between template and true ringing shifts every onset by the same
   amount, which cancels in the flight times.

Modules: ``signal`` (chunks, windows, running baseline, sums and samples of a pass; step 2's
pickup; steps 3 and 5's matched filter and timing; the ``Detector``: steps 1-3, window by
window); here step 4's rules, then the passes over the recording.

The rules on the candidate maxima of the matched-filter output (the threshold, the dead time, the
side-lobe veto, the pulses' polarity and the wrong-sign count of false detections) are the
first part below; the passes over a recording the second.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from scipy.signal import find_peaks

from .calibrate import calibrate_in_chunks, failure_message
from .signal import (
    HARMONIC_STRIDE,
    SIGMA_SAMPLE,
    ArraySource,
    Detector,
    NormalEquations,
    StrideSample,
    _side_lobe_envelope,
    subsample_onsets,
)


# --------------------------------------------------------------------------------------------
# The detector's rules on the candidate maxima of the matched-filter output: the threshold,
# the dead time (the larger maximum wins, ``_select_by_distance``) and the side-lobe veto
# (``_decide``); the pulses' polarity, and the maxima of the other sign away from every pulse,
# whose number estimates the false detections (``wrong_sign_count``).
# --------------------------------------------------------------------------------------------
def _select_by_distance(peaks, heights, distance):
    """scipy.signal.find_peaks' ``distance`` rule: from the highest peak down, drop the peaks
    closer than ``distance`` samples to a kept one."""
    keep = np.ones(len(peaks), dtype=bool)
    for j in np.argsort(heights)[::-1]:
        if not keep[j]:
            continue
        k = j - 1
        while k >= 0 and peaks[j] - peaks[k] < distance:
            keep[k] = False
            k -= 1
        k = j + 1
        while k < len(peaks) and peaks[k] - peaks[j] < distance:
            keep[k] = False
            k += 1
    return keep


def _decide(peaks, height, onset, amp, threshold, dead, env):
    """The detector's rules on candidate maxima (sorted by sample): the threshold, the dead
    time (the larger wins) and the side-lobe veto. Returns the mask of the kept ones."""
    keep = height >= threshold
    idx = np.flatnonzero(keep)
    sel = _select_by_distance(peaks[idx], height[idx], dead)
    idx = idx[sel]
    p, h = peaks[idx], height[idx]
    ok = np.ones(len(idx), dtype=bool)
    for i in range(len(idx)):  # drop maxima that a larger neighbour's side lobes explain
        for j in (i - 1, i + 1):
            if 0 <= j < len(idx):
                lag = abs(int(p[j]) - int(p[i]))
                if lag < len(env) and h[j] > h[i] and 2.0 * h[j] * env[lag] > h[i]:
                    ok[i] = False
    out = np.zeros(len(peaks), dtype=bool)
    out[idx[ok]] = True
    return out


def keep_pulses(found, threshold, dead, env):
    """The maxima of each sign that the rules keep (``_decide``): ``found`` maps the sign
    (1, -1) to a list of arrays (peaks, height, onset, amp) per window; returns the sign ->
    (peaks, height, onset, amp) of the kept ones."""
    kept = {}
    for sign in (1, -1):
        peaks, height, onset, amp = (np.concatenate([f[k] for f in found[sign]])
                                     for k in range(4))
        sel = _decide(peaks, height, onset, amp, threshold, dead, env)
        kept[sign] = (peaks[sel], height[sel], onset[sel], amp[sel])
    return kept


def check_polarity(pol_param):
    """``pulse_polarity`` must be 'auto', 1 or -1."""
    if pol_param not in ("auto", 1, -1, 1.0, -1.0):
        raise ValueError(f"pulse_polarity must be 'auto', 1 or -1, got {pol_param!r}")


def choose_polarity(kept, pol_param):
    """The pulses' sign: ``pulse_polarity`` or, with 'auto', the sign whose kept maxima
    (``keep_pulses``) have the larger summed height."""
    if pol_param == "auto":
        return 1 if kept[1][1].sum() >= kept[-1][1].sum() else -1
    return int(pol_param)


def wrong_sign_count(peaks, other, mask):
    """How many of the maxima ``other`` of the other sign are farther than ``mask`` samples
    from every pulse of ``peaks`` (both sorted): the false-detection estimate."""
    if len(peaks) and len(other):
        j = np.clip(np.searchsorted(peaks, other), 1, len(peaks)) if len(peaks) > 1 else \
            np.ones(len(other), int)
        near = np.minimum(np.abs(other - peaks[j - 1]),
                          np.abs(other - peaks[np.minimum(j, len(peaks) - 1)]))
        return int(np.sum(near > mask))
    return len(other)


# --------------------------------------------------------------------------------------------
# The passes over a recording: the collision times
# --------------------------------------------------------------------------------------------
def detect_collisions(t, x, nu, fs, params, *, chunk_rows=None, sigma_sample=SIGMA_SAMPLE):
    """Collision times detected in one recording held in memory.

    Parameters
    ----------
    t, x : numpy arrays
        Uniformly sampled time (s) and signal (V), as returned by ``recordings.read_recording``.
    nu, fs : float
        Drive frequency and sampling rate (Hz).
    params : mapping
        n_harmonics ('auto' or an integer), threshold_sigma, dead_time (s),
        template_frequency (Hz), template_decay (s) (None: calibrated from the recording,
        ``calibrate``), template_decays (template length in decays), baseline_periods,
        pulse_polarity ('auto', +1 or -1).
    chunk_rows, sigma_sample : int
        Processed in chunks of this many samples (default: one chunk); see
        ``detect_in_chunks``.

    Returns
    -------
    (events, info): DataFrame with time_s (onset), amplitude (V, > 0 in the pulses'
    polarity), snr; dict with sigma (V), threshold (V), the pickup's fundamental coefficients
    (a1, b1), the time origin t0 of their phase (the first sample), the pulse polarity, the
    harmonics removed, the template used and the false-detection estimate (see
    ``detect_in_chunks``).
    """
    return detect_in_chunks(ArraySource(t, x, fs, chunk_rows), nu, params,
                            sigma_sample=sigma_sample)


def detect_in_chunks(source, nu, params, *, sigma_sample=SIGMA_SAMPLE):
    """``detect_collisions`` on a recording read in chunks, in memory that does not grow with
    its length: ``source`` is a ``recordings.Recording`` (a file) or an ``ArraySource``
    (attributes n, t0, fs; ``chunks()`` -> consecutive (start, t, x)), read in four passes:

    1. the normal equations of the pickup fit, all samples (``Detector.fit_pickup``);
    2. the matched filter's noise sigma (median absolute deviation of a ``StrideSample`` of
       ``sigma_sample`` outputs: all of them in a recording of up to that many samples);
    3. the normal equations of the refit without the samples near candidate pulses (those
       whose output exceeds the threshold of pass 2 in either sign), and which they are;
    4. the noise sigma after the refit, and every local maximum of +c and of -c above half the
       threshold of pass 2 with its sub-sample onset.

    The threshold, the dead time and the side-lobe veto are then applied to the maxima of each
    sign, as ``scipy.signal.find_peaks`` applies them to the whole output. The pulses'
    polarity is ``pulse_polarity`` or, with 'auto', the sign whose detections have the larger
    summed height (a pulse's first lobe is its largest, so a pulse of one sign also gives a
    smaller maximum of the other half a ring period later). The detections of the other sign
    farther than a dead time + a template length from every kept pulse are noise (the
    sensor's pulses have one sign, the noise both): their number is the false-detection
    estimate (``n_wrong_sign``; ``false_rate`` = n_wrong_sign / max(n detected, 1)).

    Each chunk is processed with enough context on either side (the baseline's width and 2
    template lengths) that no sample near a chunk's edge sees a different filter output than
    it would in one piece. ``info['detector']`` is the ``Detector`` (for the injections).
    """
    params = _with_template(source, nu, params)
    det = Detector(source, nu, params)
    pol_param = params.get("pulse_polarity", "auto")
    check_polarity(pol_param)
    # 1. the pickup fitted to all samples
    det.fit_pickup()
    # 2. the noise sigma of the matched filter
    sigma = _filter_sigma(det, sigma_sample)
    # 3. refit the pickup without the samples near candidate pulses
    refit = _refit_pickup(det, sigma, source.n)
    # 4. the sigma of the refit, and the maxima of either sign
    sigma, found = _candidates(det, sigma, refit, sigma_sample)
    threshold = det.thr_sigma * sigma
    kept = keep_pulses(found, threshold, det.dead, _side_lobe_envelope(det.tmpl))
    polarity = choose_polarity(kept, pol_param)
    peaks, height, onset, amp = kept[polarity]
    n_wrong = wrong_sign_count(peaks, kept[-polarity][0], det.dead + det.length)
    events = pd.DataFrame({
        "time_s": det.t0 + onset / det.fs,
        "amplitude": amp,
        "snr": height / sigma,
    })
    coef = det.coef
    info = {"sigma": float(sigma), "threshold": float(threshold), "t0": det.t0,
            "pickup_a1": float(coef[1]), "pickup_b1": float(coef[2]),
            "polarity": polarity, "harmonics": list(det.harmonics),
            "n_harmonics": int(max(det.harmonics)),
            "template_frequency": det.f_t, "template_decay": det.tau_t,
            "n_wrong_sign": n_wrong, "false_rate": n_wrong / max(len(peaks), 1),
            "onset_samples": onset, "detector": det}
    return events, info


def _with_template(source, nu, params):
    """``params`` with the template's frequency and decay calibrated from the recording
    (``calibrate.calibrate_in_chunks``) where they are not set."""
    if params.get("template_frequency") is None or params.get("template_decay") is None:
        why = {}
        cal = calibrate_in_chunks(source, nu, params, report=why)
        if cal is None:
            raise ValueError(f"{failure_message(why)} (here: the parameters "
                             "template_frequency and template_decay)")
        params = {**params, "template_frequency": cal["ring_frequency"],
                  "template_decay": cal["ring_decay"]}
    return params


def _filter_sigma(det, sigma_sample):
    """Pass 2: the matched filter's noise sigma, after the pickup of pass 1."""
    sample = StrideSample(sigma_sample)
    for w0, _, _, _, c, lo, hi in det.windows():
        sample.add(w0 + lo, c[lo:hi])
    return sample.mad_sigma()


def _refit_pickup(det, sigma, n):
    """Pass 3: refit the pickup without the samples near candidate pulses (from a template
    length before an output above the threshold of ``sigma`` to a dead time + a template
    length after it: the ringing), choosing the harmonics (n_harmonics = 'auto'). Not
    refitted (False) if half the ``n`` samples or more are near pulses."""
    thr_sigma, length = det.thr_sigma, det.length
    n_coef = len(det.coef)
    full = det.auto_harmonics
    ne = NormalEquations(2 * det.h_max + 1 if full else n_coef)
    n_near, n_used, yy = 0, 0, 0.0
    for w0, y, d, _, c, lo, hi in det.windows(times=full):
        above = np.concatenate([[0], np.cumsum(np.abs(c) > thr_sigma * sigma)])
        i = np.arange(lo, hi)
        near = above[np.minimum(i + length + 1, len(c))] > \
            above[np.maximum(i - length - det.dead, 0)]
        n_near += int(near.sum())
        use = ~near
        if full:  # all the searched harmonics, on every HARMONIC_STRIDE-th sample
            use &= (w0 + i) % HARMONIC_STRIDE == 0
            dd = det.design(d[lo:hi][use], full=True)
        else:
            dd = d[lo:hi][use]
        y_used = y[lo:hi][use]
        ne.add(dd, y_used)
        yy += float(y_used @ y_used)
        n_used += int(use.sum())
    refit = n_near < 0.5 * n
    if refit:
        det.select_harmonics(ne, yy, n_used)
    return refit


def _candidates(det, sigma, refit, sigma_sample):
    """Pass 4: the sigma of the refit, and the maxima above half the threshold of pass 2 (all
    that the threshold of the refit can keep unless the refit more than halves sigma), with
    their sub-sample onsets. Returns (sigma, found: sign -> per window (peaks, height, onset,
    amp))."""
    fs, thr_sigma, length = det.fs, det.thr_sigma, det.length
    low = 0.5 * thr_sigma * sigma if refit else thr_sigma * max(sigma, 1e-12)
    for _ in range(8):
        sample, found = StrideSample(sigma_sample), {1: [], -1: []}
        for w0, _, _, r, c, lo, hi in det.windows():
            if refit:
                sample.add(w0 + lo, c[lo:hi])
            for sign in (1, -1):
                pk, _ = find_peaks(sign * c, height=low)
                pk = pk[(pk >= lo) & (pk < hi)]
                onset, amp = subsample_onsets(sign * r, pk, fs, det.f_t, det.tau_t, length)
                found[sign].append((w0 + pk, sign * c[pk], w0 + onset, amp))
        final = max(sample.mad_sigma() if refit else sigma, 1e-12)
        if thr_sigma * final >= low:
            break
        low = thr_sigma * final  # the refit more than halved sigma: again, at its threshold
    return final, found
