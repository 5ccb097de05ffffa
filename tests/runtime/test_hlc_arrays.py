"""The durings the lock-step engine runs as arrays (`hlc_arrays.run_durings`) give each trial's bits
as its own `RobotInterface` does, outermost state first: |F_ref|'s ramp between its limits, the
evidence, its sum and its likeliest goal; and a trial whose evidence a drop would clear (and log) is
left to its own tick.
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from proactive_hri import statecharts
from proactive_hri.plant.goals import GoalLayout
from proactive_hri.runtime.control.action_force import ActionForce
from proactive_hri.runtime.control.force_levels import ForceLevels
from proactive_hri.runtime.control.hlc_arrays import Perception, functions, run_durings, usable
from proactive_hri.runtime.control.interface import RobotInterface
from proactive_hri.runtime.control.vocabulary import ROBOT_VOCABULARY
from proactive_hri.statecharts.arrays import Values, array_plan

CHART = """
statechart: durings
parameters:
  gap: 0.3
  up: 4.0
  ref: 0.2
  down: 2.0
states:
  negotiate:
    during: ramp_force(-down)
    initial: perceive
    states:
      perceive:
        during:
          - drop_intent_after_idle(gap)
          - accumulate_intent
          - ramp_force(clip(up * (1 - speed_to_goal / ref), 0, 2 * up))
    transitions:
      - {to: done, when: time_in_trial > 1000}
  done: {final: true}
initial: negotiate
"""

GOALS = 3
NUMBERS = st.sampled_from([math.nan, math.inf, -math.inf, 0.0, -0.0, 0.2]) | st.floats(-2, 2)
LANE = st.fixed_dictionaries({
    "f_min": st.sampled_from([0.0, 2.0]) | st.floats(0, 5), "span": st.sampled_from([0.0, 10.0]) | st.floats(0, 15),
    "magnitude": st.sampled_from([0.0, -0.0, 2.0, 12.0]) | st.floats(-1, 25),
    "evidence": st.lists(st.sampled_from([0.0, 0.02, 0.04, 0.3]) | st.floats(0, 2), min_size=GOALS, max_size=GOALS),
    "intent": st.sampled_from([None, 0, 1, 2]), "idle_for": st.sampled_from([0.0, 0.28, 0.3, 0.32, 1.0]),
    "speed": NUMBERS, "period": st.sampled_from([0.02, 0.01]),
})


def _interface(lane) -> RobotInterface:
    f_max = lane["f_min"] + lane["span"]
    force = ActionForce(0.2, lane["f_min"], f_max, 1 / 500)
    iface = RobotInterface(force, ForceLevels(["weak"], lane["f_min"], f_max, 0.6), GoalLayout(), lane["period"],
                           np.random.default_rng(0), lambda: 0.0)
    force.aim(0)
    force.magnitude = lane["magnitude"]
    iface.evidence = list(lane["evidence"])
    iface.inputs.update(intent=lane["intent"], idle_for=lane["idle_for"], speed_to_goal=lane["speed"],
                        evidence_time=sum(iface.evidence), f_ref=lane["magnitude"],
                        likely_goal=iface.evidence.index(max(iface.evidence)) if any(iface.evidence) else None)
    return iface


def _bits(value: float):
    return "nan" if value != value else (value, math.copysign(1, value))


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(lanes=st.lists(LANE, min_size=1, max_size=10))
def test_the_durings_over_arrays_are_each_interfaces_own(tmp_path, lanes):
    path = tmp_path / "durings.yaml"
    path.write_text(CHART)
    chart = statecharts.compile(statecharts.load(path), ROBOT_VOCABULARY)
    plan = array_plan(chart)
    assert usable(plan)
    interfaces = [_interface(lane) for lane in lanes]
    machines = [chart.start(iface.bindings()) for iface in interfaces]
    n = len(lanes)
    state = Perception(np.array([i.force.magnitude for i in interfaces]),
                       np.array([i.evidence for i in interfaces]).T.copy(),
                       np.array([i.inputs["evidence_time"] for i in interfaces]),
                       np.array([-1 if i.inputs["likely_goal"] is None else i.inputs["likely_goal"] for i in interfaces]))
    intent = np.array([-1 if lane["intent"] is None else lane["intent"] for lane in lanes])
    inputs = {"intent": intent, "idle_for": np.array([lane["idle_for"] for lane in lanes]),
              "speed_to_goal": np.array([lane["speed"] for lane in lanes]), "f_ref": state.magnitude,
              "evidence_time": state.evidence_time, "likely_goal": state.likely_goal}
    bound = np.array([plan.bound_values(m.params) for m in machines]).T.reshape(len(plan.bound), n)
    values = Values(inputs, functions(np.full(n, -1)), np.zeros((0, n)), bound, np.zeros(n), np.zeros((0, n)))
    leaf = np.array([m.leaf_index for m in machines])
    with np.errstate(all="ignore"):
        alone = run_durings(plan, leaf, np.ones(n, dtype=bool), values, state, intent,
                            np.array([lane["period"] for lane in lanes]),
                            np.array([i.force.F_min for i in interfaces]), np.array([i.force.F_max for i in interfaces]))
    for i, (iface, machine) in enumerate(zip(interfaces, machines)):
        machine.tick()
        dropped = any(name == "drop_intent" for _, name, _ in iface.events)
        assert bool(alone[i]) == dropped, f"trial {i}: a drop is due: {dropped}, left alone: {bool(alone[i])}"
        if dropped:
            continue
        assert _bits(float(state.magnitude[i])) == _bits(iface.force.magnitude), f"|F_ref| of trial {i}"
        assert [_bits(float(e)) for e in state.evidence[:, i]] == [_bits(e) for e in iface.evidence], f"evidence, trial {i}"
        assert _bits(float(state.evidence_time[i])) == _bits(iface.inputs["evidence_time"]), f"evidence time, trial {i}"
        likely = iface.inputs["likely_goal"]
        assert int(state.likely_goal[i]) == (-1 if likely is None else likely), f"likeliest goal, trial {i}"
