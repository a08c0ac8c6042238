"""The kernels' cache directory (``_jit.kernel_cache_dir``) against edits of the package: numba
keys a cached function on its own file only, so the directory's name must change with any
module whose code or constants a kernel compiles in, and with no other; and the list it is
made from (``_jit.KERNEL_MODULES``) must hold every such module of the package."""

import ast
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


@pytest.mark.parametrize("module", list(_jit.KERNEL_MODULES))
def test_an_edit_of_a_module_the_kernels_compile_in_starts_a_fresh_cache(package, module):
    assert _after_edit(package, module) != _jit.kernel_cache_dir().name


@pytest.mark.parametrize("module", ["pipeline/jobs.py", "sim/api.py", "analysis/fit.py",
                                    "sim/plate_motion.py"])
def test_an_edit_elsewhere_keeps_the_compiled_kernels(package, module):
    assert _after_edit(package, module) == _jit.kernel_cache_dir().name


def _package_imports(path):
    """The package's modules that the module at ``path`` imports (relative imports, read with
    ``ast``: ``from .x import a``, ``from . import x``), as paths under the package."""
    out = set()
    rel = path.relative_to(_jit.PACKAGE)
    for node in ast.walk(ast.parse(path.read_text())):
        if not isinstance(node, ast.ImportFrom) or not node.level:
            continue
        base = rel.parent
        for _ in range(node.level - 1):
            base = base.parent
        names = [node.module] if node.module else [a.name for a in node.names]
        for name in names:
            target = base.joinpath(*name.split("."))
            for candidate in (target.with_suffix(".py"), target / "__init__.py"):
                if (_jit.PACKAGE / candidate).is_file():
                    out.add(candidate.as_posix())
    return out


def test_the_list_holds_every_module_the_kernels_are_compiled_from():
    """Every module that imports the jit decorators holds compiled code; every module of the
    package that one of those imports (at module level or in a function) may hand it
    constants, records or functions to compile. The closure of that relation is the list:
    a module missing from it would leave a stale cache after its edit, and a module on it
    that is not in the closure would throw away the cache for nothing."""
    files = sorted(_jit.PACKAGE.rglob("*.py"))
    jitted = {p.relative_to(_jit.PACKAGE).as_posix() for p in files
              if p.name != "_jit.py" and "_jit" in {
                  getattr(n, "module", None) for n in ast.walk(ast.parse(p.read_text()))
                  if isinstance(n, ast.ImportFrom)}}
    closure = {"_jit.py"} | jitted
    todo = sorted(jitted)
    for _ in range(len(files)):  # each step adds at least one file, or the closure is complete
        if not todo:
            break
        for found in _package_imports(_jit.PACKAGE / todo.pop()) - closure:
            closure.add(found)
            todo.append(found)
    assert sorted(closure) == sorted(_jit.KERNEL_MODULES)
