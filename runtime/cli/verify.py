"""`proactive verify CHART`: hypothesis tries to break a behaviour's properties over the plant.

Exit 0 when every property held, 1 when one failed (its shrunk counterexample written as a
trial config), 2 on bad input (one `file:line:col` line per problem).
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

from .errors import UserError
from .outputs import writable_folder

MAX_EXAMPLES = 100_000


def add_arguments(p) -> None:
    p.add_argument("chart", help="a shipped behaviour (hard) or a chart file")
    p.add_argument("--properties", metavar="FILE", help="the properties (default: X.props.yaml beside the chart X.yaml)")
    p.add_argument("--examples", type=int, help="scenarios per property (default: the file's `examples:`, else 100)")
    p.add_argument("--workers", type=int, default=1, help="processes running properties in parallel (default 1)")
    p.add_argument("--seed", type=int, default=0, help="hypothesis's seed: the same seed draws the same scenarios")
    p.add_argument("--out", metavar="DIR", default="counterexamples", help="where counterexamples go")
    p.add_argument("--database", metavar="DIR", default=".proactive/hypothesis",
                   help="hypothesis's example database: failures found before are tried first ('' for none)")
    p.add_argument("--no-plot", action="store_true", help="no plot beside a counterexample")
    p.add_argument("--json", action="store_true", help="print the report as one JSON object")


class Progress:
    """Progress on stderr: per example, without flooding. On a terminal one line rewritten in place
    after every trial; elsewhere (a log, CI) a line every `every` seconds of each property's search;
    and a line as each property ends. Properties searched side by side (`--workers`) interleave."""

    def __init__(self, stream, every: float = 5.0, clock=time.monotonic):
        self.stream, self.every, self.clock = stream, every, clock
        self.live = stream.isatty()
        self.last: dict = {}  # property -> when its search began or was last shown

    def __call__(self, name, counts, total_or_result) -> None:
        if counts is not None:
            now = self.clock()
            text = (f"{name}: {counts['examples']}/{total_or_result} examples, {counts['trials']} trials"
                    + (", shrinking a failure" if counts["shrinking"] else ""))
            if self.live:
                self.stream.write(f"\r\x1b[K  {text}")
            elif now - self.last.setdefault(name, now) >= self.every:
                self.last[name] = now
                self.stream.write(f"  {text}\n")
            else:
                return
            self.stream.flush()
            return
        r = total_or_result
        self.last.pop(name, None)
        self.stream.write(("\r\x1b[K" if self.live else "")
                          + f"  {r.name}: {r.status} ({r.examples} examples, {r.trials} trials, {r.seconds:.1f} s)\n")
        self.stream.flush()


def run(args) -> int:
    from ..verify.properties import default_properties
    from ..verify.runner import verify
    from ..verify.scenario import chart_path
    from .kinds import expect_kind

    expect_kind(args.chart, "chart", "verify")  # a file of another kind: one line naming it
    if args.properties:
        expect_kind(args.properties, "properties", "verify --properties", "--properties")
    if args.examples is not None and not 1 <= args.examples <= MAX_EXAMPLES:
        raise UserError(f"--examples must be in [1, {MAX_EXAMPLES}], got {args.examples}")
    if args.workers < 1:
        raise UserError(f"--workers must be >= 1, got {args.workers}")
    if args.seed < 0:
        raise UserError(f"--seed must be >= 0, got {args.seed}")
    try:
        chart = chart_path(args.chart)
    except LookupError as exc:
        raise UserError(str(exc.args[0])) from None
    if not chart.is_file():
        raise UserError(f"{args.chart}: no such chart")
    props = Path(args.properties) if args.properties else default_properties(chart)
    if not props.is_file():
        raise UserError(f"{props}: no such properties file" + ("" if args.properties else " (name one with --properties)"))
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise UserError(f"--out {out}: not a folder")
    writable_folder(args.out, "--out")  # a read-only folder found now, not after the search
    if args.database:
        writable_folder(args.database, "--database")
    print(f"verify {args.chart} against {props}", file=sys.stderr)
    report = verify(chart, props, args.examples, args.workers, args.seed, args.database or None, out,
                    not args.no_plot, Progress(sys.stderr))
    if args.json:
        print(json.dumps(report.to_dict()))
    else:
        for r in report.results:
            if r.status == "passed":
                print(f"passed  {r.name} ({r.examples} examples)")
            elif r.status == "vacuous":
                print(f"VACUOUS {r.name}: {r.violation}")
            else:
                print(f"FAILED  {r.name} (after {r.examples} examples; shrunk, {r.trials} trials in all)")
                print(f"        {r.violation}")
                print(f"        counterexample: {r.counterexample}" + (f", plot: {r.plot}" if r.plot else "")
                      + ("" if r.reproduced else " (NOT reproduced from the file)"))
        passed = sum(r.status == "passed" for r in report.results)
        print(f"{passed} of {len(report.results)} properties held ({report.seconds:.1f} s, seed {report.seed})")
    return 1 if report.failed else 0


def vocabulary(chart: str, as_json: bool) -> int:
    """`proactive vocabulary --properties [CHART]`: what a property may read."""
    from ..verify.reference import properties_reference, properties_reference_text
    from ..verify.scenario import chart_path, chart_spec

    spec = None
    if chart:
        from .kinds import expect_kind

        expect_kind(chart, "chart", "vocabulary --properties", "--properties")
        try:
            spec = chart_spec(str(chart_path(chart)))
        except LookupError as exc:
            raise UserError(f"--properties {chart}: {exc.args[0]}") from None
    ref = properties_reference(spec)
    if as_json:
        print(json.dumps(ref, indent=1))
    else:
        sys.stdout.write(properties_reference_text(ref))
    return 0
