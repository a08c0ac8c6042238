"""The simulator.

The kernel, jitted, in parts: ``records`` (codes, tolerances and the named records it works
on), ``rng`` (the runs' random stream), ``flight`` (one flight over the sinusoid, in closed
forms), ``averages`` (time averages in batches), ``renewal`` (bead-bead events), ``steps``
and ``repeats`` (the steps of the event loop), ``attractors`` (what a run ended on) and
``loop`` (the event loop and its entry points).

Around it: ``simulate`` (the public API), ``checks`` (its input checks), ``runner`` (the
interrupt runner), ``results`` (what a run returns), and ``orbits`` (the exact period-k
orbits of the bouncing map, in closed forms).
"""

from .orbits import energy_k, gamma_k, mean_height_k, orbit_state, stability_bound
from .results import SimulationResult, State
from .runner import SimulationInterrupted, request_stop
from .simulate import (
    SimulationBudgetError,
    initial_state,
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
