"""Real-time force filtering: a Butterworth low-pass run sample by sample, and the hold that
brings the slower sensor stream into the 500 Hz loop.

The filter is designed by scipy (`butter(..., output="sos")`, cached) and run here as the same biquad
cascade in the transposed direct form II that `scipy.signal.sosfilt` uses, one sample at a
time: calling `sosfilt` per sample costs ~25 us, this costs ~1 us with identical output.
"""

from __future__ import annotations

import json
import os
from importlib.metadata import version
from pathlib import Path

from .errors import ParameterError

from proactive_hri.plant.kernel import driver, law


def _cache_file() -> Path:
    root = os.environ.get("PROACTIVE_CACHE") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache"), "proactive")
    return Path(root) / "filters.json"


def design_lowpass(cutoff_hz: float, sample_rate_hz: float, order: int) -> list[tuple[float, ...]]:
    """Second-order sections of a Butterworth low-pass, as plain tuples (b0, b1, b2, a0, a1, a2).

    scipy designs it. Importing `scipy.signal` costs ~0.75 s, more than a whole trial, so each
    design is kept in a small JSON cache (`$PROACTIVE_CACHE`, else ~/.cache/proactive) keyed by
    its arguments and scipy's version; the coefficients round-trip exactly.
    """
    if not sample_rate_hz > 0:
        raise ValueError(f"sample rate must be > 0 Hz, got {sample_rate_hz}")
    if not 0 < cutoff_hz < sample_rate_hz / 2:
        raise ParameterError("filter_cutoff", f"filter cutoff must be in (0, {sample_rate_hz / 2}) Hz (Nyquist), got {cutoff_hz}")
    if not (isinstance(order, int) and order >= 1):
        raise ParameterError("filter_order", f"filter order must be an integer >= 1, got {order}")
    args = (float(cutoff_hz), float(sample_rate_hz), order)
    if args in _DESIGNS:
        return _DESIGNS[args]
    _DESIGNS[args] = sos = _design(*args)
    return sos


_DESIGNS: dict = {}  # this process's designs


def _design(cutoff_hz: float, sample_rate_hz: float, order: int) -> list[tuple[float, ...]]:
    key = f"butter-low {float(cutoff_hz)!r} Hz {float(sample_rate_hz)!r} Hz order {order} scipy {version('scipy')}"
    path = _cache_file()
    try:
        cache = json.loads(path.read_text())
    except (OSError, ValueError):
        cache = {}
    if key in cache:
        return [tuple(float(c) for c in section) for section in cache[key]]
    from scipy import signal  # noqa: PLC0415 (see the docstring)

    sos = [tuple(float(c) for c in section)
           for section in signal.butter(order, cutoff_hz, btype="low", fs=sample_rate_hz, output="sos")]
    cache[key] = sos
    try:  # a read-only home only loses the speed-up
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f"{path.name}.{os.getpid()}.tmp")
        tmp.write_text(json.dumps(cache))
        os.replace(tmp, path)
    except OSError:
        pass
    return sos


@law
def section(x, z0, z1, b0, b1, b2, a1, a2):
    """One biquad section (a0 = 1) in transposed direct form II, as `sosfilt` runs it, on a reading
    `x` with the section's state (z0, z1): (its output, the new z0, z1)."""
    out = b0 * x + z0
    return out, b1 * x - a1 * out + z1, b2 * x - a2 * out


class WrenchFilter:
    """Filters the three channels of a planar wrench; holds the newest output between readings.

    The loop calls `update(t, wrench)` every period; a reading is filtered only when its time
    stamp is new, so a 200 Hz sensor is filtered at 200 Hz and held (zero-order) at 500 Hz.
    Each channel runs the cascade of `section`s; the three channels share one pass over them.
    """

    def __init__(self, sos: list[tuple[float, ...]]):
        # sosfilt normalises by a0; butter already returns a0 = 1, normalise anyway.
        self.sections = [
            (b0 / a0, b1 / a0, b2 / a0, a1 / a0, a2 / a0) for b0, b1, b2, a0, a1, a2 in sos
        ]
        self._state = [[0.0] * 6 for _ in sos]  # per section: z0, z1 of F_x, then F_y, then T_z
        self._cascade = tuple(zip(self.sections, self._state))  # paired once, not per reading
        self._last_t = None
        self.value = (0.0, 0.0, 0.0)

    def restore(self, state, last_t: float | None, value) -> None:
        """Take a filter state from elsewhere (the lock-step engine's): per section, z0 and z1 of
        F_x, F_y and T_z as `_state` holds them; the time and value of the last reading."""
        for z, section_state in zip(self._state, state):
            z[:] = section_state
        self._last_t = last_t
        self.value = tuple(value)

    @driver
    def update(self, t: float, wrench) -> tuple[float, float, float]:
        if t != self._last_t:
            self._last_t = t
            x, y, r = wrench
            for (b0, b1, b2, a1, a2), z in self._cascade:
                x, z[0], z[1] = section(x, z[0], z[1], b0, b1, b2, a1, a2)
                y, z[2], z[3] = section(y, z[2], z[3], b0, b1, b2, a1, a2)
                r, z[4], z[5] = section(r, z[4], z[5], b0, b1, b2, a1, a2)
            self.value = (x, y, r)
        return self.value
