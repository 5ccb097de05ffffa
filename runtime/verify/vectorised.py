"""Properties checked on arrays: every recorded period of a batch of trials at once, with numpy.

`properties.Property.check` reads one period at a time through the compiled closures, which is
the right tool to explain one trial and far too slow for ten thousand. Here a property's
expression is evaluated over a `Batch`: the recorded periods of many trials laid end to end, each
per-period signal one long array, each per-trial value repeated over its trial's periods. The
temporal forms then reduce per trial segment (`numpy.ufunc.reduceat`):

| form | violated in a trial when |
|---|---|
| always E / never E | some period has not E / E |
| eventually E within T | no period at most T s after the grasp has E |
| whenever A then B within T | some period with A has no period with B at most T s later, in its trial |
| at_end E | not E on the trial's last period |

`where:` reads only per-trial values, so it is evaluated over the trials, one element each. The
meaning is the closures' (the same names, literals and functions; goals as indices, none as -1);
`tests/verify/test_estimate_vectorised.py` checks both give the same verdict on real trials.
"""

from __future__ import annotations

import ast
import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from proactive_hri.statecharts.expressions import GOAL_LITERAL, LITERALS, parse_expr

from .properties import EPS, GOAL_SIGNALS, Property, _show
from .signals import Trace

_COMPARE = {ast.Eq: np.equal, ast.NotEq: np.not_equal, ast.Lt: np.less, ast.LtE: np.less_equal,
            ast.Gt: np.greater, ast.GtE: np.greater_equal}
_ARITH = {ast.Add: np.add, ast.Sub: np.subtract, ast.Mult: np.multiply, ast.Div: np.divide}
_BUILTINS = {"min": np.minimum, "max": np.maximum, "abs": np.abs, "clip": np.clip}


def _number(value):
    """A per-trial value as an array element: a goal index, -1 for none."""
    if value is None:
        return -1
    return value


class Batch:
    """The recorded periods of `traces`, end to end. `row(name)`: a per-period signal over all
    periods; `trial(name)`: a per-trial value, one per trial; `per_row(values)` repeats per-trial
    values over their periods."""

    def __init__(self, traces: list[Trace]):
        self.traces = traces
        self.lengths = np.array([tr.rows for tr in traces], dtype=np.int64)
        self.ends = np.cumsum(self.lengths)
        self.starts = self.ends - self.lengths
        self.size = int(self.ends[-1]) if len(traces) else 0
        self._rows: dict = {}
        self._trials: dict = {}

    def row(self, name: str) -> np.ndarray:
        if name not in self._rows:
            self._rows[name] = np.concatenate([tr.arrays[name] for tr in self.traces])
        return self._rows[name]

    def trial(self, name: str) -> np.ndarray:
        if name not in self._trials:
            self._trials[name] = np.array([_number(tr.values[name]) for tr in self.traces])
        return self._trials[name]

    def per_row(self, values) -> np.ndarray:
        values = np.asarray(values)
        return np.repeat(values, self.lengths) if values.ndim else np.full(self.size, values)

    def segment_id(self) -> np.ndarray:
        if "__trial" not in self._rows:
            self._rows["__trial"] = np.repeat(np.arange(len(self.traces)), self.lengths)
        return self._rows["__trial"]

    # ---- the functions a property calls, per period
    def in_state(self, name: str) -> np.ndarray:
        key = ("in_state", name)
        if key not in self._rows:
            parts = []
            for tr in self.traces:
                inside = np.array([name in names for names in tr._inside], dtype=bool)
                parts.append(inside[tr.state_ids])
            self._rows[key] = np.concatenate(parts)
        return self._rows[key]

    def was_in(self, name: str) -> np.ndarray:
        now = self.in_state(name)
        before = np.empty_like(now)
        before[1:] = now[:-1]
        before[self.starts] = False  # a trial's first period has no previous one
        return before

    def happened(self, name: str) -> np.ndarray:
        first = np.array([tr.first_event.get(name, math.inf) for tr in self.traces])
        return self.row("t") >= self.per_row(first)


