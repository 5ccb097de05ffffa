"""The graph analysis on generated charts: eventless cycles against a brute-force oracle,
strongly connected components against mutual reachability, and the charts that must pass."""

import itertools

from hypothesis import given, settings, strategies as st

from proactive_hri import statecharts
from proactive_hri.statecharts.analysis import MAX_ATOMS, strongly_connected
from proactive_hri.statecharts.bench_check import chain_chart, dense_chart

from .conftest import VOCAB

# guard text -> its value for (flag, x); x in {0, 2} covers both sides of `x > 1`
GUARDS = {
    None: lambda f, x: True, "true": lambda f, x: True, "false": lambda f, x: False,
    "flag": lambda f, x: f, "not flag": lambda f, x: not f, "x > 1": lambda f, x: x > 1,
    "x <= 1": lambda f, x: x <= 1, "flag and x > 1": lambda f, x: f and x > 1,
    "flag or x > 1": lambda f, x: f or x > 1, "not flag and x <= 1": lambda f, x: not f and x <= 1,
    "x > 1 and not x > 1": lambda f, x: False,
}


@st.composite
def charts(draw):
    """A chart of top-level states s0..s(n-1), optionally a compound `c` of leaves t0..t(m-1), and a
    final `end`. Returns (yaml text, {leaf: [(leaf entered, guard)]} of the eventless transitions)."""
    n = draw(st.integers(1, 5))
    m = draw(st.integers(0, 3))
    tops = [f"s{i}" for i in range(n)] + (["c"] if m else [])
    inner = [f"t{i}" for i in range(m)]

    def transitions(targets):
        result = []
        for _ in range(draw(st.integers(0, 3))):
            target = draw(st.sampled_from(targets))
            guard = draw(st.sampled_from(sorted(GUARDS, key=str)))
            timed = draw(st.booleans()) and draw(st.booleans())
            result.append((target, guard, timed))
        return result

    own = {s: transitions(tops) for s in tops if s != "c"}
    own.update({t: transitions(tops + inner) for t in inner})
    compound = transitions(tops) if m else []

    def text_of(ts, extra):
        items = [f"{{to: {t}" + (f", when: {g}" if g else "") + (", after: 1" if timed else "") + "}"
                 for t, g, timed in ts] + extra
        return "[" + ", ".join(items) + "]"

    lines = ["statechart: t", "initial: s0", "states:"]
    for s in tops:
        if s == "c":
            lines.append(f"  c:\n    initial: t0\n    transitions: {text_of(compound, [])}\n    states:")
            for t in inner:
                lines.append(f"      {t}: {{transitions: {text_of(own[t], ['{to: end, after: 2}'])}}}")
        else:
            reach = [f"{{to: {u}, after: 3}}" for u in tops] if s == "s0" else []
            lines.append(f"  {s}: {{transitions: {text_of(own[s], ['{to: end, after: 2}'] + reach)}}}")
    lines.append("  end: {final: true}")
    entry = {s: s for s in tops} | {"c": "t0"} | {t: t for t in inner}
    every = {s: [(entry[t], g, timed) for t, g, timed in own[s]] for s in own}
    for t in inner:
        every[t] += [(entry[u], g, timed) for u, g, timed in compound]
    seen = (set(tops) - {"c"}) | ({"t0"} if m else set())  # the timers of s0 enter every top-level state
    work = list(seen)
    while work:
        for w, _, _ in every[work.pop()]:
            if w not in seen:
                seen.add(w)
                work.append(w)
    graph = {s: [(w, g) for w, g, timed in every[s] if not timed] for s in seen}
    return "\n".join(lines) + "\n", graph


def has_cycle(graph, enabled) -> bool:
    """Is there a cycle among the edges `enabled(guard)` lets through? (Kahn: peel what has no way on.)"""
    live = {v: [w for w, g in graph[v] if enabled(g)] for v in graph}
    changed = True
    while changed:
        changed = False
        for v in list(live):
            if not any(w in live for w in live[v]):
                del live[v]
                changed = True
    return bool(live)


def loops(graph) -> bool:
    return any(has_cycle(graph, lambda g: GUARDS[g](f, x)) for f, x in itertools.product((False, True), (0, 2)))


def cycle_errors(text):
    spec = statecharts.loads(text, "t.yaml")
    return [d for d in statecharts.lint(spec, VOCAB) if d.message.startswith("eventless cycle")]


@settings(max_examples=300, deadline=None)
@given(charts())
def test_eventless_cycles_match_a_brute_force_oracle(chart):
    text, graph = chart
    assert bool(cycle_errors(text)) == loops(graph), text


@given(st.dictionaries(st.integers(0, 7), st.lists(st.integers(0, 7), max_size=4), max_size=8))
def test_strongly_connected_components_are_mutual_reachability(edges):
    graph = {v: [(w, None) for w in edges.get(v, []) if w in edges] for v in edges}

    def reach(v):
        seen, work = set(), [v]
        while work:
            for w, _ in graph[work.pop()]:
                if w not in seen:
                    seen.add(w)
                    work.append(w)
        return seen

    r = {v: reach(v) for v in graph}
    expected = {frozenset(w for w in graph if w == v and v in r[v] or (w in r[v] and v in r[w])) for v in graph if v in r[v]}
    assert {frozenset(c) for c in strongly_connected(graph)} == expected


def test_a_long_chain_and_a_dense_chart_pass():
    vocab = statecharts.Vocabulary.of(statecharts.InputDecl("x", "number"), statecharts.InputDecl("flag", "bool"))
    for text in (chain_chart(3000), dense_chart(41)):
        errors = [d for d in statecharts.lint(statecharts.loads(text, "g.yaml"), vocab) if d.severity == "error"]
        assert errors == []


def ring(guards) -> str:
    lines = ["statechart: t", "initial: s0", "states:"]
    for i, g in enumerate(guards):
        lines.append(f"  s{i}: {{transitions: [{{to: s{(i + 1) % len(guards)}, when: {g}}}, {{to: end, after: 1}}]}}")
    return "\n".join(lines + ["  end: {final: true}"]) + "\n"


def test_beyond_max_atoms_a_cycle_it_cannot_rule_out_is_rejected():
    guards = [f"x > {i}" for i in range(MAX_ATOMS + 3)]
    (error,) = cycle_errors(ring(guards))
    assert "cannot rule out" in error.message and error.where.line == 4


def test_beyond_max_atoms_the_most_shared_atom_still_proves_exclusion():
    guards = [f"flag and x > {i}" for i in range(MAX_ATOMS + 3)] + ["not flag"]
    assert cycle_errors(ring(guards)) == []
