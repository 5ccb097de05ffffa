"""Hard goal, transition by transition, in simulated time (HLC period 0.02 s)."""

import pytest

from proactive_hri import statecharts
from proactive_hri.runtime.paths import behaviours_dir

_COMMON = statecharts.load(behaviours_dir() / "common.yaml").parameters  # the tests follow a retuning
F_C, F_ABORT = float(_COMMON["F_C"]), float(_COMMON["F_abort"])
MID = (F_C + F_ABORT) / 2  # above F_C, below F_abort: AHG, no abort

G_R, G_H = 0, 2


def test_initialises_force_toward_robot_goal_favouring_strong(run):
    r = run("hard", robot_goal=G_R, switch_hold=0.0)
    assert r.machine.configuration == ("negotiate", "negotiate.perceive")
    assert r.robot.calls[0] == ("aim", G_R)
    name, odds = r.robot.calls[1]
    assert name == "sample_force" and max(odds, key=odds.get) == "strong"


def test_conflict_raises_force_agreement_lowers_it(run):
    r = run("hard", robot_goal=G_R, switch_hold=0.0)
    f0 = r.robot.f_ref
    r.step(intent=G_H)  # perceived ...
    assert r.leaf == "negotiate.perceive" and r.robot.f_ref == f0
    r.step(intent=G_H)  # ... g_H != g_R: disagreement, in the same tick its during runs
    assert r.leaf == "negotiate.disagreement"
    assert r.robot.last("ramp_force")[1] == pytest.approx(4.0)  # tray at rest: ramp_up
    r.step(5, intent=G_H)
    assert r.robot.f_ref == pytest.approx(min(f0 + 6 * 4.0 * 0.02, r.robot.F_max))
    f1 = r.robot.f_ref
    r.step(intent=G_R)  # g_H = g_R: agreement
    assert r.leaf == "negotiate.agreement"
    assert r.robot.last("ramp_force")[1] == pytest.approx(-2.0)
    assert r.robot.f_ref == pytest.approx(f1 - 2.0 * 0.02)


@pytest.mark.parametrize("speed, rate", [(-0.2, 8.0), (-0.5, 8.0), (0.0, 4.0), (0.1, 2.0), (0.2, 0.0), (0.4, 0.0)])
def test_rise_rate_depends_on_speed_toward_robot_goal(run, speed, rate):
    r = run("hard", robot_goal=G_R, switch_hold=0.0)
    r.step(2, intent=G_H, speed_to_goal=speed)
    assert r.robot.last("ramp_force")[1] == pytest.approx(rate)


def test_an_idle_human_keeps_the_robot_perceiving_with_its_initial_force(run):
    r = run("hard", robot_goal=G_R, switch_hold=0.0)
    f0 = r.robot.f_ref
    r.step(100)
    assert r.leaf == "negotiate.perceive" and r.robot.f_ref == f0 and "ramp_force" not in r.robot.names()


@pytest.mark.parametrize("name", ["hard", "soft"])
@pytest.mark.parametrize("readings, phase", [((G_H,) * 12 + (G_R,) * 6, "negotiate.disagreement"),
                                             ((G_R,) * 12 + (G_H,) * 6, "negotiate.agreement")])
def test_the_cycle_enters_the_phase_the_first_sustained_readings_vote_for(run, name, readings, phase):
    r = run(name, robot_goal=G_R)  # switch_hold = 0.3 s: 15 non-idle readings
    r.step(20)  # idle: no readings, still perceiving
    first = r.robot.t + r.robot.period
    for intent in readings:
        r.step(intent=intent)
    assert r.leaf == phase and len(r.machine.trace) == 1
    assert r.machine.trace[0][0] - first >= 0.3 - 1e-9  # after switch_hold of readings, not before


def test_a_conflict_from_the_start_switches_once(run):
    """Paper: one transition in 8 of 10 trials, none in the rest: a conflict that ends costs one switch."""
    r = run("hard", robot_goal=G_R)
    r.step(40, intent=G_H)
    r.step(40, intent=G_R)
    phases = [target for _, _, target in r.machine.trace]
    assert phases == ["negotiate.disagreement", "negotiate.agreement"]


