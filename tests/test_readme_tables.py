"""tools/readme_tables.py: a missing table is named, the Markdown it prints is well formed."""

import importlib.util
import json
from pathlib import Path

import pandas as pd

_PATH = Path(__file__).resolve().parents[1] / "tools" / "readme_tables.py"
_spec = importlib.util.spec_from_file_location("readme_tables", _PATH)
readme_tables = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(readme_tables)


def test_a_missing_table_is_named(tmp_path, capsys):
    tables = tmp_path / "tables"
    tables.mkdir()
    (tables / "provenance.json").write_text(json.dumps(
        {"git_commit": "abc", "config_hash": "0123", "bouncing_bead_version": "0.0.0",
         "config": {}}))
    assert readme_tables.main(["--results", str(tmp_path), "--page", "README.md"]) == 2
    err = capsys.readouterr().err
    assert "error" in err and str(tables / "simulations.parquet") in err


def test_no_results_directory_is_an_error_not_a_traceback(tmp_path, capsys):
    assert readme_tables.main(["--results", str(tmp_path / "none")]) == 2
    assert str(tmp_path / "none" / "tables" / "provenance.json") in capsys.readouterr().err


def test_a_cell_keeps_its_bars_escaped():
    assert readme_tables.cell("|rel. diff.| <= 4 %") == "\\|rel. diff.\\| <= 4 %"


def test_gamma_s_per_eps_groups_the_eps_near_the_papers_value():
    lines = pd.DataFrame({"eps": [0.7, 0.75, 0.88, 0.95], "gamma_s": [0.36, 0.83, 0.76, 0.87],
                          "se_gamma_s": [0.17, 0.01, 0.02, 0.01]})
    assert readme_tables.gamma_s_per_eps(lines) == (
        "Gamma_s = 0.83-0.87 at eps = 0.75, 0.95; 0.76 at 0.88; 0.36 +- 0.17 at 0.7")
