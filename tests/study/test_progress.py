"""The study's progress line: shown when the trials start, then often enough that a long study is
never silent for long, never once per trial in a log."""

import io

from hypothesis import given, settings
from hypothesis import strategies as st

from proactive_hri.runtime.study.progress import Progress


class Clock:
    def __init__(self):
        self.now = 100.0

    def __call__(self):
        return self.now


@settings(max_examples=200, deadline=None)
@given(total=st.integers(1, 5000), before=st.integers(0, 50),
       steps=st.lists(st.tuples(st.floats(0, 20), st.integers(1, 400)), max_size=40))
def test_a_log_gets_a_line_at_the_start_at_every_tenth_and_at_least_every_30_s(total, before, steps):
    before = min(before, total)
    clock, stream = Clock(), io.StringIO()
    bar = Progress(total, "study s", stream=stream, clock=clock, every_log=30.0)
    bar.done = before
    bar.begin()
    assert stream.getvalue() == f"study s [{'#' * (24 * before // total)}{'.' * (24 - 24 * before // total)}] " \
                                f"{before}/{total} failed 0  0 s, estimating\n"
    shown = [(clock.now, before)]  # (when, done) of every line written
    for pause, trials in steps:
        for _ in range(min(trials, total - bar.done)):
            clock.now += pause / trials
            lines = stream.getvalue().count("\n")
            bar.advance()
            if stream.getvalue().count("\n") > lines:
                shown.append((clock.now, bar.done))
    for (t0, d0), (t1, d1) in zip(shown, shown[1:]):  # each line says something new: a tenth, or 30 s more
        assert 10 * d0 // total != 10 * d1 // total or t1 - t0 >= 30.0
    if bar.done == total:
        assert shown[-1][1] == total
    gaps = [t1 - t0 for (t0, _), (t1, _) in zip(shown, shown[1:])]
    assert all(g <= 30.0 + max(p / n for p, n in steps) + 1e-9 for g in gaps) if steps else True


def test_the_time_left_counts_only_the_trials_run_here():
    clock, stream = Clock(), io.StringIO()
    bar = Progress(100, "study s", stream=stream, clock=clock)
    bar.done = 90  # a resumed study: these took no time in this run
    bar.begin()
    clock.now += 10.0
    bar.advance()
    assert bar.line().endswith("10 s, 90 s left")
