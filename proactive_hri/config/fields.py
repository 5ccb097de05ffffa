"""Declared config fields: one declaration checks a located YAML tree and writes its JSON Schema.

A file kind (a trial config, a study config, ...) is declared once as a tree of fields:
`Map` of named fields, `Tagged` mappings chosen by a `kind:` key, `Num` (finite only, with a
unit and bounds), `Int`, `Str` (closed enums, patterns), `Bool`, `Goal` (`g1`...), `ListOf`,
`AnyOf`, `Free` (any YAML value, still finite and bounded), `Provenance` (a `source:`).
`check(field, tree)` walks the tree the located reader built and returns every problem, each a
`SourceError` at its own `file:line:col`; `json_schema(field)` is the same declaration for
editors. Nothing downstream of a check re-checks a type: it may rely on finite numbers, closed
enums and known keys.
"""

from __future__ import annotations

import difflib
import math
import re
from dataclasses import KW_ONLY, dataclass, field

from . import provenance
from .source import SourceError, Where, is_number, shown

GOAL_PATTERN = r"^g[1-9][0-9]{0,2}$"  # g1 ... g999: goals are named as in the paper
_GOAL = re.compile(GOAL_PATTERN)
_NOWHERE = Where("<config>", 1, 1)


class SourceErrors(SourceError):
    """Every problem of one file; `str()` is one `file:line:col: message` line per problem."""

    def __init__(self, problems: list[SourceError]):
        self.problems = problems
        first = problems[0]
        super().__init__(first.message, first.where, first.key, first.hint)

    def line(self) -> str:
        return "\n".join(p.line() for p in getattr(self, "problems", ())) or super().line()


@dataclass(frozen=True)
class Field:
    doc: str = ""
    _: KW_ONLY
    nullable: bool = False  # `null` is accepted (and means "not given")

    def check(self, value, at: Where, path: str, problems: list) -> None:
        if value is None:
            if not self.nullable:
                problems.append(_problem(path, f"needs {self.expected()}, got null", at))
            return
        self._check(value, at, path, problems)

    def _check(self, value, at, path, problems) -> None:  # pragma: no cover - every field overrides it
        raise NotImplementedError

    def expected(self) -> str:
        return "a value"

    def schema(self) -> dict:
        out = self._schema()
        if self.doc:
            out = {"description": self.doc, **out}
        return {"anyOf": [out, {"type": "null"}]} if self.nullable else out

    def _schema(self) -> dict:
        return {}


def bound_text(bound) -> str:
    """A bound as a message shows it: 3600 for 3600.0, every digit otherwise (repr)."""
    if isinstance(bound, float) and bound.is_integer() and abs(bound) < 1e16:
        return str(int(bound))
    return shown(bound)


def _problem(path: str, message: str, at: Where, hint: str | None = None) -> SourceError:
    if len(path) > 200:  # a key as long as a file is quoted, not echoed
        path = path[:200] + "..."
    return SourceError(f"{path}: {message}" if path else message, at, key=path or None, hint=hint)


@dataclass(frozen=True)
class Num(Field):
    unit: str = ""
    minimum: float | None = None  # value >= minimum
    above: float | None = None  # value > above
    maximum: float | None = None  # value <= maximum

    def expected(self) -> str:
        bounds = []
        if self.above is not None:
            bounds.append(f"> {bound_text(self.above)}")
        if self.minimum is not None:
            bounds.append(f">= {bound_text(self.minimum)}")
        if self.maximum is not None:
            bounds.append(f"<= {bound_text(self.maximum)}")
        unit = f" {self.unit}" if self.unit not in ("", "1") else ""  # "1": dimensionless
        return f"a finite number{' ' + ' and '.join(bounds) if bounds else ''}{unit}"

    def _check(self, value, at, path, problems):
        # an int is finite however long (math.isfinite would overflow converting it to a float)
        if not is_number(value) or (isinstance(value, float) and not math.isfinite(value)) or not self._within(value):
            problems.append(_problem(path, f"needs {self.expected()}, got {shown(value)}", at))

    def _within(self, value) -> bool:
        return ((self.minimum is None or value >= self.minimum) and (self.above is None or value > self.above)
                and (self.maximum is None or value <= self.maximum))

    def _schema(self):
        out = {"type": "number"}
        if self.minimum is not None:
            out["minimum"] = self.minimum
        if self.above is not None:
            out["exclusiveMinimum"] = self.above
        if self.maximum is not None:
            out["maximum"] = self.maximum
        return out


@dataclass(frozen=True)
class Int(Num):
    def expected(self) -> str:
        return super().expected().replace("a finite number", "an integer")

    def _check(self, value, at, path, problems):
        if not isinstance(value, int) or isinstance(value, bool) or not self._within(value):
            problems.append(_problem(path, f"needs {self.expected()}, got {shown(value)}", at))

    def _schema(self):
        return {**super()._schema(), "type": "integer"}


