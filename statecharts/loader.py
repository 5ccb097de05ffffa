"""YAML behaviour files -> `Spec`: keys checked, `uses` and `include` resolved, overrides applied.

`uses: common` and `include: kcg` name a chart: `common.yaml` in the including file's folder, else
in the folders of `search` in order (`search.py`); a path with a slash or a `.yaml` suffix is
taken relative to that folder. Cycles of either are errors. Overrides are dotted paths with an
optional leading chart name (see `apply_overrides`).
"""

from __future__ import annotations

import copy
import functools
import re
from pathlib import Path

from .expressions import MAX_NUMBER, is_goal_literal, parse_action, parse_expr, type_of_value
from ..config import provenance
from .language import (CHART_KEYS, COMMITMENTS, CONSTRAINT_KEYS, GOAL_WORD, OUTCOME_CLASSES, OUTCOME_GOALS,
                       OUTCOME_KEYS, PARAMETER_KEYS, RESERVED, STATE_KEYS, TRANSITION_KEYS, did_you_mean, valid_name)
from .model import Constraint, Include, OutcomeRule, Param, Spec, SpecError, State, Transition
from .search import ChartNotFound, find_chart, shown
from ..config.source import LocDict, LocList, SourceError, Where, finite_number, parse_yaml, read_source
from ..config.source import shown as shown_value

_COMMENT = re.compile(r"\s#\s?(.*)$")


def load(path, overrides=None, *, require_bound: bool = True, search=()) -> Spec:
    """Load a behaviour file. `overrides`: {dotted.path: value}; a `LocDict` gives errors its lines.

    `require_bound=False` (the linter) accepts top-level parameters declared `null` left unbound.
    `search`: folders where `uses`/`include` look for a chart by name after the including file's own.
    """
    loader = _Loader(search)
    spec = loader.chart(Path(path), (), None)
    apply_overrides(spec, overrides)
    check_required(spec, top=require_bound)
    return spec


def loads(text: str, name: str = "<string>", overrides=None, *, base_dir=".", require_bound: bool = True,
          search=()) -> Spec:
    """Load a chart from text; `uses`/`include` resolve in `base_dir`, then along `search`."""
    loader = _Loader(search)
    data = parse_yaml(text, name)
    loader.texts[name] = text.splitlines()
    spec = loader.build(data, name, Path(base_dir), (name,))
    apply_overrides(spec, overrides)
    check_required(spec, top=require_bound)
    return spec


def _check_name(kind: str, name, where) -> None:
    """A parameter or state name must be an identifier and not a word of the expression language."""
    if kind == "parameter" and isinstance(name, str) and GOAL_WORD.fullmatch(name):
        raise SpecError(f"parameter name {name!r} is a goal literal", where, key=name,
                        hint="g1, g2, ... name goals; call the parameter something else")
    if not valid_name(name):
        raise SpecError(f"{kind} name {name!r} is not a name", where, key=str(name),
                        hint="letters, digits and single underscores, starting with a letter"
                        + ("; none/true/false/and/or/not/itself are reserved" if name in RESERVED else ""))


def _type_name(value) -> str:
    return {bool: "boolean", int: "number", float: "number", str: "string", type(None): "null"}.get(
        type(value), "mapping" if isinstance(value, dict) else "list" if isinstance(value, list) else type(value).__name__
    )


def check_keys(node: LocDict, allowed: dict, kind: str) -> None:
    for key in node:
        if key not in allowed:
            hint = did_you_mean(key, allowed)
            raise SpecError(f"unknown key {key!r} in {kind}", node.at(key), key=str(key),
                            hint=hint or f"allowed keys: {', '.join(allowed)}")


@functools.lru_cache(maxsize=64)
def _parsed(text: str, name: str):
    """The YAML tree of a chart file, parsed once per process for the same content (the loader only
    reads trees; a study loads the same few files for every trial, and parsing is most of a load)."""
    return parse_yaml(text, name)


