"""The HLC bench runs for every behaviour and measures ticks that fire and ticks that do not.

Figures (and the issue's targets: <= 20 us without a transition, <= 200 us with one) are
`proactive bench`'s to print; timing is never asserted in a test.
"""

import math

from proactive_hri.runtime.bench.hlc import SCENARIOS, hlc_figures


def test_hlc_bench_measures_every_behaviour_and_the_floor():
    figures = hlc_figures(ticks=50)
    assert set(figures) == set(SCENARIOS) | {"hard, hand-written (floor)"}
    for no_fire, fire in figures.values():
        assert math.isfinite(no_fire) and math.isfinite(fire) and no_fire > 0 and fire > 0