def test_sustained_agreement_commits_to_kcg_after_agree_hold(run):
    r = run("hard", robot_goal=G_R, switch_hold=0.0)
    r.step(2, intent=G_H)
    r.step(intent=G_R)  # agreement entered at t = 0.06
    entered = r.robot.t
    r.step(49, intent=G_R)
    assert r.leaf == "negotiate.agreement"  # 0.98 s
    r.step(intent=G_R)
    assert r.machine.configuration == ("commit", "commit.carry")
    assert r.robot.t - entered == pytest.approx(1.0)
    assert r.robot.calls[-2:] == [("aim", G_R), ("sample_force", r.chart.spec.parameters and r.robot.calls[-1][1])]
    assert max(r.robot.calls[-1][1], key=r.robot.calls[-1][1].get) == "weak"


@pytest.mark.parametrize("name", ["hard", "soft"])
def test_an_idle_partner_is_not_agreement_kcg_waits_for_an_active_agreeing_human(run, name):
    r = run(name, robot_goal=G_R, switch_hold=0.0)
    r.step(2, intent=G_R)
    assert r.leaf == "negotiate.agreement"
    r.step(100)  # the human goes idle: 2 s, past agree_hold
    assert r.leaf == "negotiate.agreement"
    r.step(intent=G_R)  # active and agreeing
    assert r.leaf == "commit.carry"


def test_disagreement_restarts_the_agreement_timer(run):
    r = run("hard", robot_goal=G_R, switch_hold=0.0)
    r.step(40, intent=G_R)
    r.step(intent=G_H)
    assert r.leaf == "negotiate.disagreement"
    r.step(40, intent=G_R)
    assert r.leaf == "negotiate.agreement"  # 0.8 s since re-entering agreement, not 1.64 s


def test_kcg_ends_on_the_robot_goal(run):
    r = run("hard", robot_goal=G_R, switch_hold=0.0)
    r.step(52, intent=G_R)
    assert r.leaf == "commit.carry"
    r.robot.on_goal = G_R
    r.step()
    assert r.machine.done and r.machine.final == "commit.nominal"


def test_kcg_forced_when_the_human_overpowers(run):
    r = run("hard", robot_goal=G_R, switch_hold=0.0)
    r.step(52, intent=G_R)
    r.robot.on_goal = G_H
    r.step()
    assert r.machine.final == "commit.forced"


@pytest.mark.parametrize("intent", [G_R, G_H])
def test_stretch_above_threshold_aborts_from_any_negotiation_state(run, intent):
    r = run("hard", robot_goal=G_R, switch_hold=0.0)
    r.step(3, intent=intent)
    r.step(intent=intent, stretch=F_ABORT)  # at the threshold: not above it
    assert r.leaf.startswith("negotiate.")
    r.step(intent=intent, stretch=F_ABORT + 0.01)
    assert r.machine.done and r.machine.final == "abort"
    assert r.robot.calls[-1] == ("abort_ramp",)


def test_kcg_aborts_too_when_the_stretch_crosses_F_abort(run):
    r = run("hard", robot_goal=G_R, switch_hold=0.0)
    r.step(52, intent=G_R)
    r.step(stretch=F_ABORT)
    assert r.leaf == "commit.carry"
    r.step(stretch=F_ABORT + 0.01)
    assert r.machine.final == "commit.abort"


def test_no_commit_while_the_stretch_is_above_abort(run):
    r = run("hard", robot_goal=G_R, switch_hold=0.0)
    r.step(51, intent=G_R)
    r.step(intent=G_R, stretch=F_ABORT + 5.0)  # agreement timer due and stretch high: abort wins
    assert r.machine.final == "abort"


def test_override_changes_the_timer(run):
    r = run("hard", robot_goal=G_R, switch_hold=0.0, agree_hold=0.1)
    r.step(7, intent=G_R)
    assert r.leaf == "commit.carry"


@pytest.mark.parametrize("name", ["hard", "soft"])
def test_a_conflict_must_last_switch_hold_before_the_cycle_switches(run, name):
    r = run(name, robot_goal=G_R)  # switch_hold = 0.3 s = 15 HLC ticks
    r.step(16, intent=G_R)  # 15 readings, then the vote: agreement
    r.step(15, intent=G_H)  # a misread of 0.28 s (the first tick starts the timer)
    assert r.leaf == "negotiate.agreement"
    r.step(intent=G_H)
    assert r.leaf == "negotiate.disagreement"
    r.step(15, intent=G_R)
    assert r.leaf == "negotiate.disagreement"
    r.step(intent=G_R)
    assert r.leaf == "negotiate.agreement"


def test_a_short_misread_does_not_switch(run):
    r = run("hard", robot_goal=G_R)
    r.step(16, intent=G_R)
    for _ in range(5):
        r.step(3, intent=G_H)
        r.step(3, intent=G_R)
    assert r.leaf == "negotiate.agreement" and len(r.machine.trace) == 1