class _Loader:
    def __init__(self, search=()):
        self.search = tuple(search)
        self.texts: dict[str, list[str]] = {}
        self.data: dict[Path, object] = {}

    # ------------------------------------------------------------ files

    def resolve(self, name, base: Path, where: Where, key: str) -> Path:
        if not isinstance(name, str) or not name.strip():
            raise SpecError(f"`{key}` takes a chart name, got {_type_name(name)}", where, key=key)
        try:
            return find_chart(name, [base, *self.search])
        except ChartNotFound as exc:
            raise SpecError(f"`{key}: {shown(name)}`: {exc}", where, key=key, hint=exc.hint) from None

    def chart(self, path: Path, stack: tuple, where: Where | None) -> Spec:
        resolved = str(path.resolve())
        if resolved in stack:
            cycle = " -> ".join(Path(p).name for p in (*stack[stack.index(resolved):], resolved))
            raise SpecError(f"cycle of uses/include: {cycle}", where, hint="a chart may not use or include itself")
        if path not in self.data:
            text = read_source(path)
            self.data[path] = _parsed(text, str(path))
            self.texts[str(path)] = text.splitlines()
        return self.build(self.data[path], str(path), path.parent, (*stack, resolved))

    # ------------------------------------------------------------ charts

    def build(self, data, file: str, base: Path, stack: tuple) -> Spec:
        if not isinstance(data, LocDict):
            where = getattr(data, "where", Where(file, 1, 1))
            raise SpecError("a chart is a mapping starting with `statechart: <name>`", where,
                            hint=f"got {_type_name(data)}")
        check_keys(data, CHART_KEYS, "a chart")
        if "statechart" not in data:
            raise SpecError("missing `statechart: <name>`", data.where, key="statechart")
        name = data["statechart"]
        if not valid_name(name):
            raise SpecError(f"chart name {name!r} is not a name", data.value_at("statechart"), key="statechart",
                            hint="letters, digits and single underscores, starting with a letter")
        spec = Spec(name=name, file=file, where=data.where, doc=self.text(data, "doc"))
        self.uses(spec, data, base, stack)
        self.parameters(spec, data)
        if "states" in data:
            states = data["states"]
            if not isinstance(states, LocDict) or not states:
                raise SpecError("`states` is a mapping of state names to states", data.at("states"), key="states")
            spec.states = self.states(states, base, stack, spec)
            spec.initial, spec.initial_where = self.initial(data, spec.states, "the chart")
        elif "initial" in data:
            raise SpecError("`initial` without `states`", data.at("initial"), key="initial",
                            hint="a chart without states is a parameter library")
        for key in ("outcomes", "tags"):
            if key in data and "states" not in data:
                raise SpecError(f"`{key}` without `states`", data.at(key), key=key,
                                hint="a parameter library has no states to judge or tag")
        if "outcomes" in data:
            spec.outcomes = self.outcomes(data)
        if "tags" in data:
            spec.tags = self.tags(data)
        spec.constraints += self.constraints(data)
        return spec

    def text(self, node: LocDict, key: str) -> str:
        value = node.get(key, "")
        if value is None:
            return ""
        if not isinstance(value, str):
            raise SpecError(f"`{key}` is text, got {_type_name(value)}", node.at(key), key=key)
        return value

    def uses(self, spec: Spec, data: LocDict, base: Path, stack: tuple) -> None:
        if "uses" not in data:
            return
        names = data["uses"]
        wheres = names.item_where if isinstance(names, LocList) else None
        if not isinstance(names, list):
            names = [names]
        for i, name in enumerate(names):
            where = wheres[i] if wheres else data.at("uses")
            lib = self.chart(self.resolve(name, base, where, "uses"), stack, where)
            if not lib.is_library:
                raise SpecError(f"`uses: {name}`: {lib.name!r} has states; `uses` takes a parameter library",
                                where, key="uses", hint="to inline a chart as a state, use `include:`")
            spec.uses.append(lib)
            for pname, param in lib.params.items():
                spec.params[pname] = copy.deepcopy(param)
            spec.constraints += [c for c in lib.constraints if c not in spec.constraints]

    def parameters(self, spec: Spec, data: LocDict) -> None:
        if "parameters" not in data or data["parameters"] is None:
            return
        params = data["parameters"]
        if not isinstance(params, LocDict):
            raise SpecError("`parameters` is a mapping of names to values", data.at("parameters"), key="parameters")
        for pname, value in params.items():
            where = params.at(pname)
            _check_name("parameter", pname, where)
            value_where, source = params.value_at(pname), None
            if _is_declaration(value):
                check_keys(value, PARAMETER_KEYS, f"parameter {pname!r}")
                if "value" not in value:
                    raise SpecError(f"parameter {pname!r} has a `source` but no `value`", value.where, key=pname,
                                    hint="write {value: ..., source: ...}")
                if "source" in value:
                    source = _source(value["source"], value.value_at("source"), f"{pname}.source")
                value, value_where = value["value"], value.value_at("value")
            spec.params[pname] = Param(pname, plain_value(value, value_where, pname), where, spec.name,
                                       comment=self.comment(where) or self.comment(value_where),
                                       required=value is None, source=source)

    def comment(self, where: Where) -> str:
        lines = self.texts.get(where.file, [])
        if 0 < where.line <= len(lines):
            match = _COMMENT.search(lines[where.line - 1])
            if match:
                return match.group(1).strip()
        return ""

    # ------------------------------------------------------------ meaning: outcomes, tags, constraints

    def outcomes(self, data: LocDict) -> list[OutcomeRule]:
        """The rules, each checked; every rule's problem is reported (the first raised, the others with it)."""
        items = data["outcomes"]
        if not isinstance(items, LocList) or not items:
            raise SpecError("`outcomes` is a list of rules {final: ..., goal: ..., human: ..., class: ..., reason: ...}",
                            data.at("outcomes"), key="outcomes")
        result, problems = [], []
        for i, rule in enumerate(items):
            try:
                if not isinstance(rule, LocDict):
                    raise SpecError("an outcome rule is a mapping {final: ..., class: ..., reason: ...}", items.at(i),
                                    hint=f"got {_type_name(rule)}")
                check_keys(rule, OUTCOME_KEYS, "an outcome rule")
                result.append(self.outcome(items.at(i), rule))
            except SpecError as exc:
                problems.append(exc)
        if problems:
            first = problems[0]
            first.others = [*first.others, *problems[1:]]
            raise first
        return result

    def outcome(self, where: Where, rule: LocDict) -> OutcomeRule:
        for key in ("class", "reason"):
            if key not in rule:
                raise SpecError(f"outcome rule without `{key}`", rule.where, key=key,
                                hint=f"`class` is one of {', '.join(OUTCOME_CLASSES)}; `reason` says why in one line")
        cls = _word(rule["class"], rule.value_at("class"), "class", OUTCOME_CLASSES)
        reason = self.text(rule, "reason").strip()
        if not reason or "\n" in reason:
            raise SpecError("`reason` is one line of text", rule.value_at("reason"), key="reason")
        finals = tuple(_names(rule, "final"))
        goals = tuple(_word(v, w, "goal", OUTCOME_GOALS) for v, w in _names(rule, "goal", paths=False))
        humans = tuple(_word(v, w, "human", COMMITMENTS) for v, w in _names(rule, "human", paths=False))
        return OutcomeRule(cls, reason, where, finals, goals, humans)

    def tags(self, data: LocDict) -> dict[str, list[tuple[str, Where]]]:
        tags = data["tags"]
        if not isinstance(tags, LocDict) or not tags:
            raise SpecError("`tags` maps tag names to state paths, e.g. {agreement: [negotiate.agreement]}",
                            data.at("tags"), key="tags")
        result = {}
        for tag in tags:
            _check_name("tag", tag, tags.at(tag))
            result[tag] = _names(tags, tag)
        return result

    def constraints(self, data: LocDict) -> list[Constraint]:
        if "constraints" not in data:
            return []
        items = data["constraints"]
        if not isinstance(items, LocList) or not items:
            raise SpecError("`constraints` is a list of boolean expressions over parameters", data.at("constraints"),
                            key="constraints", hint="e.g. `- switch_hold < agree_hold`")
        result = []
        for i, item in enumerate(items):
            if isinstance(item, LocDict):
                check_keys(item, CONSTRAINT_KEYS, "a constraint")
                if "check" not in item:
                    raise SpecError("constraint without `check`", item.where, key="check",
                                    hint="write `{check: <expression>, doc: <why>}` or the expression alone")
                result.append(Constraint(parse_expr(item["check"], item.value_at("check")), self.text(item, "doc")))
            else:
                result.append(Constraint(parse_expr(item, items.at(i))))
        return result

    # ------------------------------------------------------------ states

    def initial(self, node: LocDict, children: dict, owner: str):
        if "initial" not in node:
            return None, None  # the compiler reports a missing initial, with the line of the owner
        value = node["initial"]
        where = node.at("initial")
        if not isinstance(value, str):
            raise SpecError(f"`initial` names a state, got {_type_name(value)}", where, key="initial")
        if value not in children:
            hint = did_you_mean(value, children)
            raise SpecError(f"initial state {value!r} of {owner} is not one of its states", where, key="initial",
                            hint=hint or f"its states: {', '.join(children)}")
        return value, where

    def states(self, mapping: LocDict, base: Path, stack: tuple, spec: Spec) -> dict:
        result = {}
        for name, node in mapping.items():
            where = mapping.at(name)
            _check_name("state", name, where)
            result[name] = self.state(name, node, where, base, stack, spec)
        return result

    def state(self, name: str, node, where: Where, base: Path, stack: tuple, spec: Spec) -> State:
        if node is None:
            return State(name, where)
        if not isinstance(node, LocDict):
            raise SpecError(f"state {name!r} must be a mapping of state keys", where, key=name,
                            hint=f"got {_type_name(node)}; an empty state is written `{name}: {{}}`")
        check_keys(node, STATE_KEYS, f"state {name!r}")
        state = State(name, where, doc=self.text(node, "doc"))
        if "source" in node:
            state.source = _source(node["source"], node.value_at("source"), "source")
        final = node.get("final", False)
        if not isinstance(final, bool):
            raise SpecError(f"`final` is true or false, got {final!r}", node.at("final"), key="final")
        state.final = final
        for key in ("enter", "during", "exit"):
            setattr(state, key, self.actions(node, key))
        if "include" in node:
            for key in ("states", "initial"):
                if key in node:
                    raise SpecError(f"state {name!r} has both `include` and `{key}`", node.at(key), key=key,
                                    hint="an included chart brings its own states")
            state.include = self.include(node, base, stack)
        elif "with" in node:
            raise SpecError("`with` without `include`", node.at("with"), key="with")
        if "states" in node:
            children = node["states"]
            if not isinstance(children, LocDict) or not children:
                raise SpecError("`states` is a mapping of state names to states", node.at("states"), key="states")
            state.states = self.states(children, base, stack, spec)
            state.initial, state.initial_where = self.initial(node, state.states, f"state {name!r}")
        elif "initial" in node:
            raise SpecError(f"`initial` in state {name!r}, which has no sub-states", node.at("initial"), key="initial")
        if "transitions" in node:
            state.transitions = self.transitions(node)
        return state

    def actions(self, node: LocDict, key: str) -> list:
        if key not in node or node[key] is None:
            return []
        value = node[key]
        if isinstance(value, LocList):
            return [parse_action(item, value.at(i)) for i, item in enumerate(value)]
        if isinstance(value, (list, dict)):
            raise SpecError(f"`{key}` is an action call or a list of them", node.at(key), key=key)
        return [parse_action(value, node.value_at(key))]

    def transitions(self, node: LocDict) -> list:
        if node["transitions"] is None:
            return []
        result = []
        for _, item in _mappings(node, "transitions", "{to: ..., when: ..., after: ...}", "a transition",
                                 "{to: state, when: guard, after: seconds}", TRANSITION_KEYS):
            if "to" not in item:
                raise SpecError("transition without `to`", item.where, key="to", hint="name the target state")
            target = item["to"]
            if not isinstance(target, str):
                raise SpecError(f"`to` names a state, got {_type_name(target)}", item.at("to"), key="to")
            t = Transition(target, item.where, item.at("to"), doc=self.text(item, "doc"))
            if "source" in item:
                t.source = _source(item["source"], item.value_at("source"), "source")
            if "when" in item:
                t.when = parse_expr(item["when"], item.value_at("when"))
            if "after" in item:
                t.after = parse_expr(item["after"], item.value_at("after"))
            result.append(t)
        return result

    def include(self, node: LocDict, base: Path, stack: tuple) -> Include:
        where = node.at("include")
        chart = node["include"]
        spec = self.chart(self.resolve(chart, base, where, "include"), stack, where)
        if spec.is_library:
            raise SpecError(f"`include: {chart}`: {spec.name!r} is a parameter library, it has no states", where,
                            key="include", hint="use `uses:` to inherit its parameters")
        inc = Include(spec.name, where, spec)
        bindings = node.get("with") or {}
        if not isinstance(bindings, LocDict) and bindings:
            raise SpecError("`with` is a mapping {included_parameter: expression}", node.at("with"), key="with")
        for pname, value in bindings.items():
            bwhere = bindings.at(pname)
            if pname not in spec.params:
                hint = did_you_mean(pname, spec.params)
                raise SpecError(f"`with`: {spec.name!r} has no parameter {pname!r}", bwhere, key=str(pname),
                                hint=hint or f"its parameters: {', '.join(spec.params)}")
            inc.bindings[pname] = parse_expr(value, bwhere)
            spec.params[pname].bound_by = "with"
        return inc


