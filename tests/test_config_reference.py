"""config/README.md is generated from the config schemas (tools/config_reference.py): the
committed page must be the generated one, and it must describe every key."""

import importlib.util

import pytest
import yaml

from tests.support import ROOT

_spec = importlib.util.spec_from_file_location("config_reference",
                                               ROOT / "tools" / "config_reference.py")
config_reference = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(config_reference)


def test_the_committed_config_reference_is_the_generated_one():
    committed = (ROOT / "config" / "README.md").read_text()
    assert committed == config_reference.render(), (
        "config/README.md differs from the schemas: run `uv run python tools/config_reference.py`")


def test_every_key_of_both_schemas_is_listed_with_a_description():
    page = config_reference.render()
    config = yaml.safe_load((ROOT / "workflow/schemas/config.schema.yaml").read_text())
    experiment = yaml.safe_load((ROOT / "workflow/schemas/experiment.schema.yaml").read_text())
    entries = (config_reference.rows(config, config)
               + config_reference.rows(experiment, experiment, "experiment."))
    keys = [k for k, *_ in entries]
    assert "experiment.sensor.ring_frequency" in keys and "sweeps.free.n_seeds" in keys
    assert "sensitivity[].name" in keys and "simulation.plate_harmonics[].k" in keys
    undescribed = [k for k, _, _, desc in entries if not desc.strip()]
    assert undescribed == []
    for key in keys:
        assert f"| `{key}` |" in page
    # every key of the shipped configs is documented
    def paths(d, prefix=""):
        for k, v in d.items():
            yield prefix + k
            if isinstance(v, dict) and not (prefix == "" and k == "sweeps"):
                yield from paths(v, f"{prefix}{k}.")
    shipped = yaml.safe_load((ROOT / "config/config.yaml").read_text())
    missing = [p for p in paths(shipped) if p not in keys and not p.startswith("sweeps.")]
    assert missing == []


def test_check_fails_on_a_stale_page_and_passes_on_the_generated_one(tmp_path, capsys):
    page = tmp_path / "README.md"
    page.write_text(config_reference.render().replace("gravity", "gravitation"))
    assert config_reference.main(["--check", "--output", str(page)]) == 1
    assert "config_reference.py" in capsys.readouterr().err
    assert config_reference.main(["--output", str(page)]) == 0
    assert config_reference.main(["--check", "--output", str(page)]) == 0


def test_a_schema_without_properties_is_a_clear_error(tmp_path):
    (tmp_path / "config.schema.yaml").write_text("type: object\n")
    (tmp_path / "experiment.schema.yaml").write_text("type: object\n")
    with pytest.raises(ValueError, match="not a schema with properties"):
        config_reference.render(tmp_path)
