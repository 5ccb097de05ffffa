"""The robot action force: a first-order approach of F_act to F_ref (paper, "Robot Action Force").

    F_act[k] = F_act[k-1] + (F_ref - F_act[k-1]) dT / T_transient

F_ref has a magnitude and a goal; its direction points from the tray to that goal. A non-zero
|F_ref| is clipped to [F_min, F_max]; a released reference (magnitude 0 or no goal) means the
robot only follows. F_act is zero while the tray is on any goal site.
"""

from __future__ import annotations

from .errors import ParameterError

from proactive_hri.plant.kernel import driver, law


@law
def approach(f, ref, gain):
    """One axis of F_act[k] from F_act[k-1] = `f` and F_ref, `gain` = dT / T_transient."""
    return f + (ref - f) * gain


class ActionForce:
    def __init__(self, T_transient: float, F_min: float, F_max: float, dt: float):
        if not T_transient > 0:
            raise ParameterError("T_transient", f"T_transient must be > 0, got {T_transient}")
        if not 0 <= F_min <= F_max:
            raise ParameterError(("F_min", "F_max"), f"need 0 <= F_min <= F_max, got F_min={F_min}, F_max={F_max}")
        if not 0 < dt <= T_transient:
            raise ParameterError("T_transient", f"the control period {dt} s must be in (0, T_transient]")
        self.T_transient = T_transient
        self.F_min = F_min
        self.F_max = F_max
        self.dt = dt
        self.gain = dt / T_transient
        self.magnitude = 0.0
        self.goal: int | None = None
        self.fx = 0.0
        self.fy = 0.0
        self.ref_x = 0.0
        self.ref_y = 0.0

    def clip(self, magnitude: float) -> float:
        """Clip a requested |F_ref| to [F_min, F_max]; zero stays zero (released)."""
        if magnitude <= 0.0:
            return 0.0
        return min(max(magnitude, self.F_min), self.F_max)

    def set_magnitude(self, magnitude: float) -> None:
        self.magnitude = self.clip(magnitude)

    def aim(self, goal: int | None) -> None:
        self.goal = goal

    def release(self) -> None:
        self.magnitude = 0.0
        self.goal = None

    @driver
    def step(self, ux: float, uy: float, on_goal: bool) -> tuple[float, float]:
        """One control period, with (ux, uy) the unit direction to the goal; return F_act."""
        if on_goal:
            self.ref_x = self.ref_y = 0.0
            self.fx = self.fy = 0.0
            return 0.0, 0.0
        m = self.magnitude if self.goal is not None else 0.0
        self.ref_x, self.ref_y = m * ux, m * uy
        fx = approach(self.fx, self.ref_x, self.gain)
        fy = approach(self.fy, self.ref_y, self.gain)
        self.fx, self.fy = fx, fy
        return fx, fy
