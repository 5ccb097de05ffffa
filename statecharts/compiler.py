"""Spec + Vocabulary -> Chart: names resolved, types checked, the engine class built.

The spec tree (with included charts inlined) is flattened into `Node`s (states, by dotted
path) and `Edge`s (transitions). Every python-statemachine trap we know of (reproduced on 3.2.2) is handled here:
the definition dict is built fresh for every class (the factory mutates it); engine ids are
path-prefixed (`s_commit__nominal`) so same-named states in different compounds never collide;
every callback has the one signature `(model, **kw)` and dispatches by index into the running
`Machine`; eventless cycles that can loop within a tick are rejected (see `analysis.py`);
timers are guards over the application's clock, never `send(delay=)`; unknown targets, missing
initial states and unknown names are reported here with their YAML lines, before the engine
could fail with a bare `KeyError` or silently pick the first state.

Numeric parameters are bound per machine, not compiled in: a chart's closures read each one from
the machine's `params` when they are made (expressions.py), so `Chart.bind(values)` gives the same
compiled chart for other values, without compiling again -- a sweep or an estimate that draws
F_abort compiles its chart once. What compiling concluded from the values (a folded constant, a
timer's sign, a constraint) is kept as decisions; values that decide otherwise are not bound
(`bind` answers None) and the caller compiles for them, which reports their error as always.
"""

from __future__ import annotations

import functools
import ast
from dataclasses import dataclass, field
from typing import Callable

import math

from statemachine.exceptions import InvalidDefinition
from statemachine.io import create_machine_class_from_definition

from . import analysis, meaning
import copy
import dataclasses

from .expressions import (MAX_NUMBER, Compiled, Scope, Symbol, accepts, compile_action, compile_expr, goal_index,
                          is_goal_literal, type_of_value)
from .language import did_you_mean
from .machine import Machine, event_of, machine_shape
from .model import Spec, SpecError, State, Transition
from ..config.source import Where
from .vocabulary import Vocabulary

TIMER_EPSILON = 1e-9  # s: `after: 0.5` fires at t - t_entry >= 0.5 - 1e-9 (ticks of 0.02 s sum inexactly)


@dataclass
class Node:
    """One state of the flattened chart."""

    index: int
    path: str  # dotted, from the chart's root: "commit.nominal"
    name: str
    state: State
    parent: int | None
    depth: int
    chart: str  # name of the chart (top or included) that declares it
    instance: int  # which chart instance declares it (the top chart is 0, each include one more)
    children: list[int] = field(default_factory=list)
    initial: int | None = None
    edges: list[int] = field(default_factory=list)  # transitions declared on this state
    enter: list[Callable] = field(default_factory=list)  # action factories: env -> () -> None
    during: list[Callable] = field(default_factory=list)
    exit: list[Callable] = field(default_factory=list)
    bindings: list[tuple[int, Callable]] = field(default_factory=list)  # (slot, env -> () -> value) on entry
    terminal: bool = False  # a final state nothing leaves

    @property
    def engine_id(self) -> str:
        return "s_" + self.path.replace(".", "__")

    @property
    def atomic(self) -> bool:
        return not self.children

    @property
    def final(self) -> bool:
        return self.state.final

    @property
    def where(self) -> Where:
        return self.state.where


@dataclass
class Edge:
    """One transition: from `source` (the state that declares it) to `target`."""

    index: int
    source: int
    target: int
    transition: Transition
    when: Compiled | None
    after: float | None
    make: Callable  # env -> () -> bool, the guard incl. the timer
    instance: int = 0  # the chart instance that declares it (names in its guard belong to that scope)
    timer: Compiled | None = None  # `after` of bound parameters (read per machine); None: `after` as is

    @property
    def eventless_only(self) -> bool:
        """Guarded by `when` alone: may fire again within the same tick."""
        return self.after is None

    @property
    def label(self) -> str:
        parts = []
        if self.after is not None:
            parts.append(f"after {self.transition.after.text} s")
        if self.transition.when is not None:
            parts.append(f"when {self.transition.when.text}")
        return ", ".join(parts)


