"""The package's public names: each the object its module defines, loaded when first used, in
a fresh interpreter (so that what an earlier test imported cannot hide a missing name)."""

import subprocess
import sys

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