def _mappings(node: LocDict, key: str, list_doc: str, what: str, item_doc: str, allowed, non_empty: bool = False):
    """(position, item) of `node[key]`, a list of mappings of the `allowed` keys; else a located error."""
    items = node[key]
    if not isinstance(items, LocList) or (non_empty and not items):
        raise SpecError(f"`{key}` is a list of {list_doc}", node.at(key), key=key)
    for i, item in enumerate(items):
        if not isinstance(item, LocDict):
            raise SpecError(f"{what} is a mapping {item_doc}", items.at(i), hint=f"got {_type_name(item)}")
        check_keys(item, allowed, what)
        yield items.at(i), item


def _is_declaration(value) -> bool:
    """`{value: ..., source: ...}` rather than a bare value (so a table has no entry named value or source)."""
    return isinstance(value, LocDict) and bool(value.keys() & PARAMETER_KEYS.keys())


def _source(value, where: Where, path: str):
    """The checked `source:` at `where`; its first problem raised, the others carried with it."""
    source, problems = provenance.read(value, where, path)
    if problems:
        errors = [SpecError(p.message, p.where, key=p.key, hint=p.hint) for p in problems]
        errors[0].others = errors[1:]
        raise errors[0]
    return source


def _word(value, where: Where, key: str, choices) -> str:
    """One of `choices`, else a located error (YAML reads `none` as a string, `null` as None)."""
    if not isinstance(value, str) or value not in choices:
        hint = did_you_mean(value, choices) if isinstance(value, str) else None
        raise SpecError(f"`{key}: {value}` is not one of {', '.join(choices)}", where, key=key, hint=hint)
    return value