class Chart:
    """A compiled chart: the flattened nodes and edges and the engine class. `start()` runs one."""

    def __init__(self, spec: Spec, vocabulary: Vocabulary, nodes: list[Node], edges: list[Edge], roots: list[int],
                 initial: int, n_slots: int, unbound: list[str], warnings: list, goal_literals: dict | None = None,
                 tags: dict | None = None, outcomes: list | None = None, values: dict | None = None,
                 decisions: list | None = None):
        self.spec = spec
        # (declaring chart, name) -> value of each numeric parameter the machines read per binding
        self.values: dict = dict(values or {})
        self.decisions: list = list(decisions or [])
        self.vocabulary = vocabulary
        self.nodes = nodes
        self.edges = edges
        self.roots = roots
        self.initial = initial
        self.n_slots = n_slots
        self.unbound = unbound
        self.warnings = warnings
        # goal index -> where its literal (g1, g2, ...) is first written, in expressions or parameter values
        self.goal_literals: dict[int, Where] = dict(sorted((goal_literals or {}).items()))
        self.by_path = {n.path: n for n in nodes}
        self.tags: dict[str, frozenset] = tags or {n.path: frozenset() for n in nodes}  # path -> tags active there
        self.tag_names = tuple(sorted(set().union(*self.tags.values())))
        self.outcomes: list[meaning.Judgement] | None = outcomes  # None: the chart does not judge trials
        self.chains = {n.index: self._chain(n.index) for n in nodes if n.atomic}
        self.configurations = frozenset(tuple(nodes[i].path for i in chain) for chain in self.chains.values())
        self.shared: dict = {}  # what its bound copies share, made when first needed (statecharts/arrays.py)

    @functools.cached_property
    def engine_class(self):
        """The python-statemachine class, built on the first `start()` (`check` never needs it,
        and for a large chart it costs more than the rest of compiling); one per process for
        every chart of the same shape (the class holds no parameter value, see `_engine_class`)."""
        return _engine_class(self.spec.name, self.nodes, self.edges, self.roots, self.initial)

    @functools.cached_property
    def used_actions(self) -> set[str]:
        """The actions the chart's states call (a machine's vocabulary must hold each)."""
        return {c.name for n in self.nodes for kind in ("enter", "during", "exit") for c in getattr(n.state, kind)}

    @functools.cached_property
    def used_functions(self) -> set[str]:
        """The vocabulary's functions the chart's guards, action arguments and include bindings call."""
        exprs = [t.when for n in self.nodes for t in n.state.transitions if t.when is not None]
        exprs += [a for n in self.nodes for kind in ("enter", "during", "exit") for c in getattr(n.state, kind)
                  for a in c.args]
        exprs += [e for n in self.nodes if n.state.include for e in n.state.include.bindings.values()]
        names = {sub.func.id for e in exprs for sub in ast.walk(e.tree)
                 if isinstance(sub, ast.Call) and isinstance(sub.func, ast.Name)}
        return names & set(self.vocabulary.functions)

    def _chain(self, index: int) -> tuple[int, ...]:
        chain = []
        node: int | None = index
        while node is not None:
            chain.append(node)
            node = self.nodes[node].parent
        return tuple(reversed(chain))

    @property
    def name(self) -> str:
        return self.spec.name

    @property
    def max_goal(self) -> int | None:
        """The highest goal index a literal of this chart names (g3 -> 2), or None: a trial's goal
        layout must have more goals than that (`goal_literals` says where each is written)."""
        return max(self.goal_literals, default=None)

    @property
    def paths(self) -> tuple[str, ...]:
        return tuple(n.path for n in self.nodes)

    @property
    def initial_leaf(self) -> str:
        return self.nodes[analysis.entry_leaf(self.nodes, self.initial)].path

    def landing(self, path: str) -> str:
        """The atomic state a transition to `path` lands in (following initial sub-states)."""
        return self.nodes[analysis.entry_leaf(self.nodes, self.by_path[path].index)].path

    def bind(self, values: dict, where: dict | None = None) -> "Chart | None":
        """This chart with numeric parameters bound to other values ({(declaring chart, name): number},
        `where`: the same keys -> the line that set each, for errors about its value), sharing its
        compiled structure; its `spec` gives the bound values. None when a key is not a numeric
        parameter of the chart or the values decide something otherwise than compiling did (a
        constraint broken, a timer not positive, a zero divisor): compile for them instead."""
        if not values:
            return self
        if any(key not in self.values or not _number(value) for key, value in values.items()):
            return None
        params = {**self.values, **values}
        try:
            if any(d.ask(params) != d.answer for d in self.decisions):
                return None
        except Exception:  # noqa: BLE001 - any value compiling would refuse: let it say so
            return None
        self.engine_class, self.used_actions, self.used_functions, machine_shape(self)  # made once, shared by the copies
        bound = copy.copy(self)
        bound.values = params
        bound.spec = _bound_spec(self.spec, values, where or {})
        return bound

    def start(self, bindings):
        """Run a machine wired to `bindings`; enters the initial configuration (runs enter actions)."""
        if self.unbound:
            raise SpecError(f"chart {self.name!r} has unbound required parameters: {', '.join(self.unbound)}",
                            self.spec.where, hint="load it with overrides binding them")
        return Machine(self, bindings)

    def __repr__(self) -> str:
        return f"<Chart {self.name}: {len(self.nodes)} states, {len(self.edges)} transitions>"


