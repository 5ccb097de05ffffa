"""Hypothesis: random input sequences into each compiled behaviour.

They never raise, never leave a configuration the spec declares, keep |F_ref| in [F_min, F_max]
whenever the robot aims (0 when released), ramp up in disagreement and down in agreement, and
reach abort exactly when the stretch force rises above F_abort while negotiating.
"""

import pytest

from proactive_hri import statecharts
from proactive_hri.runtime.paths import behaviours_dir

_COMMON = statecharts.load(behaviours_dir() / "common.yaml").parameters  # the tests follow a retuning
F_C, F_ABORT = float(_COMMON["F_C"]), float(_COMMON["F_abort"])
from hypothesis import given, strategies as st

GOALS = [None, 0, 1, 2]

# One segment: the human's intent, the stretch force, the speed toward the aimed goal and the goal
# site the tray is on, held for a number of HLC ticks.
segment = st.tuples(
    st.sampled_from(GOALS),
    st.one_of(st.floats(0, F_C), st.floats(F_C, F_ABORT + 5), st.sampled_from([F_C, F_ABORT, F_ABORT + 1e-4])),
    st.floats(-0.5, 0.5),
    st.sampled_from([None] * 6 + [0, 1, 2]),
    st.integers(1, 60),
)
scripts = st.lists(segment, max_size=12)

NEGOTIATING = ("negotiate.", "ahg.")


def drive(r, script, check):
    for intent, stretch, speed, on_goal, ticks in script:
        for _ in range(ticks):
            before = r.leaf
            r.robot.on_goal = on_goal
            r.step(intent=intent, stretch=stretch, speed_to_goal=speed)
            check(r, before, stretch)
            if r.machine.done:
                return


def invariants(r, before, stretch):
    m, robot = r.machine, r.robot
    assert m.configuration in r.chart.configurations
    assert (robot.goal is None and robot.f_ref == 0.0) or robot.F_min <= robot.f_ref <= robot.F_max
    leaf = m.leaf.rsplit(".", 1)[-1]
    if leaf in ("agreement", "disagreement") and robot.calls and robot.calls[-1][0] == "ramp_force":
        rate = robot.calls[-1][1]
        assert rate >= 0 if leaf == "disagreement" else rate < 0
    if r.chart.name in ("hard", "soft") and before.startswith(NEGOTIATING):
        F_abort = r.chart.spec.parameters["F_abort"]
        assert (m.leaf == "abort") == (stretch > F_abort), (before, m.leaf, stretch)


@pytest.mark.parametrize("name", ["kcg", "follower", "hard", "soft"])
@given(script=scripts, goal=st.sampled_from([0, 1, 2]))
def test_random_inputs_keep_the_invariants(run, name, script, goal):
    r = run(name) if name == "follower" else run(name, robot_goal=goal)
    drive(r, script, invariants)
