"""The run's random stream: xoshiro256** seeded through splitmix64, so that a 64-bit seed fixes
the stream on every platform and in every thread (numba's own np.random state is per thread).
"""

import numpy as np

from .._jit import jit, jit_step


@jit
def rng_init(seed, state):
    """Fill the 4-word xoshiro256** ``state`` from a 64-bit ``seed`` with splitmix64."""
    x = np.uint64(seed)
    for i in range(4):
        x = x + np.uint64(0x9E3779B97F4A7C15)
        z = x
        z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
        z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
        state[i] = z ^ (z >> np.uint64(31))


@jit_step
def _rotl(x, k):
    return (x << np.uint64(k)) | (x >> np.uint64(64 - k))


@jit_step
def rng_uniform(state):
    """Next double, uniform in [0, 1), 53 random bits."""
    result = _rotl(state[1] * np.uint64(5), 7) * np.uint64(9)
    t = state[1] << np.uint64(17)
    state[2] ^= state[0]
    state[3] ^= state[1]
    state[1] ^= state[2]
    state[0] ^= state[3]
    state[2] ^= t
    state[3] = _rotl(state[3], 45)
    return float(result >> np.uint64(11)) * (1.0 / 9007199254740992.0)
