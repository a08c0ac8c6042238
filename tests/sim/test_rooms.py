"""The kernel's rooms keep their promises: every plate implements the whole interface with its
arguments, the loop never asks which plate it has, and the impact law's formula lives once."""

import ast
import importlib
import inspect
import re

import pytest

from bouncing_bead import _jit
from bouncing_bead.sim import loop, plate, restitution

OPERATIONS = ["state", "contact", "flight_start", "release_delay", "never_releases",
              "stuck_integral", "above"]


def test_the_interface_is_the_list_of_operations():
    declared = [name for name, obj in vars(plate).items()
                if inspect.isfunction(obj) and getattr(obj, "__wrapped__", None) is not None]
    assert sorted(declared) == sorted(OPERATIONS)


@pytest.mark.parametrize("kind", list(plate.IMPLEMENTATIONS))
def test_each_plate_implements_every_operation_with_its_arguments(kind):
    module = importlib.import_module(f"bouncing_bead.sim.{plate.IMPLEMENTATIONS[kind]}")
    for name in OPERATIONS:
        impl = getattr(module, name, None)
        assert impl is not None, f"{module.__name__} lacks {name}"
        want = inspect.signature(getattr(plate, name).__wrapped__)
        assert inspect.signature(impl.py_func) == want, (module.__name__, name)


def test_an_operation_called_from_python_says_where_to_look():
    with pytest.raises(TypeError, match="sinusoid.state"):
        plate.state(plate.SINUSOID, 0.0)


def _asks_which_plate(tree):
    """The code (not the docstrings) of a module that names a plate type, or tests a name
    ``plate`` against None or with isinstance."""
    named = {"Sinusoid", "Series", "SINUSOID", "instance_class", "IMPLEMENTATIONS"}
    for node in ast.walk(tree):
        if isinstance(node, ast.Name) and node.id in named:
            yield ast.unparse(node)
        if isinstance(node, ast.Attribute) and node.attr in named:
            yield ast.unparse(node)
        if (isinstance(node, ast.Compare) and isinstance(node.left, ast.Name)
                and node.left.id == "plate"):
            yield ast.unparse(node)
        if (isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
                and node.func.id == "isinstance" and ast.unparse(node.args[0]) == "plate"):
            yield ast.unparse(node)


def test_no_kernel_module_but_the_plates_asks_which_plate_it_has():
    plates = {"sim/plate.py", *(f"sim/{m}.py" for m in plate.IMPLEMENTATIONS.values())}
    for name in sorted(set(_jit.KERNEL_MODULES) - plates):
        tree = ast.parse((_jit.PACKAGE / name).read_text())
        assert list(_asks_which_plate(tree)) == [], name


def test_the_check_finds_a_dispatch_by_hand():
    code = "def f(p, plate):\n    if plate is None:\n        return 1\n    return SINUSOID\n"
    assert len(list(_asks_which_plate(ast.parse(code)))) == 2


def test_the_impact_law_is_written_once():
    assert loop.law_eps.py_func is restitution.impact_eps
    # the viscoelastic series 1 - x + c x^2 appears in one function of the package
    hits = [p for p in _jit.PACKAGE.rglob("*.py")
            if re.search(r"1\.0 - x \+ VISCO_C2_OVER_C1_SQ", p.read_text())]
    assert [p.name for p in hits] == ["restitution.py"]
    assert restitution.ViscoelasticRestitution(0.2)(3.0) == restitution.impact_eps(
        restitution.LAW_VISCOELASTIC, 0.2, 0.0, 1.0, 3.0)
