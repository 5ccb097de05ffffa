"""The intent features: what the recogniser sees of one 250 Hz sample.

Feature definition version 1 (`FEATURE_VERSION`), for a layout of n goals (the paper's n = 3
gives 3 n + 4 = 13 features). Inputs, exactly as the loop passes them to the recogniser:

- `human_force` (F_x, F_y, T_z): the 5 Hz-filtered human wrench on the tray, task frame, N, N, N m;
- `pose` (x, y, yaw): the tray centre in the task frame, m, m, rad;
- `twist` (v_x, v_y, w_z): the tray centre's velocity, task frame, m/s, m/s, rad/s;
- `stretch` (S_x, S_y, S_z): F_str = F_H - F_R in the object (tray) frame, N, N, N m;
- goal positions (gx_i, gy_i), task frame, m, from `plant.goals.GoalLayout.positions`.

For goal i the unit goal direction from the tray centre is

    d_i = (gx_i - x, gy_i - y),   u_i = d_i / |d_i|   (u_i = (0, 0) when |d_i| < 1e-9 m)

and the feature vector, in this order, is

| index        | name        | formula                          | unit  |
|--------------|-------------|----------------------------------|-------|
| i            | `force_g{i+1}` | f_i = F_x u_ix + F_y u_iy     | N     |
| n + i        | `velocity_g{i+1}` | v_i = v_x u_ix + v_y u_iy  | m/s   |
| 2 n + i      | `power_g{i+1}` | p_i = f_i v_i                  | W     |
| 3 n          | `stretch_x` | S_x, along the tray's long axis    | N     |
| 3 n + 1      | `stretch_y` | S_y, across the tray               | N     |
| 3 n + 2      | `stretch_tz`| S_z                                | N m   |
| 3 n + 3      | `yaw_rate`  | w_z                                | rad/s |

f_i is how hard the human pushes toward goal i, v_i how fast the tray moves toward it, and p_i
the power of the goal-directed force component along the goal-directed motion (positive when
the human's push toward goal i is moving the tray toward goal i). The paper names the first
12 (goal-projected force, velocity and power, and the raw stretch force in the object frame);
the yaw rate completes its 13: a push toward a side goal at the handle turns the tray.

`features()` is the one definition; training, evaluation and the run-time recogniser all call
it (the recogniser generates code with the same arithmetic for speed, and a test checks they agree).
"""

from __future__ import annotations

from proactive_hri.plant.kernel import FLOATS, law

FEATURE_VERSION = 1

_UNITS = {"force": "N", "velocity": "m/s", "power": "W"}
_TAIL = (("stretch_x", "N"), ("stretch_y", "N"), ("stretch_tz", "N m"), ("yaw_rate", "rad/s"))


def feature_names(n_goals: int) -> list[str]:
    """Names of the features, in vector order, for a layout of `n_goals` goals."""
    return [name for name, _ in feature_spec(n_goals)]


def feature_spec(n_goals: int) -> list[tuple[str, str]]:
    """(name, unit) of every feature, in vector order."""
    if n_goals < 1:
        raise ValueError(f"need at least one goal, got {n_goals}")
    head = [(f"{kind}_g{i + 1}", unit) for kind, unit in _UNITS.items() for i in range(n_goals)]
    return head + list(_TAIL)


def n_features(n_goals: int) -> int:
    return 3 * n_goals + len(_TAIL)


@law
def goal_features(fx, fy, vx, vy, x, y, gx, gy, ops):
    """(f_i, v_i, p_i) of the goal at (gx, gy): f_i = F . u_i computed as (F . d_i) / |d_i|, all
    three 0 within 1e-9 m of the goal (a NaN norm is not < 1e-9 and stays NaN)."""
    dx, dy = gx - x, gy - y
    norm = ops.sqrt(dx * dx + dy * dy)
    near = norm < 1e-9
    force, speed = fx * dx + fy * dy, vx * dx + vy * dy
    f, v = ops.ratios(force, speed, norm, near)
    return f, v, f * v


def features(human_force, pose, twist, stretch, goals) -> list[float]:
    """The feature vector of one sample (see the module docstring for every component)."""
    fx, fy = human_force[0], human_force[1]
    x, y = pose[0], pose[1]
    vx, vy = twist[0], twist[1]
    forces, velocities, powers = zip(*(goal_features.floats(fx, fy, vx, vy, x, y, gx, gy, FLOATS) for gx, gy in goals))
    return [*forces, *velocities, *powers, stretch[0], stretch[1], stretch[2], twist[2]]
