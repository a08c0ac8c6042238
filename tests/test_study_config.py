"""A user's short config: the keys it leaves out take the schema's defaults, which for the
fit choices and the convergence study are the full reproduction's (config/config.yaml); and a
value the model cannot mean is refused with its reason (simulation.cutoff beyond a period)."""

import math

import pytest
import yaml

from bouncing_bead import pipeline
from tests.support import ROOT, edited_ci_config

SCHEMAS = ROOT / "workflow/schemas"
FULL = yaml.safe_load((ROOT / "config/config.yaml").read_text())
EXAMPLES = sorted((ROOT / "config/examples").glob("*.yaml"))


def test_there_is_an_example_study():
    assert EXAMPLES


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_an_example_study_sets_only_what_it_needs(path):
    given = yaml.safe_load(path.read_text())
    assert set(given) <= {"simulation", "sweeps", "figures", "seed"}
    config = pipeline.check_config_file(path, SCHEMAS)
    # what it leaves out is the full reproduction's choice
    for section in ("fit", "convergence"):
        assert section not in given
        assert config[section] == FULL[section]
    assert config["experiment"]["detect"]["dead_time"] == FULL["experiment"]["detect"]["dead_time"]
    assert config["simulation"]["cutoff"] == FULL["simulation"]["cutoff"]


@pytest.mark.parametrize("cutoff", [10.0, 2 * math.pi, 7])
def test_a_cutoff_of_a_plate_period_or_more_is_refused_with_the_reason(tmp_path, cutoff):
    path = edited_ci_config(tmp_path, lambda c: c["simulation"].update(cutoff=cutoff))
    with pytest.raises(ValueError) as err:
        pipeline.check_config_file(path, SCHEMAS)
    text = str(err.value)
    assert "simulation.cutoff" in text and str(path) in text
    assert "plate period" in text and "stick" in text


@pytest.mark.parametrize("cutoff", [1e-4, 1e-2, 0.99 * 2 * math.pi])
def test_a_cutoff_below_a_plate_period_passes(tmp_path, cutoff):
    path = edited_ci_config(tmp_path, lambda c: c["simulation"].update(cutoff=cutoff))
    assert pipeline.check_config_file(path, SCHEMAS)["simulation"]["cutoff"] == cutoff
