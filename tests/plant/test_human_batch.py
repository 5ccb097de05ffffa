"""The human batch gives every simulated human the bits its own `act` gives, step by step.

Each subject is built twice from the same parameters and seed: one acts alone (`HumanPartner.act`),
its twin in a `HumanBatch` with the others. Both are driven with the same handle motion: a
point-mass tray (first-order, `B v = F_H + F_robot`, a little yaw) pushed by the lone human and by
a robot pulling toward a goal, the human's or another, hard or not at all, so the batch sees
waiting, holding, leading, escalation and its release, giving up, following, helping and walking.
"""

from __future__ import annotations

import math

import numpy as np

from proactive_hri.plant.goals import GoalLayout
from proactive_hri.plant.humans import HumanPartner, Population
from proactive_hri.plant.humans.batch import HumanBatch, batchable
from proactive_hri.plant.protocol import Pose, Twist, Wrench
from proactive_hri.config.source import load_yaml
from proactive_hri.runtime.partner_files import plain_sources  # the sources as the runtime hands a population on

from .conftest import POPULATION

LAYOUT = GoalLayout()
DT = 0.002


def _bits(a) -> bytes:
    return np.ascontiguousarray(a, dtype=float).tobytes()


def _subjects(n: int):
    population = Population(plain_sources(load_yaml(POPULATION)))
    subjects = []
    for i in range(n):
        values = population.values(i % population.size)
        if i % 5 == 0:
            values.update(swap_prob=1.0)
        if i % 7 == 0:
            values.update(indecision_prob=1.0)
        commitment = ("hard", "soft", "none")[i % 3]
        goal = None if commitment == "none" else i % 3
        robot_goal = (None, 0, 1, 2)[(i // 3) % 4]
        robot_force = (0.0, 8.0, 25.0)[(i // 12) % 3]
        offset = 0.2275 if i % 4 else -0.2275
        subjects.append((values, commitment, goal, offset, robot_goal, robot_force))
    return subjects


def _make(values, commitment, goal, offset, seed):
    from proactive_hri.plant.humans import HumanParams

    human = HumanPartner(HumanParams.from_mapping(dict(values)), commitment, goal, offset)
    human.reset(list(LAYOUT.positions), np.random.default_rng(seed))
    return human


def _state(h: HumanPartner):
    path = h.path
    return (repr(h.events), h.mode, h.push, h.adopted, h.pending, h.replans, h.given_up, h.escalating,
            h.next_look, h.arm_force, h.saturated, h.lagging, h.behind, h.aside, h.resisted_time,
            None if path is None else (path.t0, path.duration, path.x0, path.y0, path.dx, path.dy, path.wx, path.wy),
            h.perception.px, h.perception.py, list(h.perception.evidence), h.perception.quiet_time)


def test_a_batch_of_humans_pushes_as_each_alone():
    subjects = _subjects(48)
    n = len(subjects)
    alone = [_make(v, c, g, o, seed) for seed, (v, c, g, o, _, _) in enumerate(subjects)]
    twins = [_make(v, c, g, o, seed) for seed, (v, c, g, o, _, _) in enumerate(subjects)]
    assert all(batchable(h) for h in twins)
    batch = HumanBatch(twins)
    x, y, yaw = np.zeros(n), np.zeros(n), np.zeros(n)
    vx, vy, wz = np.zeros(n), np.zeros(n), np.zeros(n)
    felt = [Wrench()] * n
    B, B_yaw = 30.0, 2.5
    seen = set()
    t = 0.0
    for _ in range(int(12.0 / DT)):
        c = np.array([math.cos(a) for a in yaw.tolist()])
        s = np.array([math.sin(a) for a in yaw.tolist()])
        h = np.array([hm.handle_offset for hm in alone])
        rhx, rhy = -c * h, -s * h
        hx, hy = x + rhx, y + rhy
        hvx, hvy = vx - wz * rhy, vy + wz * rhx
        pushes = np.array([hm.act(t, Pose(hx[i], hy[i], yaw[i]), Twist(hvx[i], hvy[i], wz[i]), felt[i])
                           for i, hm in enumerate(alone)])
        together = batch.act(t, hx, hy, yaw, c, s, hvx, hvy, wz, on_error=lambda row, exc: pytest_fail(exc)).T
        assert _bits(together) == _bits(pushes), f"t = {t}"
        seen.update(hm.mode for hm in alone)
        seen.update("escalating" for hm in alone if hm.escalating)
        felt = [Wrench(-f[0], -f[1], -f[2]) for f in pushes.tolist()]
        # the tray: the human's push and the robot's, first order
        for i, (_, _, _, _, robot_goal, robot_force) in enumerate(subjects):
            rx = ry = 0.0
            if robot_goal is not None and robot_force > 0.0 and t > 0.8:
                ux, uy = LAYOUT.direction(robot_goal, x[i], y[i])
                rx, ry = robot_force * ux, robot_force * uy
            vx[i], vy[i] = (pushes[i, 0] + rx) / B, (pushes[i, 1] + ry) / B
            wz[i] = pushes[i, 2] / B_yaw + 0.02 * math.sin(3.0 * t + i)
            x[i] += vx[i] * DT
            y[i] += vy[i] * DT
            yaw[i] += wz[i] * DT
        t += DT
    assert {"wait", "hold", "lead", "follow", "help", "escalating"} <= seen
    batch.sync()
    for i, (a, b) in enumerate(zip(alone, twins)):
        assert _state(a) == _state(b), f"subject {i}"


def test_batches_only_the_model_itself():
    (values, commitment, goal, offset, _, _), = _subjects(1)
    human = _make(values, commitment, goal, offset, 0)
    assert batchable(human)

    class Other(HumanPartner):
        pass

    assert not batchable(Other(human.params, commitment, goal))
    human.act = lambda *args: None
    assert not batchable(human)


def pytest_fail(exc):
    raise AssertionError(f"a partner raised in the batch: {exc!r}")