def _names(node: LocDict, key: str, paths: bool = True) -> list[tuple[str, Where]]:
    """The name, or the non-empty list of names, under `key`, each with where it is written;
    `paths`: each must be a state path (names joined by dots)."""
    if key not in node:
        return []
    value = node[key]
    if isinstance(value, LocList):
        items = [(item, value.at(i)) for i, item in enumerate(value)]
    else:
        items = [(value, node.value_at(key))]
    if not items:
        raise SpecError(f"`{key}` is a name or a non-empty list of names", node.at(key), key=str(key))
    for item, where in items:
        if not isinstance(item, str) or (paths and not all(valid_name(p) for p in item.split("."))):
            raise SpecError(f"`{key}: {item}` is not {'a state path' if paths else 'a name'}", where, key=str(key),
                            hint="state names joined by dots, e.g. commit.nominal" if paths else None)
    return items


def _number(value, where: Where, name: str):
    """A finite number within ±MAX_NUMBER, else a located error (YAML reads .nan, .inf, 1e999 as floats)."""
    try:
        return finite_number(value, where, f"parameter {name!r}", limit=MAX_NUMBER)
    except SourceError as exc:
        raise SpecError(exc.message, exc.where, key=name, hint=exc.hint) from None


def plain_value(value, where: Where, name: str):
    """A parameter value as plain Python: number, bool, None, a goal literal (g1, ..., none),
    {name: number}, [name or number]. Numbers are finite and within ±MAX_NUMBER."""
    if value is None or isinstance(value, bool):
        return value
    if isinstance(value, (int, float)):
        return _number(value, where, name)
    if is_goal_literal(value):
        return value
    if isinstance(value, dict):
        out = {}
        for key, item in value.items():
            at = value.value_at(key) if isinstance(value, LocDict) else where
            if not isinstance(key, str) or isinstance(item, bool) or not isinstance(item, (int, float)):
                raise SpecError(f"parameter {name!r}: a table maps names to numbers, got {key!r}: {item!r}", at,
                                key=name)
            out[key] = _number(item, at, f"{name}.{key}")
        return out
    if isinstance(value, list):
        for i, item in enumerate(value):
            at = value.at(i) if isinstance(value, LocList) else where
            if isinstance(item, bool) or not isinstance(item, (str, int, float)):
                raise SpecError(f"parameter {name!r}: a list holds names or numbers, got {item!r}", at, key=name)
            if not isinstance(item, str):
                _number(item, at, name)
            elif not valid_name(item):
                raise SpecError(f"parameter {name!r}: list item {item!r} is not a name", at, key=name,
                                hint="letters, digits and single underscores, starting with a letter")
        return list(value)
    if isinstance(value, str) and GOAL_WORD.fullmatch(value):
        raise SpecError(f"parameter {name!r}: {value!r} is not a goal literal", where, key=name,
                        hint="goals are g1, g2, ... (g1 is the first goal of the layout)")
    raise SpecError(f"parameter {name!r}: {_type_name(value)} is not a parameter value", where, key=name,
                    hint="parameters are numbers, booleans, goals (g1, g2, ..., none), tables of numbers, "
                         "lists of names, or null (required)")


