"""Running compiled charts: the tick, timers in simulated time, nesting, includes, and the engine traps."""

import threading
import time

import pytest

from proactive_hri import statecharts
from proactive_hri.statecharts import RunawayError

NESTED = """
statechart: t
parameters: {k: 2.0, hold: 0.5}
initial: outer
states:
  outer:
    enter: [push(1)]
    during: push(10)
    exit: [push(-1)]
    initial: a
    states:
      a:
        enter: [push(2)]
        during: push(20)
        exit: [push(-2)]
        transitions:
          - {to: b, when: flag}
      b:
        during: push(30)
        transitions:
          - {to: a, when: not flag}
    transitions:
      - {to: done, after: hold}
      - {to: done, when: x > k}
  done: {final: true, enter: act}
"""


def test_start_enters_the_initial_configuration(build):
    chart, rec, m = build(NESTED)
    assert m.configuration == ("outer", "outer.a") and m.leaf == "outer.a" and not m.done and m.final is None
    assert rec.calls == [("push", 1), ("push", 2)]
    assert chart.configurations == {("outer", "outer.a"), ("outer", "outer.b"), ("done",)}


def test_transitions_fire_only_inside_tick(build):
    chart, rec, m = build(NESTED, flag=True)  # the guard is true from the start
    assert m.leaf == "outer.a"
    m.tick()
    assert m.leaf == "outer.b"


def test_tick_runs_during_outermost_first_after_the_transitions(build):
    chart, rec, m = build(NESTED)
    rec.calls.clear()
    m.tick()
    assert rec.calls == [("push", 10), ("push", 20)]
    rec.calls.clear()
    rec.inputs["flag"] = True
    m.tick()
    assert rec.calls == [("push", -2), ("push", 10), ("push", 30)]  # exit a, then b's configuration


def test_compound_timer_counts_from_the_compounds_entry(build):
    chart, rec, m = build(NESTED)
    for i in range(1, 25):  # switching sub-states does not restart outer's timer
        rec.t = i * 0.02
        rec.inputs["flag"] = bool(i % 2)
        m.tick()
    assert m.leaf.startswith("outer.")
    rec.t = 0.5
    m.tick()
    assert m.done and m.final == "done"
    assert m.trace[-1] == (0.5, "outer", "done")
    assert rec.calls[-2:] == [("push", -1), ("act",)]  # outer's exit, then done's entry


def test_exit_order_is_innermost_first(build):
    chart, rec, m = build(NESTED, x=5.0)
    rec.calls.clear()
    m.tick()
    assert rec.calls == [("push", -2), ("push", -1), ("act",)]
    assert m.final == "done"


def test_timers_use_the_bindings_clock_not_wall_time(build):
    chart, rec, m = build(NESTED)
    threads = threading.active_count()
    time.sleep(0.6)  # more than `hold` of wall time
    m.tick()
    assert m.leaf == "outer.a" and threading.active_count() == threads


def test_trace_records_every_transition_of_a_macrostep(build):
    text = """
    statechart: t
    initial: a
    states:
      a: {transitions: [{to: b, when: flag}]}
      b: {transitions: [{to: c, when: x > 1}]}
      c: {final: true}
    """
    chart, rec, m = build(text, flag=True, x=2.0)
    rec.t = 1.0
    m.tick()
    assert m.trace == [(1.0, "a", "b"), (1.0, "b", "c")] and m.final == "c"


def test_same_names_in_sibling_compounds_do_not_collide(build):
    text = """
    statechart: t
    initial: p
    states:
      p:
        initial: x
        states:
          x: {enter: push(1), transitions: [{to: q, when: flag}]}
      q:
        initial: x
        states:
          x: {enter: push(2), transitions: [{to: end, when: not flag}]}
      end: {final: true}
    """
    chart, rec, m = build(text)
    rec.inputs["flag"] = True
    m.tick()
    assert m.configuration == ("q", "q.x") and rec.calls == [("push", 1), ("push", 2)]
    rec.inputs["flag"] = False
    m.tick()
    assert m.final == "end"


def test_many_generated_guards_each_keep_their_own_logic(build):
    """The engine caches signatures by qualname: every guard must still run its own closure."""
    states = "\n".join(f"  s{i}: {{transitions: [{{to: s{i + 1}, when: x == {i}}}]}}" for i in range(20))
    text = f"statechart: t\ninitial: s0\nstates:\n{states}\n  s20: {{final: true}}\n"
    chart, rec, m = build(text)
    for i in range(20):
        rec.inputs["x"] = i + 100
        m.tick()
        assert m.leaf == f"s{i}"
        rec.inputs["x"] = i
        m.tick()
        assert m.leaf == f"s{i + 1}"


def test_compiling_twice_and_running_two_machines_are_independent(write, vocab, recorder):
    spec = statecharts.load(write("t", NESTED))
    a, b = statecharts.compile(spec, vocab), statecharts.compile(spec, vocab)
    ra, rb = recorder(), recorder()
    ma, mb = a.start(ra.bindings()), a.start(rb.bindings())
    mc = b.start(recorder(flag=True).bindings())
    ra.inputs["flag"] = True
    ma.tick(), mb.tick(), mc.tick()
    assert (ma.leaf, mb.leaf, mc.leaf) == ("outer.b", "outer.a", "outer.b")


