"""The figure registry (bouncing_bead.plots.FIGURES) that the workflow reads."""

import inspect

from bouncing_bead import plots
from tests.support import ROOT

SIMULATION = ["fig1", "fig4", "fig5", "gamma_s_nu_c", "nu_c_star", "gamma_s_eps", "convergence",
              "deterministic", "b_nu_c", "renewal_limit", "atlas", "bifurcation", "impact_pdfs",
              "velocity_correlation", "phase_memory"]
EXPERIMENT = ["fig2", "fig3", "experiment_detection", "experiment_efficiency",
              "experiment_worst_flights"]


def test_every_figure_of_the_workflow_is_registered_once():
    assert list(plots.FIGURES) == SIMULATION + EXPERIMENT
    assert plots.names(plots.SIMULATION_INPUTS) == SIMULATION
    assert plots.names(("experiment",)) == EXPERIMENT
    assert plots.names(plots.SIMULATION_INPUTS, paper_only=True) == ["fig1", "fig4", "fig5"]
    assert plots.names(paper_only=True) == ["fig1", "fig4", "fig5", "fig2", "fig3"]
    assert {n for n, f in plots.FIGURES.items() if f.inputs == "free"} == {"fig1", "gamma_s_eps"}


def test_each_entry_names_a_drawing_function_that_takes_its_input_set():
    for name, fig in plots.FIGURES.items():
        assert fig.inputs in plots.INPUTS, name
        func = fig.drawing_function()
        assert callable(func) and func.__module__ == f"bouncing_bead.plots.{fig.module}"
        if fig.inputs in plots.SIMULATION_INPUTS:
            # called by plots.paper.draw with the tables of the set and params
            required = {p.name for p in inspect.signature(func).parameters.values()
                        if p.kind is p.POSITIONAL_OR_KEYWORD and p.default is p.empty}
            assert required <= set(plots.INPUTS[fig.inputs]) | {"params"}, name


def test_the_experiment_rule_writes_the_registered_experiment_figures():
    # its outputs are spelled in workflow/rules/experiment.smk, not read from the registry
    text = (ROOT / "workflow/rules/experiment.smk").read_text()
    for name in EXPERIMENT:  # the PNG in the report, the PDF an output beside it
        assert f'"results/figures/{name}.png"' in text, name
        assert f'"results/figures/{name}.pdf"' in text, name


def test_importing_the_registry_imports_no_plotting_library():
    import subprocess
    import sys

    code = "import sys, bouncing_bead.plots; print('matplotlib' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
