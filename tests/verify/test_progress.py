"""`proactive verify`'s progress: per example, in place on a terminal, a line now and then elsewhere."""

import io
from types import SimpleNamespace

from hypothesis import given
from hypothesis import strategies as st

from proactive_hri.runtime.cli.verify import Progress


class Stream(io.StringIO):
    def __init__(self, tty: bool):
        super().__init__()
        self.tty = tty

    def isatty(self):
        return self.tty


class Clock:
    def __init__(self):
        self.now = 100.0

    def __call__(self):
        return self.now


def result(name):
    return SimpleNamespace(name=name, status="passed", examples=3, trials=4, seconds=1.0)


def counts(i, shrinking=False):
    return {"examples": i, "trials": i, "shrinking": shrinking}


@given(steps=st.lists(st.floats(0, 3), max_size=60), every=st.floats(0.5, 10))
def test_a_log_gets_a_line_at_most_every_interval_and_one_per_property(steps, every):
    stream, clock = Stream(False), Clock()
    progress = Progress(stream, every, clock)
    start = clock.now
    for i, step in enumerate(steps, 1):
        clock.now += step
        progress("p", counts(i), len(steps))
    progress("p", None, result("p"))
    lines = stream.getvalue().splitlines()
    assert "\r" not in stream.getvalue()
    assert lines[-1] == "  p: passed (3 examples, 4 trials, 1.0 s)"
    assert len(lines) - 1 <= (clock.now - start) / every + 1e-9
    assert all(line.startswith("  p: ") and "examples" in line for line in lines)


def test_a_log_shows_the_count_once_the_interval_has_passed():
    stream, clock = Stream(False), Clock()
    progress = Progress(stream, 5.0, clock)
    progress("p", counts(1), 10)
    clock.now += 6
    progress("p", counts(2, shrinking=True), 10)
    assert stream.getvalue() == "  p: 2/10 examples, 2 trials, shrinking a failure\n"


def test_a_terminal_gets_every_example_in_place():
    stream = Stream(True)
    progress = Progress(stream, 5.0, Clock())
    for i in range(1, 4):
        progress("p", counts(i), 3)
    progress("p", None, result("p"))
    text = stream.getvalue()
    assert text.count("\n") == 1 and text.endswith("\r\x1b[K  p: passed (3 examples, 4 trials, 1.0 s)\n")
    assert [part for part in text.split("\r\x1b[K") if part][:3] == [f"  p: {i}/3 examples, {i} trial{'s' if i > 1 else ''}" for i in (1, 2, 3)]


@given(order=st.lists(st.sampled_from("pq"), max_size=80), every=st.floats(0.5, 10))
def test_properties_searched_side_by_side_each_keep_their_interval(order, every):
    """With --workers, reports of two properties interleave: each gets at most a line an interval."""
    stream, clock = Stream(False), Clock()
    progress = Progress(stream, every, clock)
    start = clock.now
    for i, name in enumerate(order, 1):
        clock.now += 1.0
        progress(name, counts(i), 100)
    lines = stream.getvalue().splitlines()
    for name in "pq":
        assert len([line for line in lines if line.startswith(f"  {name}: ")]) <= (clock.now - start) / every + 1e-9


def test_two_alternating_properties_are_both_shown():
    stream, clock = Stream(False), Clock()
    progress = Progress(stream, 3.0, clock)
    for i in range(1, 9):
        clock.now += 1.0
        progress("pq"[i % 2], counts(i), 100)
    shown = {line.split(":")[0].strip() for line in stream.getvalue().splitlines()}
    assert shown == {"p", "q"}
