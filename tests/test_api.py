"""The package's public names: each the object its module defines, loaded when first used, in
a fresh interpreter (so that what an earlier test imported cannot hide a missing name)."""

import subprocess
import sys

import pytest

import bouncing_bead as bb

CHECK = """
import importlib, inspect, sys
import bouncing_bead as bb
from bouncing_bead import sim
assert "numba" not in sys.modules, "importing the package imported numba"
import bouncing_bead.sim.api  # the module that defines simulate, imported before the name
for name in bb.__all__:
    value = getattr(bb, name)
    assert not inspect.ismodule(value), (name, value)
    assert name == "point_seed" or value is getattr(sim, name), name
    assert name in dir(bb), name
assert bb.simulate is bouncing_bead.sim.api.simulate
from bouncing_bead.sim import simulate
assert simulate is bb.simulate
try:
    bb.no_such_name
except AttributeError as err:
    assert "no_such_name" in str(err)
else:
    raise AssertionError("bb.no_such_name did not raise")
print("ok", len(bb.__all__))
"""


def test_every_public_name_is_its_object_and_the_package_imports_no_numba():
    res = subprocess.run([sys.executable, "-c", CHECK], capture_output=True, text=True,
                         timeout=300)
    assert res.returncode == 0, res.stderr[-3000:]
    assert res.stdout.split()[0] == "ok" and int(res.stdout.split()[1]) >= 16


def test_the_model_keywords_are_one_list_checked_by_name():
    """simulate, simulate_columns (and simulate_many) and trajectory take the model's keywords
    from one list (``api.MODEL_KEYWORDS``, defaults from the schema), state them in their
    docstrings, and refuse a misspelt one naming the allowed ones."""
    from bouncing_bead import defaults
    from bouncing_bead.sim import api

    sim = defaults.simulation()
    assert api.MODEL_KEYWORDS == {"release_noise": sim["release_noise"],
                                  "eps_noise": sim["eps_noise"],
                                  "plate_harmonics": tuple(sim["plate_harmonics"]),
                                  "restitution": sim["restitution"], "nu": sim["nu"],
                                  "g": sim["g"]}
    calls = {
        "simulate": lambda **k: bb.simulate(1.5, 0.8, n_periods=10, **k),
        "simulate_columns": lambda **k: bb.simulate_columns(
            {"gamma": [1.5], "eps": [0.8], "n_periods": [10]}, **k),
        "trajectory": lambda **k: bb.trajectory(1.5, 0.8, h0=2.0, v0=0.0, phase0=0.0,
                                                n_collisions=2, **k),
    }
    for name, call in calls.items():
        with pytest.raises(TypeError, match=rf"{name}\(\).*relese_noise.*'release_noise'"):
            call(relese_noise=0.0)
        call(release_noise=0.0, eps_noise=0.0, g=9.81)  # each keyword of the list is taken
        doc = getattr(bb, name).__doc__
        assert all(f"{k} :" in doc or f"{k}, " in doc for k in api.MODEL_KEYWORDS), name
    assert "{model}" not in bb.simulate_many.__doc__
