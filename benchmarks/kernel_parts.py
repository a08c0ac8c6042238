"""Where a collision's and a renewal's time goes inside the kernel (used by bench_simulate.py).

* ``contact_steps``: the contact-search steps per plate collision, counted by replaying the
  flights of a recorded trajectory through the kernel's own search (``sinusoid.contact`` from
  the start ``sinusoid.flight_start`` gives), event by event: the same inputs the run's loop
  gave it, so the same steps.
* ``renewal_parts``: the cost of each part of a bead-bead renewal as ``loop.glide`` makes it
  (the exponential draw of the next event, the draw of phase and velocity with its rejection
  test, the test that the flight cannot reach the plate's crest before the next event), each
  part timed in a loop of its own over the states the renewal process itself produces, and the
  contact search of the same flight, which that test spares; the rest of a renewal's measured
  cost is the loop's own bookkeeping (clock, tally, records).
"""

import math
import time

import numpy as np

import bouncing_bead as bb
from bouncing_bead._jit import jit
from bouncing_bead.sim import records
from bouncing_bead.sim.plate import SINUSOID
from bouncing_bead.sim.renewal import renew
from bouncing_bead.sim.rng import rng_init, rng_uniform
from bouncing_bead.sim.sinusoid import contact, flight_start

RENEWAL_STAGES = ("next event drawn", "phase and velocity drawn (renew)",
                  "the flight cannot reach the crest (glide's test)",
                  "its contact search (skipped where the test holds)")


@jit
def _replay(p, phase, v_after, kind, t):
    """Contact-search steps of every flight of a recorded run that ends in a collision or a
    stick: (flights, steps)."""
    n = phase.shape[0]
    flights = 0
    steps = 0
    for i in range(n - 1):
        if kind[i + 1] == records.KIND_RELEASE or kind[i] == records.KIND_STICK:
            continue  # no flight ends in a release; a stick leaves the bead on the plate
        th = phase[i]
        z = math.cos(th)
        vp = -math.sin(th)
        v = v_after[i]
        s0 = flight_start(SINUSOID, p.gamma, z, v, th, z, vp)
        found = contact(SINUSOID, p.gamma, z, v, th, s0, (t[i + 1] - t[i]) * 2.0 + 1.0, z, vp,
                        0)
        if found.found == records.SEARCH_FOUND:
            flights += 1
            steps += found.steps + 1  # the evaluation that finds the root counts
    return flights, steps


def contact_steps(gamma, eps, n_collisions=200_000, seed=1):
    """(collisions replayed, contact-search evaluations per collision) at (gamma, eps),
    nu_c = 0, the regularised release, after a transient of 1000 collisions."""
    ev = bb.trajectory(gamma, eps, h0=2.0, v0=0.0, phase0=0.3, n_collisions=n_collisions + 1000,
                       seed=seed)
    ev = ev.iloc[1000:]
    kind = ev["event"].map({"collision": records.KIND_COLLISION, "stick": records.KIND_STICK,
                            "release": records.KIND_RELEASE}).to_numpy(np.int64)
    p = np.zeros(1, dtype=records.PARAMS)
    p[0]["gamma"] = gamma
    flights, steps = _replay(p[0], ev["phase"].to_numpy(), ev["v_after"].to_numpy(), kind,
                             ev["time"].to_numpy())
    return flights, steps / max(flights, 1)


@jit
def _renewals(p, big_h, n, stage, seed):
    """n renewals at energy big_h doing the parts up to ``stage`` (0: the next event's draw;
    1: + renew; 2: + the test ``loop.glide`` makes of the flight up to the next event, that it
    cannot reach the plate's crest; 3: + the contact search of that flight, which glide skips
    where the test passes). Returns a checksum so that nothing is optimised away."""
    rng = np.zeros(4, dtype=np.uint64)
    rng_init(seed, rng)
    rate = p.nu_c / records.TWO_PI
    r = math.sqrt(2.0 * (big_h - 1.0) / p.gamma) if big_h > 1.0 else math.nan
    theta, h, v = 0.0, big_h - 1.0, 0.0
    acc = 0.0
    for _ in range(n):
        horizon = -math.log(1.0 - rng_uniform(rng)) / rate
        acc += horizon
        if stage >= 1:
            theta, h, v, ok = renew(SINUSOID, big_h, p.gamma, theta, h, v, rng)
            acc += h
        if stage >= 2 and h > 1.0 and p.gamma * (v + r) > horizon:
            acc += 1.0
        if stage >= 3:
            acc += contact(SINUSOID, p.gamma, h, v, theta, 0.0, horizon, math.nan, math.nan,
                           0).s
    return acc


def renewal_parts(gamma, eps, nu_c, n=2_000_000):
    """{part: ns per renewal} at (gamma, eps, nu_c), big_h the run's mean H_b, and the
    renewal's whole cost in the run (ns per event), best of 3. The bookkeeping is that cost
    less the first three parts (the contact search is what the kernel does not do)."""
    run = bb.simulate(gamma, eps, nu_c=nu_c, n_periods=max(int(n / nu_c), 10), n_transient=0,
                      seed=1)
    big_h = float(run.mean_H)
    p = np.zeros(1, dtype=records.PARAMS)
    p[0]["gamma"], p[0]["nu_c"] = gamma, nu_c
    cum = []
    for stage in range(len(RENEWAL_STAGES)):
        _renewals(p[0], big_h, 10, stage, 1)
        best = math.inf
        for _ in range(3):
            t0 = time.perf_counter()
            _renewals(p[0], big_h, n, stage, 1)
            best = min(best, time.perf_counter() - t0)
        cum.append(1e9 * best / n)
    parts = dict(zip(RENEWAL_STAGES, np.diff([0.0] + cum), strict=True))
    best = math.inf
    for _ in range(3):
        t0 = time.perf_counter()
        r = bb.simulate(gamma, eps, nu_c=nu_c, n_periods=max(int(n / nu_c), 10), n_transient=0,
                        seed=1)
        best = min(best, time.perf_counter() - t0)
    total = 1e9 * best / (r.n_bead_events + r.n_collisions)
    parts["the loop's bookkeeping (the rest)"] = total - cum[2]
    return big_h, total, parts
