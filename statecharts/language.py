"""The fixed key set of the spec language, one table per kind of node.

The loader checks every mapping against these tables (unknown keys get a did-you-mean), and
`schema.py` generates the shipped JSON Schema from the same tables; a test keeps them equal.
"""

from __future__ import annotations

import difflib
import re

# key -> one-line description (the schema's `description`).
CHART_KEYS = {
    "statechart": "Name of the chart (an identifier); other files refer to it by file name.",
    "doc": "What this chart does.",
    "uses": "Parameter libraries (files without states, e.g. common) whose parameters this chart inherits.",
    "parameters": "Named values: numbers, booleans, tables of numbers (odds, per-axis gains) or lists of names. null = required. "
                  "A value with its source is written {value: ..., source: ...}.",
    "initial": "The state entered first.",
    "states": "The top-level states, by name.",
    "outcomes": "How a trial is judged: rules tried in order, the first whose conditions hold gives the class and reason.",
    "tags": "Tags of states (a tag -> state paths); a compound's tag holds while any state inside it is active.",
    "constraints": "Conditions on the parameters (expressions), checked after overrides: a violated one is an error.",
}

STATE_KEYS = {
    "doc": "What this state means.",
    "initial": "The sub-state entered first (required when the state has sub-states).",
    "states": "Sub-states, by name.",
    "transitions": "Ways out, tried in order; on a compound state they apply from any sub-state.",
    "enter": "Actions run once on entry.",
    "during": "Actions run every tick while the state is active, outermost state first.",
    "exit": "Actions run once on exit.",
    "final": "true: the machine is done here (unless an enclosing state has a way out).",
    "include": "Another chart, inlined as this compound state; its final states become this state's.",
    "with": "Bindings of the included chart's parameters to expressions of this chart (evaluated on entry).",
    "source": "Where the rule this state implements comes from (optional): {paper: ..., section: ...}, "
              "{literature: ...} or {assumption: ...}.",
}

TRANSITION_KEYS = {
    "to": "Target state: a sibling, a state of an enclosing scope, or a dotted path (a.b).",
    "when": "Guard: a boolean expression over inputs, parameters and declared functions.",
    "after": "Timer in seconds (a number or parameter) measured from the entry of the state that owns the transition.",
    "doc": "Why this transition exists.",
    "source": "Where the rule comes from: {paper: <quote>, section: <section>}, {literature: <citation>} or "
              "{assumption: <why>}.",
}

PARAMETER_KEYS = {  # a parameter written as a declaration rather than as its bare value
    "value": "The value: a number, boolean, goal, table of numbers, list of names, or null (required).",
    "source": "Where the value comes from: {paper: <quote>, section: <section>}, {literature: <citation>} or "
              "{assumption: <why>}.",
}

OUTCOME_KEYS = {
    "final": "Where the trial ended: a final state's path, a compound's (its finals), or a list; omitted: anywhere.",
    "goal": "The goal site the tray ended on: robot, human, any, none, or a list of them; omitted: any or none.",
    "human": "The partner's commitment: hard, soft, none, or a list; omitted: any partner.",
    "class": "What the trial counts as: success, failure, abort or stalemate.",
    "reason": "Why, in one line (the report lists failures by it).",
}

CONSTRAINT_KEYS = {
    "check": "A boolean expression over the chart's parameters.",
    "doc": "Why it must hold.",
}

# What an outcome rule may say. `human` is the goal the partner was assigned; a partner with none
# assigned: the goal it chose itself, and any goal if it never chose one.
OUTCOME_CLASSES = ("success", "failure", "abort", "stalemate")
OUTCOME_GOALS = ("robot", "human", "any", "none")
COMMITMENTS = ("hard", "soft", "none")

REQUIRED = {"chart": ("statechart",), "state": (), "transition": ("to",), "outcome": ("class", "reason"),
            "constraint": ("check",), "parameter": ("value",)}

IDENT = re.compile(r"[A-Za-z][A-Za-z0-9_]*")  # plain ASCII, matched whole (`$` would let "idle\n" through)
RESERVED = frozenset({"none", "true", "false", "and", "or", "not", "itself"})
GOAL_WORD = re.compile(r"g[0-9]+")  # g1, g2, ...: goal literals, so no parameter may be called so


def did_you_mean(word: str, choices) -> str | None:
    """`"did you mean 'x'?"` for the closest choice, or None."""
    close = difflib.get_close_matches(str(word), [str(c) for c in choices], n=1, cutoff=0.6)
    return f"did you mean {close[0]!r}?" if close else None


def valid_name(name) -> bool:
    return isinstance(name, str) and bool(IDENT.fullmatch(name)) and "__" not in name and name not in RESERVED
