"""cos and sin of many angles at once, with libm's bits.

The scalar loop takes `math.cos` and `math.sin` (libm) of each angle; the lock-step engine must
get the same bits for every trial. numpy's float64 cos and sin call libm element by element on
the builds we know, at a fifth of the cost of calling `math.cos` from Python per element. A numpy
build that takes SIMD code of its own instead would differ from libm in the last bit on a share
of angles, so the first use checks numpy against libm on a fixed set of angles and takes numpy
only where every one agrees; libm one angle at a time otherwise.

An infinite angle gives NaN either way (`math.cos` raises `ValueError` on it instead; numpy warns,
unless the caller ignores invalid values, as the engine does).
"""

from __future__ import annotations

import math
from functools import cache

import numpy as np


@cache
def _probe() -> np.ndarray:
    """Angles to compare on: a dense grid over the yaws a tray can take, wide random ones, edges
    (made once: cos and sin are both checked on them)."""
    rng = np.random.default_rng(20260101)
    edges = [0.0, -0.0, 5e-324, -5e-324, 1e-300, 1e-8, math.pi / 4, math.pi / 2, math.pi, 2 * math.pi,
             1e5, 1e10, 1e22, 1e300, -1e300]
    return np.concatenate([np.linspace(-8.0, 8.0, 16001), rng.uniform(-1e3, 1e3, 8000), edges])


def agrees(vector, scalar) -> bool:
    """Whether the array function `vector` gives the bits of `scalar` on every probe angle."""
    angles = _probe()
    values = angles.tolist()
    return bool(np.array_equal(vector(angles), np.fromiter(map(scalar, values), float, len(values))))


@cache
def numpy_is_libm() -> bool:
    """Whether numpy's float64 cos and sin give libm's bits here (checked once per process)."""
    return agrees(np.cos, math.cos) and agrees(np.sin, math.sin)


def _libm(scalar, values: list) -> np.ndarray:
    try:
        return np.fromiter(map(scalar, values), float, len(values))
    except ValueError:  # an infinite angle: NaN, as numpy gives it
        return np.array([scalar(v) if not math.isinf(v) else math.nan for v in values], dtype=float)


def cos_sin(angles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """cos and sin of every angle, with libm's bits."""
    if numpy_is_libm():
        return np.cos(angles), np.sin(angles)
    values = angles.tolist()
    return _libm(math.cos, values), _libm(math.sin, values)


def sin(angles: np.ndarray) -> np.ndarray:
    """sin of every angle, with libm's bits."""
    if numpy_is_libm():
        return np.sin(angles)
    return _libm(math.sin, angles.tolist())
