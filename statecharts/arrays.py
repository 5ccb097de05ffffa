"""A chart's guards and `during` actions evaluated for many machines at once.

The lock-step engine runs hundreds of machines in step, and at most HLC ticks a machine fires
nothing: every guard of its active configuration is false, and only its `during` actions run.
`ArrayPlan` answers "which machines fire?" for all of them together, from the expressions' data
form (`Compiled.ir`), over arrays with one entry per machine; only the machines that fire enter
`Machine.tick()`. The application runs the other machines' `during` actions on its own arrays
(the plan lists them per active leaf, their arguments evaluated here).

What the arrays hold is the application's (`Values`): its inputs by name, the vocabulary's
functions in array form, the machines' include slots, their bound parameters' values and the
clock and entry times their timers read. A goal is an int, -1 for none. Every operation is the
one the machine's own closure performs, element by element (+ - * / and comparisons are exact;
`min`, `max` and `clip` choose as Python's do), so an answer is the machine's own. A divisor that
is zero for a machine marks it `unsafe`: its own tick decides (it raises there, unless a
short-circuit spares it).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .compiler import TIMER_EPSILON


@dataclass
class Values:
    """What the expressions of one plan read, each an array over the machines (or a number)."""

    inputs: dict  # input name -> array
    functions: dict  # vocabulary function name -> function of arrays
    slots: np.ndarray  # (plan.slots, n): the include slots' values (a goal: its index, -1: none)
    bound: np.ndarray  # (plan.bound, n): each machine's value of each bound constant
    clock: np.ndarray  # each machine's clock
    entered: np.ndarray  # (plan.owners, n): when each timer's owner state was last entered
    unsafe: np.ndarray | None = None  # set where a divisor is zero


def _min(a, b):
    return np.where(b < a, b, a)  # Python's min keeps the first unless the second is smaller


def _max(a, b):
    return np.where(b > a, b, a)


def _clip(x, lo, hi):
    return np.where(x < lo, lo, np.where(x > hi, hi, x))


BUILTINS = {"min": _min, "max": _max, "abs": np.abs, "clip": _clip}


@dataclass(eq=False)
class ArrayPlan:
    """The guards and durings of one compiled chart (its bound copies share it), per active leaf."""

    guards: list  # per transition: (its source state's node index, its guard's ir with the timer; None: always true)
    node_durings: list  # (node index, ((action name, argument irs), ...)) of each state with durings, outermost first
    bound: list = field(default_factory=list)  # the bound constants' `at` functions, by table row
    slots: list = field(default_factory=list)  # the include slots read, by table row
    owners: list = field(default_factory=list)  # the timers' owner states, by table row
    inputs: set = field(default_factory=set)
    functions: set = field(default_factory=set)
    actions: set = field(default_factory=set)  # the `during` actions
    _rows: dict = field(default_factory=dict)  # id of an `at` / ("slot", i) / ("owner", i) -> table row
    _in_node: list = field(default_factory=list)  # per node: a bool per leaf node, whether the node is in its chain

    def bound_values(self, params) -> list:
        """One machine's value of each bound constant (its `params`: `Machine.params`)."""
        return [float(at(params)) for at in self.bound]

    def evaluate(self, ir, values: Values):
        kind = ir[0]
        if kind == "const":
            return -1 if ir[1] is None else ir[1]
        if kind == "input":
            return values.inputs[ir[1]]
        if kind == "bound":
            return values.bound[self._rows[id(ir[1])]]
        if kind == "slot":
            return values.slots[self._rows[("slot", ir[1])]]
        if kind == "timer":  # ("timer", owner, threshold ir, when ir or None)
            due = values.clock - values.entered[self._rows[("owner", ir[1])]] >= self.evaluate(ir[2], values)
            return due if ir[3] is None else due & self.evaluate(ir[3], values)
        if kind == "not":
            return ~np.asarray(self.evaluate(ir[1], values), dtype=bool)
        if kind == "neg":
            return -self.evaluate(ir[1], values)
        if kind == "pos":
            return +self.evaluate(ir[1], values)
        if kind == "op":
            return ir[1](self.evaluate(ir[2], values), self.evaluate(ir[3], values))
        if kind == "div":
            a, b = self.evaluate(ir[1], values), self.evaluate(ir[2], values)
            zero = np.asarray(b) == 0
            if np.count_nonzero(zero):
                values.unsafe = zero if values.unsafe is None else values.unsafe | zero
            return a / np.where(zero, 1.0, b)
        if kind == "all":
            result = self.evaluate(ir[1][0], values)
            for part in ir[1][1:]:
                result = result & self.evaluate(part, values)
            return result
        if kind == "any":
            result = self.evaluate(ir[1][0], values)
            for part in ir[1][1:]:
                result = result | self.evaluate(part, values)
            return result
        args = [self.evaluate(a, values) for a in ir[2]]
        return BUILTINS[ir[1]](*args) if kind == "builtin" else values.functions[ir[1]](*args)

    def firing(self, leaf: np.ndarray, values: Values) -> np.ndarray:
        """Where a machine at `leaf` (its active leaf's index, per machine) has a true guard: a
        transition can fire wherever its source state is active."""
        fires = np.zeros(len(leaf), dtype=bool)
        for source, ir in self.guards:
            here = self.in_state(source, leaf)
            if not np.count_nonzero(here):
                continue
            truth = True if ir is None else self.evaluate(ir, values)
            fires |= here & truth
        return fires

    def in_state(self, node: int, leaf: np.ndarray) -> np.ndarray:
        """Where `node` is active (in the chain of each machine's leaf)."""
        return self._in_node[node][leaf]


