"""`proactive check FILE|DIR ...`: one line per problem, a line per clean file on stderr, exit 2 on any error.

`--sources`: instead, the table of where each number and rule comes from (item, value, class,
source) of every chart and population named; `--json` prints it as one JSON object.
"""

from __future__ import annotations

import json
import sys

from ..check import OWN_KINDS, check_file, files_of, sources_of

VALUE_WIDTH = 48  # a long guard is cut in the text table (the JSON has it whole)


def run(paths, out=None, sources: bool = False, as_json: bool = False) -> int:
    out = out or sys.stdout
    if sources:
        return run_sources(paths, out, as_json)
    files = files_of(paths)
    errors = warnings = skipped = 0
    for path in files:
        kind, bad, notes = check_file(path)
        if kind in OWN_KINDS:
            print(f"{path}: {kind}: skipped", file=sys.stderr)
            skipped += 1
            continue
        for line in bad + notes:
            print(line, file=out)
        errors += len(bad)
        warnings += len(notes)
        if not bad:
            print(f"{path}: {kind}: ok" + (f" ({len(notes)} warning{'s' if len(notes) != 1 else ''})" if notes else ""),
                  file=sys.stderr)
    n = len(files) - skipped
    print(f"checked {n} file{'s' if n != 1 else ''}: {errors} error{'s' if errors != 1 else ''}, "
          f"{warnings} warning{'s' if warnings != 1 else ''}"
          + (f" ({skipped} of proactive's own outputs skipped)" if skipped else ""), file=sys.stderr)
    return 2 if errors or not files else 0


def run_sources(paths, out, as_json: bool) -> int:
    """The sources table of each chart, population, study and baseline config; other kinds are named on
    stderr and skipped."""
    files = files_of(paths)
    errors, tables = 0, []
    for path in files:
        kind, bad, rows = sources_of(path)
        for line in bad:  # with --json the problems go to stderr, so stdout stays one JSON object
            print(line, file=sys.stderr if as_json else out)
        errors += len(bad)
        if not bad and kind in ("chart", "population", "study", "baseline"):
            tables.append((path, kind, rows))
        elif not bad:
            print(f"{path}: {kind}: no sources (charts, populations, studies and baselines carry them)", file=sys.stderr)
    if as_json:
        print(json.dumps({"files": [{"file": str(path), "kind": kind, "items": [r.as_json() for r in rows]}
                                    for path, kind, rows in tables]}, indent=1), file=out)
    else:
        for i, (path, kind, rows) in enumerate(tables):
            print(("\n" if i else "") + f"{path} ({kind})", file=out)
            print(table(rows), file=out)
    missing = sum(r.source is None for _, _, rows in tables for r in rows)
    items = sum(len(rows) for _, _, rows in tables)
    print(f"{items} item{'s' if items != 1 else ''} in {len(tables)} file{'s' if len(tables) != 1 else ''}, "
          f"{missing} without a source" + (f"; {errors} error{'s' if errors != 1 else ''}" if errors else ""),
          file=sys.stderr)
    return 2 if errors or not files else 0


def table(rows) -> str:
    """Aligned columns item, value, class, source; `-` where an item has no source."""
    lines = [("item", "value", "class", "source")]
    for r in rows:
        value = " ".join(r.value.split())
        if len(value) > VALUE_WIDTH:
            value = value[:VALUE_WIDTH - 3] + "..."
        lines.append((r.item, value, r.cls or "-", str(r.source) if r.source else "-"))
    widths = [max(len(line[i]) for line in lines) for i in range(3)]
    return "\n".join("  ".join(cell.ljust(w) for cell, w in zip(line[:3], widths)) + "  " + line[3]
                     for line in lines).rstrip()
