"""What a chart's states mean, compiled: `tags:`, `outcomes:` and `constraints:`.

The compiler calls these once the states are flattened into nodes (dotted paths from the
chart's root, included charts inlined). Tags resolve to nodes, a tag of a compound holding in
every state inside it; tags of an included chart come along, under its state's path. Outcome
rules resolve their `final:` paths to the final states they cover (a compound: every final
inside it); only the top chart's rules judge a trial. Constraints are folded to a constant with
the parameters' values after overrides: one that does not hold is an error with the values.
"""

from __future__ import annotations

import ast
from dataclasses import dataclass

from .expressions import Scope, Symbol, compile_expr
from .language import COMMITMENTS, did_you_mean
from .model import Diagnostic, OutcomeRule, Spec, SpecError


@dataclass(frozen=True)
class Judgement:
    """An outcome rule with its `final:` paths resolved: `finals` None means wherever the trial ended."""

    rule: OutcomeRule
    finals: frozenset | None

    def covers(self, final: str | None) -> bool:
        """Could this rule judge a trial that ended in `final` (None: the trial ended with no final state)?"""
        return self.finals is None or (final is not None and final in self.finals)


def classes_of(judgements: list[Judgement], final: str) -> list[str]:
    """The classes a trial ending in `final` may be given, in rule order (rules after one that
    judges every such trial never apply)."""
    classes = []
    for j in judgements:
        if j.covers(final):
            if j.rule.cls not in classes:
                classes.append(j.rule.cls)
            if j.rule.any_goal and not j.rule.humans:
                break
    return classes


def resolve_tags(nodes, by_path: dict, scopes, fail) -> dict[str, frozenset]:
    """{path: tags active there} for every node; `scopes`: (path prefix, spec) of the chart and its includes."""
    own: dict[int, set] = {n.index: set() for n in nodes}
    for prefix, spec in scopes:
        for tag, paths in spec.tags.items():
            for path, where in paths:
                node = by_path.get(prefix + path)
                if node is None:
                    known = [p[len(prefix):] for p in by_path if p.startswith(prefix)]
                    fail(SpecError(f"tag {tag!r}: {spec.name!r} has no state {path!r}", where, key=tag,
                                   hint=did_you_mean(path, known) or "state paths are dotted from the chart's root, "
                                                                     "e.g. negotiate.agreement"))
                    continue
                own[node.index].add(tag)
    tags = {}
    for n in nodes:  # parents come before their children
        inherited = tags[nodes[n.parent].path] if n.parent is not None else frozenset()
        tags[n.path] = inherited | own[n.index]
    return tags


def resolve_outcomes(spec: Spec, nodes, by_path: dict, fail) -> list[Judgement] | None:
    if spec.outcomes is None:
        return None
    finals_under = {}
    for n in nodes:
        if n.final:
            for prefix in _prefixes(n.path):
                finals_under.setdefault(prefix, set()).add(n.path)
    result = []
    for rule in spec.outcomes:
        if not rule.finals:
            result.append(Judgement(rule, None))
            continue
        covered = set()
        for path, where in rule.finals:
            if path not in by_path:
                fail(SpecError(f"outcome rule: no state {path!r}", where, key="final",
                               hint=did_you_mean(path, sorted(finals_under)) or
                               f"final states: {', '.join(sorted(n.path for n in nodes if n.final))}"))
            elif path not in finals_under:
                fail(SpecError(f"outcome rule: {path!r} is not a final state and holds none", where, key="final",
                               hint="name a final state, or a compound state with final states inside"))
            else:
                covered |= finals_under[path]
        result.append(Judgement(rule, frozenset(covered)))
    return result


def unjudged(spec: Spec, nodes, judgements: list[Judgement] | None) -> list[Diagnostic]:
    """Warnings for the final states where some trial with a human partner would match no rule: for
    each commitment, a rule must cover the final whatever the tray's goal."""
    if judgements is None:
        return []
    out = []
    for n in nodes:
        if not n.final:
            continue
        humans = set()
        for j in judgements:
            if j.covers(n.path) and j.rule.any_goal:
                humans |= set(j.rule.humans or COMMITMENTS)
        missing = [c for c in COMMITMENTS if c not in humans]
        if missing:
            out.append(Diagnostic("warning", spec.outcomes[0].where,
                                  f"outcomes: a trial ending in {n.path!r} with a {' or '.join(missing)} human may "
                                  "match no rule", "it is then reported as not judged; end the rules with one "
                                  "without `goal:` (and `human:`) to judge every trial"))
    return out


STOPPED_CLASSES = ("abort", "stalemate")  # what a stopped trial may be: nobody carried the tray anywhere

# Every case a rule's `goal:` and `human:` tell apart: the robot's goal (g1 or none), the human's
# (the same, another, or any: a partner that never chose), the tray's site (either goal, a third
# one, none) and the partner's commitment.
_HUMAN_ANY = "any"
_CASES = [(robot, human, tray, c) for robot in (0, None) for human in (0, 1, _HUMAN_ANY)
          for tray in (0, 1, 2, None) for c in COMMITMENTS]