def test_the_engine_takes_the_first_true_guard_innermost_first_and_asks_no_false_one_again(write, vocab, recorder):
    text = """
    statechart: t
    initial: outer
    states:
      outer:
        initial: a
        states:
          a:
            transitions:
              - {to: b, when: gain(1) > 5}
              - {to: c, when: flag}
          b: {}
          c: {}
        transitions:
          - {to: d, when: flag}
      d: {final: true}
    """
    chart = statecharts.compile(statecharts.load(write("t", text)), vocab)
    rec = recorder(flag=True)
    bindings = rec.bindings()
    asked = []
    gain = bindings.functions["gain"]
    bindings.functions["gain"] = lambda k: asked.append(k) or gain(k)
    m = chart.start(bindings)
    m.tick()
    # a's own second transition before its parent's, then the macrostep goes on from c
    assert [(src, dst) for _, src, dst in m.trace] == [("outer.a", "outer.c"), ("outer", "d")] and m.leaf == "d"
    assert asked == [1]  # the fast path's one evaluation of the false guard: the engine did not repeat it


def test_self_transition_reenters_and_restarts_its_timer(build):
    text = """
    statechart: t
    initial: a
    states:
      a:
        enter: act
        transitions:
          - {to: a, after: 1, when: flag}
          - {to: end, after: 1.5}
      end: {final: true}
    """
    chart, rec, m = build(text, flag=True)
    rec.t = 1.0
    m.tick()
    assert rec.calls == [("act",), ("act",)] and m.trace == [(1.0, "a", "a")]
    rec.inputs["flag"] = False
    rec.t = 2.0
    m.tick()
    assert m.leaf == "a"  # 1 s since re-entry, not 2
    rec.t = 2.5
    m.tick()
    assert m.final == "end"


def test_include_binds_parameters_on_entry_and_its_finals_end_the_machine(write, vocab, recorder):
    write("sub", """
    statechart: sub
    parameters: {target: null, gain_k: 1}
    initial: go
    states:
      go:
        enter: point(target)
        during: push(gain_k)
        transitions: [{to: hit, when: near(target)}, {to: miss, when: x < 0}]
      hit: {final: true}
      miss: {final: true}
    """.replace("\n    ", "\n"))
    path = write("t", """
    statechart: t
    initial: wait
    states:
      wait: {transitions: [{to: run, when: flag}]}
      run:
        include: sub
        with: {target: seen, gain_k: 3}
    """.replace("\n    ", "\n"))
    chart = statecharts.compile(statecharts.load(path), vocab)
    rec = recorder(seen=1)
    m = chart.start(rec.bindings())
    rec.inputs["flag"] = True
    m.tick()
    assert m.configuration == ("run", "run.go") and rec.calls == [("point", 1), ("push", 3)]
    rec.inputs["seen"] = 2  # the binding was evaluated on entry
    rec.near_goal = 1
    m.tick()
    assert m.done and m.final == "run.hit"


def test_included_final_with_an_enclosing_way_out_is_not_done(write, vocab, recorder):
    write("sub", "statechart: sub\ninitial: go\nstates:\n  go: {transitions: [{to: end, when: flag}]}\n"
                 "  end: {final: true}\n")
    path = write("t", "statechart: t\ninitial: run\nstates:\n  run:\n    include: sub\n"
                      "    transitions: [{to: out, when: x > 1}]\n  out: {final: true}\n")
    chart = statecharts.compile(statecharts.load(path), vocab)
    rec = recorder(flag=True)
    m = chart.start(rec.bindings())
    m.tick()
    assert m.leaf == "run.end" and not m.done
    rec.inputs["x"] = 2.0
    m.tick()
    assert m.final == "out"


def test_runaway_loops_through_actions_are_stopped(write, vocab):
    """Actions that flip the inputs a guard reads can loop; the machine stops and says so."""
    text = """
    statechart: t
    initial: a
    states:
      a: {enter: push(0), transitions: [{to: b, when: flag}]}
      b: {enter: push(1), transitions: [{to: a, when: not flag}]}
    """
    chart = statecharts.compile(statecharts.load(write("t", text.replace("\n    ", "\n"))), vocab)
    inputs = {"x": 0.0, "flag": False, "seen": None}
    actions = {a: (lambda *args: None) for a in vocab.actions}
    actions["push"] = lambda v: inputs.__setitem__("flag", v == 0)
    m = chart.start(statecharts.Bindings(inputs, actions, {"near": bool, "gain": abs}, lambda: 0.0))
    with pytest.raises(RunawayError, match="more than 1000 transitions in one tick"):
        m.tick()


def test_exceptions_in_actions_reach_the_caller(build, write, vocab, recorder):
    chart, rec, m = build(NESTED)
    rec2 = recorder()
    b = rec2.bindings()
    b.actions["act"] = lambda: 1 / 0
    m2 = chart.start(b)
    rec2.inputs["x"] = 5.0
    with pytest.raises(ZeroDivisionError):
        m2.tick()


def test_missing_bindings_are_named(build, recorder):
    chart, rec, m = build(NESTED)
    b = recorder().bindings()
    del b.actions["push"]
    with pytest.raises(ValueError, match="lack action 'push'"):
        chart.start(b)


def test_unbound_required_parameter_cannot_start(write, vocab, recorder):
    spec = statecharts.load(write("t", "statechart: t\nparameters: {g: null}\ninitial: a\nstates:\n"
                                       "  a: {enter: point(g), transitions: [{to: b, when: flag}]}\n  b: {final: true}\n"),
                            require_bound=False)
    chart = statecharts.compile(spec, vocab)
    with pytest.raises(statecharts.SpecError, match="unbound required parameters: g"):
        chart.start(recorder().bindings())