def array_plan(chart) -> ArrayPlan:
    """The plan of a compiled chart, made once for it and its bound copies."""
    if "array_plan" not in chart.shared:
        chart.shared["array_plan"] = _build(chart)
    return chart.shared["array_plan"]


def _build(chart) -> ArrayPlan:
    nodes = chart.nodes
    guards = []
    for e in chart.edges:
        if e.when is None:
            when = None
        elif e.when.const:  # its truth is the same in every binding (the compiler decided on it)
            when = ("const", bool(e.when.value))
        else:
            when = e.when.ir
        if e.after is None:
            guards.append((e.source, when))
            continue
        if e.timer is not None:
            at = e.timer.at
            threshold = ("bound", lambda params, at=at: float(at(params)) - TIMER_EPSILON, "number")
        else:
            threshold = ("const", e.after - TIMER_EPSILON)
        guards.append((e.source, ("timer", e.source, threshold, when)))
    node_durings = []
    for node in sorted(nodes, key=lambda n: n.depth):  # a machine's states in its chain's order
        durings = []
        for call, make in zip(node.state.during, node.during):
            durings.append((call.name, tuple(a.ir for a in make.arguments)))
        if durings:
            node_durings.append((node.index, tuple(durings)))
    plan = ArrayPlan(guards, node_durings)
    for _, ir in guards:
        if ir is not None:
            _collect(plan, ir)
    for _, durings in node_durings:
        for name, args in durings:
            plan.actions.add(name)
            for ir in args:
                _collect(plan, ir)
    plan._in_node = [np.zeros(len(nodes), dtype=bool) for _ in nodes]
    for leaf, chain in chart.chains.items():
        for s in chain:
            plan._in_node[s][leaf] = True
    return plan


def _collect(plan: ArrayPlan, ir) -> None:
    """Number the bound constants, slots and timer owners `ir` reads; note its inputs and functions."""
    kind = ir[0]
    if kind == "bound" and id(ir[1]) not in plan._rows:
        plan._rows[id(ir[1])] = len(plan.bound)
        plan.bound.append(ir[1])
    elif kind == "slot" and ("slot", ir[1]) not in plan._rows:
        plan._rows[("slot", ir[1])] = len(plan.slots)
        plan.slots.append(ir[1])
    elif kind == "input":
        plan.inputs.add(ir[1])
    elif kind == "timer":
        if ("owner", ir[1]) not in plan._rows:
            plan._rows[("owner", ir[1])] = len(plan.owners)
            plan.owners.append(ir[1])
        _collect(plan, ir[2])
        if ir[3] is not None:
            _collect(plan, ir[3])
    elif kind in ("not", "neg", "pos"):
        _collect(plan, ir[1])
    elif kind == "op":
        _collect(plan, ir[2])
        _collect(plan, ir[3])
    elif kind == "div":
        _collect(plan, ir[1])
        _collect(plan, ir[2])
    elif kind in ("all", "any"):
        for part in ir[1]:
            _collect(plan, part)
    elif kind in ("builtin", "call"):
        if kind == "call":
            plan.functions.add(ir[1])
        for part in ir[2]:
            _collect(plan, part)

