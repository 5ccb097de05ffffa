"""Diagrams of a compiled chart: Mermaid and Graphviz dot as text; svg/png through Graphviz `dot`.

Nested states are nested blocks (Mermaid `state x { }`, dot clusters); arrows carry their
guards and timers; final states are marked, with the classes the chart's `outcomes:` may give
them; tags follow a state's name in «»; constraints are a note. Included charts appear inlined
under their state, with their `with:` bindings: a parameter bound to a constant (a parameter of
the including chart, a literal) is shown as its value in the included guards; one bound to what
an input or a function reads on entry stays a name, and the compound's label says what it holds.
"""

from __future__ import annotations

import ast
import io
import shutil
import subprocess
import tokenize

from ..config.errors import InputError
from .meaning import classes_of

FORMATS = ("mermaid", "dot", "svg", "png")


class DiagramError(InputError):
    pass


def _one_line(text: str) -> str:
    """`text` with every line break (all that str.splitlines knows, \u2028 included) a space: a
    doc or an expression written over lines must not start a line of the diagram's own."""
    return " ".join(text.splitlines()) if text else text


def _mermaid_label(text: str) -> str:
    """An arrow's label: after `:` to the end of the line, where these would end or split it."""
    text = _one_line(text)
    for raw, code in (("#", "#35;"), (";", "#59;"), (":", "#58;"), ("<", "#lt;"), (">", "#gt;")):
        text = text.replace(raw, code)
    return text


def _mermaid_name(text: str) -> str:
    """A state's label, inside double quotes: only a quote or a line break would end it."""
    return _one_line(text).replace("#", "#35;").replace('"', "#quot;")


def _owners(chart) -> dict[int, int]:
    """Chart instance (each include is one) -> the node of the state that includes it."""
    return {chart.nodes[n.children[0]].instance: n.index for n in chart.nodes if n.state.include and n.children}


def _swap_names(text: str, swaps: dict[str, str]) -> str:
    """`text` with each name token of `swaps` replaced (never inside a quoted name, never a part of a longer name)."""
    if not swaps:
        return text
    starts = [0]
    for line in text.splitlines(keepends=True):
        starts.append(starts[-1] + len(line))
    try:
        tokens = [t for t in tokenize.generate_tokens(io.StringIO(text).readline)
                  if t.type == tokenize.NAME and t.string in swaps]
    except (tokenize.TokenError, SyntaxError):
        return text
    for t in reversed(tokens):
        at = starts[t.start[0] - 1] + t.start[1]
        text = text[:at] + swaps[t.string] + text[at + len(t.string):]
    return text


def _resolved(chart, owners: dict, expr, instance: int) -> tuple[str, bool]:
    """(the expression as the chart's reader sees it, whether it is constant over a trial): the
    names an include binds to constants replaced by their values, through every enclosing include."""
    names = {n.id for n in ast.walk(expr.tree) if isinstance(n, ast.Name)}
    constant = not any(isinstance(n, ast.Call) for n in ast.walk(expr.tree)) and not names & set(chart.vocabulary.inputs)
    if instance not in owners:
        return expr.text, constant
    owner = chart.nodes[owners[instance]]
    swaps = {}
    for name, bound in owner.state.include.bindings.items():
        if name not in names:
            continue
        text, const = _resolved(chart, owners, bound, owner.instance)
        if const:
            simple = isinstance(bound.tree, (ast.Name, ast.Constant))
            swaps[name] = text if simple else f"({text})"
        else:
            constant = False
    return _swap_names(expr.text, swaps), constant


def _edge_label(chart, owners: dict, e) -> str:
    """The arrow's timer and guard, as `Edge.label` writes them, with the include's bindings shown."""
    parts = []
    t = e.transition
    if e.after is not None:
        parts.append(f"after {_resolved(chart, owners, t.after, e.instance)[0]} s")
    if t.when is not None:
        parts.append(f"when {_resolved(chart, owners, t.when, e.instance)[0]}")
    return _one_line(", ".join(parts))


def _bindings_note(chart, owners: dict, n) -> str:
    """`kcg with robot_goal = likely_goal on entry`: an include's bindings that are not the same name
    (`on entry`: what an input or a function read as the state was entered)."""
    inc = n.state.include
    shown = []
    for name, bound in inc.bindings.items():
        text, constant = _resolved(chart, owners, bound, n.instance)
        if text != name:
            shown.append(f"{name} = {_one_line(text)}" + ("" if constant else " on entry"))
    return inc.chart + (" with " + ", ".join(shown) if shown else "")


def _label(chart, n, owners: dict | None = None) -> str:
    """A state's name, its included chart and bindings, its own tags and (a final) the classes it may be judged."""
    owners = _owners(chart) if owners is None else owners
    label = n.name + (f" ({_bindings_note(chart, owners, n)})" if n.state.include else "")
    inherited = chart.tags[chart.nodes[n.parent].path] if n.parent is not None else frozenset()
    own = sorted(chart.tags[n.path] - inherited)
    if own:
        label += " «" + ", ".join(own) + "»"
    if n.final and chart.outcomes is not None:
        label += " => " + (" / ".join(classes_of(chart.outcomes, n.path)) or "not judged")
    return label


