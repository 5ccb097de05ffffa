"""KCG: static F_ref toward the common goal, mostly weak; Nominal or Forced Termination; the stretch abort."""

import pytest

from proactive_hri import statecharts
from proactive_hri.runtime.paths import behaviours_dir

F_ABORT = float(statecharts.load(behaviours_dir() / "common.yaml").parameters["F_abort"])


def test_enters_carry_aiming_at_the_goal_with_mostly_weak_odds(run):
    r = run("kcg", robot_goal=1)
    assert r.machine.configuration == ("carry",)
    assert r.robot.calls[0] == ("aim", 1)
    name, odds = r.robot.calls[1]
    assert name == "sample_force" and max(odds, key=odds.get) == "weak"
    assert r.robot.f_ref == r.robot.level_mean("weak")


def test_static_force_while_carrying(run):
    r = run("kcg", robot_goal=1)
    r.step(100, intent=0, stretch=F_ABORT)  # whatever the human does short of overpowering, nothing changes until a goal site
    assert r.leaf == "carry" and not r.machine.trace
    assert r.robot.names().count("sample_force") == 1 and "ramp_force" not in r.robot.names()


def test_nominal_termination_on_the_common_goal(run):
    r = run("kcg", robot_goal=1)
    r.step(3)
    r.robot.on_goal = 1
    r.step()
    assert r.machine.done and r.machine.final == "nominal"
    assert r.robot.calls[-1] == ("release",)
    assert r.machine.trace == [(r.robot.t, "carry", "nominal")]


def test_forced_termination_on_another_goal(run):
    r = run("kcg", robot_goal=1)
    r.robot.on_goal = 2
    r.step()
    assert r.machine.done and r.machine.final == "forced"


def test_done_machine_ignores_ticks(run):
    r = run("kcg", robot_goal=0)
    r.robot.on_goal = 0
    r.step()
    n = len(r.robot.calls)
    r.step(5)
    assert len(r.robot.calls) == n and r.machine.final == "nominal"


@pytest.mark.parametrize("chart, path", [("kcg", "abort"), ("hard", "commit.abort"), ("soft", "commit.abort")])
def test_the_stretch_abort_holds_while_carrying_too(run, chart, path):
    r = run(chart, robot_goal=0, switch_hold=0.0, agree_hold=0.1) if chart != "kcg" else run(chart, robot_goal=0)
    r.step(12, intent=0)
    assert r.leaf.endswith("carry")
    r.step(intent=0, stretch=F_ABORT + 0.01)
    assert r.machine.done and r.machine.final == path and r.robot.calls[-1] == ("abort_ramp",)
