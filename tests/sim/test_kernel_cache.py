"""The kernels' cache directory (``_jit.kernel_cache_dir``) against edits of the package: numba
keys a cached function on its own file only, so the directory's name must change with any
module whose code or constants a kernel compiles in, and with no other."""

import shutil

import pytest

from bouncing_bead import _jit


@pytest.fixture
def package(tmp_path, monkeypatch):
    """A copy of the package that ``_jit`` looks at, and a cache base that is not the repo's."""
    copy = tmp_path / "bouncing_bead"
    shutil.copytree(_jit.PACKAGE, copy, ignore=shutil.ignore_patterns("__pycache__"))
    monkeypatch.setattr(_jit, "PACKAGE", copy)
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "cache"))
    return copy


def _after_edit(package, module):
    path = package / module
    text = path.read_text()
    path.write_text(text + "\n# an edit\n")
    try:
        return _jit.kernel_cache_dir().name
    finally:
        path.write_text(text)


@pytest.mark.parametrize("module", [
    "sim/loop.py",          # holds jitted code
    "sim/records.py",       # the codes, tolerances and record layouts every kernel compiles in
    "sim/restitution.py",   # the impact law's constants, compiled into motion.impact_eps
])
def test_an_edit_of_a_module_the_kernels_compile_in_starts_a_fresh_cache(package, module):
    assert _after_edit(package, module) != _jit.kernel_cache_dir().name


@pytest.mark.parametrize("module", ["pipeline.py", "sim/api.py", "analysis/fit.py"])
def test_an_edit_elsewhere_keeps_the_compiled_kernels(package, module):
    assert _after_edit(package, module) == _jit.kernel_cache_dir().name


def test_a_module_imported_in_parentheses_over_several_lines_counts_too(package):
    """``from .x import (\\n a,\\n)``, the form the formatter gives a long import: the module
    it names is followed like any other."""
    (package / "sim" / "extra_constants.py").write_text("EXTRA = 1.0\n")
    trig = package / "sim" / "trig.py"
    trig.write_text(trig.read_text().replace(
        "from .._jit import jit_step\n",
        "from .._jit import jit_step\nfrom .extra_constants import (\n    EXTRA,\n)\n"))
    assert "EXTRA" in trig.read_text()
    assert _after_edit(package, "sim/extra_constants.py") != _jit.kernel_cache_dir().name
