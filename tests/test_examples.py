"""The gallery (examples/): each script runs at its reduced size (--small) and writes its one
figure, a non-empty PNG, where --out says; each says in its header what it shows and how to
run it."""

import subprocess
import sys

import pytest

from tests.support import ROOT

SCRIPTS = {
    "01_trajectory.py": [],
    "02_bifurcation.py": [],
    "03_atlas.py": [],
    "04_sticking_cycle.py": [],
    "05_analyse_recording.py": [],
    "06_workflow_module.py": [],
}


def test_the_gallery_lists_every_script_with_its_header():
    found = sorted(p.name for p in (ROOT / "examples").glob("[0-9][0-9]_*.py"))
    assert found == sorted(SCRIPTS)
    readme = (ROOT / "examples/README.md").read_text()
    for name in SCRIPTS:
        head = (ROOT / "examples" / name).read_text().split('"""')[1]
        assert f"uv run python examples/{name}" in head, name
        assert name in readme, name


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(SCRIPTS))
def test_each_example_writes_its_figure(name, tmp_path):
    extra = ["--dir", str(tmp_path / "wrapper")] if name.startswith("06") else []
    res = subprocess.run([sys.executable, str(ROOT / "examples" / name), "--small", "--out",
                          str(tmp_path), *extra, *SCRIPTS[name]],
                         capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert res.returncode == 0, res.stderr[-3000:]
    png = tmp_path / (name[:-3] + ".png")
    assert png.is_file() and png.stat().st_size > 1000
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    if name.startswith("06"):
        wrapper = (tmp_path / "wrapper" / "Snakefile").read_text()
        assert "module bead:" in wrapper and "use rule * from bead" in wrapper
        assert str(ROOT / "Snakefile") in wrapper