class _Evaluator:
    """An expression's AST over a `Batch`: per period (`rows`) or per trial (a `where:`)."""

    def __init__(self, batch: Batch, rows: bool):
        self.batch, self.rows = batch, rows

    def value(self, node):
        return getattr(self, "visit_" + type(node).__name__)(node)

    def visit_Constant(self, node):
        return node.value

    def visit_Name(self, node):
        name = node.id
        if name in LITERALS:
            return _number(LITERALS[name][0])
        match = GOAL_LITERAL.fullmatch(name)
        if match:
            return int(match.group(1)) - 1
        b = self.batch
        if self.rows and b.traces and name in b.traces[0].arrays:
            return b.row(name)
        values = b.trial(name)
        return b.per_row(values) if self.rows else values

    def visit_UnaryOp(self, node):
        a = self.value(node.operand)
        if isinstance(node.op, ast.Not):
            return np.logical_not(a)
        return np.negative(a) if isinstance(node.op, ast.USub) else a

    def visit_BinOp(self, node):
        with np.errstate(divide="ignore", invalid="ignore"):
            return _ARITH[type(node.op)](self.value(node.left), self.value(node.right))

    def visit_BoolOp(self, node):
        combine = np.logical_and if isinstance(node.op, ast.And) else np.logical_or
        out = self.value(node.values[0])
        for part in node.values[1:]:
            out = combine(out, self.value(part))
        return out

    def visit_Compare(self, node):
        operands = [self.value(n) for n in (node.left, *node.comparators)]
        out = True
        for op, a, b in zip(node.ops, operands, operands[1:]):
            out = np.logical_and(out, _COMPARE[type(op)](a, b))
        return out

    def visit_Call(self, node):
        name = node.func.id
        if name in _BUILTINS:
            return _BUILTINS[name](*[self.value(a) for a in node.args])
        arg = node.args[0].value  # every other function takes one quoted name
        b = self.batch
        if name == "partner_is":
            return self._trials([tr.partner_kind == arg for tr in b.traces])
        if name == "outcome_is":
            return self._trials([tr.result.outcome == arg for tr in b.traces])
        if not self.rows:  # pragma: no cover - a where: reads no period (the compiler refuses it)
            raise ValueError(f"{name} reads periods")
        if name == "in_state":
            return b.in_state(arg)
        if name == "was_in":
            return b.was_in(arg)
        if name == "entered":
            return np.logical_and(b.in_state(arg), np.logical_not(b.was_in(arg)))
        if name == "happened":
            return b.happened(arg)
        raise ValueError(f"unknown function {name!r}")  # pragma: no cover - the compiler knows them all

    def _trials(self, flags):
        values = np.array(flags, dtype=bool)
        return self.batch.per_row(values) if self.rows else values


@lru_cache(maxsize=256)
def _tree(text) -> ast.AST:
    return parse_expr(text, None, texts=True).tree


def evaluate(text, batch: Batch, rows: bool = True) -> np.ndarray:
    """An expression's value on every period of the batch (`rows`) or on every trial, as an array."""
    out = _Evaluator(batch, rows).value(_tree(text))
    size = batch.size if rows else len(batch.traces)
    return np.broadcast_to(np.asarray(out), (size,))


@dataclass
class Verdicts:
    """One property over a batch: per trial whether its `where:` holds, whether it was violated
    (only where it applies), the period of the first violation (-1: none) and why."""

    applies: np.ndarray
    violated: np.ndarray
    row: np.ndarray
    messages: dict  # trial index in the batch -> the violation's line


