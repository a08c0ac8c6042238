"""The simulator: jitted event-driven kernels (``model``), the public API with input checks
(``simulate``), and the exact periodic orbits of the bouncing map (``orbits``)."""

from .orbits import energy_k, gamma_k, mean_height_k, orbit_state, stability_bound
from .simulate import (
    SimulationBudgetError,
    SimulationResult,
    State,
    initial_state,
    simulate,
    simulate_columns,
    simulate_many,
    trajectory,
)

__all__ = [
    "SimulationBudgetError",
    "SimulationResult",
    "State",
    "energy_k",
    "gamma_k",
    "initial_state",
    "mean_height_k",
    "orbit_state",
    "simulate",
    "simulate_columns",
    "simulate_many",
    "stability_bound",
    "trajectory",
]
