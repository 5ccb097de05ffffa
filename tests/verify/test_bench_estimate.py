"""`proactive bench --estimate`'s figures: each run an estimate of its own, in a fresh interpreter,
the same figures on 1 and 2 workers. Timing is the bench's to print, never asserted here."""

from proactive_hri.runtime.bench.estimate import estimate_figures


def test_the_estimate_bench_runs_each_estimate_fresh_and_compares_workers():
    figures = estimate_figures(trials=24, workers=2, repeat=1, seed=1)
    assert figures["hard: same figures on 1 and 2 worker(s)"] is True
    for w in (1, 2):
        assert figures[f"hard: CPU per trial-step, {w} worker(s) [us]"] > 0
        assert figures[f"hard: 24 trials x 6 properties, {w} worker(s), wall [s]"] > 0
    assert figures["hard: median of"] == "1 run(s) each, seed 1"