# ---------------------------------------------------------------- overrides


def _tree(spec: Spec):
    """The chart and every chart included in it, recursively."""
    yield spec
    for inc in spec.includes():
        yield from _tree(inc.spec)


def _declarations(spec: Spec) -> dict:
    """(declaring chart, parameter) -> every copy of that declaration in the tree that an override
    may set (a copy bound by `with` is the including chart's business, so it is left out)."""
    copies: dict = {}
    for chart in _tree(spec):
        for pname, p in chart.params.items():
            copies.setdefault((p.origin, pname), [])
            if p.bound_by != "with":
                copies[(p.origin, pname)].append(p)
    return copies


def _spellings(spec: Spec, declarer: str, pname: str) -> str:
    """How to write an override of `pname` as `declarer` declares it: `declarer.pname`, or bare when
    the trial's own chart has that very declaration."""
    own = spec.params.get(pname)
    qualified = f"{declarer}.{pname}"
    return f"{qualified!r} or {pname!r}" if own is not None and own.origin == declarer else repr(qualified)


def override_keys(spec: Spec) -> list[str]:
    """Every key `apply_overrides` accepts for this spec (for did-you-mean and docs)."""
    keys = set(spec.params)
    keys.update(f"{declarer}.{pname}" for (declarer, pname), copies in _declarations(spec).items() if copies)
    return sorted(keys)


