"""Event-driven simulation of a single bead bouncing on a vibrating plate.

Reference reproduction of J.-C. Geminard and C. Laroche, Phys. Rev. E 68, 031305 (2003).
The public API is the simulator's (``bouncing_bead.sim``) and ``point_seed``.
"""

from importlib.metadata import PackageNotFoundError, version

from . import sim as _sim
from .seeds import point_seed

try:
    __version__ = version("bouncing-bead")
except PackageNotFoundError:  # pragma: no cover - running from a source tree
    __version__ = "0+unknown"

__all__ = [*_sim.__all__, "point_seed"]


def __getattr__(name):
    """The simulator's API (``sim.__all__``), imported from ``sim`` when first used: importing
    the package, or one of its modules, does not import numba."""
    if name in _sim.__all__:
        value = getattr(_sim, name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted({*globals(), *__all__})
