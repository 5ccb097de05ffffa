"""Shared test settings: hypothesis profiles.

`ci` (the default) keeps the suite fast on 2 cores and draws the same examples on every run, so an
unchanged tree never flips from green to red; `HYPOTHESIS_PROFILE=thorough` explores more, with fresh
random examples each run (where rare counterexamples are found).
"""

import os

from hypothesis import HealthCheck, settings

settings.register_profile("ci", max_examples=25, deadline=None, derandomize=True,
                          suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("thorough", max_examples=500, deadline=None, suppress_health_check=[HealthCheck.too_slow])
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))


def pytest_collection_modifyitems(config, items):
    """Under pytest-xdist (`make test` runs two workers), the tests of the UR loopback emulator run one
    after another on one worker: they bind the UR's fixed ports on their own loopback addresses."""
    import pytest

    for item in items:
        if item.get_closest_marker("hardware") is not None:
            item.add_marker(pytest.mark.xdist_group("ur-emulator"))