def mermaid(chart) -> str:
    nodes, edges = chart.nodes, chart.edges
    owners = _owners(chart)
    lines = ["stateDiagram-v2"]
    if chart.spec.doc:
        lines.insert(0, f"%% {chart.name}: {_one_line(chart.spec.doc)}")
    lines += [f"  %% constraint: {_one_line(c.expr.text)}" for c in chart.spec.constraints]

    def emit(indices, indent, initial):
        pad = "  " * indent
        lines.append(f"{pad}[*] --> {nodes[initial].engine_id}")
        for i in indices:
            n = nodes[i]
            lines.append(f'{pad}state "{_mermaid_name(_label(chart, n, owners))}" as {n.engine_id}')
            if n.children:
                lines.append(f"{pad}state {n.engine_id} {{")
                emit(n.children, indent + 1, n.initial)
                lines.append(f"{pad}}}")
            if n.final:
                lines.append(f"{pad}{n.engine_id} --> [*]")

    emit(chart.roots, 1, chart.initial)
    for e in edges:
        label = _mermaid_label(_edge_label(chart, owners, e))
        arrow = f"  {nodes[e.source].engine_id} --> {nodes[e.target].engine_id}"
        lines.append(f"{arrow} : {label}" if label else arrow)
    return "\n".join(lines) + "\n"


def _q(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def dot(chart) -> str:
    nodes, edges = chart.nodes, chart.edges
    owners = _owners(chart)
    out = [f"digraph {_q(chart.name)} {{", "  compound=true; rankdir=LR;",
           '  node [shape=box, style=rounded, fontname="Helvetica"]; edge [fontname="Helvetica", fontsize=10];']

    def anchor(i: int) -> str:
        return _q("a" + nodes[i].engine_id[1:])  # a_...: never a state id (those start with s_)

    def emit(indices, indent, initial):
        pad = "  " * indent
        start = _q(f"i_{initial}")  # the initial pseudo-state of this level
        out.append(f"{pad}{start} [shape=point, width=0.12, label=\"\"];")
        out.append(f"{pad}{start} -> {_ref(initial)[0]}{_ref(initial)[1]};")
        for i in indices:
            n = nodes[i]
            if n.children:
                out.append(f"{pad}subgraph {_q('cluster_' + n.engine_id)} {{")
                out.append(f"{pad}  label={_q(_label(chart, n, owners))}; style=rounded;")
                out.append(f"{pad}  {anchor(i)} [shape=point, style=invis, width=0.01, label=\"\"];")
                emit(n.children, indent + 1, n.initial)
                out.append(f"{pad}}}")
            else:
                extra = ", peripheries=2" if n.final else ""
                out.append(f"{pad}{_q(n.engine_id)} [label={_q(_label(chart, n, owners))}{extra}];")

    def _ref(i: int):
        """(node name, edge attributes) to point an edge at state i (a cluster's anchor for compounds)."""
        if nodes[i].children:
            return anchor(i), f" [lhead={_q('cluster_' + nodes[i].engine_id)}]"
        return _q(nodes[i].engine_id), ""

    if chart.spec.constraints:
        out.append(f"  label={_q('constraints: ' + '; '.join(c.expr.text for c in chart.spec.constraints))}; labelloc=b;")
    emit(chart.roots, 1, chart.initial)
    for e in edges:
        attrs = []
        src = _q(nodes[e.source].engine_id)
        if nodes[e.source].children:
            src = anchor(e.source)
            attrs.append(f"ltail={_q('cluster_' + nodes[e.source].engine_id)}")
        dst = _q(nodes[e.target].engine_id)
        if nodes[e.target].children:
            dst = anchor(e.target)
            attrs.append(f"lhead={_q('cluster_' + nodes[e.target].engine_id)}")
        label = _edge_label(chart, owners, e)
        if label:
            attrs.append(f"label={_q(label)}")
        out.append(f"  {src} -> {dst}" + (f" [{', '.join(attrs)}]" if attrs else "") + ";")
    out.append("}")
    return "\n".join(out) + "\n"


def render(chart, fmt: str) -> bytes:
    """The diagram in `fmt` (one of FORMATS) as bytes."""
    if fmt == "mermaid":
        return mermaid(chart).encode()
    if fmt == "dot":
        return dot(chart).encode()
    if fmt in ("svg", "png"):
        exe = shutil.which("dot")
        if exe is None:
            raise DiagramError(f"--format {fmt} needs Graphviz `dot` on PATH (Debian: apt-get install graphviz); "
                               "--format dot or mermaid need nothing")
        result = subprocess.run([exe, f"-T{fmt}"], input=dot(chart).encode(), capture_output=True, timeout=60)
        if result.returncode != 0:
            raise DiagramError(f"dot failed: {result.stderr.decode(errors='replace').strip()}")
        return result.stdout
    raise DiagramError(f"unknown diagram format {fmt!r}; formats: {', '.join(FORMATS)}")