@dataclass(frozen=True)
class Bool(Field):
    def expected(self) -> str:
        return "true or false"

    def _check(self, value, at, path, problems):
        if not isinstance(value, bool):
            problems.append(_problem(path, f"needs true or false, got {shown(value)}", at))

    def _schema(self):
        return {"type": "boolean"}


@dataclass(frozen=True)
class Str(Field):
    enum: tuple[str, ...] = ()  # closed: nothing else is accepted
    pattern: str = ""
    max_length: int = 1000

    def expected(self) -> str:
        if self.enum:
            return "one of " + ", ".join(self.enum)
        return f"text matching {self.pattern}" if self.pattern else "text"

    def _check(self, value, at, path, problems):
        if not isinstance(value, str):
            problems.append(_problem(path, f"needs {self.expected()}, got {shown(value)}", at))
        elif self.enum and value not in self.enum:
            close = difflib.get_close_matches(value[:200], self.enum, n=1)
            problems.append(_problem(path, f"needs {self.expected()}, got {shown(value)}", at,
                                     f"did you mean {close[0]!r}?" if close else None))
        elif self.pattern and not re.fullmatch(self.pattern, value):
            problems.append(_problem(path, f"needs {self.expected()}, got {shown(value)}", at))
        elif len(value) > self.max_length:
            problems.append(_problem(path, f"is {len(value)} characters long, at most {self.max_length} allowed", at))

    def _schema(self):
        out: dict = {"type": "string", "maxLength": self.max_length}
        if self.enum:
            out["enum"] = list(self.enum)
        if self.pattern:
            out["pattern"] = self.pattern
        return out


@dataclass(frozen=True)
class Goal(Field):
    """A goal by name, `g1`, `g2`, ...; whether the layout has it is the caller's check."""

    def expected(self) -> str:
        return "a goal g1, g2, ..."

    def _check(self, value, at, path, problems):
        if not isinstance(value, str) or not _GOAL.match(value):
            problems.append(_problem(path, f"needs {self.expected()}, got {shown(value)}", at))

    def _schema(self):
        return {"type": "string", "pattern": GOAL_PATTERN}


@dataclass(frozen=True)
class ListOf(Field):
    item: Field = field(default_factory=Field)
    min_items: int = 0
    max_items: int = 10_000

    def expected(self) -> str:
        return f"a list of {self.item.expected()}"

    def _check(self, value, at, path, problems):
        if not isinstance(value, list):
            problems.append(_problem(path, f"needs {self.expected()}, got {shown(value)}", at))
            return
        if not self.min_items <= len(value) <= self.max_items:
            problems.append(_problem(path, f"needs {self.min_items} to {self.max_items} items, got {len(value)}", at))
            return
        item_at = getattr(value, "at", None)
        for i, item in enumerate(value):
            self.item.check(item, item_at(i) if item_at else at, f"{path}[{i}]", problems)

    def _schema(self):
        return {"type": "array", "items": self.item.schema(), "minItems": self.min_items, "maxItems": self.max_items}


@dataclass(frozen=True)
class Map(Field):
    """A mapping of declared keys; `extra` (with `key_pattern`) accepts further keys, e.g. overrides."""

    fields: dict = field(default_factory=dict)
    required: tuple[str, ...] = ()
    extra: Field | None = None
    key_pattern: str = ""
    max_keys: int = 1000

    def expected(self) -> str:
        return "a mapping" + (f" of {', '.join(self.fields)}" if self.fields else "")

    def _check(self, value, at, path, problems):
        if not isinstance(value, dict):
            problems.append(_problem(path, f"needs {self.expected()}, got {shown(value)}", at))
            return
        if len(value) > self.max_keys:
            problems.append(_problem(path, f"has {len(value)} keys, at most {self.max_keys} allowed", at))
            return
        key_at = getattr(value, "at", None)
        for key, item in value.items():
            where = key_at(key) if key_at else at
            sub = f"{path}.{key}" if path else str(key)
            declared = self.fields.get(key) if isinstance(key, str) else None
            if declared is not None:
                declared.check(item, where, sub, problems)
            elif self.extra is not None and isinstance(key, str) and (not self.key_pattern or re.fullmatch(self.key_pattern, key)):
                self.extra.check(item, where, sub, problems)
            elif self.extra is not None:
                problems.append(_problem(sub, f"is not a valid key (needs {self.key_pattern or 'text'})", where))
            else:
                problems.append(self.unknown(key, path, where))
        for key in self.required:
            if key not in value:
                problems.append(_problem(path, f"missing key {key!r}", at, self.fields[key].doc or None))

    def unknown(self, key, path: str, where: Where) -> SourceError:
        names = sorted(self.fields)
        close = difflib.get_close_matches(str(key)[:200], names, n=1)
        hint = f"did you mean {close[0]!r}?" if close else f"expected one of: {', '.join(names)}"
        return SourceError(f"unknown key {shown(key)}" + (f" in {path}" if path else ""), where,
                           key=f"{path}.{key}" if path else str(key), hint=hint)

    def _schema(self):
        out: dict = {"type": "object", "properties": {k: f.schema() for k, f in self.fields.items()}}
        if self.required:
            out["required"] = list(self.required)
        if self.extra is None:
            out["additionalProperties"] = False
        elif self.key_pattern:
            out["patternProperties"] = {self.key_pattern: self.extra.schema()}
            out["additionalProperties"] = False
        else:
            out["additionalProperties"] = self.extra.schema()
        return out


