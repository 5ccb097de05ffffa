"""The movement-planning rule: minimum-jerk plans against their closed form, Fitts-type durations,
a hand that brakes along its plan, and a plan re-timed when the move is not going as planned."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from proactive_hri.plant.goals import GoalLayout
from proactive_hri.plant.humans import HumanParams, HumanPartner, MinJerk
from proactive_hri.plant.protocol import Pose, Twist, Wrench

LAYOUT = GoalLayout()
DT = 0.002
L = 0.2275


def accel(path, t, h=1e-4):
    return tuple((b - a) / (2 * h) for a, b in zip(path.at(t - h)[2:], path.at(t + h)[2:]))


@given(st.floats(0.05, 1.0), st.floats(-1.0, 1.0), st.floats(0.5, 20.0))
@settings(max_examples=60, deadline=None)
def test_from_rest_the_speed_peaks_at_1_875_D_over_T_half_way_and_both_ends_are_at_rest(dx, dy, T):
    path = MinJerk(2.0, T, (0.1, 0.2), (0.1 + dx, 0.2 + dy))
    D = math.hypot(dx, dy)
    x, y, vx, vy = path.at(2.0 + T / 2)
    assert (x, y) == (pytest.approx(0.1 + dx / 2), pytest.approx(0.2 + dy / 2))
    assert math.hypot(vx, vy) == pytest.approx(1.875 * D / T)
    speeds = [math.hypot(*path.at(2.0 + T * k / 200)[2:]) for k in range(201)]
    assert max(speeds) == pytest.approx(1.875 * D / T)  # the half-way speed is the peak
    for end in (2.0 + 1e-3 * T, 2.0 + T - 1e-3 * T):  # velocity and acceleration vanish at both ends
        assert math.hypot(*path.at(end)[2:]) < 1e-4 * D / T
        assert math.hypot(*accel(path, end, 1e-5 * T)) < 0.1 * D / T**2
    assert path.at(2.0 + 2 * T) == (0.1 + dx, 0.2 + dy, 0.0, 0.0)  # and stays there


@given(st.floats(0.05, 0.6), st.floats(0.0, 1.0), st.floats(0.5, 15.0))
@settings(max_examples=60, deadline=None)
def test_a_plan_made_while_moving_starts_at_that_velocity_ends_at_rest_and_never_reverses(d, k, T):
    """v0 T <= 2 d: the quintic from v0 to rest never backs up (the bound the planner keeps)."""
    v0 = 2.0 * d * k / T
    path = MinJerk(0.0, T, (0.0, 0.0), (d, 0.0), (v0, 0.0))
    assert path.at(0.0)[2] == pytest.approx(v0)
    assert path.at(2 * T) == (d, 0.0, 0.0, 0.0)
    assert path.at(T * (1 - 1e-4))[2] == pytest.approx(0.0, abs=1e-6 * (d / T + v0))
    xs = [path.at(T * j / 400)[0] for j in range(401)]
    assert all(b >= a - 1e-12 for a, b in zip(xs, xs[1:]))
    assert xs[-1] == pytest.approx(d)


def test_move_duration_grows_with_distance_as_fitts_law_has_it(params):
    human = HumanPartner(params, "hard", 1)
    human.reset(list(LAYOUT.positions), np.random.default_rng(0))
    D = human.reference_distance
    w = params.target_width
    full = human._path_to(0.0, 0.0, 0.0, 0.0, 0.0, 1)
    assert full.duration == pytest.approx(params.move_duration * math.log2(1 + 0.5 / w) / math.log2(1 + D / w))
    durations = [human._path_to(0.0, 0.5 - d, 0.0, 0.0, 0.0, 1).duration for d in (0.05, 0.1, 0.2, 0.4)]
    assert durations == sorted(durations)
    for d, T in zip((0.05, 0.1, 0.2, 0.4), durations):
        assert T == pytest.approx(params.move_duration * math.log2(1 + d / w) / math.log2(1 + D / w))
    # a short move is slower on average than a long one (the log law, not a constant speed)
    assert 0.05 / durations[0] < 0.4 / durations[-1]
    # moving toward the goal at v, no longer than 2 d / v
    fast = human._path_to(0.0, 0.3, 0.0, 0.5, 0.0, 1)
    assert fast.duration == pytest.approx(2 * 0.2 / 0.5)


def drive(human, seconds, speed, felt_partner=(0.0, 0.0)):
    """The tray carried along +x at `speed` from the onset, whatever the hand does; the hand feels
    the reaction to its push plus `felt_partner`. Yields (t, hand force along x)."""
    human.reset(list(LAYOUT.positions), np.random.default_rng(0))
    onset = human.params.grasp_reaction + human.params.onset_delay
    t, x, last = 0.0, 0.0, Wrench()
    while t < seconds:
        v = speed if t >= onset else 0.0
        f = human.act(t, Pose(x - L, 0.0, 0.0), Twist(v, 0.0, 0.0),
                      Wrench(-last.fx + felt_partner[0], -last.fy + felt_partner[1], -last.tz))
        last = f
        x += v * DT
        t += DT
        yield t, f.fx


def test_carried_ahead_of_its_plan_the_hand_brakes(params):
    """Carried toward its goal far faster than planned by a partner it cannot read, the hand
    pulls back (it used never to brake): its force along the motion turns negative."""
    values = params.as_dict()
    values.update(decisive_force=100.0)  # the partner never reads as heading anywhere
    human = HumanPartner(HumanParams.from_mapping(values), "hard", 1)
    forces = [f for t, f in drive(human, 2.0, 0.2) if t > 1.5]  # the tray still short of the goal
    assert max(forces) < 0.0
    assert min(forces) >= -human.limit - 1e-9  # braking within its comfortable limit


def test_carried_ahead_by_a_partner_heading_to_the_same_goal_the_hand_takes_its_pace(params):
    """The partner reads as heading to the hand's own goal and carries the tray ahead of the plan:
    the hand re-times its move to the tray's pace instead of braking for the rest of the move."""
    human = HumanPartner(params, "hard", 1)
    samples = list(drive(human, 3.0, 0.15))
    assert human.replans >= 1
    late = [f for t, f in samples if t > 2.5]
    assert max(abs(f) for f in late) < 0.5 * human.limit


def test_same_config_and_seed_same_trial(params):
    runs = []
    for _ in range(2):
        human = HumanPartner(params, "soft", 0)
        runs.append([f for _, f in drive(human, 3.0, 0.1, felt_partner=(0.0, 8.0))] + [human.events])
    assert runs[0] == runs[1]
