"""The public API: strategies of scenarios, run_scenario's typed trace, the pytest fixtures."""

import numpy as np
from hypothesis import given, settings

from proactive_hri.runtime.verify import Scenario, load_properties, run_scenario, scenarios
from proactive_hri.runtime.verify.pytest_plugin import properties_hold, trial_of  # noqa: F401 - fixtures of this module
from proactive_hri.runtime.paths import behaviours_dir

HARD = load_properties(behaviours_dir() / "hard.props.yaml")


def test_a_trace_has_typed_signals_and_values():
    scenario = Scenario(robot_goal="g1", partner={"kind": "human", "commitment": "hard", "goal": "g1",
                                                  "population": "population", "subject": "typical"}, seed=3)
    trace = run_scenario(scenario, "hard")
    assert trace.t.shape == trace.stretch.shape == trace.F_act.shape and trace.tick.dtype == bool
    assert trace.value("robot_goal") == "g1" == trace.value("partner_goal")  # goals by name, as files write them
    assert trace.values["robot_goal"] == 0  # held as an index
    assert trace.value("F_abort") == 32.0 and trace.value("v_max_x") == 0.5
    assert np.array_equal(trace.in_state("negotiate"), np.array([s.startswith("negotiate") for s in trace.states]))
    assert trace.summary()["seed"] == 3


@settings(max_examples=3)
@given(scenarios(HARD))
def test_a_users_own_property_test(trial_of, properties_hold, scenario):  # noqa: F811
    trace = trial_of(HARD, scenario)
    properties_hold(HARD, trace)
    assert trace.F_act.max() <= trace.value("F_max") + 1e-9


def test_trial_of_rejects_a_subject_the_plant_refuses_as_the_command_does(trial_of):  # noqa: F811
    """A drawn force_limit_max below the subject's force_limit is no scenario: hypothesis draws another
    (the command's route rejects it too), while run_scenario, outside hypothesis, says why."""
    import pytest
    from hypothesis import strategies as st
    from hypothesis.errors import Unsatisfiable

    from proactive_hri.config.source import SourceError

    scenario = Scenario(robot_goal="g1", partner={"kind": "human", "commitment": "hard", "goal": "g1",
                                                  "population": "population", "subject": "typical",
                                                  "parameters": {"force_limit_max": 5.0}}, seed=1)

    @settings(max_examples=2, database=None)
    @given(st.just(scenario))
    def search(drawn):
        trial_of(HARD, drawn)

    with pytest.raises(Unsatisfiable):  # every draw rejected, none failed
        search()
    with pytest.raises(SourceError, match="force_limit"):
        run_scenario(scenario, "hard")
