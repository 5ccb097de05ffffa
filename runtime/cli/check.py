"""`proactive check FILE|DIR ...`: one line per problem, a line per clean file on stderr, exit 2 on any error."""

from __future__ import annotations

import sys

from ..check import OWN_KINDS, check_file, files_of


def run(paths, out=None) -> int:
    out = out or sys.stdout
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
