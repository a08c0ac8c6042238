"""Input checks of the public API: each raises ValueError naming the input and what is allowed."""

import math
from collections import namedtuple
from collections.abc import Mapping

import numpy as np

from .. import defaults
from .plate_motion import PlateMotion, plate_bounds
from .records import MAX_HARMONICS, TWO_PI
from .restitution import law_parameters

SIM = defaults.simulation()


# ------------------------------------------------------------------------------------------
def _finite(name, value):
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a real number, got {value!r}") from None
    if not math.isfinite(x):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return x


def _count(name, value, minimum, maximum=None):
    try:
        whole = not isinstance(value, bool) and float(value).is_integer()
    except (TypeError, ValueError, OverflowError):
        whole = False
    if not whole:
        raise ValueError(f"{name} must be a whole number >= {minimum}, got {value!r}")
    n = int(value)
    if n < minimum:
        raise ValueError(f"{name} must be a whole number >= {minimum}, got {n}")
    if maximum is not None and n > maximum:
        raise ValueError(f"{name} must be <= {maximum:.0e}, got {n}")
    return n


MAX_PERIODS = 10**13
"""Longest run (plate periods; 5000 years at 60 Hz): its event budget must fit in 64 bits."""


def check_parameters(gamma, eps, nu_c=0.0, cutoff=SIM["cutoff"]):
    """Validate the physical parameters; return them as floats. Raises ValueError naming the
    parameter and its allowed range."""
    gamma = _finite("gamma", gamma)
    if gamma <= 0.0:
        raise ValueError(f"gamma must be > 0 (dimensionless peak acceleration), got {gamma!r}")
    eps = _finite("eps", eps)
    if not 0.0 <= eps < 1.0:
        raise ValueError(f"eps must be in [0, 1) (restitution coefficient), got {eps!r}")
    nu_c = _finite("nu_c", nu_c)
    if nu_c < 0.0:
        raise ValueError(f"nu_c must be >= 0 (bead-bead events per plate period), got {nu_c!r}")
    cutoff = _finite("cutoff", cutoff)
    if not 0.0 < cutoff < TWO_PI:
        raise ValueError(f"cutoff must be in (0, 2 pi) (the sticking cutoff, in units of "
                         f"1/omega: a flight shorter than it ends in a stick, so one of a plate "
                         f"period or more would stick every bead), got {cutoff!r}")
    return gamma, eps, nu_c, cutoff


def _seed64(seed):
    seed = _count("seed", seed, 0)
    if seed >= 2**64:
        raise ValueError(f"seed must be < 2**64, got {seed!r}")
    return seed


def check_options(release_noise=SIM["release_noise"], eps_noise=SIM["eps_noise"],
                  extrapolate_cycles=SIM["extrapolate_cycles"], target_rel_se=None,
                  max_periods=None, n_periods=None):
    """Validate the regularisation and run-length options; return (regularisation, adaptive)
    as ``_params_record`` takes them. Raises ValueError naming the option."""
    release_noise = _finite("release_noise", release_noise)
    if not 0.0 <= release_noise <= 1.0:
        raise ValueError(f"release_noise must be in [0, 1] (radians of plate phase), got "
                         f"{release_noise:g}")
    eps_noise = _finite("eps_noise", eps_noise)
    if not 0.0 <= eps_noise <= 0.1:
        raise ValueError(f"eps_noise must be in [0, 0.1], got {eps_noise:g}")
    regularisation = (release_noise, eps_noise, bool(extrapolate_cycles))
    if target_rel_se is None:
        return regularisation, None
    target = _finite("target_rel_se", target_rel_se)
    if not 0.0 < target < 1.0:
        raise ValueError(f"target_rel_se must be in (0, 1), got {target:g}")
    if max_periods is None:
        raise ValueError("max_periods is required with target_rel_se (the cap of the run length)")
    max_periods = _count("max_periods", max_periods, 1, MAX_PERIODS)
    if n_periods is not None and max_periods < n_periods:
        raise ValueError(f"max_periods must be >= n_periods = {n_periods}, got {max_periods}")
    return regularisation, (target, max_periods)


