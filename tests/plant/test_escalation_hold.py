"""The escalation law and the hold phase, against a partner that resists or moves the tray."""

from __future__ import annotations

import math

import numpy as np
import pytest

from proactive_hri.plant.goals import GoalLayout
from proactive_hri.plant.humans import HumanParams, HumanPartner
from proactive_hri.plant.protocol import Pose, Twist, Wrench

LAYOUT = GoalLayout()
DT = 0.002
L = 0.2275


def toward(goal: int, force: float) -> tuple[float, float]:
    """`force` N pointing from the start at `goal`."""
    gx, gy = LAYOUT.positions[goal]
    d = math.hypot(gx, gy)
    return force * gx / d, force * gy / d


ELSEWHERE = toward(2, 60.0)  # a partner pulling hard toward g3 (the humans below head for g1 or g2)


def held_still(human, seconds, resist=ELSEWHERE):
    """The tray held where it is by a partner that pulls with `resist` N and does not let it move
    (felt by the hand as the tray not moving while the partner pulls): yields (t, push, |hand
    force|) every step."""
    human.reset(list(LAYOUT.positions), np.random.default_rng(0))
    t = 0.0
    last = Wrench()
    while t < seconds:
        f = human.act(t, Pose(-L, 0.0, 0.0), Twist(), Wrench(-last.fx + resist[0], -last.fy + resist[1], -last.tz))
        last = f
        t += DT
        yield t, human.push, math.hypot(f.fx, f.fy)


def test_a_resisted_hard_human_escalates_at_its_rate_up_to_its_ceiling(params):
    human = HumanPartner(params, "hard", 0)
    samples = list(held_still(human, 12.0))
    (t_escalate,) = [t for t, name, _ in human.events if name == "escalate"]
    look = 1.0 / params.perception_rate
    for t, push, force in samples:
        expected = min(params.force_limit_max, params.escalation_rate * max(0.0, t - t_escalate))
        assert push == pytest.approx(expected, abs=params.escalation_rate * 2 * look + 1e-9)  # closed form, per look
        assert force <= params.force_limit_max + 1e-9  # never past the ceiling
    assert samples[-1][2] == pytest.approx(params.force_limit_max, rel=1e-6)  # the actual push reached it


def test_the_push_is_let_go_over_its_release_time_once_no_longer_resisted(params):
    """Held by a partner pulling toward g3 for 3 s, then the tray is let go along the human's plan:
    within a few reaction times (and the perception's settling) the resistance is over, and the
    push is let go over release_time."""
    human = HumanPartner(params, "hard", 1)
    human.reset(list(LAYOUT.positions), np.random.default_rng(0))
    t, x, last = 0.0, 0.0, Wrench()
    released, peak = None, 0.0
    while t < 12.0:
        vx, resist = 0.0, ELSEWHERE
        if released is not None:
            resist = (0.0, 0.0)
            if human.path is not None:
                tx, _, tvx, _ = human.path.at(t)
                x, vx = tx - L, tvx  # the tray goes exactly where the hand aims: nothing resists
        f = human.act(t, Pose(x, 0.0, 0.0), Twist(vx, 0.0, 0.0), Wrench(-last.fx + resist[0], -last.fy + resist[1], -last.tz))
        last = f
        t += DT
        if released is None and t > 3.0:
            released, peak = t, human.push
    assert peak > 0
    (stop,) = [at for at, name, _ in human.events if name == "escalate_stop"]
    assert stop - released <= 3 * params.reaction_time + 5 * params.perception_tau
    assert human.push == 0.0


def test_a_hand_held_back_with_no_one_pulling_elsewhere_re_times_its_move_instead_of_escalating(params):
    """A partner that only holds (no pull toward another goal) is not a goal conflict: the hand
    at its limit re-plans from where the tray is, and never escalates."""
    human = HumanPartner(params, "hard", 0)
    for t, push, force in held_still(human, 6.0, resist=(0.0, 0.0)):
        assert push == 0.0
        assert force <= human.limit + 1e-9
    assert "escalate" not in [name for _, name, _ in human.events]
    assert human.replans >= 1


def test_soft_gives_up_when_its_actual_push_reaches_its_patience(params):
    values = params.as_dict()
    values.update(patience_time=60.0)  # only the force can make it give up
    human = HumanPartner(HumanParams.from_mapping(values), "soft", 0)
    for t, push, force in held_still(human, 12.0):
        if human.pending is not None or human.mode == "follow":
            break
    assert any(name == "decide_give_up" for _, name, _ in human.events)
    (why,) = [d for _, name, d in human.events if name == "decide_give_up"]
    assert "past its patience" in why
    assert force <= params.patience_force + 2 * params.escalation_rate / params.perception_rate + 1e-6  # within a look or two


@pytest.mark.parametrize("commitment", ["hard", "soft", "none"])
def test_the_hold_before_moving_is_compliant(params, commitment):
    """Between the grasp and the onset the hand only drags: against a partner carrying the tray at v,
    |F_H| = follow_damping |v| exactly (no grasp force here), and nothing holds the tray in place."""
    goal = None if commitment == "none" else 2
    human = HumanPartner(params, commitment, goal)
    human.reset(list(LAYOUT.positions), np.random.default_rng(0))
    onset = params.grasp_reaction + params.onset_delay
    t, x, last = 0.0, 0.0, Wrench()
    v = 0.3  # m/s, toward g2, the partner's doing
    checked = 0
    while t < onset - 0.02:
        f = human.act(t, Pose(x - L, 0.0, 0.0), Twist(v, 0.0, 0.0), Wrench(-last.fx, -last.fy, -last.tz))
        last = f
        if human.mode == "hold":
            assert f.fx == pytest.approx(-params.follow_damping * v) and f.fy == pytest.approx(0.0)
            checked += 1
        x += v * DT
        t += DT
    assert checked > 0.8 * params.onset_delay / DT
    assert [n for _, n, _ in human.events if n in ("lead", "follow", "help")] == []  # still holding


def test_a_partner_at_the_far_end_squeezes_toward_the_other(params):
    values = params.as_dict()
    values.update(grasp_force=2.0, stretch_prob=0.0)
    p = HumanParams.from_mapping(values)
    near, far = HumanPartner(p, "none", None, L), HumanPartner(p, "none", None, -L)
    forces = []
    for human in (near, far):
        human.reset(list(LAYOUT.positions), np.random.default_rng(0))
        forces.append(human.act(1.0, Pose(0.0, 0.0, 0.0), Twist(), Wrench()).fx)
    assert forces == [pytest.approx(2.0), pytest.approx(-2.0)]
