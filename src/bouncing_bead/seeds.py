"""Seeds that derive from the parameter point, never from job order or time."""

import numpy as np

SCALE = 10**6
"""Parameters are rounded to 1e-6 before hashing, so 1.15 and 1.1500000000000001 (an arange
artefact) give the same seed."""


def point_seed(eps, gamma, nu_c, replicate, base=0):
    """64-bit seed of ensemble member ``replicate`` at the point (eps, gamma, nu_c).

    numpy's SeedSequence hashes the integers (base, round(1e6 eps), round(1e6 gamma),
    round(1e6 nu_c), replicate) into a well-mixed seed; ``base`` is the config's global seed.
    """
    if replicate < 0 or base < 0:
        raise ValueError(f"replicate and base must be >= 0, got {replicate!r}, {base!r}")
    key = [int(base)] + [int(round(float(x) * SCALE)) for x in (eps, gamma, nu_c)]
    if min(key) < 0:
        raise ValueError(f"eps, gamma and nu_c must be >= 0 to derive a seed, got {key[1:]}")
    ss = np.random.SeedSequence(key + [int(replicate)])
    return int(ss.generate_state(1, dtype=np.uint64)[0])


# Random streams derived from one seed, by id: a stream is SeedSequence([seed, id]), so that two
# uses of the same seed never share draws.
INITIAL_STATE_STREAM = 1
"""The initial plate phase and height of a run (``initial_state``)."""
RAMP_WAIT_STREAM = 2
"""The kernel's stream (regularised release) while a ramp setting runs unrecorded."""
RAMP_RECORD_STREAM = 3
"""The kernel's stream while a ramp setting is recorded."""
BIFURCATION_STREAM = 4
"""The kernel's stream while a bifurcation run's last impacts are recorded (``bifurcation``)."""


def substream_seed(seed, stream):
    """64-bit seed of stream ``stream`` (one of the *_STREAM ids above) of ``seed``."""
    ss = np.random.SeedSequence([int(seed), int(stream)])
    return int(ss.generate_state(1, dtype=np.uint64)[0])
