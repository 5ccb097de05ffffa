"""The few operations whose float and array forms differ: every law takes them from here.

Each law of the loop, the tray and the simulated human is one function over plain numbers. It
runs on one trial's floats (the scalar loop, the UR's real-time path, `verify`) and on arrays over
the trial axis (the lock-step engine), with the same bits per element, because + - * / and sqrt
are exactly rounded either way and everything else a law needs comes from one of the two
namespaces below, given by its driver as `ops`:

- `FLOATS`: Python's own conditional expressions, `math.sqrt`, libm's cos and sin;
- `ARRAYS`: numpy, elementwise, with the floats' semantics kept where numpy's differ (NaN in
  `min`/`max`, division by zero, libm's trig bits: plant/trig.py decides when numpy may be used).

Callers of the array forms run under `np.errstate(all="ignore")`: NaN and division by zero
propagate as IEEE says, which the float forms avoid by never dividing by a zero they test for.
"""

from __future__ import annotations

import math

import numpy as np

from . import trig


class FLOATS:
    """One trial's numbers."""

    @staticmethod
    def clip(v, low, high):
        """`v` within [low, high] (NaN stays NaN)."""
        return high if v > high else (low if v < low else v)

    @staticmethod
    def where(condition, a, b):
        return a if condition else b

    @staticmethod
    def div_or_zero(a, b, zero):
        """a / b, or 0.0 where `zero` (a divisor near 0 the law tests for)."""
        return 0.0 if zero else a / b

    @staticmethod
    def positive(v):
        """Python's `max(0.0, v)`: 0.0 unless v > 0 (NaN included)."""
        return v if v > 0.0 else 0.0

    @staticmethod
    def smaller(a, b):
        """Python's `min(a, b)`: b if b < a, else a (NaN included)."""
        return b if b < a else a

    @staticmethod
    def larger(a, b):
        """Python's `max(a, b)`: b if b > a, else a (NaN included)."""
        return b if b > a else a

    @staticmethod
    def invert(condition):
        return not condition

    sqrt = staticmethod(math.sqrt)
    isfinite = staticmethod(math.isfinite)
    sin = staticmethod(math.sin)

    @staticmethod
    def cos_sin(angle):
        return math.cos(angle), math.sin(angle)


class ARRAYS:
    """Arrays over the trial axis (the same bits per element as FLOATS)."""

    @staticmethod
    def clip(v, low, high):
        return np.minimum(np.maximum(v, low), high)

    @staticmethod
    def where(condition, a, b):
        return np.where(condition, a, b)

    @staticmethod
    def div_or_zero(a, b, zero):
        q = a / b
        if np.count_nonzero(zero):
            np.copyto(q, 0.0, where=zero)
        return q

    @staticmethod
    def positive(v):
        out = np.array(v, dtype=float)
        np.putmask(out, ~(out > 0.0), 0.0)
        return out

    @staticmethod
    def smaller(a, b):
        return np.where(b < a, b, a)

    @staticmethod
    def larger(a, b):
        return np.where(b > a, b, a)

    invert = staticmethod(np.invert)

    sqrt = staticmethod(np.sqrt)
    isfinite = staticmethod(np.isfinite)
    sin = staticmethod(trig.sin)
    cos_sin = staticmethod(trig.cos_sin)