LAW_CHECK_EPS = 0.9
"""The eps at which ``check_model`` checks a law's spec (its keys, u_ref, nu and g) before any
run's eps is known: any eps a law can be anchored at serves (the viscoelastic law takes
eps in (7/12, 1]). Each run's own eps is checked with the law when its record is made
(``law_of``), with an error naming that eps."""

Model = namedtuple("Model", ["plate", "harm", "n", "bounds", "peak", "restitution", "nu", "g"])
"""A run's model, checked: the plate (``plate_motion.PlateMotion``), its series as the kernel
takes it (``harm``, rows (k, a_k, phi_k), the first ``n`` in use), its bounds
(``plate_motion.plate_bounds``) and its peak acceleration in units of Gamma (max|z''|, 1 for the
sinusoid), the impact law's spec, and the drive frequency and gravity (Hz, m/s^2)."""


def _harmonic(h):
    """(k, amplitude, phase) from a mapping {k, amplitude, phase} or a sequence of three."""
    if isinstance(h, Mapping):
        missing = sorted({"k", "amplitude", "phase"} - set(h))
        extra = sorted(set(h) - {"k", "amplitude", "phase"})
        if missing or extra:
            raise ValueError(f"plate_harmonics entry {dict(h)!r}: expected keys k, amplitude, "
                             f"phase{'; missing ' + str(missing) if missing else ''}"
                             f"{'; unknown ' + str(extra) if extra else ''}")
        return h["k"], h["amplitude"], h["phase"]
    return h


def check_model(plate_harmonics=(), restitution=None, nu=None, g=SIM["g"]):
    """Validate the plate series and the impact law; return a ``Model``. Raises ValueError
    naming the input and what is allowed."""
    if isinstance(plate_harmonics, (str, bytes)) or not isinstance(plate_harmonics,
                                                                   (list, tuple)):
        raise ValueError(f"plate_harmonics must be a list of (k, amplitude, phase), got "
                         f"{plate_harmonics!r}")
    if len(plate_harmonics) > MAX_HARMONICS:
        raise ValueError(f"plate_harmonics: at most {MAX_HARMONICS} harmonics, got "
                         f"{len(plate_harmonics)}")
    plate = PlateMotion(tuple(_harmonic(h) for h in plate_harmonics))
    rows = [h for h in plate.harmonics if h[1] > 0]  # a zero amplitude is the sinusoid's
    harm = np.zeros((MAX_HARMONICS, 3))
    if rows:
        harm[: len(rows)] = rows
    spec = {"law": "constant"} if restitution is None else dict(restitution)
    nu = None if nu is None else _finite("nu", nu)
    g = _finite("g", g)
    if g <= 0 or (nu is not None and nu <= 0):
        raise ValueError(f"nu and g must be > 0 (Hz, m/s^2), got nu={nu!r}, g={g!r}")
    law_parameters(spec, LAW_CHECK_EPS, nu, g)  # the spec's own checks
    if spec.get("law") == "viscoelastic" and nu is None:
        raise ValueError("restitution law 'viscoelastic' needs the drive frequency nu (Hz; "
                         "simulation.nu in the config): the law is stated in physical units")
    peak = plate.peak_acceleration_ratio() if rows else 1.0
    bounds = plate_bounds(harm, len(rows))
    return Model(plate, harm, len(rows), bounds, peak, spec, nu, g)


def law_of(model, eps):
    """(law code, b) of the model's impact law at a run's eps (the viscoelastic law is anchored
    there); ValueError naming eps where the law cannot be."""
    try:
        return law_parameters(model.restitution, eps, model.nu, model.g)
    except ValueError as err:
        raise ValueError(f"eps={eps!r} with restitution {model.restitution}: {err}") from None
