"""The paper's discrete admittance law, per axis (x, y, yaw), with speed and acceleration saturation.

    M xdd[k] + B xd[k] = F_act[k] + F_R[k],   xd[k] = xd[k-1] + dT xdd[k]
    =>  xdd[k] = (M + dT B)^-1 (F_act + F_R - B xd[k-1])

The output is the twist commanded to the robot's grip.
"""

from __future__ import annotations

from dataclasses import dataclass

from proactive_hri.plant.kernel import FLOATS, driver, law

from .errors import ParameterError

AXES = ("x", "y", "yaw")


@dataclass(frozen=True)
class AdmittanceGains:
    M: tuple[float, float, float]  # kg, kg, kg m^2
    B: tuple[float, float, float]  # N s/m, N s/m, N m s/rad
    v_max: tuple[float, float, float]  # m/s, m/s, rad/s
    a_max: tuple[float, float, float]  # m/s^2, m/s^2, rad/s^2

    def __post_init__(self):
        for name in ("M", "B", "v_max", "a_max"):
            values = getattr(self, name)
            if len(values) != 3:
                raise ParameterError(name, f"{name} needs one value per axis {AXES}")
            for axis, v in zip(AXES, values):
                if not v > 0:
                    raise ParameterError(name, f"{name}.{axis} must be > 0, got {v}")

    @classmethod
    def from_parameters(cls, p: dict) -> "AdmittanceGains":
        """From a behaviour's resolved parameters: per-axis mappings `M`, `B`, `v_max`, `a_max`."""
        return cls(*(tuple(float(p[name][axis]) for axis in AXES) for name in ("M", "B", "v_max", "a_max")))


@law
def admit(v, f, B, inv, a_max, v_max, dt, ops):
    """One axis, one period: the velocity after `v` under the total force `f` (F_act + F_R), its
    acceleration and then itself saturated; `inv` = 1 / (M + dT B)."""
    acc = (f - B * v) * inv
    low = -a_max
    acc = ops.clip(acc, low, a_max)
    v = v + dt * acc
    low = -v_max
    return ops.clip(v, low, v_max)


@law
def toward(previous, target, a_max, dt, ops):
    """From the `previous` command toward `target`, no faster than a_max: the abort ramp scales the
    twist down, and a scale falling under a moving tray must not add to a_max."""
    step = a_max * dt
    low = -step
    change = target - previous
    return previous + ops.clip(change, low, step)


class Admittance:
    def __init__(self, gains: AdmittanceGains, dt: float):
        if not dt > 0:
            raise ValueError(f"admittance period must be > 0, got {dt}")
        self.gains = gains
        self.dt = dt
        # Per axis (x, y, yaw): B, 1 / (M + dT B), a_max, v_max (the lock-step engine reads them too).
        inv = (1.0 / (m + dt * b) for m, b in zip(gains.M, gains.B))
        self.axes = tuple(zip(gains.B, inv, gains.a_max, gains.v_max))
        self.velocity = (0.0, 0.0, 0.0)

    def reset(self) -> None:
        self.velocity = (0.0, 0.0, 0.0)

    @driver
    def step(self, fx: float, fy: float, tz: float) -> tuple[float, float, float]:
        """Advance one period under the total wrench (F_act + F_R); return the saturated twist."""
        # The three axes written out: this runs every 500 Hz period (a loop over them costs more).
        (bx, ix, ax, mx), (by, iy, ay, my), (bz, iz, az, mz) = self.axes
        vx, vy, wz = self.velocity
        dt = self.dt
        vx = admit.floats(vx, fx, bx, ix, ax, mx, dt, FLOATS)
        vy = admit.floats(vy, fy, by, iy, ay, my, dt, FLOATS)
        wz = admit.floats(wz, tz, bz, iz, az, mz, dt, FLOATS)
        self.velocity = twist = (vx, vy, wz)
        return twist

    def toward(self, previous: tuple, target: tuple) -> tuple[float, float, float]:
        """From the `previous` command toward `target`, no faster than a_max per axis: the abort
        ramp scales the twist down, and a scale falling under a moving tray must not add to a_max."""
        return tuple(toward.floats(p, g, a, self.dt, FLOATS) for (_, _, a, _), p, g in zip(self.axes, previous, target))
