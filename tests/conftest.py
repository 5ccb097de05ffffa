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
