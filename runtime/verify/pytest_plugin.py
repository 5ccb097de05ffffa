"""Fixtures for a user's own property tests: `pytest_plugins = ["proactive_hri.runtime.verify.pytest_plugin"]` in a conftest.

    from hypothesis import given
    from proactive_hri.runtime.verify import load_properties, scenarios

    HARD = load_properties("behaviours/hard.props.yaml")

    @given(scenarios(HARD))
    def test_hard(scenario, trial_of):
        trace = trial_of(HARD, scenario)
        assert trace.stretch.max() < 200
        assert_properties(HARD, trace)   # every property of the file, as `proactive verify` checks them
"""

from __future__ import annotations

import pytest

from .properties import PropertyFile, Violation, check_trace
from .scenario import Scenario, run_scenario
from .signals import Trace


def assert_properties(props: PropertyFile, trace: Trace) -> None:
    """Fail with every violated property of the file, one line each."""
    broken = [f"{name}: {v.line()}" for name, v in check_trace(props, trace).items() if isinstance(v, Violation)]
    assert not broken, "\n".join(broken)


@pytest.fixture(scope="session")
def trial_of():
    """`trial_of(props_or_chart, scenario)` -> the scenario's `Trace` (a PropertyFile names its chart)."""

    def run(chart, scenario: Scenario) -> Trace:
        return run_scenario(scenario, chart.chart if isinstance(chart, PropertyFile) else chart)

    return run


@pytest.fixture(scope="session")
def properties_hold():
    """`properties_hold(props, trace)`: assert every property of the file on one trace."""
    return assert_properties
