"""A chart's guards and durings over many machines at once (`statecharts.arrays`) answer as each
machine's own closures do, for random inputs, bindings, clocks and slots.

Every guard of a chart that uses every expression form (arithmetic, a divisor known only while
running, builtins, chained comparisons, goals and `none`, and/or/not, a function, bound timers and
an include's slot) is evaluated machine by machine through its closure and once over arrays; each
machine's truth must be the arrays' element, and a machine whose closure raises (a zero divisor)
must be marked unsafe. The durings' arguments likewise, bit for bit (NaN matches NaN).
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from proactive_hri import statecharts
from proactive_hri.statecharts.arrays import Values, array_plan
from proactive_hri.statecharts.expressions import ExpressionError

INNER = """
statechart: inner
parameters:
  k: 1.0
  mark: g1
states:
  work:
    during: push(k * 2 - x)
    transitions:
      - {to: done, when: x > k or near(mark)}
  done: {final: true}
initial: work
"""

CHART = """
statechart: t
parameters:
  lim: 4.0
  off: 0.5
  hold: 0.3
  target: g2
states:
  idle:
    during:
      - push(clip(x, 0 - off, lim))
      - push(min(x, lim) / 2)
      - push(-x + abs(x - off))
    transitions:
      - {to: busy, when: x > lim - off and flag}
      - {to: wait, when: seen != none and seen == target and not flag}
      - {to: busy, when: 0 < x / (x - lim) < 3}
  busy:
    during: push(max(x, off) * lim)
    transitions:
      - {to: idle, after: hold * 2, when: not flag or x < 0}
      - {to: sub, when: gain(off) > lim and seen == none}
      - {to: wait, after: 0.5}
  wait:
    transitions:
      - {to: idle, after: hold}
  sub:
    include: inner
    with: {k: lim * 2, mark: seen}
    transitions:
      - {to: idle, after: 0.2, when: not flag and x < off}
initial: idle
"""

NUMBERS = st.sampled_from([math.nan, math.inf, -math.inf, 0.0, -0.0, 4.0, 3.5, 2.0]) | st.floats(-10, 10)
GOALS = st.sampled_from([None, 0, 1, 2])
MACHINE = st.fixed_dictionaries({
    "x": NUMBERS, "flag": st.booleans(), "seen": GOALS, "near": GOALS,
    "t": st.floats(0, 5), "entered": st.lists(st.floats(0, 5), min_size=8, max_size=8),
    "slot": GOALS, "leaf": st.integers(0, 99), "lim": st.floats(0.5, 10), "off": st.floats(-2, 2), "hold": st.floats(0.01, 2),
})


def _goal(value):
    return -1 if value is None else value


def _machines(chart, recorder, draws):
    """A machine per draw, its chart bound to the draw's numbers, its inputs, clock, entries and slot set."""
    machines = []
    for d in draws:
        rec = recorder(x=d["x"], flag=d["flag"], seen=d["seen"])
        rec.near_goal, rec.t = d["near"], d["t"]
        bound = chart.bind({("t", "lim"): d["lim"], ("t", "off"): d["off"], ("t", "hold"): d["hold"]})
        machine = bound.start(rec.bindings())
        machine.entered[:] = d["entered"][:len(machine.entered)]
        machine.slots[:] = [d["slot"]] * len(machine.slots)  # (a goal slot: an index or none)
        machines.append((machine, rec))
    return machines


def _values(plan, machines, draws) -> Values:
    near = np.array([_goal(d["near"]) for d in draws])
    functions = {"near": lambda g: (g >= 0) & (g == near), "gain": lambda k: 2.0 * k}
    inputs = {"x": np.array([d["x"] for d in draws]), "flag": np.array([d["flag"] for d in draws]),
              "seen": np.array([_goal(d["seen"]) for d in draws])}
    n = len(draws)
    slots = _table([[_goal(m.slots[i]) for m, _ in machines] for i in plan.slots], n)
    bound = _table([[plan.bound_values(m.params)[j] for m, _ in machines] for j in range(len(plan.bound))], n)
    entered = _table([[m.entered[i] for m, _ in machines] for i in plan.owners], n)
    return Values(inputs, functions, slots, bound, np.array([d["t"] for d in draws]), entered)


