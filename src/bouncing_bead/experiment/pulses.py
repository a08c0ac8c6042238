"""The detector's rules on the candidate maxima of the matched-filter output: the threshold,
the dead time (the larger maximum wins, ``_select_by_distance``) and the side-lobe veto
(``_decide``); the pulses' polarity, and the maxima of the other sign away from every pulse,
whose number estimates the false detections (``wrong_sign_count``).
"""

from __future__ import annotations

import numpy as np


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
