"""The linter: every error `compile()` would raise, all at once, plus warnings.

Errors: YAML syntax; unknown keys (with a did-you-mean); unknown target, action, input,
function or parameter; wrong argument type or count; expressions that do not parse or leave the
whitelist; missing initial; duplicate states; unreachable states; non-final states with no way
out; transitions out of a final state; eventless cycles that can loop within a tick;
non-positive timers; `uses`/`include` cycles; overrides of undeclared parameters; unknown states,
classes, goals or commitments in `outcomes:`, rules that class a trial success or failure where it
ended in a final state entered with a stopping action (it was stopped, not carried: an abort or a
stalemate), unknown states in `tags:`, constraints that are not boolean, name inputs or do not hold.
Warnings: states that can never reach a final state; a chart without a reachable final state;
parameters a chart declares but never uses; final states some trial would match no outcome rule in;
with `require_sources`, parameters and transitions without a `source:`.
"""

from __future__ import annotations

import ast
from pathlib import Path

from ..config import provenance
from .compiler import compile as compile_spec
from .loader import load
from .model import Diagnostic, Spec, SpecError
from ..config.source import SourceError


def lint(path_or_spec, vocabulary, overrides=None, search=(), require_sources: bool = False) -> list[Diagnostic]:
    """Diagnostics for one chart file (or an already loaded `Spec`), errors first, in line order.
    `search`: where `uses`/`include` look for charts by name after the file's own folder.
    `require_sources`: warn of every parameter and transition of the file without a `source:` (the
    shipped charts keep theirs complete; a user's chart need not)."""
    if isinstance(path_or_spec, Spec):
        spec = path_or_spec
    else:
        try:
            spec = load(Path(path_or_spec), overrides, require_bound=False, search=search)
        except SourceError as exc:  # a chart's rules are reported together: the first carries the others
            return [Diagnostic.of(e) for e in (exc, *getattr(exc, "others", ()))]
    unsourced = [Diagnostic("warning", where, message, "say where it comes from: {paper: ..., section: ...}, "
                            "{literature: ...} or {assumption: ...}")
                 for where, message in provenance.missing(provenance.chart_rows(spec))] if require_sources else []
    if spec.is_library:
        return unsourced  # a parameter library: its values were checked on load
    try:
        chart = compile_spec(spec, vocabulary)
    except SpecError as exc:
        return [Diagnostic.of(e) for e in (exc, *exc.others)]
    warnings = list(chart.warnings)
    warnings += unused_parameters(spec)
    warnings += never_true_guards(chart)
    warnings += unsourced
    return sorted(warnings, key=lambda d: (d.where.file, d.where.line, d.where.col) if d.where else ("", 0, 0))


def _names(spec: Spec) -> set[str]:
    """Every name an expression of this chart (not its includes) mentions."""
    names: set[str] = set()
    stack = list(spec.states.values())
    while stack:
        state = stack.pop()
        stack.extend(state.states.values())
        exprs = [a for kind in ("enter", "during", "exit") for call in getattr(state, kind) for a in call.args]
        for t in state.transitions:
            exprs += [e for e in (t.when, t.after) if e is not None]
        if state.include:
            exprs += list(state.include.bindings.values())
        for e in exprs:
            names.update(n.id for n in ast.walk(e.tree) if isinstance(n, ast.Name))
    return names


def never_true_guards(chart) -> list[Diagnostic]:
    """Transitions whose `when:` folds to false: with these numbers and parameter values they never fire."""
    out, seen = [], set()
    for edge in chart.edges:
        when, t = edge.when, edge.transition
        if when is None or not when.const or when.value is None or when.value or id(t) in seen:
            continue
        seen.add(id(t))  # an included chart's transition is one line, whatever its instances
        out.append(Diagnostic("warning", t.when.where, f"guard `{t.when.text}` is never true (it folds to false): "
                              f"the transition to {t.target!r} never fires", "fix the guard, or remove the transition"))
    return out


def unused_parameters(spec: Spec) -> list[Diagnostic]:
    """Parameters declared in this chart (not inherited) that nothing in it or its includes reads."""
    used = _names(spec)
    return [Diagnostic("warning", p.where, f"parameter {name!r} is declared but never used",
                       "use it or remove it")
            for name, p in spec.params.items() if p.origin == spec.name and name not in used]
