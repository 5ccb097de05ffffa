"""The neutral spec model: what a behaviour file says, as plain dataclasses with positions.

The loader builds it from YAML; the linter, the diagram writers and the compiler read it. It
knows neither YAML nor the engine. Every node carries the `Where` it was written at.
"""

from __future__ import annotations

import ast
from dataclasses import dataclass, field

from ..config.provenance import Source
from ..config.source import SourceError, Where


class SpecError(SourceError):
    """A spec that cannot be loaded or compiled. `str()` is `file:line:col: message (hint)`.

    `others` holds further errors found in the same pass (the compiler reports all it finds;
    `compile()` raises the first, carrying the rest here).
    """

    def __init__(self, message: str, where: Where | None = None, key: str | None = None, hint: str | None = None):
        super().__init__(message, where, key, hint)
        self.others: list[SpecError] = []


@dataclass(frozen=True)
class Diagnostic:
    """One finding about a spec: an error or a warning, where, what, and what to do."""

    severity: str  # "error" | "warning"
    where: Where | None
    message: str
    hint: str | None = None

    def __str__(self) -> str:
        prefix = f"{self.where}: " if self.where else ""
        kind = "warning: " if self.severity == "warning" else ""
        return f"{prefix}{kind}{self.message}" + (f" ({self.hint})" if self.hint else "")

    @classmethod
    def of(cls, error: SourceError, severity: str = "error") -> "Diagnostic":
        return cls(severity, error.where, error.message, error.hint)

    def error(self) -> SpecError:
        return SpecError(self.message, self.where, hint=self.hint)


@dataclass(frozen=True)
class Expr:
    """An expression as written (`text`), where, and its parsed, whitelisted AST."""

    text: str
    where: Where
    tree: ast.expr = field(compare=False, repr=False)

    def __str__(self) -> str:
        return self.text


@dataclass(frozen=True)
class ActionCall:
    """`name(arg, ...)` in an `enter`, `during` or `exit` list; `release` is `release()`."""

    name: str
    args: tuple[Expr, ...]
    text: str
    where: Where


@dataclass
class Param:
    """A declared parameter. `value` None with `required` means: must be bound before running."""

    name: str
    value: object
    where: Where
    origin: str  # name of the chart or parameter library that declared it
    comment: str = ""  # the trailing YAML comment (unit and source), if any
    required: bool = False
    bound_by: str = ""  # "override" or "with" once bound from outside
    override_where: Where | None = None  # the override line that set it (errors about its value point there)
    source: Source | None = None  # where the value comes from (`{value: ..., source: ...}`); metadata only


@dataclass
class Transition:
    target: str
    where: Where
    target_where: Where
    when: Expr | None = None
    after: Expr | None = None
    doc: str = ""
    source: Source | None = None  # where the rule comes from; metadata only


@dataclass
class Include:
    """`include: chart` + `with: {param: expr}` — another chart inlined as this compound state."""

    chart: str
    where: Where
    spec: "Spec"
    bindings: dict[str, Expr] = field(default_factory=dict)


@dataclass(frozen=True)
class OutcomeRule:
    """One rule of `outcomes:`: where the trial ended, the tray's goal and the partner's
    commitment it asks for (empty: anything), and what such a trial counts as."""

    cls: str  # success | failure | abort | stalemate
    reason: str
    where: Where
    finals: tuple[tuple[str, Where], ...] = ()  # state paths as written, each where; () = wherever it ended
    goals: tuple[str, ...] = ()  # robot | human | any | none
    humans: tuple[str, ...] = ()  # hard | soft | none

    @property
    def any_goal(self) -> bool:
        """The rule holds wherever the tray ended (no `goal:`, or both `any` and `none`)."""
        return not self.goals or {"any", "none"} <= set(self.goals)


@dataclass(frozen=True)
class Constraint:
    """One entry of `constraints:`, a boolean expression over parameters."""

    expr: Expr
    doc: str = ""


@dataclass(repr=False)
class State:
    name: str
    where: Where
    doc: str = ""
    initial: str | None = None
    initial_where: Where | None = None
    states: dict[str, "State"] = field(default_factory=dict)
    transitions: list[Transition] = field(default_factory=list)
    enter: list[ActionCall] = field(default_factory=list)
    during: list[ActionCall] = field(default_factory=list)
    exit: list[ActionCall] = field(default_factory=list)
    final: bool = False
    include: Include | None = None
    source: Source | None = None  # where the rule the state implements comes from, if it says; metadata only

    def __repr__(self) -> str:
        return f"<State {self.name} at {self.where}>"

    @property
    def children(self) -> dict[str, "State"]:
        """Sub-states, whether written here or inlined by `include`."""
        return self.include.spec.states if self.include else self.states

    @property
    def child_initial(self) -> str | None:
        return self.include.spec.initial if self.include else self.initial


@dataclass(repr=False)
class Spec:
    """One chart (or parameter library) with its parameters resolved."""

    name: str
    file: str
    where: Where
    doc: str = ""
    uses: list["Spec"] = field(default_factory=list)
    params: dict[str, Param] = field(default_factory=dict)
    initial: str | None = None
    initial_where: Where | None = None
    states: dict[str, State] = field(default_factory=dict)
    outcomes: list[OutcomeRule] | None = None  # None: the chart does not judge trials
    tags: dict[str, list[tuple[str, Where]]] = field(default_factory=dict)  # tag -> state paths, each where
    constraints: list[Constraint] = field(default_factory=list)  # its own and its libraries'

    def __repr__(self) -> str:
        kind = "library" if self.is_library else f"{len(self.states)} top-level states"
        return f"<Spec {self.name} ({self.file}): {kind}, {len(self.params)} parameters>"

    @property
    def parameters(self) -> dict[str, object]:
        """Resolved parameter values (after `uses` and overrides), plain Python values."""
        return {name: p.value for name, p in self.params.items()}

    @property
    def is_library(self) -> bool:
        return not self.states

    def includes(self):
        """Every `Include` in this chart, depth first (not those of included charts)."""
        stack = list(self.states.values())
        while stack:
            state = stack.pop(0)
            if state.include:
                yield state.include
            stack[:0] = list(state.states.values())
