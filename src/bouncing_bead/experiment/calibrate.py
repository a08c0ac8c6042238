"""The sensor's ringing calibrated from the recording itself: the frequency and decay time of
the damped sine a exp(-u / tau) sin(2 pi f u) that the detector's matched filter uses
(``detect``), for a user who does not know them.

Method (``calibrate_in_chunks``, one pickup fit and one pass over the recording, in chunks):

1. the baseline and the pickup are removed as the detector removes them (``signal.Detector``);
2. the largest excursions of |residual| at least a dead time apart are collected (the
   ``N_CANDIDATES`` largest), with a snippet of the residual about each: from a quarter dead
   time before the excursion to a dead time after it (the ringing must have decayed within the
   dead time, as the detector assumes);
3. the *isolated* ones (no other candidate above a fifth of their height within a dead time +
   the snippet), at least ``MIN_SNR`` times the residual's noise (MAD), the ``N_FIT``
   strongest, each made positive at its largest excursion, are averaged; the average is
   fitted with the damped sine (least squares, started from its spectral peak and the decay
   of its envelope);
4. from there, all of them are fitted at once with one frequency and decay and their own
   onsets and amplitudes (``fit_pulses``): the noise averages over the pulses, so weak pulses
   calibrate too. The standard errors come from the fit; if the frequency is not known to
   1 % or the decay to 10 %, or fewer than ``MIN_PULSES`` pulses qualify, the recording is
   not calibrated (None); ``analyse`` then uses the other recordings' calibration or the
   config's values.

The onset convention of the fitted model is the template's (the ringing starts at sin(0)),
so the fitted values are the template that best matches the pulses; a sensor whose ringing
starts at another phase shifts every onset by the same amount, which cancels in the flight
times.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import least_squares
from scipy.signal import find_peaks
from scipy.sparse import csr_matrix

from .signal import Detector, StrideSample, ring_template

N_CANDIDATES = 200
N_FIT = 32
MIN_PULSES = 3
MIN_SNR = 5.0
"""A pulse is fitted if its largest excursion is at least this many noise sigmas."""


def _guess(snippet, fs, pre):
    """Start values (t0 in samples of the snippet, a, f, tau) of the damped-sine fit."""
    n = len(snippet)
    spec = np.abs(np.fft.rfft(snippet * np.hanning(n), 8 * n))
    freqs = np.fft.rfftfreq(8 * n, 1.0 / fs)
    spec[freqs < 2.0 * fs / n] = 0.0  # not the offset of a short window
    f0 = float(freqs[int(np.argmax(spec))])
    env = np.abs(snippet[pre:])
    pk, _ = find_peaks(env)
    pk = pk[env[pk] > 0.05 * env.max()] if len(pk) else pk
    tau0 = n / fs / 4.0
    if len(pk) >= 3:
        slope = np.polyfit(pk / fs, np.log(env[pk]), 1)[0]
        if slope < 0:
            tau0 = -1.0 / slope
    t0 = pre - 0.25 * fs / max(f0, 1.0)
    a0 = snippet[pre] * math.exp(0.25 / max(f0, 1.0) / tau0)
    return t0, a0, f0, tau0


def fit_damped_sine(snippet, fs, pre):
    """Least-squares fit of a exp(-(i - t0)/(fs tau)) sin(2 pi f (i - t0)/fs), i >= t0, to the
    ``snippet`` (its excursion at index ``pre``). Returns (f, tau, a, t0, r2), r2 the fraction
    of the snippet's variance explained; None if the fit fails."""
    y = np.asarray(snippet, dtype=float)
    i = np.arange(len(y), dtype=float)
    t0, a0, f0, tau0 = _guess(y, fs, pre)
    if not (f0 > 0 and math.isfinite(a0) and a0 != 0):
        return None

    def model(p):
        u = (i - p[0]) / fs
        return np.where(u >= 0, p[1] * np.exp(-np.abs(u) / p[3]) * np.sin(2 * math.pi * p[2] * u),
                        0.0)

    lo = [pre - 0.75 * fs / f0 - 2, -np.inf, 0.5 * f0, 0.5 / fs]
    hi = [pre + 1.0, np.inf, min(1.5 * f0, 0.5 * fs), 10.0 * len(y) / fs]
    x0 = np.clip([t0, a0, f0, tau0], np.array(lo) + 1e-9, np.array(hi) - 1e-9)
    try:
        res = least_squares(lambda p: model(p) - y, x0, bounds=(lo, hi),
                            x_scale=[1.0, abs(a0), f0, tau0], max_nfev=200)
    except (ValueError, np.linalg.LinAlgError):
        return None
    ss = float(np.sum((y - y.mean()) ** 2))
    r2 = 1.0 - float(np.sum(res.fun**2)) / ss if ss > 0 else 0.0
    t0, a, f, tau = res.x
    return float(f), float(tau), float(a), float(t0), r2


