"""Time averages of H_b over the window, in batches, and their batch-means standard error."""

import math

from .._jit import jit, jit_step
from .motion import stuck_area


@jit_step
def accumulate(batch, t_a, s, big_h, stuck, theta_a, p, plate):
    """Add the integral of H_b over the elapsed-time interval [t_a, t_a + s], clipped to the
    averaging window [t_w, t_w + len(batch) * batch_len], into the batches it overlaps.

    In flight H_b is the constant ``big_h``; a stuck bead's H_b follows the plate phase, which
    is ``theta_a`` at t_a, and is integrated exactly. The window and the plate are the run's
    (``p``, a PARAMS record). Returns (stuck time inside the window, integral added).
    """
    t_w = p.t_window
    batch_len = p.batch_len
    nb = batch.shape[0]
    t_end = t_w + nb * batch_len
    lo = max(t_a, t_w)
    hi = min(t_a + s, t_end)
    if hi <= lo:
        return 0.0, 0.0
    k = min(int((lo - t_w) / batch_len), nb - 1)
    x = lo
    added = 0.0
    for _ in range(nb + 1):
        y = min(hi, t_w + (k + 1) * batch_len) if k < nb - 1 else hi
        if y > x:
            if stuck:
                d = stuck_area(p, plate, theta_a + (x - t_a), y - x)
            else:
                d = big_h * (y - x)
            batch[k] += d
            added += d
        x = y
        if x >= hi or k >= nb - 1:
            break
        k += 1
    return ((hi - lo) if stuck else 0.0), added


@jit
def batch_statistics(batch, window, batch_len):
    """Mean of H_b over the window and its batch-means standard error (NaN for one batch)."""
    n_batches = batch.shape[0]
    total = 0.0
    for k in range(n_batches):
        total += batch[k]
    mean = total / window
    var = 0.0
    for k in range(n_batches):
        d = batch[k] / batch_len - mean
        var += d * d
    sem = math.sqrt(var / (n_batches - 1) / n_batches) if n_batches > 1 else math.nan
    return mean, sem
