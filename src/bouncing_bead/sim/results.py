"""What a run returns: its state, its result, and the labels of the kernel's codes."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import records

ATTRACTORS = {
    records.ATTRACTOR_CHAOTIC: "chaotic",
    records.ATTRACTOR_PERIODIC: "periodic",
    records.ATTRACTOR_STUCK: "stuck",
    records.ATTRACTOR_STICKING_CYCLE: "sticking_cycle",
    records.ATTRACTOR_NO_COLLISION: "no_collision",
}
STATUSES = {
    records.STATUS_OK: "ok",
    records.STATUS_EVENT_BUDGET: "event_budget",
    records.STATUS_ROOT_BUDGET: "root_budget",
    records.STATUS_INTERRUPTED: "interrupted",
    records.STATUS_LAW_RANGE: "law_range",
}
EVENTS = {
    records.KIND_COLLISION: "collision",
    records.KIND_STICK: "stick",
    records.KIND_RELEASE: "release",
    records.KIND_RENEWAL: "renewal",
}


@dataclass(frozen=True)
class State:
    """Dimensionless state of the bead: plate phase t + phi in [0, 2 pi), height h and velocity
    v (units A and A omega), whether it is stuck on the plate, and the elapsed time (1/omega)
    since the start of the run that produced it (informative only: a run restarts its clock)."""

    phase: float
    h: float
    v: float
    stuck: bool = False
    time: float = 0.0

    def energy_at(self, gamma: float) -> float:
        """H_b = Gamma v^2 / 2 + h."""
        return 0.5 * gamma * self.v**2 + self.h


@dataclass(frozen=True)
class SimulationResult:
    """Observables of one run (see ``simulate``).

    The inputs are fields; the observables are the fields of ``records.OBSERVABLES`` (codes
    decoded to labels), read as attributes (``r.mean_H``) or all at once from ``observables``.
    """

    gamma: float
    eps: float
    nu_c: float
    seed: int
    n_periods: int
    n_transient: int
    cutoff: float
    release_noise: float
    eps_noise: float
    extrapolate_cycles: bool
    target_rel_se: float | None
    max_periods: int | None
    plate_harmonics: str
    restitution: str
    restitution_b: float
    gamma_peak: float
    observables: dict
    initial_state: State
    final_state: State
    events: object = None

    def __repr__(self):
        o = self.observables
        how = f"release_noise={self.release_noise:g}"
        if self.eps_noise:
            how += f", eps_noise={self.eps_noise:g}"
        if self.target_rel_se is not None:
            how += f", target_rel_se={self.target_rel_se:g}, max_periods={self.max_periods}"
        attractor = o["attractor"]
        if attractor == "periodic":
            attractor += f" (period {o['period']:g})"
        elif attractor == "sticking_cycle":
            attractor += f" ({o['cycle_events']} events, {o['cycle_periods']:.6g} periods)"
        return (f"SimulationResult(gamma={self.gamma:g}, eps={self.eps:g}, nu_c={self.nu_c:g}, "
                f"seed={self.seed}: mean_H={o['mean_H']:.6g} +- {o['sem_H']:.2g} A over "
                f"{o['periods_averaged']:.6g} periods, {attractor}, status {o['status']}; "
                f"{how}, cutoff={self.cutoff:g})")

    def __getattr__(self, name):
        # only called for names that are not fields: the observables
        try:
            return self.__dict__["observables"][name]
        except KeyError:
            raise AttributeError(f"SimulationResult has no attribute {name!r}") from None

    def __dir__(self):
        return sorted(set(super().__dir__()) | set(self.observables))


LABELS = {"attractor": ATTRACTORS, "status": STATUSES}
"""Observables stored as codes in the kernels, and their labels."""

TABLE_FIELDS = [f for f in records.OBSERVABLES.names if f not in records.INTERNAL_FIELDS]
"""The observables that become columns of the tables of runs, in order."""


def decode(out):
    """The observables of an array of OBSERVABLES records as a dict of numpy columns (codes
    turned into labels, internal fields left out)."""
    cols = {}
    for name in TABLE_FIELDS:
        col = out[name]
        if name in LABELS:
            col = np.array([LABELS[name][int(k)] for k in col], dtype=object).astype(str)
        cols[name] = col.copy()
    return cols