def _like_the_others(snip, rows, sign, fs, pre, fitted):
    """Mask of the snippets ``snip[rows] * sign`` whose own damped-sine fit
    (``fit_damped_sine``) has a frequency within 20 % and a decay within a factor 3 of the
    median of all the fits: an electrical glitch or burst, stronger than the pulses, is no
    ringing of the sensor's (issue 17). All True when fewer than ``MIN_PULSES`` fits succeed.
    ``fitted``: a dict of the fits done so far, by row and sign (the second selection of
    ``calibrate_in_chunks`` holds most of the first's snippets with their sign: the same
    numbers in, the same fit out), to which the new ones are added."""
    fits = []
    for k, s in zip(rows, sign, strict=True):
        key = (int(k), float(s), bool(np.signbit(s)))
        if key not in fitted:
            fitted[key] = fit_damped_sine(snip[k] * s, fs, pre)
        fits.append(fitted[key])
    ok = np.array([f is not None for f in fits])
    if ok.sum() < MIN_PULSES:
        return np.ones(len(rows), bool)
    f = np.array([x[0] if x else np.nan for x in fits])
    tau = np.array([x[1] if x else np.nan for x in fits])
    fm, tm = np.nanmedian(f), np.nanmedian(tau)
    return ok & (np.abs(f / fm - 1.0) < 0.2) & (np.abs(np.log(tau / tm)) < math.log(3.0))


