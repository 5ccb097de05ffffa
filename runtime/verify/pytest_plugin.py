"""Fixtures for a user's own property tests: `pytest_plugins = ["proactive_hri.runtime.verify.pytest_plugin"]` in a conftest.

    from pathlib import Path

    from hypothesis import given
    from proactive_hri.runtime.verify import load_properties, scenarios

    HARD = load_properties(Path(__file__).with_name("hard.props.yaml"))

    @given(scenario=scenarios(HARD))         # by keyword: a positional strategy would fill the last argument
    def test_hard(scenario, trial_of, properties_hold):
        trace = trial_of(HARD, scenario)
        assert trace.stretch.max() < 200
        properties_hold(HARD, trace)         # every property of the file, as `proactive verify` checks them

`trial_of(props_or_chart, scenario)` runs the scenario as `proactive verify` runs it and returns its
`Trace`; `properties_hold(props, trace)` fails with every violated property, one line each. A test
per property, sharing its trials as the command does:

    @pytest.mark.parametrize("name", [p.name for p in HARD.properties])
    @seed(0)                                 # the same scenarios for every property
    @given(scenario=scenarios(HARD))
    def test_each(name, scenario, property_holds):
        property_holds(HARD, name, scenario)

A trial takes 20-300 ms (more on a busy machine), so hypothesis's default deadline of 200 ms
fails good properties at random, and each such failure makes hypothesis re-run and shrink (what
made this route several times slower than the command). Unless a hypothesis profile was chosen
(`--hypothesis-profile`, or `settings.load_profile` before this plugin loads), the plugin loads
the `proactive` profile: hypothesis's defaults without a deadline or the too-slow health check.
On a CI machine hypothesis loads its own `ci` profile, which has neither either; it is kept.

Loading the plugin imports neither hypothesis nor the runtime (pytest loads it before it knows
whether a test will use it), and hypothesis is imported without pytest's assertion rewriting:
see `_hypothesis_unrewritten`.
"""

from __future__ import annotations

import sys
from typing import TYPE_CHECKING

import pytest

if TYPE_CHECKING:
    from .properties import PropertyFile
    from .scenario import Scenario
    from .signals import Trace

PROFILE = "proactive"


def _hypothesis_unrewritten(config) -> None:
    # pytest rewrites the asserts of every module of a distribution that ships a pytest plugin, so that
    # a plugin's helpers fail with a diff: for hypothesis that is some 80 internal modules, about 1 s of
    # CPU. pytest keeps what it rewrote beside the bytecode, so it does it again on every run where no
    # bytecode is written (PYTHONDONTWRITEBYTECODE, a read-only install). A user's test gains nothing by
    # it (their own files are still rewritten). The marks are pytest's private state: should pytest keep
    # them otherwise, this does nothing and hypothesis is rewritten as before.
    hook = getattr(config.pluginmanager, "rewrite_hook", None)
    marked = getattr(hook, "_must_rewrite", None)
    if "hypothesis" in sys.modules or not isinstance(marked, set) or "hypothesis" not in marked:
        return
    marked.discard("hypothesis")
    cache = getattr(hook, "_marked_for_rewrite_cache", None)
    if isinstance(cache, dict):
        cache.clear()


@pytest.hookimpl(tryfirst=True)  # before hypothesis's own plugin imports hypothesis for a --hypothesis-* option
def pytest_configure(config):
    _hypothesis_unrewritten(config)
    from hypothesis import HealthCheck, settings

    settings.register_profile(PROFILE, deadline=None, suppress_health_check=[HealthCheck.too_slow])
    # "default" is what hypothesis loads when nobody chose; its "ci" (loaded by itself on CI machines) is kept.
    chosen = config.getoption("hypothesis_profile", None) or settings.get_current_profile_name() != "default"
    if not chosen:
        settings.load_profile(PROFILE)


def assert_properties(props: PropertyFile, trace: Trace) -> None:
    """Fail with every violated property of the file, one line each."""
    from .properties import Violation, check_trace

    broken = [f"{name}: {v.line()}" for name, v in check_trace(props, trace).items() if isinstance(v, Violation)]
    assert not broken, "\n".join(broken)


@pytest.fixture(scope="session")
def trial_of():
    """`trial_of(props_or_chart, scenario)` -> the scenario's `Trace` (a PropertyFile names its chart)."""
    from hypothesis import reject

    from proactive_hri.config.source import SourceError

    from .properties import PropertyFile
    from .runner import OUT, refused, trace_of
    from .scenario import run_scenario

    def run(chart, scenario: Scenario) -> Trace:
        if not isinstance(chart, PropertyFile):
            return run_scenario(scenario, chart)
        try:
            # the command's own route, from where its default --out would put the trial config
            return trace_of(chart, scenario, OUT.resolve() / "scenario.yaml")
        except SourceError as exc:
            if refused(exc):
                reject()  # as the command does: a subject the plant refuses is no scenario
            raise

    return run


@pytest.fixture(scope="session")
def properties_hold():
    """`properties_hold(props, trace)`: assert every property of the file on one trace."""
    return assert_properties


@pytest.fixture(scope="session")
def property_holds():
    """`property_holds(props, name, scenario)`: assert one property of the file on the scenario's trial.

    As `proactive verify` does, a trial is run once per scenario and checked against every property
    of its file, the results kept: a test parametrized over the file's properties with one `@seed`
    draws the same scenarios for each, so its trials are run once, not once per property."""
    from .properties import Violation
    from .runner import OUT, outcomes

    def check(props: PropertyFile, name: str, scenario: Scenario) -> None:
        result = outcomes(props, scenario, OUT.resolve())[name]
        assert not isinstance(result, Violation), f"{name}: {result.line()}"

    return check
