"""Force-level sampling (paper, "Robot Force Sampling").

Levels (weak, medium, strong) are normal distributions with a fixed sigma (0.6 N in the paper)
and means spread uniformly in [F_min, F_max]: level i of n has its mean at the centre of the
i-th of n equal bins. A controller first draws a level with its own odds, then |F_ref| from that
level; the draw is clipped to [F_min, F_max].
"""

from __future__ import annotations

import math

from .errors import ParameterError


class ForceLevels:
    def __init__(self, names: list[str], F_min: float, F_max: float, sigma: float):
        if not names:
            raise ParameterError("levels", "levels must name at least one level")
        if len(set(names)) != len(names):
            raise ParameterError("levels", f"levels must be distinct, got {names}")
        if not sigma >= 0:
            raise ParameterError("level_sigma", f"level_sigma must be >= 0, got {sigma}")
        if not 0 <= F_min <= F_max:
            raise ValueError(f"need 0 <= F_min <= F_max, got {F_min}, {F_max}")
        self.names = list(names)
        self.F_min = F_min
        self.F_max = F_max
        self.sigma = sigma
        width = (F_max - F_min) / len(names)
        self.means = {name: F_min + (i + 0.5) * width for i, name in enumerate(names)}

    def check_odds(self, odds: dict) -> None:
        unknown = set(odds) - set(self.names)
        if unknown:
            raise ValueError(f"odds name unknown levels {sorted(unknown)} (levels: {', '.join(self.names)})")
        for name, p in odds.items():
            if not 0.0 <= p <= 1.0:
                raise ValueError(f"odds of {name!r} must be in [0, 1], got {p}")
        total = sum(odds.values())
        if not math.isclose(total, 1.0, abs_tol=1e-9):
            raise ValueError(f"odds must sum to 1, got {total}")

    def draw_level(self, odds: dict, rng) -> str:
        u = rng.random()
        acc = 0.0
        last = None
        for name in self.names:
            p = odds.get(name, 0.0)
            if p <= 0.0:
                continue
            acc += p
            last = name
            if u < acc:
                return name
        return last  # rounding: u within 1e-9 of the total

    def sample(self, odds: dict, rng) -> tuple[str, float]:
        """Draw (level, |F_ref|) with the given odds from the seeded generator `rng`."""
        self.check_odds(odds)
        level = self.draw_level(odds, rng)
        magnitude = rng.normal(self.means[level], self.sigma)
        return level, min(max(magnitude, self.F_min), self.F_max)
