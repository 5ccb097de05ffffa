"""The declared vocabulary a spec may use: actions, inputs and functions.

The framework knows nothing of robots; an application (here `runtime/control/vocabulary.py`) declares
what its specs may call and read, with a docstring and typed arguments for each entry, and the
compiler checks every call and name in a spec against it.

Argument and value types are those of `TYPES`; `reference.py` lists a vocabulary with them.
"""

from __future__ import annotations

from dataclasses import dataclass, field

# type -> what a value of it is (the compiler checks every argument and comparison against these)
TYPE_DOCS = {
    "number": "an int or a float (a boolean is not a number)",
    "bool": "true or false",
    "odds": "a table of names to probabilities in [0, 1] that sum to 1",
    "goal": "a goal: g1 ... gN in a chart (an index at run time), or none for no goal",
    "text": "a quoted name, only as an argument of a function declared to take one",
    "any": "any value",
}
TYPES = tuple(TYPE_DOCS)


@dataclass(frozen=True)
class Arg:
    name: str
    type: str = "number"
    doc: str = ""
    unit: str = ""


@dataclass(frozen=True)
class ActionDecl:
    """Something a state does on `enter`, `exit` or every tick (`during`). `stops`: it stops the
    application (brings it to rest); a final state entered with it ends a trial that was stopped."""

    name: str
    args: tuple[Arg, ...] = ()
    doc: str = ""
    stops: bool = False


@dataclass(frozen=True)
class InputDecl:
    """A value the runtime refreshes before every tick (e.g. `stretch`, `intent`)."""

    name: str
    type: str = "number"
    unit: str = ""
    doc: str = ""


@dataclass(frozen=True)
class FunctionDecl:
    """A pure query callable from expressions (e.g. `at_goal(g)`)."""

    name: str
    args: tuple[Arg, ...] = ()
    returns: str = "bool"
    doc: str = ""


@dataclass(frozen=True)
class Vocabulary:
    actions: dict[str, ActionDecl] = field(default_factory=dict)
    inputs: dict[str, InputDecl] = field(default_factory=dict)
    functions: dict[str, FunctionDecl] = field(default_factory=dict)

    @classmethod
    def of(cls, *entries: ActionDecl | InputDecl | FunctionDecl) -> "Vocabulary":
        vocab = cls()
        for entry in entries:
            table = {ActionDecl: vocab.actions, InputDecl: vocab.inputs, FunctionDecl: vocab.functions}[
                type(entry)
            ]
            if entry.name in table:
                raise ValueError(f"vocabulary declares {entry.name!r} twice")
            table[entry.name] = entry
        return vocab


@dataclass
class Bindings:
    """What one running machine is wired to.

    `inputs` is a dict the application mutates in place before each tick; `actions` and
    `functions` map declared names to Python callables taking the evaluated arguments
    positionally; `clock` returns the application's time in seconds (the loop's simulated clock —
    a machine never reads wall time).
    """

    inputs: dict
    actions: dict
    functions: dict
    clock: object  # Callable[[], float]
