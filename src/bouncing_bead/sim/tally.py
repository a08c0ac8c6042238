"""What a run counts and averages: the tally of a window, updated in one place per event kind,
and the batches of H_b with their batch-means standard error.

The tally is a float64 array of shape (2, N_TALLY): one row for the window (WINDOW_ROW) and one
for a cycle being measured (CYCLE_ROW, ``attractors.measure_cycle``), one slot per quantity
(``records.TALLY_*``: the integral of H_b, the time in flight and stuck, the collisions, sticks,
bead-bead events and rejected renewals). The cycle's row is added to the window's whole, times
the cycles it stands for (``add_cycles``). Each update is one indexed store; the array is a
field of the window's record (``records.WINDOW``), which the loop hands on as a view. The
integral of H_b is also split into the window's batches, from which its standard error comes.
Counts are exact in a float64 below 2^53 (a run's event budget is far below that).

A new time average or count is one slot of ``records.TALLY_*`` and a line in the functions
below for each event kind it changes; ``loop.finish`` turns it into an observable.
"""

import math

from .._jit import jit, jit_step
from . import plate as plates
from .records import (
    CYCLE_ROW,
    N_TALLY,
    TALLY_COLLISIONS,
    TALLY_FLIGHT,
    TALLY_H,
    TALLY_REJECTED,
    TALLY_RENEWALS,
    TALLY_STICKS,
    TALLY_STUCK,
    WINDOW_ROW,
)


@jit_step
def accumulate(batch, t_a, s, big_h, stuck, theta_a, p, plate):
    """Add the integral of H_b over the elapsed-time interval [t_a, t_a + s], clipped to the
    averaging window [t_w, t_w + len(batch) * batch_len], into the batches it overlaps.

    In flight H_b is the constant ``big_h``; a stuck bead's H_b follows the plate phase, which
    is ``theta_a`` at t_a, and is integrated exactly. The window and the plate are the run's
    (``p``, a PARAMS record). Returns (time inside the window, integral added).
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
                d = plates.stuck_integral(plate, p.gamma, theta_a + (x - t_a), y - x)
            else:
                d = big_h * (y - x)
            batch[k] += d
            added += d
        x = y
        if x >= hi or k >= nb - 1:
            break
        k += 1
    return hi - lo, added


@jit_step
def add(tal, slot, x):
    """Add x to a slot of the window's and the cycle's rows."""
    tal[WINDOW_ROW, slot] += x
    tal[CYCLE_ROW, slot] += x


@jit_step
def flight(tal, batch, t, s, big_h, theta, p, plate):
    """A flight of length s from elapsed time t at constant H_b = big_h."""
    inside, added = accumulate(batch, t, s, big_h, False, theta, p, plate)
    add(tal, TALLY_FLIGHT, inside)
    add(tal, TALLY_H, added)


@jit_step
def on_plate(tal, batch, t, s, theta, p, plate):
    """A stay of length s on the plate from elapsed time t, phase theta."""
    inside, added = accumulate(batch, t, s, 0.0, True, theta, p, plate)
    add(tal, TALLY_STUCK, inside)
    add(tal, TALLY_H, added)


@jit_step
def collision(tal, stuck):
    """A collision in the window (``stuck``: the bead sticks after it)."""
    add(tal, TALLY_COLLISIONS, 1.0)
    if stuck:
        add(tal, TALLY_STICKS, 1.0)


@jit_step
def renewal(tal, accepted):
    """A bead-bead event in the window (a cycle being measured ends at one, ``attractors``)."""
    tal[WINDOW_ROW, TALLY_RENEWALS] += 1.0
    if not accepted:
        tal[WINDOW_ROW, TALLY_REJECTED] += 1.0


@jit_step
def add_cycles(tal, n):
    """The whole tally of n cycles (the cycle's row) added to the window's, slot by slot."""
    for i in range(N_TALLY):
        tal[WINDOW_ROW, i] += n * tal[CYCLE_ROW, i]


@jit_step
def start_cycle(tal):
    """A new cycle is measured: its row from 0."""
    for i in range(N_TALLY):
        tal[CYCLE_ROW, i] = 0.0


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


@jit_step
def count(tal, row, slot):
    """The count in a slot of a row of the tally, as an integer."""
    return int(tal[row, slot])