# ---------------------------------------------------------------- the engine class


# Every callback has the one signature `(model)`: python-statemachine caches signatures by
# qualname and argument names, so generated closures must all look alike. Only the states that
# need a callback get one (each engine callback costs microseconds): an enter callback where there
# are enter actions, `with` bindings or `after` timers to start; an exit callback where there are
# exit actions. Transitions have no `cond`: each is its own event, sent only once its guard
# answered True (`Machine.tick`), which then records it (the trace, the active leaf, `done`).


def _number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value) \
        and abs(value) <= MAX_NUMBER


def _bound_spec(spec: Spec, values: dict, where: dict) -> Spec:
    """`spec` with its own parameters of `values` set as an override sets them (the included charts'
    copies are read through the chart's `values`)."""
    params = dict(spec.params)
    for name, p in spec.params.items():
        key = (p.origin, name)
        if key in values and p.bound_by != "with":
            params[name] = dataclasses.replace(p, value=values[key], bound_by="override",
                                               override_where=where.get(key, p.override_where))
    bound = copy.copy(spec)
    bound.params = params
    return bound


def _enter_cb(i: int):
    def enter(model):
        model.machine._on_enter(i)

    return enter


def _exit_cb(i: int):
    def exit_(model):
        model.machine._on_exit(i)

    return exit_


# shape -> engine class, this process's: charts that differ only in their values share one class, so no one chart
# can own it (building one costs milliseconds; a study compiles a chart per robot goal and grid point)
_ENGINE_CLASSES: dict = {}


def _engine_class(name: str, nodes: list[Node], edges: list[Edge], roots: list[int], initial: int):
    """The engine class of a chart's shape: its states, which of them have enter or exit
    callbacks, its transitions. The callbacks reach the running `Machine` by index through the
    engine's model (a `machine.Seat`), so no parameter value is in the class, and charts that
    differ only in their values (a trial's robot goal, a sweep's grid point) share one."""
    def shape(i: int, is_initial: bool) -> tuple:
        node = nodes[i]
        return (i, node.engine_id, bool(node.enter or node.bindings or any(edges[k].after is not None for k in node.edges)),
                bool(node.exit), is_initial, node.final,
                tuple(shape(c, c == node.initial) for c in node.children),
                tuple((k, nodes[edges[k].target].engine_id) for k in node.edges))

    key = (name, tuple(shape(r, r == initial) for r in roots))
    cls = _ENGINE_CLASSES.get(key)
    if cls is None:
        cls = _ENGINE_CLASSES[key] = _build_engine_class(name, key[1])
        cls.released = []  # instances finished machines gave back, seated again by the next start (machine._engine)
    return cls


def _build_engine_class(name: str, roots: tuple):
    def definition(shape: tuple) -> dict:
        i, _, enter, exit_, is_initial, final, children, transitions = shape
        d: dict = {}
        if enter:
            d["enter"] = [_enter_cb(i)]
        if exit_:
            d["exit"] = [_exit_cb(i)]
        if is_initial:
            d["initial"] = True
        if final:
            d["final"] = True  # top level: terminates the engine; nested: raises done.state.<parent>, unheard
        if children:
            d["states"] = {c[1]: definition(c) for c in children}
        if transitions:
            d["transitions"] = [{"target": target, "event": event_of(k)} for k, target in transitions]
        return d

    states = {r[1]: definition(r) for r in roots}  # a fresh dict each time
    try:
        return create_machine_class_from_definition(
            "".join(part.capitalize() for part in name.split("_")) + "Chart",
            states=states,
            catch_errors_as_events=False,  # exceptions in actions reach the caller
            validate_disconnected_states=False,  # the linter reports these with lines
            validate_trap_states=False,
            validate_final_reachability=False,
        )
    except InvalidDefinition as exc:  # pragma: no cover - the analysis rejects these first
        raise SpecError(f"the engine rejects chart {name!r}: {exc}") from None