def apply_overrides(spec: Spec, overrides) -> None:
    """Set parameters from {key: value}. One spelling per parameter:

    - `chart.name`: the parameter `name` as the chart whose file declares it has it (`common.F_max`,
      `kcg.kcg_odds`, `soft.ramp_up`), set in every chart of the tree that has that declaration;
    - bare `name`: the trial's own chart's parameter (declared there or inherited through `uses`,
      then the same as `library.name`).

    `name.entry` sets one entry of a table. Any other prefix (`kcg.F_max`, when `common` declares
    F_max) is an error that names the right spelling.
    """
    if not overrides:
        return
    if not isinstance(overrides, dict):
        raise SpecError(f"overrides must be a mapping of parameter paths to values, got {_type_name(overrides)}",
                        getattr(overrides, "where", None))
    copies = _declarations(spec)
    charts = {declarer for declarer, _ in copies} | {chart.name for chart in _tree(spec)}
    written: dict = {}  # (declarer, parameter) -> {entry or None: (key, where)}: one value, one line
    odds: dict = {}  # id(param) -> [param, odds before any override, the last key and line that set it]
    for key, value in overrides.items():
        where = overrides.at(key) if isinstance(overrides, LocDict) else None
        if not isinstance(key, str):
            raise SpecError(f"override key {key!r} is not a dotted parameter path", where)
        parts = key.split(".")
        if parts[0] in spec.params:  # bare: the trial's own chart
            param = spec.params[parts[0]]
            declarer, pname, sub = param.origin, parts[0], parts[1:]
            targets = [param] if declarer == spec.name else copies[(declarer, pname)]
        elif len(parts) > 1 and parts[0] in charts:
            declarer, pname, sub = parts[0], parts[1], parts[2:]
            if (declarer, pname) in copies:
                targets = copies[(declarer, pname)]
                if not targets:
                    raise SpecError(f"override {key!r}: {declarer}.{pname} is bound by `with` in the including chart",
                                    where, key=key, hint="override the including chart's parameter instead")
            else:
                _wrong_spelling(spec, copies, key, pname, where, f"{declarer!r} does not declare {pname!r}")
        else:
            _wrong_spelling(spec, copies, key, parts[0], where,
                            f"the trial's chart {spec.name!r} has no parameter {parts[0]!r}")
        if len(sub) > 1:
            raise SpecError(f"override {key!r}: tables are one level deep", where, key=key)
        entry = sub[0] if sub else None
        earlier = written.setdefault((declarer, pname), {})
        clash = earlier.get(entry) or (earlier.get(None) if entry else next(iter(earlier.values()), None))
        if clash:  # `F_C` and `common.F_C` are one parameter: which would win is the order of the lines
            first, first_where = clash
            raise SpecError(f"override {key!r} sets {declarer}.{pname}{'.' + entry if entry else ''}, which "
                            f"{first!r} sets too", where, key=key,
                            hint=f"{first!r} is at {first_where}; keep one of the two" if first_where else "keep one")
        earlier[entry] = (key, where)
        for param in targets:
            odds.setdefault(id(param), [param, type_of_value(param.value) == "odds", key, where])[2:] = key, where
            _set(param, sub[0] if sub else None, value, key, where)
    for param, was_odds, key, where in odds.values():  # once every entry is set: odds stay odds
        if was_odds and type_of_value(param.value) != "odds":  # else the chart's use of it would take the blame
            raise SpecError(f"override {key!r}: {param.name!r} is odds (probabilities in [0, 1] summing to 1), "
                            f"which {shown_value(param.value)} is not", where, key=key,
                            hint="give every level's probability, e.g. {weak: 0.6, medium: 0.3, strong: 0.1}")


