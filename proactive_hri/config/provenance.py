"""Where a rule or a number comes from: the `source:` a parameter, a transition, a state or a population entry carries.

A source is one of three forms, so that a reader can tell what was reproduced from what was assumed:

    source: {paper: "the sentence, quoted", section: High-Level Reasoning}
    source: {literature: "Fitts 1954, J Exp Psychol 47:381"}
    source: {assumption: "why this value or this rule"}

`read(value, where)` checks one and returns a `Source`, or the problems, each at its own
`file:line:col`. The same checks serve charts (the loader) and the runtime's declared file kinds
(`fields.Provenance`).
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass

from .source import SourceError, Where, shown

CLASSES = ("paper", "literature", "assumption")  # the class is the form's key
KEYS = {
    "paper": "The paper's sentence that states the rule or the value, quoted (LaTeX markup dropped, `...` for "
             "an omission).",
    "section": "The paper's section the quoted sentence is in (with `paper:` only).",
    "literature": "A citation: authors, year, where published; an earlier study or a data set counts.",
    "assumption": "Why this value or this rule, where neither the paper nor the literature states it.",
}
MAX_TEXT = 2000
FORMS = "{paper: <quote>, section: <section>}, {literature: <citation>} or {assumption: <why>}"


@dataclass(frozen=True)
class Source:
    cls: str  # paper | literature | assumption
    text: str  # the quote, the citation or the reason
    where: Where
    section: str = ""  # the paper's section (paper only)

    def __str__(self) -> str:
        """One line, as the sources table shows it: a quote in quotes with its section, else the text."""
        text = " ".join(self.text.split())
        return f'"{text}" ({" ".join(self.section.split())})' if self.cls == "paper" else text

    def line(self) -> str:
        """`class: source`, one line (what a reader that keeps only text is handed)."""
        return f"{self.cls}: {self}"


def read(value, where: Where, path: str = "source") -> tuple[Source | None, list[SourceError]]:
    """The `Source` written as `value` at `where`, or (None, its problems)."""
    if not isinstance(value, dict):
        return None, [SourceError(f"{path}: needs {FORMS}, got {shown(value)}", where, key=path,
                                  hint='a mapping, e.g. {assumption: "why"}' if isinstance(value, str) else None)]
    key_at = getattr(value, "at", lambda key: where)
    value_at = getattr(value, "value_at", key_at)
    problems = []
    for key in value:
        if key not in KEYS:
            close = difflib.get_close_matches(str(key)[:200], list(KEYS), n=1)
            problems.append(SourceError(f"{path}: unknown key {shown(key)}", key_at(key), key=f"{path}.{key}",
                                        hint=f"did you mean {close[0]!r}?" if close else f"expected {FORMS}"))
    classes = [key for key in CLASSES if key in value]
    if len(classes) > 1 or not (classes or problems):  # a misspelt class is reported as such, once
        got = "none of paper, literature, assumption" if not classes else " and ".join(classes)
        problems.append(SourceError(f"{path}: needs exactly one of paper, literature, assumption, got {got}", where,
                                    key=path, hint=f"write {FORMS}"))
    if "section" in value and classes != ["paper"]:
        problems.append(SourceError(f"{path}.section: only a paper source has a section", key_at("section"),
                                    key=f"{path}.section"))
    if classes == ["paper"] and "section" not in value:
        problems.append(SourceError(f"{path}: a paper source names its section", where, key=path,
                                    hint="add `section: <the section the sentence is in>`"))
    for key in (*classes, "section"):
        if key in value:
            problems += _text(value[key], value_at(key), f"{path}.{key}", quote=key == "paper")
    if problems:
        return None, problems
    cls = classes[0]
    return Source(cls, value[cls].strip(), where, (value.get("section") or "").strip()), []


def _text(text, where: Where, path: str, quote: bool) -> list[SourceError]:
    if not isinstance(text, str):
        return [SourceError(f"{path}: needs text, got {shown(text)}", where, key=path)]
    if not text.strip(" \t\r\n\"'.…"):  # quote marks and an ellipsis alone quote nothing
        return [SourceError(f"{path}: {'an empty quote' if quote else 'is empty'}", where, key=path,
                            hint="quote the sentence" if quote else "say where it comes from")]
    if len(text) > MAX_TEXT:
        return [SourceError(f"{path}: is {len(text)} characters long, at most {MAX_TEXT} allowed", where, key=path)]
    return []


def schema(described: bool = True) -> dict:
    """The JSON Schema of a source (charts: one definition; a population repeats it in every entry,
    so there without the keys' descriptions)."""
    text = {"type": "string", "minLength": 1, "maxLength": MAX_TEXT}

    def form(*keys):
        return {"type": "object", "additionalProperties": False, "required": list(keys),
                "properties": {key: {**({"description": KEYS[key]} if described else {}), **text} for key in keys}}

    return {"description": "Where this comes from: the paper (a quoted sentence and its section), the literature "
                           "(a citation), or an assumption (why).",
            "oneOf": [form("paper", "section"), form("literature"), form("assumption")]}


# ---------------------------------------------------------------- a chart's sources, as rows


@dataclass(frozen=True)
class Row:
    """One line of the sources table: a parameter or a transition, its value, and where it comes from."""

    item: str
    value: str
    source: Source | None
    where: Where

    @property
    def cls(self) -> str:
        return self.source.cls if self.source else ""

    def as_json(self) -> dict:
        s = self.source
        return {"file": self.where.file, "line": self.where.line, "col": self.where.col, "item": self.item,
                "value": self.value, "class": s.cls if s else None, "source": s.text if s else None,
                **({"section": s.section} if s and s.section else {})}


def value_text(value) -> str:
    """A parameter's value as the table shows it (YAML-like: null, true, {x: 8, y: 8})."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k}: {value_text(v)}" for k, v in value.items()) + "}"
    if isinstance(value, list):
        return "[" + ", ".join(value_text(v) for v in value) + "]"
    return shown(value)


def chart_rows(spec) -> list[Row]:
    """The parameters the chart's own file declares, the transitions of its own states (an included
    chart's are its own file's) and the states that name the source of their rule, in file order."""
    rows = [Row(name, value_text(p.value), p.source, p.where)
            for name, p in spec.params.items() if p.origin == spec.name]
    stack = [(name, state) for name, state in spec.states.items()]
    while stack:
        path, state = stack.pop(0)
        if state.source:
            rows.append(Row(f"{path} (state)", "", state.source, state.where))
        for t in state.transitions:
            parts = [f"after {t.after.text}"] if t.after else []
            parts += [f"when {t.when.text}"] if t.when else []
            rows.append(Row(f"{path} -> {t.target}", ", ".join(parts), t.source, t.where))
        stack[:0] = [(f"{path}.{name}", child) for name, child in state.states.items()]
    return sorted(rows, key=lambda r: (r.where.line, r.where.col))


def missing(rows: list[Row], what: str = "") -> list[tuple[Where, str]]:
    """(where, message) for every row without a source."""
    return [(r.where, f"{what or ('transition' if ' -> ' in r.item else 'parameter')} {r.item} has no `source:`")
            for r in rows if r.source is None]