# ---------------------------------------------------------------- compiling


class _Compiler:
    def __init__(self, spec: Spec, vocabulary: Vocabulary):
        self.spec = spec
        self.vocab = vocabulary
        self.nodes: list[Node] = []
        self.edges: list[Edge] = []
        self.errors: list[SpecError] = []
        self.n_slots = 0
        self.instances = 0
        self.roots: list[int] = []
        self.unbound: list[str] = []
        self.pending: list[tuple[Node, Transition, Scope, list[int]]] = []  # transitions to resolve
        self.goals: dict[int, Where] = {}  # goal literal index -> first place written
        self.goal_params: dict[int, set[str]] = {}  # id(spec) -> its parameters declared null and used as goals
        self.level_names: dict[int, dict[str, int]] = {}  # id(sibling list) -> {name: index}; the lists live on
        self.tag_scopes: list[tuple[str, Spec]] = [("", spec)]  # (path prefix, chart) whose `tags:` apply
        self.constraint_problems: set = set()
        self.decisions: list = []  # what compiling concluded from bound parameters' values
        self.values = _bindable(spec)  # (declaring chart, name) -> value: the numeric parameters bound per machine

    def fail(self, error: SpecError) -> None:
        self.errors.append(error)

    def scope(self, spec: Spec, bound: dict[str, Symbol] | None = None) -> Scope:
        symbols = {}
        for name, inp in self.vocab.inputs.items():
            symbols[name] = Symbol("input", inp.type, key=name, origin="input")
        for name, param in spec.params.items():
            if name in self.vocab.inputs:
                self.fail(SpecError(f"parameter {name!r} has the name of an input", param.where, key=name,
                                    hint="rename the parameter"))
                continue
            if bound and name in bound:
                symbols[name] = bound[name]
            elif param.value is None:
                if spec is self.spec:
                    self.unbound.append(name)
                symbols[name] = Symbol("const", "any", None, origin="parameter")
            elif is_goal_literal(param.value) or name in self.goal_parameters(spec):
                try:
                    index = goal_index(param.value)
                except ValueError:
                    self.fail(SpecError(f"parameter {name!r} is a goal (used as one in {spec.name!r}), got "
                                        f"{param.value!r}", param.where, key=name,
                                        hint="bind it to g1, g2, ... or none"))
                    index = None
                if index is not None:  # a literal, or an index a trial bound: the layout must have it
                    self.goals.setdefault(index, param.where)
                symbols[name] = Symbol("const", "goal", index, origin="parameter")
            elif (param.origin, name) in self.values:
                key = (param.origin, name)
                symbols[name] = Symbol("const", "number", param.value, origin="parameter",
                                       at=lambda params, key=key: params[key])
            else:
                symbols[name] = Symbol("const", type_of_value(param.value), param.value, origin="parameter")
        return Scope(symbols, self.vocab.functions, self.vocab.actions, label=repr(spec.name), goals=self.goals,
                     decisions=self.decisions)

    def goal_parameters(self, spec: Spec) -> set[str]:
        """The parameters of `spec` declared null (bound by a trial or `with`) that it uses as goals:
        passed where a goal argument is declared, compared with a goal, or bound by `with` to an
        included chart's goal parameter. Such a parameter takes goals (g1, ..., none, or an index)."""
        key = id(spec)
        if key in self.goal_params:
            return self.goal_params[key]
        self.goal_params[key] = set()  # a uses/include cycle was refused on load; this ends recursion anyway
        goal_inputs = {n for n, d in self.vocab.inputs.items() if d.type == "goal"}
        declared = {**self.vocab.functions, **self.vocab.actions}
        found: set[str] = set()

        def goal_like(node) -> bool:
            return isinstance(node, ast.Name) and (node.id in goal_inputs or node.id == "none" or is_goal_literal(node.id)
                                                   or is_goal_literal(spec.params.get(node.id) and spec.params[node.id].value))

        def scan(tree, call=None) -> None:
            if call is not None:  # an action call: its arguments against the declaration
                decl = declared.get(call.name)
                for arg, expr in zip(decl.args if decl else (), call.args):
                    if arg.type == "goal" and isinstance(expr.tree, ast.Name):
                        found.add(expr.tree.id)
                return
            for node in ast.walk(tree):
                if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id in declared:
                    for arg, a in zip(declared[node.func.id].args, node.args):
                        if arg.type == "goal" and isinstance(a, ast.Name):
                            found.add(a.id)
                elif isinstance(node, ast.Compare):
                    operands = [node.left, *node.comparators]
                    for op, a, b in zip(node.ops, operands, operands[1:]):
                        if isinstance(op, (ast.Eq, ast.NotEq)):
                            for x, y in ((a, b), (b, a)):
                                if goal_like(x) and isinstance(y, ast.Name):
                                    found.add(y.id)

        stack = list(spec.states.values())
        while stack:
            state = stack.pop()
            stack.extend(state.states.values())
            for kind in ("enter", "during", "exit"):
                for call in getattr(state, kind):
                    scan(None, call)
                    for a in call.args:
                        scan(a.tree)
            for t in state.transitions:
                for e in (t.when, t.after):
                    if e is not None:
                        scan(e.tree)
            if state.include:
                inner = state.include.spec
                goals = self.goal_parameters(inner)
                for pname, expr in state.include.bindings.items():
                    scan(expr.tree)
                    declared_goal = pname in goals or is_goal_literal(inner.params[pname].value)
                    if declared_goal and isinstance(expr.tree, ast.Name):
                        found.add(expr.tree.id)
        result = {n for n in found if n in spec.params and spec.params[n].required}
        self.goal_params[key] = result
        return result

    def run(self) -> Chart:
        spec = self.spec
        scope = self.scope(spec)
        meaning.check_constraints(spec, scope, self.fail, self.constraint_problems)
        roots = self.states(spec.states, spec, scope, None, "", 0)
        if not spec.states:
            raise SpecError(f"{spec.name!r} is a parameter library: it has no states to run", spec.where)
        initial = self.initial_of(spec.initial, spec.initial_where, roots, spec.where, "the chart")
        for node, t, tscope, siblings in self.pending:
            self.edge(node, t, tscope, siblings)
        if initial is None:
            initial = roots[0]
        by_path = {n.path: n for n in self.nodes}
        tags = meaning.resolve_tags(self.nodes, by_path, self.tag_scopes, self.fail)
        outcomes = meaning.resolve_outcomes(spec, self.nodes, by_path, self.fail)
        meaning.stopped_finals_judged(self.nodes, outcomes, {a for a, d in self.vocab.actions.items() if d.stops},
                                      self.fail)
        warnings = []
        if not self.errors:  # the graph checks would only echo unresolved names
            problems = analysis.check(self.nodes, self.edges, roots, initial)
            self.errors.extend(p.error() for p in problems if p.severity == "error")
            warnings = [p for p in problems if p.severity == "warning"] + meaning.unjudged(spec, self.nodes, outcomes)
        if self.errors:
            self.errors.sort(key=lambda e: (e.where.line, e.where.col) if e.where else (0, 0))
            first = self.errors[0]
            first.others = self.errors[1:]
            raise first
        analysis.mark_terminal(self.nodes)
        return Chart(spec, self.vocab, self.nodes, self.edges, roots, initial, self.n_slots, self.unbound, warnings,
                     self.goals, tags, outcomes, self.values, self.decisions)

    def initial_of(self, name, where, children: list[int], owner_where: Where, owner: str) -> int | None:
        if not children:
            return None
        if name is None:
            names = ", ".join(self.nodes[c].name for c in children)
            self.fail(SpecError(f"{owner} has sub-states but no `initial`", owner_where, key="initial",
                                hint=f"add `initial: <one of {names}>`"))
            return None
        for c in children:
            if self.nodes[c].name == name:
                return c
        return None  # pragma: no cover - the loader checked the name

    def states(self, states: dict, spec: Spec, scope: Scope, parent: int | None, prefix: str, instance: int) -> list[int]:
        indices = []
        for name, state in states.items():
            indices.append(self.state(state, spec, scope, parent, prefix + name, instance))
        if parent is None:
            self.roots = indices
        for i in indices:  # sibling lists are known now: register this level's transitions
            for t in self.nodes[i].state.transitions:
                self.pending.append((self.nodes[i], t, scope, indices))
        return indices

    def state(self, state: State, spec: Spec, scope: Scope, parent: int | None, path: str, instance: int) -> int:
        depth = 0 if parent is None else self.nodes[parent].depth + 1
        node = Node(len(self.nodes), path, state.name, state, parent, depth, spec.name, instance)
        self.nodes.append(node)
        for kind in ("enter", "during", "exit"):
            for call in getattr(state, kind):
                try:
                    getattr(node, kind).append(compile_action(call, scope))
                except SpecError as exc:
                    self.fail(exc)
        if state.final and state.transitions:
            self.fail(SpecError(f"final state {path!r} has transitions", state.transitions[0].where,
                                hint="a final state is where the chart ends; remove `final: true` or the transitions"))
        if state.final and (state.states or state.include):
            self.fail(SpecError(f"final state {path!r} has sub-states", state.where,
                                hint="a final state is atomic"))
        child_spec, child_scope, child_states, child_initial = spec, scope, state.states, state.initial
        child_instance = instance
        owner_where = state.where
        if state.include:
            inc = state.include
            child_spec, child_states, child_initial = inc.spec, inc.spec.states, inc.spec.initial
            child_scope = self.include_scope(node, inc, scope)
            meaning.check_constraints(inc.spec, child_scope, self.fail, self.constraint_problems)
            self.tag_scopes.append((path + ".", inc.spec))
            owner_where = inc.where
            self.instances += 1
            child_instance = self.instances
        if child_states:
            node.children = self.states(child_states, child_spec, child_scope, node.index, path + ".", child_instance)
            node.initial = self.initial_of(child_initial, None, node.children, owner_where, f"state {path!r}")
            if node.initial is None and child_initial is None:
                node.initial = node.children[0]
        return node.index

    def include_scope(self, node: Node, inc, outer: Scope) -> Scope:
        bound: dict[str, Symbol] = {}
        for pname, expr in inc.bindings.items():
            declared = inc.spec.params[pname]
            try:
                c = compile_expr(expr, outer, role=f"`with: {pname}`")
            except SpecError as exc:
                self.fail(exc)
                continue
            declared_type = type_of_value(declared.value)
            if pname in self.goal_parameters(inc.spec):
                declared_type = "goal"
            if declared_type != "any" and not accepts(declared_type, c.type):
                self.fail(SpecError(f"`with: {pname}`: {inc.chart}.{pname} is {declared_type}, got {c.type}",
                                    expr.where, key=pname))
                continue
            if c.const:
                bound[pname] = Symbol("const", c.type, c.value, origin="included parameter", at=c.at)
            else:
                slot = self.n_slots
                self.n_slots += 1
                node.bindings.append((slot, c.make))
                bound[pname] = Symbol("slot", c.type if declared_type == "any" else declared_type, key=slot,
                                      origin="included parameter")
        return self.scope(inc.spec, bound)

    def names_of(self, level: list[int]) -> dict[str, int]:
        """{name: index} of one list of sibling states, built once per list (a chart of n states
        resolves n targets: one dict per transition would make that quadratic)."""
        names = self.level_names.get(id(level))
        if names is None:
            names = self.level_names[id(level)] = {self.nodes[i].name: i for i in level}
        return names

    def resolve(self, node: Node, t: Transition, siblings: list[int]) -> int | None:
        """Find the target: a sibling, else a state of an enclosing scope (nearest first); `a.b` descends.

        The search stops at the root of the chart that declares the transition: an included
        chart cannot name the states of the chart that includes it.
        """
        first, *rest = t.target.split(".")
        level, container = siblings, node.parent
        visible: list[dict] = []  # the levels searched, for the message
        while True:
            names = self.names_of(level)
            visible.append(names)
            if first in names:
                found = names[first]
                for part in rest:
                    kids = self.names_of(self.nodes[found].children)
                    if part not in kids:
                        hint = did_you_mean(part, kids)
                        self.fail(SpecError(f"unknown target state {t.target!r}: {self.nodes[found].path!r} has no "
                                            f"sub-state {part!r}", t.target_where, key="to", hint=hint))
                        return None
                    found = kids[part]
                return found
            if container is None or self.nodes[container].instance != node.instance:
                break
            parent = self.nodes[container].parent
            level = self.nodes[parent].children if parent is not None else self.roots
            container = parent
        visible_names = [name for names in visible for name in names]
        hint = did_you_mean(t.target, visible_names)
        self.fail(SpecError(f"unknown target state {t.target!r}", t.target_where, key="to",
                            hint=hint or f"states in scope: {', '.join(dict.fromkeys(visible_names))}"))
        return None

    def edge(self, node: Node, t: Transition, scope: Scope, siblings: list[int]) -> None:
        target = self.resolve(node, t, siblings)
        when = after = timer = None
        try:
            if t.when is not None:
                when = compile_expr(t.when, scope, "bool", role="guard")
                if when.const and when.at is not None:  # the cycle analysis reads a constant guard's truth
                    scope.decide(lambda params, at=when.at: bool(at(params)), bool(when.value))
        except SpecError as exc:
            self.fail(exc)
        try:
            if t.after is not None:
                c = compile_expr(t.after, scope, "number", role="timer")
                if not c.const:
                    raise SpecError(f"timer `after: {t.after.text}` must be a constant: numbers and parameters",
                                    t.after.where, key="after", hint="inputs change every tick; use `when` for them")
                if c.value is None:
                    after = 1.0  # an unbound required parameter while linting
                elif c.value <= 0:
                    raise SpecError(f"timer `after: {t.after.text}` is {c.value} s; a timer must be positive",
                                    t.after.where, key="after", hint="use `when` alone for a transition without delay")
                else:
                    after = float(c.value)
                    if c.at is not None:
                        scope.decide(lambda params, at=c.at: at(params) > 0, True)
                        timer = c
        except SpecError as exc:
            self.fail(exc)
        if target is None:
            return
        k = len(self.edges)
        self.edges.append(Edge(k, node.index, target, t, when, after, _guard(node.index, when, after, timer),
                               node.instance, timer))
        node.edges.append(k)


