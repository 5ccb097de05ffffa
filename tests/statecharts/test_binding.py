"""Numeric parameters bound per machine (`Chart.bind`): one compile serves every value.

A chart compiled once and bound to values must behave exactly as the chart compiled with those
values: the same transitions at the same ticks and the same action calls with the same bits, over
drawn values and drawn input scripts. Its compiled structure must not depend on the numbers, and
values compiling would refuse (a broken constraint, a timer that is not positive, a zero divisor)
must not be bound: the caller compiles for them and gets the error compiling gives.
"""

from __future__ import annotations

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from proactive_hri import statecharts
from proactive_hri.statecharts import SpecError

INNER = """
statechart: inner
parameters:
  k: 1.0
  step: 0.5
states:
  work:
    during: push(k * step)
    transitions:
      - {to: done, when: x > k}
  done: {final: true}
initial: work
"""

# Numeric parameters in every place a value reaches: guards, folded arithmetic, timers (bare and
# computed), action arguments, a constant guard, a divisor, builtins, a function's argument, a
# constraint, and an included chart's `with:` and own parameters.
CHART = """
statechart: t
parameters:
  lim: 4.0
  off: 0.5
  hold: 0.3
  rate: 2.0
  gate: 5.0
constraints:
  - hold < 2
states:
  idle:
    enter: [push(rate * 0.5 + off)]
    during: push(-rate)
    transitions:
      - {to: busy, when: x > lim - off and flag}
      - {to: wait, when: gate > 3 and x < 0 - lim}
  busy:
    during: push(min(x, lim) / rate)
    transitions:
      - {to: idle, after: hold * 2, when: not flag}
      - {to: sub, when: x / lim > 1.5}
      - {to: wait, when: gain(off) > lim}
  wait:
    during: push(clip(x, 0 - off, lim))
    transitions:
      - {to: idle, after: hold}
  sub:
    include: inner
    with: {k: lim * 2}
    transitions:
      - {to: idle, when: not flag and x < off}
initial: idle
"""

NAMES = ("lim", "off", "hold", "rate", "gate")
FIXTURES = HealthCheck.function_scoped_fixture  # they write the same two files, or hand out constants


def _charts(write, vocab, values: dict):
    """(the chart compiled for `values` or the SpecError compiling raises, the template bound to them)."""
    write("inner", INNER)
    path = write("t", CHART)
    template = statecharts.compile(statecharts.load(path), vocab)
    bound = template.bind({("t", n): v for n, v in values.items()})
    try:
        fresh = statecharts.compile(statecharts.load(path, overrides=values), vocab)
    except SpecError as exc:
        fresh = exc
    return fresh, bound


def _run(chart, recorder, script):
    rec = recorder()
    machine = chart.start(rec.bindings())
    seen = []
    for dt, x, flag in script:
        rec.t += dt
        rec.inputs["x"], rec.inputs["flag"] = x, flag
        machine.tick()
        seen.append((machine.configuration, machine.done))
    return machine.trace, rec.calls, seen


numbers = st.floats(-10, 10, allow_nan=False, width=32).map(float)
# Mostly values compiling accepts (the refused ones are the next tests' business), some at its edges.
ranges = {"lim": st.floats(0.1, 10), "off": numbers, "hold": st.floats(0.01, 1.99), "rate": numbers,
          "gate": st.floats(3.01, 10)}
accepted = st.fixed_dictionaries({}, optional={n: ranges[n].map(float) for n in NAMES})
values_of = st.fixed_dictionaries({}, optional={n: numbers for n in NAMES})
scripts = st.lists(st.tuples(st.sampled_from([0.02, 0.1, 0.4]), numbers, st.booleans()), min_size=1, max_size=40)


@settings(max_examples=60, deadline=None, suppress_health_check=[FIXTURES])
@given(values=accepted, script=scripts)
def test_a_bound_chart_runs_as_the_chart_compiled_with_its_values(write, vocab, recorder, values, script):
    fresh, bound = _charts(write, vocab, values)
    if isinstance(fresh, SpecError):  # compiling refuses these values: binding must not take them
        assert bound is None
        return
    assert bound is not None  # these values decide as the template's did
    assert bound.spec.parameters == fresh.spec.parameters
    assert _run(bound, recorder, script) == _run(fresh, recorder, script)


def _structure(chart) -> tuple:
    nodes = tuple((n.path, n.parent, tuple(n.children), n.initial, tuple(n.edges), len(n.enter), len(n.during),
                   len(n.exit), len(n.bindings), n.terminal) for n in chart.nodes)
    edges = tuple((e.source, e.target, e.after is None, e.when is None or e.when.const, e.instance) for e in chart.edges)
    return nodes, edges, tuple(sorted(chart.values)), len(chart.decisions), chart.engine_class


@settings(max_examples=25, deadline=None, suppress_health_check=[FIXTURES])
@given(a=values_of, b=values_of)
def test_the_compiled_structure_is_the_same_for_any_numbers(write, vocab, a, b):
    write("inner", INNER)
    path = write("t", CHART)
    charts = []
    for values in (a, b):
        try:
            charts.append(statecharts.compile(statecharts.load(path, overrides=values), vocab))
        except SpecError:
            return
    same_truths = all(d.ask(charts[0].values) == d.ask(charts[1].values) for d in charts[0].decisions)
    if same_truths:
        assert _structure(charts[0]) == _structure(charts[1])


def test_values_compiling_refuses_are_not_bound(write, vocab):
    for values in ({"hold": 3.0}, {"hold": -0.5}, {"lim": 0.0}):  # a constraint, a timer, a divisor
        fresh, bound = _charts(write, vocab, values)
        assert isinstance(fresh, SpecError) and bound is None
    _, bound = _charts(write, vocab, {"gate": 1.0})  # a constant guard turned false: compiled afresh
    assert bound is None
    _, bound = _charts(write, vocab, {"lim": float("nan")})
    assert bound is None


def test_hard_compiles_to_one_structure_whatever_its_numbers(robot_vocabulary):
    from proactive_hri.runtime.paths import behaviours_dir

    charts = [statecharts.compile(statecharts.load(behaviours_dir() / "hard.yaml", overrides={
        "robot_goal": 1, "F_abort": f, "agree_hold": h}), robot_vocabulary) for f, h in ((20.0, 0.5), (35.5, 0.9))]
    assert _structure(charts[0]) == _structure(charts[1])
    assert ("common", "F_abort") in charts[0].values
    bound = charts[0].bind({("common", "F_abort"): 35.5, ("hard", "agree_hold"): 0.9})
    assert bound is not None and bound.spec.parameters == charts[1].spec.parameters
