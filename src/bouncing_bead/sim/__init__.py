"""The simulator: jitted event-driven kernels (``model``), the public API with input checks
(``simulate``), and the exact periodic orbits of the bouncing map (``orbits``)."""

from .orbits import energy_k, gamma_k, mean_height_k, orbit_state, stability_bound
from .simulate import (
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
    "request_stop",
    "simulate",
    "simulate_columns",
    "simulate_many",
    "stability_bound",
    "trajectory",
]