def _guard(owner: int, when: Compiled | None, after: float | None, timer: Compiled | None = None) -> Callable:
    """The guard factory of one transition: `after` (from the owner's entry; `timer`: its bound
    parameters' expression, read per machine) and `when`."""
    if after is None:
        if when is None:
            return lambda env: (lambda: True)
        if when.const:
            if when.at is None:
                value = bool(when.value)
                return lambda env: (lambda: value)

            def make_const(env):
                value = bool(when.value_in(env))
                return lambda: value

            return make_const
        return when.make
    fixed = after - TIMER_EPSILON
    make_when = None if when is None else when.make

    def make(env):
        clock, entered = env.clock, env.entered
        threshold = fixed if timer is None else float(timer.value_in(env)) - TIMER_EPSILON
        if make_when is None:
            return lambda: clock() - entered[owner] >= threshold
        w = make_when(env)
        return lambda: clock() - entered[owner] >= threshold and w()

    return make


def _bindable(spec: Spec) -> dict:
    """(declaring chart, name) -> value of the numeric parameters a machine reads per binding: a
    number (not a goal, not required), the same value in every copy the chart and its includes hold."""
    values: dict = {}
    mixed: set = set()
    charts = [spec]
    while charts:
        chart = charts.pop()
        charts += [inc.spec for inc in chart.includes()]
        for name, p in chart.params.items():
            key = (p.origin, name)
            if p.bound_by == "with":
                continue
            if p.required or type_of_value(p.value) != "number" or values.get(key, p.value) != p.value:
                mixed.add(key)
            values.setdefault(key, p.value)
    return {key: value for key, value in values.items() if key not in mixed}


def compile(spec: Spec, vocabulary: Vocabulary) -> Chart:  # noqa: A001 - the API name
    """Check `spec` against `vocabulary` and build its engine class. Raises the first `SpecError`
    (in line order; the others are in its `others`). A spec loaded with `require_bound=False`
    compiles too (for the linter and diagrams), but cannot `start()` until its parameters are bound."""
    return _Compiler(spec, vocabulary).run()