def _goal_holds(word: str, robot, human, tray) -> bool:
    if word == "none":
        return tray is None
    if tray is None:
        return False
    if word == "robot":
        return tray == robot
    if word == "human":
        return human == _HUMAN_ANY or tray == human
    return True  # any


def _first_rule(judgements: list[Judgement], final: str, robot, human, tray, commitment) -> int | None:
    for i, j in enumerate(judgements):
        rule = j.rule
        if (j.covers(final) and (not rule.humans or commitment in rule.humans)
                and (not rule.goals or any(_goal_holds(w, robot, human, tray) for w in rule.goals))):
            return i
    return None


def stopped_finals_judged(nodes, judgements: list[Judgement] | None, stops: set[str], fail) -> None:
    """An error at each rule that classes some trial success or failure although it ended in a final
    state entered with a stopping action (`stops`: the vocabulary's actions declared `stops`, e.g. a
    safety abort's ramp). Such a trial was stopped, not carried: the tray lies wherever the stop left
    it, so its goal says nothing of who prevailed, and the trial is an abort or a stalemate."""
    if judgements is None or not stops:
        return
    hits: dict[int, list[tuple[str, str]]] = {}  # rule index -> (final path, stopping action)
    for n in nodes:
        action = next((c.name for c in n.state.enter if c.name in stops), None) if n.final else None
        if action is None:
            continue
        rules = {_first_rule(judgements, n.path, *case) for case in _CASES} - {None}
        for i in sorted(rules):
            if judgements[i].rule.cls not in STOPPED_CLASSES:
                hits.setdefault(i, []).append((n.path, action))
    for i, found in hits.items():
        rule = judgements[i].rule
        paths = [p for p, _ in found]
        actions = " and ".join(dict.fromkeys(a for _, a in found))
        fail(SpecError(f"outcomes: this rule classes a trial ending in {' or '.join(map(repr, paths))} as "
                       f"{rule.cls}, but {'that state is' if len(paths) == 1 else 'those states are'} entered with "
                       f"{actions}, which stops the robot: such a trial was stopped, not carried to a goal, so it is "
                       f"an abort or a stalemate wherever the tray lies", rule.where, key="class",
                       hint=f"put a rule `{{final: [{', '.join(paths)}], class: abort, reason: ...}}` before this one"))


def _prefixes(path: str):
    parts = path.split(".")
    for i in range(1, len(parts) + 1):
        yield ".".join(parts[:i])


def check_constraints(spec: Spec, scope: Scope, fail, seen: set) -> None:
    """Each constraint of `spec` is a boolean over its parameters and holds for their values.
    One over a parameter unbound here (linting) or bound at run time (`with:` an input) is
    type-checked only. `seen`: problems already reported (a library's constraint reaches
    every chart that uses it)."""
    for constraint in spec.constraints:
        expr = constraint.expr
        names = list(dict.fromkeys(n.id for n in ast.walk(expr.tree) if isinstance(n, ast.Name)))
        symbols = dict(scope.symbols)
        open_names = False
        for name in names:
            sym = symbols.get(name)
            if sym is not None and sym.origin == "input":
                _once(fail, seen, SpecError(f"constraint `{expr.text}`: {name!r} is an input; constraints are over "
                                            "parameters only", expr.where, hint="use a transition's `when:` for inputs"))
                break
            if sym is not None and (sym.kind != "const" or sym.value is None):
                symbols[name] = Symbol("slot", sym.type, key=-1, origin=sym.origin)  # not known until run time
                open_names = True
        else:
            try:
                compiled = compile_expr(expr, Scope(symbols, scope.functions, scope.actions, scope.label, scope.goals,
                                                    scope.decisions), "bool", role="constraint")
            except SpecError as exc:
                _once(fail, seen, exc)
                continue
            if compiled.const and compiled.at is not None:  # over numeric parameters bound per machine: kept per binding
                scope.decide(lambda params, at=compiled.at: bool(at(params)), bool(compiled.value))
            if open_names or not compiled.const or compiled.value:
                continue
            values = ", ".join(f"{n} = {_shown(scope.symbols[n].value)}" + (
                " (overridden)" if n in spec.params and spec.params[n].bound_by == "override" else "")
                for n in names if n in scope.symbols)
            overridden = [spec.params[n].override_where for n in names
                          if n in spec.params and spec.params[n].override_where is not None]
            if overridden:  # the user's override line broke it: point there, and at the constraint in the message
                _once(fail, seen, SpecError(f"constraint `{expr.text}` ({expr.where}) does not hold: {values}",
                                            overridden[0], hint=constraint.doc or None))
                continue
            _once(fail, seen, SpecError(f"constraint `{expr.text}` does not hold: {values}", expr.where,
                                        hint=constraint.doc or None))


def _shown(value) -> str:
    if isinstance(value, float):  # every digit (repr), so a value just past a bound never looks equal to it
        return str(int(value)) if value.is_integer() and abs(value) < 1e16 else repr(value)
    return repr(value) if isinstance(value, str) else str(value)


def _once(fail, seen: set, error: SpecError) -> None:
    key = (error.where, error.message)
    if key not in seen:
        seen.add(key)
        fail(error)