def check(prop: Property, batch: Batch) -> Verdicts:
    n = len(batch.traces)
    applies = evaluate(prop.where_text, batch, rows=False).astype(bool) if prop.where_text else np.ones(n, bool)
    starts, ends = batch.starts, batch.ends
    first = np.full(n, -1, dtype=np.int64)
    late = {}
    if n == 0:
        return Verdicts(applies, np.zeros(0, bool), first, {})
    values = evaluate(prop.text, batch).astype(bool)
    index = np.arange(batch.size)
    big = np.int64(batch.size)
    if prop.form in ("always", "never"):
        bad = ~values if prop.form == "always" else values
        first = _first(bad, batch)
    elif prop.form == "at_end":
        last = ends - 1
        first = np.where(values[last], -1, last)
    elif prop.form == "eventually":
        t = batch.row("t")
        grasp = batch.per_row(batch.trial("grasp_t"))
        within = math.inf if prop.within is None else prop.within
        inside = t <= grasp + within + EPS
        held = np.logical_or.reduceat(values & inside, starts)
        # the period a scalar check stops at: the last one within the limit, else the trial's last
        last_in = np.maximum.reduceat(np.where(inside, index, -1), starts)
        first = np.where(held, -1, np.where(last_in >= starts, last_in, ends - 1))
    else:  # whenever A then B within T
        then = evaluate(prop.then, batch).astype(bool)
        t = batch.row("t")
        nxt = np.where(then, index, big)
        nxt = np.minimum.accumulate(nxt[::-1])[::-1]  # the next period with B, in any trial
        end_row = batch.per_row(ends)
        never = nxt >= end_row  # none left in this trial
        gap = t[np.minimum(nxt, batch.size - 1)] - t
        within = math.inf if prop.within is None else prop.within
        bad = values & (never | (gap > within + EPS))
        first = _first(bad, batch)
        for i in np.flatnonzero(first >= 0):
            r = first[i]
            late[int(i)] = "never" if never[r] else f"only {gap[r]:.3f} s later"
    violated = (first >= 0) & applies
    first = np.where(violated, first, -1)
    messages = {int(i): _message(prop, batch, int(i), int(first[i]), late.get(int(i)))
                for i in np.flatnonzero(violated)}
    return Verdicts(applies, violated, first, messages)


def _first(bad: np.ndarray, batch: Batch) -> np.ndarray:
    """Per trial, the first period where `bad` holds, -1 where none does."""
    any_bad = np.logical_or.reduceat(bad, batch.starts)
    first = np.full(len(batch.traces), -1, dtype=np.int64)
    for i in np.flatnonzero(any_bad):  # only the violated trials: few
        s, e = batch.starts[i], batch.ends[i]
        first[i] = s + int(np.argmax(bad[s:e]))
    return first


def _message(prop: Property, batch: Batch, i: int, row: int, late: str | None) -> str:
    """The violation's line as the scalar check words it: when after the grasp, what, in which state,
    the values it read."""
    tr = batch.traces[i]
    r = row - int(batch.starts[i])
    shown = []
    for name in prop.names:
        value = tr.arrays[name][r] if name in tr.arrays else tr.values[name]
        if name in ("intent", "partner_heading"):
            value = None if value < 0 else int(value)
        elif isinstance(value, np.generic):
            value = value.item()
        shown.append(f"{name} = {_show(value, name in GOAL_SIGNALS)}")
    state = tr.state_names[tr.state_ids[r]]
    if prop.form == "at_end":
        what = f"at_end `{prop.text}` is false at the end"
    elif prop.form in ("always", "never"):
        what = f"{prop.form} `{prop.text}` is {'false' if prop.form == 'always' else 'true'}"
    elif prop.form == "eventually":
        what = (f"eventually `{prop.text}` did not happen before the trial ended" if prop.within is None or
                tr.arrays["t"][-1] <= tr.values["grasp_t"] + prop.within + EPS else
                f"eventually `{prop.text}` did not happen within {prop.within:g} s of the grasp")
    else:
        within = math.inf if prop.within is None else prop.within
        what = f"whenever `{prop.text}`, then `{prop.then}` within {within:g} s: {late}"
    t = float(tr.arrays["t"][r]) - float(tr.values["grasp_t"])
    return f"t = {t:.3f} s after the grasp: {what} (in {state}{'; ' + ', '.join(shown) if shown else ''})"
