"""Event-driven simulation of a single bead bouncing on a vibrating plate.

Reference reproduction of J.-C. Geminard and C. Laroche, Phys. Rev. E 68, 031305 (2003).
The public API is the simulator's (``bouncing_bead.sim``) and ``point_seed``.
"""

from importlib.metadata import PackageNotFoundError, version

from . import sim as _sim
from .seeds import point_seed
from .sim import *  # noqa: F403 - the simulator's API, as listed in sim.__all__

try:
    __version__ = version("bouncing-bead")
except PackageNotFoundError:  # pragma: no cover - running from a source tree
    __version__ = "0+unknown"

__all__ = [*_sim.__all__, "point_seed"]
