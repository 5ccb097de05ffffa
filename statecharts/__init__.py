"""Declarative statecharts in YAML, compiled to python-statemachine.

    spec = statecharts.load("behaviours/hard.yaml", overrides={"robot_goal": 1})   # model.Spec
    # `uses`/`include` find charts by name in the file's folder, then in `search=[folders]`
    chart = statecharts.compile(spec, vocabulary)                                # compiler.Chart
    machine = chart.start(statecharts.Bindings(inputs, actions, functions, clock))
    machine.tick()          # machine.configuration, .leaf, .done, .final, .trace

Tools: `lint(path_or_spec, vocabulary)` -> [Diagnostic]; `cli_check`, `cli_diagram`, `cli_schema`
(what `proactive check|diagram|schema` call); `mermaid(chart)`, `dot(chart)`, `render(chart, fmt)`;
`bench_chart`, `bench_callable`. One module per concept: source (YAML with positions), language
(the key tables), model, search (charts by name), loader, expressions, compiler, meaning (tags, outcome rules,
constraints), provenance (the `source:` of a parameter, transition or state, and the sources table),
analysis, machine, lint, diagram, schema, bench, cli.
"""

from .bench import TickTimes, bench_callable, bench_chart
from .cli import cli_check, cli_diagram, cli_schema
from .compiler import Chart, compile
from .diagram import mermaid, dot, render
from .lint import Diagnostic, lint
from .loader import apply_overrides, load, loads
from .machine import Machine, RunawayError
from .search import ChartNotFound, find_chart
from .expressions import ExpressionError
from .model import ActionCall, Constraint, Expr, Include, OutcomeRule, Param, Spec, SpecError, State, Transition
from ..config.source import LocDict, LocList, SourceError, Where, load_yaml, parse_yaml
from .vocabulary import ActionDecl, Arg, Bindings, FunctionDecl, InputDecl, Vocabulary

__all__ = [
    "ActionCall", "ActionDecl", "Arg", "Bindings", "Chart", "ChartNotFound", "Constraint", "OutcomeRule", "find_chart", "Diagnostic", "Expr", "ExpressionError", "TickTimes",
    "bench_callable", "bench_chart", "cli_check", "cli_diagram", "cli_schema", "dot", "lint", "mermaid", "render", "FunctionDecl", "Include", "InputDecl",
    "LocDict", "LocList", "Machine", "Param", "RunawayError", "SourceError", "Spec", "SpecError", "State",
    "Transition", "Vocabulary", "Where", "apply_overrides", "compile", "load", "load_yaml", "loads", "parse_yaml",
]
