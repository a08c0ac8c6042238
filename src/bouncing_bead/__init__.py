"""Event-driven simulation of a single bead bouncing on a vibrating plate.

Reference reproduction of J.-C. Geminard and C. Laroche, Phys. Rev. E 68, 031305 (2003).
"""

from importlib.metadata import PackageNotFoundError, version

from .seeds import point_seed
from .sim.orbits import energy_k, gamma_k, mean_height_k, orbit_state, stability_bound
from .sim.simulate import (
    SimulationBudgetError,
    SimulationInterrupted,
    SimulationResult,
    State,
    initial_state,
    request_stop,
    simulate,
    simulate_columns,
    simulate_many,
    trajectory,
)

try:
    __version__ = version("bouncing-bead")
except PackageNotFoundError:  # pragma: no cover - running from a source tree
    __version__ = "0+unknown"

__all__ = [
    "SimulationBudgetError",
    "SimulationInterrupted",
    "SimulationResult",
    "State",
    "energy_k",
    "gamma_k",
    "initial_state",
    "mean_height_k",
    "orbit_state",
    "point_seed",
    "request_stop",
    "simulate",
    "simulate_columns",
    "simulate_many",
    "stability_bound",
    "trajectory",
]
