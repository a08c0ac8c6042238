"""The simulator.

The kernel, jitted, in rooms: ``loop`` (the event loop, its steps and entry points),
``plate`` (the plate's interface, with one module per plate motion: ``sinusoid``, the paper's,
in closed forms, and ``series``, a Fourier series), ``restitution`` (the impact law, also as an
input), ``renewal`` (bead-bead events), ``tally`` (what a run counts and averages),
``attractors`` (the orbit's repeats: cycles found as the run goes, and what it ended on),
``rng`` (the runs' random stream) and ``records`` (the codes, tolerances and records they
share).

Around it: ``api`` (the public API), ``checks`` (its input checks), ``runner`` (the
interrupt runner), ``results`` (what a run returns), ``plate_motion`` (the plate as an input)
and ``orbits`` (the exact period-k orbits of the bouncing map, in closed forms).
"""

import importlib

_API = {
    "SimulationBudgetError": "api",
    "SimulationInterrupted": "runner",
    "SimulationResult": "results",
    "State": "results",
    "energy_k": "orbits",
    "gamma_k": "orbits",
    "impacts": "api",
    "initial_state": "api",
    "mean_height_k": "orbits",
    "orbit_state": "orbits",
    "request_stop": "runner",
    "simulate": "api",
    "simulate_columns": "api",
    "simulate_many": "api",
    "stability_bound": "orbits",
    "trajectory": "api",
}
"""The simulator's API: each name and the module of this package that defines it. A name is
imported from its module when first used, so that importing the package (as the workflow's
planning does, for ``runner.request_stop``) does not import numba and the kernel."""

__all__ = sorted(_API)


def __getattr__(name):
    if name not in _API:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{_API[name]}", __name__), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted({*globals(), *_API})