@dataclass(frozen=True)
class Tagged(Field):
    """A mapping whose `tag` key (default `kind`) chooses its declaration from a closed set."""

    tag: str = "kind"
    kinds: dict = field(default_factory=dict)  # tag value -> Map
    default: str = ""  # the kind when the tag is absent ("" = the tag is required)

    def expected(self) -> str:
        return f"a mapping with {self.tag}: {' | '.join(self.kinds)}"

    def _check(self, value, at, path, problems):
        if not isinstance(value, dict):
            problems.append(_problem(path, f"needs {self.expected()}, got {shown(value)}", at))
            return
        kind = value.get(self.tag, self.default or None)
        key_at = getattr(value, "at", None)
        where = key_at(self.tag) if key_at and self.tag in value else at
        sub = f"{path}.{self.tag}" if path else self.tag
        if not isinstance(kind, str) or kind not in self.kinds:
            close = difflib.get_close_matches(str(kind), list(self.kinds), n=1)
            got = "nothing" if kind is None else shown(kind)
            problems.append(_problem(sub, f"needs one of {', '.join(self.kinds)}, got {got}", where,
                                     f"did you mean {close[0]!r}?" if close else None))
            return
        self.kinds[kind].check(value, at, path, problems)

    def _schema(self):
        options = []
        for kind, declared in self.kinds.items():
            s = declared.schema()
            s["properties"] = {**s.get("properties", {}), self.tag: {"const": kind}}
            if kind != self.default:
                s["required"] = sorted({*s.get("required", ()), self.tag})
            options.append(s)
        return {"anyOf": options}


@dataclass(frozen=True)
class AnyOf(Field):
    options: tuple[Field, ...] = ()

    def expected(self) -> str:
        return " or ".join(o.expected() for o in self.options)

    def _check(self, value, at, path, problems):
        attempts = []
        for option in self.options:
            found: list = []
            option.check(value, at, path, found)
            if not found:
                return
            attempts.append(found)
        # the option that got furthest (fewest problems, deepest first problem) explains best
        problems.extend(min(attempts, key=lambda found: (len(found), -len(found[0].key or ""))))

    def _schema(self):
        return {"anyOf": [o.schema() for o in self.options]}


@dataclass(frozen=True)
class Free(Field):
    """Any YAML value (checked elsewhere, e.g. against a chart), but finite and of bounded size."""

    max_nodes: int = 10_000

    def _check(self, value, at, path, problems):
        count = 0
        stack = [(value, at, path)]
        while stack:
            item, where, sub = stack.pop()
            count += 1
            if count > self.max_nodes:
                problems.append(_problem(path, f"holds more than {self.max_nodes} values", at))
                return
            if isinstance(item, float) and not math.isfinite(item):
                problems.append(_problem(sub, f"needs a finite number, got {item!r}", where))
            elif isinstance(item, dict):
                key_at = getattr(item, "at", None)
                for key, child in item.items():
                    if not isinstance(key, str):
                        problems.append(_problem(sub, f"keys must be names, got {shown(key)}", key_at(key) if key_at else where))
                    stack.append((child, key_at(key) if key_at else where, f"{sub}.{key}"))
            elif isinstance(item, list):
                item_at = getattr(item, "at", None)
                stack.extend((child, item_at(i) if item_at else where, f"{sub}[{i}]") for i, child in enumerate(item))


@dataclass(frozen=True)
class Provenance(Field):
    """A `source:`: {paper: <quote>, section: <section>}, {literature: <citation>} or {assumption: <why>}."""

    def expected(self) -> str:
        return provenance.FORMS

    def _check(self, value, at, path, problems):
        problems += provenance.read(value, at, path)[1]  # each already `path: message`, at its own place

    def _schema(self):
        return provenance.schema(described=False)


def check(declared: Field, tree, where: Where | None = None) -> list[SourceError]:
    """Every problem of `tree` against `declared`, in file order."""
    problems: list[SourceError] = []
    declared.check(tree, getattr(tree, "where", None) or where or _NOWHERE, "", problems)
    return sorted(problems, key=lambda p: (p.where.line, p.where.col) if p.where else (0, 0))


def require(declared: Field, tree, where: Where | None = None) -> None:
    """Raise `SourceErrors` listing every problem of `tree`, if it has any."""
    problems = check(declared, tree, where)
    if problems:
        raise SourceErrors(problems)


def json_schema(declared: Field, title: str, description: str = "") -> dict:
    """The declaration as a JSON Schema (draft 2020-12) document, for editors."""
    body = declared.schema()
    return {"$schema": "https://json-schema.org/draft/2020-12/schema", "title": title,
            **({"description": description} if description else {}), **body}