def calibrate_in_chunks(source, nu, params, exclude=None, report=None):
    """The ringing's frequency and decay from the strongest isolated pulses of a recording
    (``source``: a ``recordings.Recording`` or a ``signal.ArraySource``; ``params``: the
    detect section: n_harmonics, dead_time, baseline_periods, threshold_sigma, ...).

    Returns a dict (ring_frequency (Hz), ring_decay (s), their standard errors, n_pulses
    fitted, polarity: the sign of most pulses' largest excursion; ``fit_pulses``) or None
    when fewer than ``MIN_PULSES`` pulses qualify or the fit does not determine the ringing
    (a bead at rest, too weak pulses). ``exclude``: sorted sample indices (the converter's
    rails, ``screen.find_rails``) that no fitted snippet may hold: clipped pulses do not calibrate.
    ``report``: a dict that, when no calibration comes out, receives why (``failure_message``
    words it): the test that failed and the counts behind it."""
    fs = float(source.fs)
    # a provisional template (it only sets the detector's padding): a ringing of a tenth of
    # the dead time
    dead_s = float(params["dead_time"])
    det = Detector(source, nu, {**params, "template_frequency": min(10.0 / dead_s, 0.4 * fs),
                                "template_decay": 0.1 * dead_s})
    det.fit_pickup()
    dead = det.dead
    pre, post = dead // 4 + 2, dead
    sample = StrideSample()
    cand_pos, cand_h, cand_snip = np.empty(0, int), np.empty(0), np.empty((0, pre + post))
    for w0, _, _, r, _, lo, hi in det.windows(with_filter=False):
        sample.add(w0 + lo, r[lo:hi])
        a = np.abs(r)
        pk, _ = find_peaks(a, distance=dead)
        pk = pk[(pk >= lo) & (pk < hi) & (pk >= pre) & (pk + post <= len(r))]
        if not len(pk):
            continue
        top = pk[np.argsort(a[pk])[::-1][:N_CANDIDATES]]
        snips = r[top[:, None] + np.arange(-pre, post)[None, :]]
        cand_pos = np.concatenate([cand_pos, w0 + top])
        cand_h = np.concatenate([cand_h, a[top]])
        cand_snip = np.concatenate([cand_snip, snips])
        order = np.argsort(cand_h)[::-1][:N_CANDIDATES]
        cand_pos, cand_h, cand_snip = cand_pos[order], cand_h[order], cand_snip[order]
    noise = sample.mad_sigma()
    order = np.argsort(cand_pos)
    pos, h, snip = cand_pos[order], cand_h[order], cand_snip[order]
    isolated = np.ones(len(pos), bool)
    reach = dead + pre + post
    for k in range(len(pos)):
        near = np.abs(pos - pos[k]) <= reach
        near[k] = False
        isolated[k] = not np.any(h[near] > 0.2 * h[k])
    if exclude is not None and len(exclude):
        a = np.searchsorted(exclude, pos - pre)
        isolated &= np.searchsorted(exclude, pos + post) == a
    strong = h >= MIN_SNR * max(noise, 1e-300)
    good = np.flatnonzero(isolated & strong)
    good = good[np.argsort(h[good])[::-1][:N_FIT]]
    if len(good) < MIN_PULSES:
        return _failed(report, "isolated", pos, h, snip, strong, isolated, reach, fs, pre,
                       dead_s, exclude)
    sign = np.sign(snip[good, pre])
    fitted = {}
    like = _like_the_others(snip, good, sign, fs, pre, fitted)
    n_isolated = len(good)
    good, sign = good[like], sign[like]
    if len(good) < MIN_PULSES:
        return _failed(report, "alike", pos, h, snip, strong, isolated, reach, fs, pre,
                       dead_s, exclude, n_alike=len(good), n_tried=n_isolated)
    first = fit_pulses(snip[good] * sign[:, None], fs, pre,
                       polarity=int(np.sign(sign.sum()) or 1))
    if first is None:
        return _failed(report, "fit", pos, h, snip, strong, isolated, reach, fs, pre,
                       dead_s, exclude, n_tried=len(good))
    # again with the pulses that the first calibration's matched filter finds strongest: the
    # largest excursions favour pulses whose noise raised their first lobe, which shortens
    # the fitted decay when the pulses are weak
    ok = np.flatnonzero(isolated & (h >= MIN_SNR * max(noise, 1e-300)))
    ring = ring_template((np.arange(pre + post) - pre + 1.0) / fs, first["ring_frequency"],
                         first["ring_decay"])
    mf = np.abs(snip[ok] @ ring)
    best = ok[np.argsort(mf)[::-1][:N_FIT]]
    sign = np.sign(snip[best] @ ring)
    like = _like_the_others(snip, best, sign, fs, pre, fitted)
    best, sign = best[like], sign[like]
    if len(best) < MIN_PULSES:
        return first
    again = fit_pulses(snip[best] * sign[:, None], fs, pre,
                       polarity=int(np.sign(sign.sum()) or 1))
    return again or first


def _failed(report, test, pos, h, snip, strong, isolated, reach, fs, pre, dead_s, exclude,
            **more):
    """Fill ``report`` (if given) with why the calibration failed at ``test`` ('isolated':
    fewer than MIN_PULSES strong isolated pulses; 'alike': they do not ring alike; 'fit': the
    joint fit does not determine the ringing), and return None. The strong pulses are counted
    as the strong excursions with no stronger one within the isolation reach (a pulse's own
    ringing, a dead time later, is not another pulse); their ringing is measured where it can
    be: the median decay of damped-sine fits of the strongest of them."""
    if report is None:
        return None
    heads = np.flatnonzero(strong)
    heads = heads[[not np.any(h[(np.abs(pos - pos[k]) <= reach) & strong] > h[k])
                   for k in heads]]
    decay = math.nan
    top = heads[np.argsort(h[heads])[::-1][:8]]
    fits = [fit_damped_sine(snip[k] * np.sign(snip[k, pre]), fs, pre) for k in top]
    fits = [f for f in fits if f is not None and f[4] > 0.5 and f[1] > 0]
    if len(fits) >= min(MIN_PULSES, len(top)) and fits:
        decay = float(np.median([f[1] for f in fits]))
    n_rails = 0
    if exclude is not None and len(exclude):
        n_rails = int(np.sum(np.searchsorted(exclude, pos[strong] + snip.shape[1] - pre)
                             != np.searchsorted(exclude, pos[strong] - pre)))
    report.update({"test": test, "n_strong": int(strong.sum()), "n_pulses": len(heads),
                   "n_isolated": int(np.sum(strong & isolated)), "dead_time": dead_s,
                   "ring_decay": decay, "n_on_rails": n_rails, "min_pulses": MIN_PULSES,
                   "min_snr": MIN_SNR, **more})
    return None