def _table(rows: list, n: int) -> np.ndarray:
    return np.array(rows, dtype=float).reshape(len(rows), n)


def _same(a: float, b: float) -> bool:
    return (a != a and b != b) or (a == b and math.copysign(1, a) == math.copysign(1, b))


def _chart(write, vocab):
    write("inner", INNER)
    chart = statecharts.compile(statecharts.load(write("t", CHART)), vocab)
    return chart, array_plan(chart)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(draws=st.lists(MACHINE, min_size=1, max_size=12))
def test_every_guard_over_arrays_answers_as_each_machines_closure(write, vocab, recorder, draws):
    chart, plan = _chart(write, vocab)
    machines = _machines(chart, recorder, draws)
    for k, edge in enumerate(chart.edges):
        values = _values(plan, machines, draws)
        with np.errstate(all="ignore"):  # as in the engine: NaN and infinities propagate
            source, ir = plan.guards[k]
            assert source == edge.source
            truth = True if ir is None else plan.evaluate(ir, values)
        truth = np.broadcast_to(truth, len(draws))
        unsafe = np.zeros(len(draws), bool) if values.unsafe is None else values.unsafe
        for i, (machine, _) in enumerate(machines):
            try:
                expected = bool(edge.make(machine)())
            except ExpressionError:
                assert unsafe[i], f"{edge.label}: machine {i} raises, the arrays did not mark it unsafe"
                continue
            if not unsafe[i]:
                assert bool(truth[i]) == expected, f"guard `{edge.label}`, machine {i}: {draws[i]}"


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(draws=st.lists(MACHINE, min_size=1, max_size=12))
def test_a_machine_fires_where_a_guard_of_its_active_states_is_true(write, vocab, recorder, draws):
    chart, plan = _chart(write, vocab)
    machines = _machines(chart, recorder, draws)
    leaves = sorted(chart.chains)
    leaf = np.array([leaves[d["leaf"] % len(leaves)] for d in draws])
    values = _values(plan, machines, draws)
    with np.errstate(all="ignore"):
        fires = plan.firing(leaf, values)
    unsafe = np.zeros(len(draws), bool) if values.unsafe is None else values.unsafe
    for i, (machine, _) in enumerate(machines):
        chain = chart.chains[int(leaf[i])]
        for node in chart.nodes:
            assert bool(plan.in_state(node.index, leaf)[i]) == (node.index in chain)
        if unsafe[i]:
            continue
        truths = [bool(edge.make(machine)()) for edge in chart.edges if edge.source in chain]  # (raising: unsafe)
        assert bool(fires[i]) == any(truths), f"machine {i} at {chart.nodes[int(leaf[i])].path}: {draws[i]}"


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(draws=st.lists(MACHINE, min_size=1, max_size=12))
def test_every_durings_argument_over_arrays_is_each_machines_bit_for_bit(write, vocab, recorder, draws):
    chart, plan = _chart(write, vocab)
    machines = _machines(chart, recorder, draws)
    for node, durings in plan.node_durings:
        for j, (name, args) in enumerate(durings):
            values = _values(plan, machines, draws)
            with np.errstate(all="ignore"):
                got = [np.broadcast_to(plan.evaluate(a, values), len(draws)) for a in args]
            for i, (machine, rec) in enumerate(machines):
                rec.calls.clear()
                chart.nodes[node].during[j](machine)()
                expected = rec.calls[0][1:]
                for e, g in zip(expected, got):
                    assert _same(float(e), float(g[i])), f"{chart.nodes[node].path}: {name} argument, machine {i}"


def test_a_plan_is_made_once_for_a_chart_and_its_bound_copies(write, vocab):
    chart, plan = _chart(write, vocab)
    assert array_plan(chart.bind({("t", "lim"): 2.0})) is plan
    assert plan.actions == {"push"} and plan.functions == {"near", "gain"} and plan.inputs == {"x", "flag", "seen"}
    assert len(plan.owners) == 3 and len(plan.slots) == 1
