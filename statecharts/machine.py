"""One running chart: the HLC tick, with a fast path around the engine.

`tick()` evaluates, in plain Python, the guards of every transition that could fire from the
active configuration (the leaf's and its ancestors', innermost first, in document order: the
order the engine selects in). Only when one is true does it enter python-statemachine: every
transition k is compiled as its own event `t<k>`, without a guard, and sending the event of the
first true guard makes the engine run one microstep with its own SCXML semantics (it selects
the one transition the event names from the active configuration, runs exit, transition and
entry callbacks); the engine evaluates no guard: the fast path found this one true, the others
false, and nothing has changed since. While a guard of the new configuration is true the machine
sends again, in the same tick and at the same clock time, so a tick is one macrostep:
transitions chain until the configuration is stable, as eventless transitions do in SCXML.
Afterwards the `during` actions of the states now active run, outermost first. A tick that fires
nothing never touches the engine.

The machine is the engine's model: the engine's callbacks call `_on_enter` and `_on_exit` by
index (see compiler.py); the transition is recorded (`_on_select`) as its event is sent, before
the engine exits and enters states. Nothing fires while the engine enters the initial
configuration: only `tick()` sends events.
"""

from __future__ import annotations

from .analysis import entry_leaf
from ..config.errors import ProactiveError

MAX_MICROSTEPS = 1000  # transitions in one tick before the machine declares a runaway loop


def event_of(k: int) -> str:
    """The engine event of transition k: every transition is its own event, and `Machine.tick()`
    is the only sender (once k's guard is true)."""
    return f"t{k}"


class RunawayError(RuntimeError, ProactiveError):
    """More than MAX_MICROSTEPS transitions in one tick: an eventless loop the analysis let through."""


class Machine:
    def __init__(self, chart, bindings):
        self.chart = chart
        self.inputs = bindings.inputs
        self.actions = bindings.actions
        self.functions = bindings.functions
        self.clock = bindings.clock
        self.params = chart.values  # the numeric parameters' values this machine's closures read (Chart.bind)
        missing = [f"action {a!r}" for a in chart.vocabulary.actions if a in chart.used_actions and a not in self.actions]
        missing += [f"function {f!r}" for f in chart.used_functions if f not in self.functions]
        if missing:
            raise ValueError(f"bindings for chart {chart.name!r} lack {', '.join(missing)}")
        shape = machine_shape(chart)
        self.slots = [None] * chart.n_slots
        self.entered = [0.0] * len(chart.nodes)
        self.trace: list[tuple[float, str, str]] = []
        # A state's callbacks and a transition's guard are bound to this machine's inputs when a
        # configuration that holds them is first entered (`_prepare`): a trial visits few of them.
        self._guards: list = [None] * len(chart.edges)
        self._enter: list = [None] * len(chart.nodes)
        self._exit: list = [None] * len(chart.nodes)
        self._bind: list = [None] * len(chart.nodes)
        self._during: list = [None] * len(chart.nodes)
        # leaf -> (its chain's guards innermost first, its chain's durings outermost first, the guards' transitions)
        self._plans: dict = {}
        self._paths, self._terminal, self._lands, self._events = shape.paths, shape.terminal, shape.lands, shape.events
        self._configurations = shape.configurations
        self._leaf = shape.initial_leaf  # the active atomic state's index
        # Plain attributes, read by the loop every tick (kept by `_on_select`):
        self.leaf: str = self._paths[self._leaf]  # its path
        self.done: bool = self._terminal[self._leaf]  # a final state that nothing leaves is active
        self._prepare(self._leaf)
        self._engine = _engine(chart.engine_class, self)  # enters the initial configuration

    # ------------------------------------------------------------ the public surface

    def tick(self) -> None:
        """One HLC tick: at most one macrostep of transitions, then the active states' `during`."""
        if self.done:
            return
        guards, durings, edges = self._plans[self._leaf]
        for guard in guards:
            if guard():
                self._fire(edges[guards.index(guard)])  # (a guard met twice answered the same the first time)
                durings = self._plans[self._leaf][1]  # the configuration the macrostep ended in
                break
        for action in durings:
            action()

    @property
    def leaf_index(self) -> int:
        """The active atomic state's index in `chart.nodes`."""
        return self._leaf

    @property
    def configuration(self) -> tuple[str, ...]:
        """Dotted paths of the active states, outermost first."""
        return self._configurations[self._leaf]

    @property
    def final(self) -> str | None:
        return self.leaf if self.done else None

    @property
    def engine(self):
        """The python-statemachine instance (for inspection; drive the machine with `tick()`);
        None once released."""
        return self._engine

    def release(self) -> None:
        """Give the engine instance back for another machine of the same shape to reuse (its
        trace, leaf and outcome stay readable here; the machine can no longer tick)."""
        engine, self._engine = self._engine, None
        if engine is not None:
            engine.model.machine = None
            type(engine).released.append(engine)

    def time_in(self, path: str) -> float:
        """Seconds since the state at `path` was last entered (by the machine's clock)."""
        return self.clock() - self.entered[self.chart.by_path[path].index]

    def __repr__(self) -> str:
        return f"<Machine {self.chart.name} at {self.leaf}{' (done)' if self.done else ''}>"

    # ------------------------------------------------------------ engine callbacks

    def _fire(self, k: int) -> None:
        """Microsteps until no guard of the active configuration is true (one macrostep); k is the
        first transition whose guard is true, in the engine's order (innermost state first)."""
        engine, events = self._engine, self._events
        for _ in range(MAX_MICROSTEPS):
            self._on_select(k)
            getattr(engine, events[k])()  # the event, bound to the engine, sent (`send` would bind it twice)
            if self.done:
                return
            guards, _, edges = self._plans[self._leaf]
            k = next((edges[i] for i, guard in enumerate(guards) if guard()), None)
            if k is None:
                return
        raise RunawayError(f"chart {self.chart.name!r}: more than {MAX_MICROSTEPS} transitions in one tick "
                           f"(an eventless loop); last: {self.trace[-1][1]} -> {self.trace[-1][2]}")

    def _on_enter(self, i: int) -> None:
        self.entered[i] = self.clock()
        for slot, value in self._bind[i]:
            self.slots[slot] = value()
        for action in self._enter[i]:
            action()

    def _on_exit(self, i: int) -> None:
        for action in self._exit[i]:
            action()

    def _on_select(self, k: int) -> None:
        """The engine takes transition k (its guard just answered True)."""
        edge = self.chart.edges[k]
        self.trace.append((self.clock(), self._paths[edge.source], self._paths[edge.target]))
        leaf = self._leaf = self._lands[k]
        self.leaf, self.done = self._paths[leaf], self._terminal[leaf]
        if leaf not in self._plans:  # before the engine enters it: its states' callbacks are bound now
            self._prepare(leaf)

    def _prepare(self, leaf: int) -> None:
        """Bind the callbacks of the states active at `leaf` and the guards of their transitions."""
        nodes, guards = self.chart.nodes, self._guards
        chain = self.chart.chains[leaf]
        for s in chain:
            if self._enter[s] is None:
                node = nodes[s]
                self._enter[s] = tuple(m(self) for m in node.enter)
                self._exit[s] = tuple(m(self) for m in node.exit)
                self._bind[s] = tuple((slot, m(self)) for slot, m in node.bindings)
                self._during[s] = tuple(m(self) for m in node.during)
                for k in node.edges:
                    guards[k] = self.chart.edges[k].make(self)
        edges = tuple(k for s in reversed(chain) for k in nodes[s].edges)
        self._plans[leaf] = (tuple(guards[k] for k in edges), tuple(a for s in chain for a in self._during[s]), edges)


