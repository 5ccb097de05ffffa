"""What `proactive check|diagram|schema` call. Each returns the process exit code.

Messages are one line each, `file:line:col: message`, never a traceback: 0 = clean (warnings
allowed), 2 = errors.
"""

from __future__ import annotations

import sys
from pathlib import Path

from .compiler import compile as compile_spec
from .diagram import FORMATS, DiagramError, render
from .lint import lint
from .loader import load
from .schema import schema_text
from ..config.source import SourceError


def cli_check(paths, vocabulary, out=None, search=()) -> int:
    """Load, compile and lint each file; print every diagnostic; 2 if any error, else 0."""
    out = out or sys.stdout
    errors = warnings = 0
    for path in paths:
        for d in lint(Path(path), vocabulary, search=search):
            print(d, file=out)
            if d.severity == "error":
                errors += 1
            else:
                warnings += 1
    n = len(list(paths))
    print(f"checked {n} file{'s' if n != 1 else ''}: {errors} error{'s' if errors != 1 else ''}, "
          f"{warnings} warning{'s' if warnings != 1 else ''}", file=sys.stderr)
    return 2 if errors else 0


def cli_diagram(path, fmt: str = "mermaid", out=None, vocabulary=None, overrides=None, search=()) -> int:
    """Write the diagram of a chart: to the file `out`, or to stdout (text formats only) when None."""
    if fmt not in FORMATS:
        print(f"unknown format {fmt!r}; formats: {', '.join(FORMATS)}", file=sys.stderr)
        return 2
    if vocabulary is None:
        print("a diagram needs the vocabulary the chart is checked against", file=sys.stderr)
        return 2
    try:
        chart = compile_spec(load(Path(path), overrides, require_bound=False, search=search), vocabulary)
        data = render(chart, fmt)
    except SourceError as exc:
        print(exc, file=sys.stderr)
        for other in getattr(exc, "others", []):
            print(other, file=sys.stderr)
        return 2
    except DiagramError as exc:
        print(f"{path}: {exc}", file=sys.stderr)
        return 2
    if out is None or str(out) == "-":
        if fmt == "png":
            sys.stdout.buffer.write(data)
        else:
            sys.stdout.write(data.decode())
        return 0
    Path(out).write_bytes(data)
    return 0


def cli_schema(out=None) -> int:
    """Write the JSON Schema of the language to `out`, or stdout."""
    text = schema_text()
    if out is None or str(out) == "-":
        sys.stdout.write(text)
    else:
        Path(out).write_text(text, encoding="utf-8")
    return 0
