"""Goal layout: where the goal sites are and whether the tray is on one."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from .errors import PlantConfigError
from .kernel import FLOATS, driver, law


@law
def on_site(x, y, gx, gy, r2):
    """Whether the point (x, y) is on the site at (gx, gy) of squared radius `r2` (NaN is on none)."""
    dx, dy = x - gx, y - gy
    return dx * dx + dy * dy <= r2


@law
def direction(gx, gy, x, y, ops):
    """The unit vector from (x, y) toward (gx, gy); (0, 0) within 1e-9 m of it (NaN stays NaN)."""
    dx, dy = gx - x, gy - y
    norm = ops.sqrt(dx * dx + dy * dy)
    near = norm < 1e-9
    return ops.ratios(dx, dy, norm, near)


@dataclass(frozen=True)
class GoalLayout:
    """Goals `distance` from the start, at `angles_deg` measured from the task frame's x axis.

    Goal i is named `g{i+1}` (the paper's g1, g2, g3). The tray is "on" a goal site when its
    centre is within `site_radius` of the goal.
    """

    distance: float = 0.5
    angles_deg: tuple[float, ...] = (-40.0, 0.0, 40.0)
    site_radius: float = 0.05
    positions: tuple[tuple[float, float], ...] = field(init=False, default=())

    def __post_init__(self):
        if self.distance <= 0:
            raise PlantConfigError(f"goals.distance must be > 0 m, got {self.distance}", "distance")
        if self.site_radius <= 0:
            raise PlantConfigError(f"goals.site_radius must be > 0 m, got {self.site_radius}", "site_radius")
        if not self.angles_deg:
            raise PlantConfigError("goals.angles_deg must list at least one goal", "angles_deg")
        object.__setattr__(self, "positions", tuple(
            (self.distance * math.cos(math.radians(a)), self.distance * math.sin(math.radians(a)))
            for a in self.angles_deg
        ))
        self._check_sites_apart()
        # Every goal site lies in the ring distance +- site_radius around the start.
        near = max(0.0, self.distance - self.site_radius)
        object.__setattr__(self, "_near2", near * near * (1 - 1e-12))
        object.__setattr__(self, "_far2", (self.distance + self.site_radius) ** 2 * (1 + 1e-12))

    def _check_sites_apart(self) -> None:
        """A site that holds the start ends every trial on it at t = 0; two sites that overlap make
        "the goal reached" depend on the order they are tested in. Neither layout is a task."""
        if self.site_radius >= self.distance:
            raise PlantConfigError(f"goals.site_radius: {self.site_radius!r} m is not less than goals.distance "
                                   f"({self.distance!r} m): the start lies on every goal site", "site_radius")
        for i, (ax, ay) in enumerate(self.positions):
            for j in range(i + 1, len(self.positions)):
                bx, by = self.positions[j]
                apart = math.hypot(ax - bx, ay - by)
                if apart <= 2 * self.site_radius:
                    key = "site_radius" if apart > 1e-9 * self.distance else "angles_deg"
                    raise PlantConfigError(
                        f"goals.{key}: the sites of g{i + 1} and g{j + 1} overlap: their centres are {apart:.6g} m "
                        f"apart, not more than two site radii ({2 * self.site_radius!r} m)", key)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(f"g{i + 1}" for i in range(len(self.angles_deg)))

    def index(self, goal) -> int:
        """Goal index from a name (`g2`) or an index; ValueError naming the layout otherwise."""
        if isinstance(goal, bool):
            raise ValueError(f"goal {goal!r} is not a goal (expected one of {', '.join(self.names)})")
        if isinstance(goal, int) and 0 <= goal < len(self.positions):
            return goal
        if isinstance(goal, str) and goal in self.names:
            return self.names.index(goal)
        raise ValueError(f"unknown goal {goal!r} (the layout has {', '.join(self.names)})")

    @driver
    def at_goal(self, x: float, y: float) -> int | None:
        """Index of the goal site the point is on, or None."""
        d2 = x * x + y * y
        if d2 < self._near2 or d2 > self._far2:  # called every period: reject the ring without goals at once
            return None
        r2 = self.site_radius * self.site_radius
        for i, (gx, gy) in enumerate(self.positions):
            on = on_site(x, y, gx, gy, r2)
            if on:
                return i
        return None

    @driver
    def direction(self, goal: int, x: float, y: float) -> tuple[float, float]:
        """Unit vector from (x, y) toward the goal; (0, 0) on the goal itself."""
        gx, gy = self.positions[goal]
        return direction.floats(gx, gy, x, y, FLOATS)