class _Shape:
    """What every machine of one chart shares: paths, final leaves, where each transition lands,
    each leaf's configuration."""

    def __init__(self, chart):
        nodes = chart.nodes
        self.paths = [n.path for n in nodes]
        self.terminal = [n.terminal for n in nodes]
        self.lands = [entry_leaf(nodes, e.target) for e in chart.edges]  # the leaf each transition lands in
        self.events = [event_of(e.index) for e in chart.edges]
        self.initial_leaf = entry_leaf(nodes, chart.initial)
        self.configurations = {leaf: tuple(nodes[i].path for i in chain) for leaf, chain in chart.chains.items()}


def machine_shape(chart) -> _Shape:
    """What every machine of `chart` shares, made once per chart."""
    shape = getattr(chart, "_machine_shape", None)
    if shape is None:
        shape = chart._machine_shape = _Shape(chart)
    return shape


class Seat:
    """An engine instance's model: the Machine it runs for now. The engine's callbacks reach
    the machine through it, so a released engine can be seated for another machine."""

    def __init__(self, machine: Machine):
        self.machine = machine


def _engine(engine_class, machine: Machine):
    """An engine instance for `machine`, in the initial configuration, its entry callbacks run.

    Building an instance registers every callback against its model (most of the cost of a
    start); a released instance has them already, against its `Seat`: it is seated for the new
    machine and given a fresh configuration and a fresh engine loop, as its own `__init__` does."""
    spare = engine_class.released
    if not spare:
        return engine_class(model=Seat(machine))
    engine = spare.pop()
    engine.model.machine = machine
    setattr(engine.model, engine.state_field, None)  # where the engine keeps its configuration: none yet
    engine.history_values = {}
    engine._config = engine._build_configuration()
    engine._engine = engine._get_engine()
    engine._engine.start()
    return engine
