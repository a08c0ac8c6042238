"""The package's import graph runs one way: no module imports a layer above its own, and no two
parts of the package import each other, directly or through others.

The graph is read from the source with ``ast`` (nothing is imported): every ``import`` and
``from ... import`` of every module of src/bouncing_bead, at any depth (the imports inside
functions included), relative or absolute, resolved to the module it names. A part is a
subpackage (``sim``, ``analysis`` ...) or a module at the package's top (``pipeline``,
``io`` ...; the package's own ``__init__`` is ``bouncing_bead``). The lazy loaders of the
subpackages' ``__init__`` (``importlib.import_module``) load modules of their own subpackage
only, so they add no edge between parts.
"""

import ast
from collections import defaultdict

import pytest

from tests.support import ROOT

SRC = ROOT / "src" / "bouncing_bead"
PACKAGE = "bouncing_bead"

WORKFLOW = ("pipeline", "report", "cli", "__main__")
"""The modules of the workflow and the command line: the layer above every subpackage."""

MUST_NOT_IMPORT = {
    "sim": ("analysis", "experiment", "plots", *WORKFLOW),
    "experiment": ("analysis", "plots", *WORKFLOW),
    "analysis": ("plots", *WORKFLOW),
    "plots": WORKFLOW,
}
"""The layering: each part, and the parts it must not import. The simulator stands alone; the
synthetic experiment runs it; the analyses read runs and recordings and may run both; the
figures draw what the analyses compute; the workflow's modules call all of them."""


def module_name(path, src):
    """``bouncing_bead.sim.api`` of src/bouncing_bead/sim/api.py (a package: its name)."""
    parts = list(path.relative_to(src.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def import_graph(src=SRC):
    """{module: {(module it imports, line)}} over the package's own modules."""
    files = {module_name(p, src): p for p in sorted(src.rglob("*.py"))}
    graph = defaultdict(set)
    for name, path in files.items():
        here = name if path.name == "__init__.py" else name.rpartition(".")[0]
        for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
            if isinstance(node, ast.Import):
                targets = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    parts = here.split(".")
                    base = ".".join(parts[: len(parts) - node.level + 1])
                    module = f"{base}.{node.module}" if node.module else base
                else:
                    module = node.module or ""
                # `from x import y`: the submodule x.y if there is one, else the module x
                targets = [f"{module}.{a.name}" if f"{module}.{a.name}" in files else module
                           for a in node.names]
            else:
                continue
            for target in targets:
                while target and target not in files and target.startswith(f"{PACKAGE}."):
                    target = target.rpartition(".")[0]  # `import p.m.attr`: the module p.m
                if target in files and target != name:
                    graph[name].add((target, node.lineno))
    return graph


def part(module):
    """The part of the package a module belongs to: its subpackage, or its own name."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else parts[0]


def part_edges(graph):
    """{(part, part it imports): [(module, imported module, line), ...]} between parts."""
    edges = defaultdict(list)
    for module, targets in graph.items():
        for target, line in sorted(targets):
            if part(module) != part(target):
                edges[part(module), part(target)].append((module, target, line))
    return edges


def layering_violations(graph, rules=MUST_NOT_IMPORT):
    """'module:line imports module (part must not import part)' for each import that
    ``rules`` forbids."""
    return [f"{m}:{line} imports {t} ({a} must not import {b})"
            for (a, b), found in sorted(part_edges(graph).items()) if b in rules.get(a, ())
            for m, t, line in found]


def cycles(graph):
    """The strongly connected sets of two or more parts (Tarjan), each sorted."""
    succ = defaultdict(set)
    for a, b in part_edges(graph):
        succ[a].add(b)
    index, low, stack, on_stack, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(succ[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            scc = set()
            while True:
                w = stack.pop()
                on_stack.discard(w)
                scc.add(w)
                if w == v:
                    break
            if len(scc) > 1:
                out.append(sorted(scc))

    for v in sorted(set(succ) | {b for bs in succ.values() for b in bs}):
        if v not in index:
            visit(v)
    return sorted(out)


def test_no_module_imports_a_layer_above_its_own():
    assert layering_violations(import_graph()) == []


def test_no_two_parts_of_the_package_import_each_other():
    assert cycles(import_graph()) == []


def test_the_graph_sees_imports_at_the_top_and_inside_functions():
    run = {target for target, _ in import_graph()["bouncing_bead.pipeline.run"]}
    assert "bouncing_bead.seeds" in run  # at the top: from ..seeds import point_seed
    assert "bouncing_bead.sim.api" in run  # in a function: from ..sim.api import ...
    assert set(MUST_NOT_IMPORT) <= {part(module) for module in import_graph()}


@pytest.fixture
def faulty_package(tmp_path):
    """A package with a back edge inside a function (analysis -> plots), an absolute one at the
    top (sim -> experiment) and a cycle of parts (plots -> analysis -> plots)."""
    src = tmp_path / PACKAGE
    files = {
        "__init__.py": "",
        "io.py": "",
        "sim/__init__.py": "",
        "sim/loop.py": "from bouncing_bead.experiment.generate import run_ramp\n",
        "experiment/__init__.py": "",
        "experiment/generate.py": "from ..sim import loop\n",
        "analysis/__init__.py": "",
        "analysis/fit.py": "from .. import io\n\ndef f():\n    from ..plots import draw\n",
        "plots/__init__.py": "",
        "plots/draw.py": "import bouncing_bead.analysis.fit\n",
    }
    for rel, text in files.items():
        (src / rel).parent.mkdir(parents=True, exist_ok=True)
        (src / rel).write_text(text)
    return src


def test_the_checks_find_back_edges_and_cycles(faulty_package):
    graph = import_graph(faulty_package)
    assert graph["bouncing_bead.analysis.fit"] == {("bouncing_bead.io", 1),
                                                   ("bouncing_bead.plots.draw", 4)}
    found = layering_violations(graph)
    assert len(found) == 2
    assert any(v.startswith("bouncing_bead.analysis.fit:4 imports bouncing_bead.plots.draw")
               for v in found)
    assert any(v.startswith("bouncing_bead.sim.loop:1 imports bouncing_bead.experiment")
               for v in found)
    assert cycles(graph) == [["analysis", "plots"], ["experiment", "sim"]]