def _round_up(x):
    """``x`` rounded up to one significant digit (0.00193 -> 0.002)."""
    e = math.floor(math.log10(x))
    return math.ceil(x / 10**e - 1e-9) * 10**e


def failure_message(report):
    """Why a recording could not be calibrated (``report`` of ``calibrate_in_chunks``) and what
    to try, in a few sentences; the generic reason if ``report`` says nothing."""
    if not report or "test" not in report:
        return (f"the sensor's ringing cannot be calibrated (fewer than {MIN_PULSES} strong "
                "isolated pulses); set experiment.detect.template_frequency (Hz) and "
                "template_decay (s)")
    r = report
    head = "the sensor's ringing cannot be calibrated from this recording: "
    give = ("give the ringing instead: experiment.detect.template_frequency (Hz) and "
            "template_decay (s), or --detect template_frequency=HZ --detect template_decay=S")
    decay = r["ring_decay"]
    # isolated: no other excursion above a fifth of the pulse's height within about two dead
    # times, so a pulse rings out within one when it falls to a fifth in less
    length = decay * math.log(5.0) if math.isfinite(decay) else math.nan
    rings = (f" Their ringing has a decay time of {1e3 * decay:.2g} ms: it falls to a fifth "
             f"in {1e3 * length:.2g} ms." if math.isfinite(decay) else "")
    if r["test"] == "isolated" and r["n_pulses"] < r["min_pulses"]:
        return (head + f"it has {r['n_pulses']} strong pulse(s) (excursions of at least "
                f"{r['min_snr']:g} noise sigmas), fewer than the {r['min_pulses']} needed: a "
                "bead at rest, or pulses too weak to calibrate on. The workflow then takes the "
                "calibration of the other recordings; alone, " + give)
    if r["test"] == "isolated":
        n_iso = "none is" if r["n_isolated"] == 0 else (
            f"{r['n_isolated']} {'is' if r['n_isolated'] == 1 else 'are'}")
        text = (head + f"of its {r['n_pulses']} strong pulses, {n_iso} isolated at dead_time "
                f"= {r['dead_time']:g} s ({r['min_pulses']} needed; a pulse is isolated when "
                "no other excursion reaches a fifth of its height within about two dead "
                "times).")
        if r.get("n_on_rails"):
            text += f" {r['n_on_rails']} strong excursions touch the converter's rails."
        text += rings
        if length > 0.8 * r["dead_time"]:
            advice = _round_up(1.5 * length)
            return (text + f" That is longer than the dead time of {1e3 * r['dead_time']:g} "
                    "ms. Try a dead time longer than the ringing and shorter than the "
                    f"shortest flight: --detect dead_time={advice:g} (in the config, "
                    f"experiment.detect.dead_time: {advice:g}); or " + give)
        return (text + " The pulses come closer together than they ring out (a chattering "
                "bead?): try a stretch where the bead bounces higher, or a longer dead time "
                "(--detect dead_time=S, experiment.detect.dead_time); or " + give)
    if r["test"] == "alike":
        return (head + f"of its {r['n_tried']} strong isolated excursions only {r['n_alike']} "
                "ring alike (the others' frequency or decay differs: electrical glitches or "
                f"bursts?), fewer than the {r['min_pulses']} needed; " + give)
    return (head + f"the joint fit of its {r['n_tried']} strong isolated pulses does not "
            "determine the ringing (its frequency to 1 %, its decay to 10 %)." + rings
            + " Longer recordings give more pulses; or " + give)


