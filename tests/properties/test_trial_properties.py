"""Properties of whole trials over the pymunk plant, written on the public verification API
(runtime/verify): the shipped `behaviours/*.props.yaml` on drawn scenarios, and the invariants of
the runtime that are not about one behaviour (states change on HLC ticks, only declared transitions).

Default run: the `ci` hypothesis profile of tests/conftest.py; `HYPOTHESIS_PROFILE=thorough`
explores more. `proactive verify CHART` runs the same files with more examples and shrinks.
"""

from __future__ import annotations

import pytest
from hypothesis import given, note

from proactive_hri import statecharts
from proactive_hri.runtime.paths import behaviours_dir
from proactive_hri.runtime.verify import load_properties, run_scenario, scenarios
from proactive_hri.runtime.verify.pytest_plugin import assert_properties

pytestmark = pytest.mark.slow

PROPS = {name: load_properties(behaviours_dir() / f"{name}.props.yaml") for name in ("kcg", "follower", "hard", "soft")}


def _trace(props, scenario):
    trace = run_scenario(scenario, props.chart)
    note(scenario.describe())
    note(f"outcome {trace.outcome} ({trace.result.end.reason}, {trace.result.final_state}), tray on "
         f"{trace.value('goal_reached')}; human: {[(t, n) for t, n, _ in trace.result.partner_events]}")
    return trace


def _declared_transitions(props) -> set[tuple[str, str]]:
    """(source, target) of every transition the chart declares, as dotted paths."""
    spec, states = props.spec, props.shape.states
    out = set()

    def walk(children: dict, prefix: str) -> None:
        for name, state in children.items():
            path = f"{prefix}{name}"
            for transition in state.transitions:  # a target is a sibling of the owner or of an ancestor
                parts = path.split(".")
                for level in range(len(parts) - 1, -1, -1):
                    candidate = ".".join(parts[:level] + [transition.target])
                    if candidate in states:
                        out.add((path, candidate))
                        break
                else:
                    raise AssertionError(f"cannot resolve target {transition.target!r} of {path}")
            walk(state.children, path + ".")

    walk(spec.states, "")
    return out


def _check(name, scenario):
    props = PROPS[name]
    trace = _trace(props, scenario)
    assert_properties(props, trace)  # the paper's claims and the limits, as shipped

    # States change only on HLC ticks, by transitions the chart declares, on the HLC clock.
    states, tick, t = trace.states, trace.tick, trace.t
    changes = [i for i in range(1, len(states)) if states[i] != states[i - 1]]
    assert all(tick[i] for i in changes), "a state changed between HLC ticks"
    period = 1.0 / float(trace.value("hlc_rate"))
    declared = _declared_transitions(props)
    for at, source, target in trace.transitions:
        assert (source, target) in declared, f"undeclared transition {source} -> {target}"
        assert abs(at / period - round(at / period)) < 1e-6, f"transition at t = {at}, off the HLC clock"
    for i in changes:
        if states[i - 1] == "waiting for grasp":
            continue
        entered = [target for when, _, target in trace.transitions if abs(when - t[i]) < 1e-9]
        assert entered and (states[i] == entered[-1] or states[i].startswith(entered[-1] + "."))


@given(scenarios(PROPS["kcg"]))
def test_kcg(scenario):
    _check("kcg", scenario)


@given(scenarios(PROPS["follower"]))
def test_follower(scenario):
    _check("follower", scenario)


@given(scenarios(PROPS["hard"]))
def test_hard(scenario):
    _check("hard", scenario)


@given(scenarios(PROPS["soft"]))
def test_soft(scenario):
    _check("soft", scenario)


@pytest.mark.parametrize("chart", ["kcg", "hard", "soft"])
def test_a_shared_goal_is_reached_when_nobody_errs(chart):
    """The claim on a space where it always applies: a committed, error-free human sharing the goal."""
    props = PROPS[chart]
    space = scenarios(chart=chart, partner={"commitment": ["hard", "soft"], "goal": "same",
                                            "subject": ["typical", 0, 1, 2, 3, 4, 5, 6, 7, 8, 9],
                                            "parameters": {"swap_prob": 0.0, "indecision_prob": 0.0,
                                                           "force_limit_max": [18, 40]}})

    @given(space)
    def shared(scenario):
        trace = _trace(props, scenario)
        assert props.property("shared_goal_reached_when_nobody_errs").applies(trace)
        assert trace.value("goal_reached") == trace.value("robot_goal")

    shared()


def test_a_slow_subject_carried_to_the_shared_goal_arrives():
    """A counterexample the thorough profile found: subject 2 moves slowly (its own move takes
    about 11 s); carried ahead by KCG toward the goal it shares, it re-planned its whole move from
    every point of the way, braking forever (a stalemate). A re-plan ahead of plan now keeps the
    arrival time of the plan it replaces."""
    from proactive_hri.runtime.verify.scenario import Scenario

    scenario = Scenario(robot_goal="g1", seed=281, duration=30.0, partner={
        "kind": "human", "commitment": "hard", "goal": "g1", "subject": 2, "population": "population",
        "parameters": {"swap_prob": 0.0, "indecision_prob": 0.0, "force_limit_max": 18.0}})
    trace = run_scenario(scenario, PROPS["kcg"].chart)
    assert trace.outcome == "nominal" and trace.value("goal_reached") == trace.value("robot_goal")


def test_the_shipped_properties_cover_the_papers_claims():
    names = {chart: {p.name for p in props.properties} for chart, props in PROPS.items()}
    for chart in PROPS:
        assert {"ends_in_a_final_state", "action_force_within_F_max", "twist_within_limits"} <= names[chart]
    for chart in ("hard", "soft"):
        assert "aborts_exactly_when_stretch_crosses_F_abort" in names[chart]
    assert "attempts_the_human_goal_only_above_F_C" in names["soft"]
    assert {"no_action_force_before_the_perception_timer", "commits_only_after_perceive_time"} <= names["follower"]
    for chart in ("kcg", "hard", "soft"):
        assert "shared_goal_reached_when_nobody_errs" in names[chart]
    assert statecharts  # the charts load through the same loader