def _wrong_spelling(spec: Spec, copies: dict, key: str, pname: str, where, why: str | None):
    """The error for a key that names no parameter: the right spelling if `pname` is declared somewhere."""
    declarers = sorted(d for (d, p), c in copies.items() if p == pname and c)
    if why and declarers:
        raise SpecError(f"override {key!r}: {why}", where, key=key,
                        hint="write " + " or ".join(_spellings(spec, d, pname) for d in declarers))
    hint = did_you_mean(key, override_keys(spec))
    raise SpecError(f"override {key!r}: no such parameter in {spec.name!r}", where, key=key,
                    hint=hint or f"parameters: {', '.join(spec.params)}")


def _set(param: Param, sub, value, key: str, where) -> None:
    value = plain_value(value, where or param.where, key)
    if sub is not None:
        if not isinstance(param.value, dict):
            raise SpecError(f"override {key!r}: {param.name!r} is not a table", where, key=key)
        if sub not in param.value:
            hint = did_you_mean(sub, param.value)
            raise SpecError(f"override {key!r}: table {param.name!r} has no entry {sub!r}", where, key=key,
                            hint=hint or f"its entries: {', '.join(param.value)}")
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise SpecError(f"override {key!r}: a table entry is a number, got {value!r}", where, key=key)
        param.value = {**param.value, sub: value}
    else:
        old = type_of_value(param.value)
        new = type_of_value(value)
        index = old == "goal" and new == "number" and isinstance(value, int) and value >= 0  # a goal by its index
        same = (old == new or {old, new} <= {"odds", "table"} or param.required or old == "any" or index)
        if not same:
            raise SpecError(f"override {key!r}: {param.name!r} is {'an' if old[0] in 'aeiou' else 'a'} {old} ({param.value!r}), got {value!r}",
                            where, key=key)
        param.value = copy.deepcopy(value)
    param.bound_by = "override"
    param.override_where = where


def check_required(spec: Spec, top: bool = True) -> None:
    """A parameter declared `null` must be bound: by an override (top level) or `with` (included)."""
    if top:
        for p in spec.params.values():
            if p.required and p.value is None:
                raise SpecError(f"parameter {p.name!r} of {spec.name!r} is required (declared null) and unbound",
                                p.where, key=p.name,
                                hint=f"bind it: overrides={{{p.name!r}: ...}}, e.g. in the trial config")
    for inc in spec.includes():
        for p in inc.spec.params.values():
            if p.required and p.value is None and p.name not in inc.bindings:
                raise SpecError(f"included chart {inc.chart!r} requires parameter {p.name!r}", inc.where,
                                key=p.name, hint=f"bind it: `with: {{{p.name}: <expression>}}`")
        check_required(inc.spec, top=False)
