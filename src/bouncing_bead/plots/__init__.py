"""The figures of the workflow: one registry naming each figure, the module and function that
draw it (a function of tables that returns a matplotlib Figure) and the set of tables it needs.

The workflow reads it (workflow/rules/common.smk, figures.smk): the simulation figures
(inputs 'free' or 'collisions') are drawn one per job by ``plots.paper.draw``; the experiment's
(inputs 'experiment') together by ``plots.experiment.make_figures``. Importing this module
imports no plotting library.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass

# The tables of each input set: the keyword arguments the drawing functions take.
INPUTS = {
    # the fit of the nu_c = 0 sweep alone (fit_free rule) and its runs
    "free": ("points", "constants", "lines", "runs"),
    # the fit of both sweeps (fit rule), with nu_c* per eps
    "collisions": ("points", "constants", "lines", "per_eps"),
    # the experiment's tables, the constants of the fit rule, the ground truth (synthetic only)
    # and the recordings the detection figure reads
    "experiment": ("events", "energy", "constants", "truth", "recordings", "injections"),
    # the convergence study of the regularised release and the deterministic release beside it
    "cycles": ("convergence", "deterministic"),
    # the tests of the paper's nu_c > 0 statements (claims rule) and the nu_c -> oo limit
    "claims": ("b_nu_c", "comparison", "plateau", "limit", "constants_limit"),
    # the runs of every sweep (the atlas reads the free sweep's attractor labels)
    "atlas": ("simulations",),
    # the bifurcation runs' last impacts (rule bifurcation)
    "bifurcation": ("bifurcation",),
    # the statistics at impact per point (rule impact_statistics), the nu_c -> oo limit's
    # (rule renewal_limit) and nu_c* per eps (fit rule)
    "impacts": ("impacts", "limit", "per_eps"),
}
SIMULATION_INPUTS = ("free", "collisions", "cycles", "claims", "atlas", "bifurcation",
                     "impacts")


@dataclass(frozen=True)
class Figure:
    """``results/figures/{name}.png|pdf``, drawn by ``bouncing_bead.plots.{module}.{function}``
    from the tables of ``INPUTS[inputs]``; ``paper``: the paper's figure it reproduces (None:
    a supporting figure)."""

    name: str
    module: str
    function: str
    inputs: str
    paper: str | None = None

    def drawing_function(self):
        return getattr(importlib.import_module(f"{__name__}.{self.module}"), self.function)


FIGURES = {f.name: f for f in (
    Figure("fig1", "paper", "fig1", "free", paper="Fig. 1"),
    Figure("fig4", "paper", "fig4", "collisions", paper="Fig. 4"),
    Figure("fig5", "paper", "fig5", "collisions", paper="Fig. 5"),
    Figure("gamma_s_nu_c", "paper", "gamma_s_nu_c", "collisions"),
    Figure("nu_c_star", "paper", "nu_c_star", "collisions"),
    Figure("gamma_s_eps", "paper", "gamma_s_eps", "free"),
    Figure("convergence", "cycles", "convergence", "cycles"),
    Figure("deterministic", "cycles", "deterministic", "cycles"),
    Figure("b_nu_c", "claims", "b_nu_c", "claims"),
    Figure("renewal_limit", "claims", "renewal_limit", "claims"),
    Figure("atlas", "attractors", "atlas", "atlas"),
    Figure("bifurcation", "attractors", "bifurcation", "bifurcation"),
    Figure("impact_pdfs", "impacts", "impact_pdfs", "impacts"),
    Figure("velocity_correlation", "impacts", "velocity_correlation", "impacts"),
    Figure("phase_memory", "impacts", "phase_memory", "impacts"),
    Figure("fig2", "experiment", "fig2", "experiment", paper="Fig. 2"),
    Figure("fig3", "experiment", "fig3", "experiment", paper="Fig. 3"),
    Figure("experiment_detection", "experiment", "detection_figure", "experiment"),
    Figure("experiment_efficiency", "screening", "efficiency_figure", "experiment"),
    Figure("experiment_worst_flights", "screening", "worst_flights_figure", "experiment"),
)}


def figure_params(config):
    """What the simulation figures are drawn with (their ``params``): the config's ``figures``
    block, and its ``impacts`` block (the schema's defaults for the keys a config leaves out,
    as the workflow's validation fills them)."""
    from .. import defaults

    return dict(config["figures"], impacts={**defaults.block("impacts"),
                                            **config.get("impacts", {})})


def names(inputs=tuple(INPUTS), paper_only=False):
    """Names of the registered figures whose input set is in ``inputs`` (in registry order),
    only those that reproduce a figure of the paper if ``paper_only``."""
    return [f.name for f in FIGURES.values()
            if f.inputs in inputs and (f.paper is not None or not paper_only)]


def style():
    """The house style of every figure (``bouncing_bead.mplstyle``), as a context: draw a
    figure of your own inside ``with bouncing_bead.plots.style():`` to match the package's.
    (Imports matplotlib when called, not when this module is imported.)"""
    from ._common import style as _style

    return _style()