def fit_pulses(snippets, fs, pre, polarity=1):
    """The joint least-squares fit of ``snippets`` (rows, each with its largest excursion,
    made positive, at index ``pre``) by damped sines of one frequency and decay, each with
    its own onset and amplitude: the noise of each snippet averages out over all of them.
    Started from the fit of their average (``fit_damped_sine``). Returns the calibration
    dict, or None if the frequency is not determined to 1 % or the decay to 10 % (standard
    errors from the fit's Jacobian)."""
    y = np.asarray(snippets, dtype=float)
    m, n = y.shape
    start = fit_damped_sine(y.mean(axis=0), fs, pre)
    if start is None:
        return None
    f0, tau0, a0, t00, _ = start
    i = np.arange(n, dtype=float)

    def resid(p):
        f, tau, t0, a = p[0], p[1], p[2:2 + m], p[2 + m:]
        u = (i[None, :] - t0[:, None]) / fs
        mod = np.where(u >= 0, a[:, None] * np.exp(-np.abs(u) / tau)
                       * np.sin(2 * math.pi * f * u), 0.0)
        return (mod - y).ravel()

    scale = np.max(np.abs(y), axis=1) / max(np.max(np.abs(y.mean(axis=0))), 1e-300)
    x0 = np.concatenate([[f0, tau0], np.full(m, t00), a0 * scale])
    lo = np.concatenate([[0.5 * f0, 0.5 / fs], np.full(m, t00 - 0.5 * fs / f0),
                         np.full(m, -np.inf)])
    hi = np.concatenate([[min(1.5 * f0, 0.5 * fs), 10.0 * n / fs],
                         np.full(m, t00 + 0.5 * fs / f0), np.full(m, np.inf)])
    inner = 1e-9 * (np.abs(x0) + 1e-300)
    x0 = np.minimum(np.maximum(x0, lo + inner), hi - inner)
    try:
        res = least_squares(resid, x0, bounds=(lo, hi), max_nfev=400,
                            jac_sparsity=_pulses_sparsity(m, n),
                            x_scale=np.concatenate([[f0, tau0], np.ones(m),
                                                    np.abs(x0[2 + m:]) + 1e-300]))
    except (ValueError, np.linalg.LinAlgError):
        return None
    dof = max(res.fun.size - res.x.size, 1)
    s2 = float(res.fun @ res.fun) / dof
    jac = res.jac.toarray() if hasattr(res.jac, "toarray") else res.jac
    try:
        cov = s2 * np.linalg.inv(jac.T @ jac)
    except np.linalg.LinAlgError:
        return None
    f, tau = float(res.x[0]), float(res.x[1])
    se_f, se_tau = math.sqrt(max(cov[0, 0], 0.0)), math.sqrt(max(cov[1, 1], 0.0))
    if not (se_f < 0.01 * f and se_tau < 0.1 * tau):
        return None
    return {"ring_frequency": f, "ring_decay": tau, "ring_frequency_se": se_f,
            "ring_decay_se": se_tau, "n_pulses": m, "polarity": polarity}


def _pulses_sparsity(m, n):
    """The Jacobian's sparsity of ``fit_pulses`` (m snippets of n samples): every residual
    depends on the frequency and the decay, those of snippet k on its onset and amplitude
    (columns 2 + k and 2 + m + k). CSR: least_squares reads its columns at every Jacobian
    (``scipy.sparse.find``, whose entries come out in row-major order whatever the format)."""
    block = np.arange(m * n) // n
    cols = np.stack([np.zeros(m * n, int), np.ones(m * n, int), 2 + block, 2 + m + block],
                    axis=1).ravel()
    rows = np.repeat(np.arange(m * n), 4)
    return csr_matrix((np.ones(len(rows), dtype=int), (rows, cols)), shape=(m * n, 2 + 2 * m))
