"""`proactive verify CHART`: hypothesis tries to break a behaviour's properties over the plant.

Exit 0 when every property held, 1 when one failed (its shrunk counterexample written as a
trial config), 2 on bad input (one `file:line:col` line per problem).

`--shrink FILE`: a failing trial config (one `--estimate --write` wrote, or any whose scenario lies in
the `given:` space) run again and each property it violates shrunk to its smallest failing scenario,
printed and written as the search's counterexamples are (runtime/verify/shrink.py); exit 1 when it
still fails, 0 (one line saying so) when it holds every property.

`--estimate`: how often each property fails over the `given:` population instead (exit 0 whatever
the rates, 2 on bad input), by seeded Monte Carlo with exact intervals (runtime/verify/estimate.py).
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

from proactive_hri.config.wording import counted

from .errors import UserError
from .outputs import writable_folder

# Each handler imports its command's modules when it runs: a command loads only what it needs.

MAX_EXAMPLES = 100_000
MAX_TRIALS = 10_000_000


def add_arguments(p) -> None:
    p.add_argument("chart", help="a shipped behaviour (hard) or a chart file")
    p.add_argument("--properties", metavar="FILE", help="the properties (default: X.props.yaml beside the chart X.yaml)")
    p.add_argument("--examples", type=int, help="scenarios per property (default: the file's `examples:`, else 100)")
    p.add_argument("--workers", type=int, default=1, help="processes running properties in parallel (default 1)")
    p.add_argument("--seed", type=int, default=0, help="hypothesis's seed: the same seed draws the same scenarios")
    p.add_argument("--out", metavar="DIR", default="counterexamples", help="where counterexamples go")
    p.add_argument("--database", metavar="DIR", default=".proactive/hypothesis",
                   help="hypothesis's example database: failures found before are tried first ('' for none)")
    p.add_argument("--shrink", metavar="TRIAL",
                   help="instead of searching: run this failing trial config (one --estimate --write wrote, or any in "
                        "the given: space) and shrink each property it violates to its smallest failing scenario")
    p.add_argument("--no-plot", action="store_true", help="no plot beside a counterexample")
    p.add_argument("--json", action="store_true", help="print the report as one JSON object")
    e = p.add_argument_group("how often a property fails (--estimate)")
    e.add_argument("--estimate", action="store_true",
                   help="draw scenarios from given: as a distribution (seeded Monte Carlo) and report each property's "
                        "failure rate with an exact interval, instead of searching for a counterexample")
    e.add_argument("--trials", type=int, help="trials to draw (default 1000); with --width, the most it may draw "
                                              "(default 100000)")
    e.add_argument("--width", type=float, help="draw until every interval is narrower than this (a fraction, 0.02: two "
                                               "percentage points), by a confidence sequence valid under that stopping")
    e.add_argument("--confidence", type=float, default=0.95, help="the intervals' confidence (default 0.95)")
    e.add_argument("--executor", choices=("process", "dask"), default="process",
                   help="where the trials run: local processes (--workers) or a Dask cluster (--scheduler)")
    e.add_argument("--scheduler", metavar="ADDRESS", help="with --executor dask: the scheduler, tcp://127.0.0.1:8786")
    e.add_argument("--write", action="store_true",
                   help="write every violating trial to --out as a trial config proactive run reproduces")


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
            text = (f"{name}: {counts['examples']}/{counted(total_or_result, 'example')}, "
                    f"{counted(counts['trials'], 'trial')}"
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
                          + f"  {r.name}: {r.status} ({counted(r.examples, 'example')}, {counted(r.trials, 'trial')}, "
                          f"{r.seconds:.1f} s)\n")
        self.stream.flush()


def run(args) -> int:
    from ..verify.properties import default_properties
    from ..verify.runner import verify
    from ..verify.scenario import chart_path
    from .kinds import expect_kind

    if not args.estimate:
        for flag in ("trials", "width", "scheduler"):
            if getattr(args, flag) is not None:
                raise UserError(f"--{flag} goes with --estimate")
        if args.write or args.executor != "process" or args.confidence != 0.95:
            raise UserError(f"--{'write' if args.write else 'executor' if args.executor != 'process' else 'confidence'}"
                            " goes with --estimate")
    if args.shrink is not None:
        _shrink_flags(args)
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
    if not props.is_file() and not args.properties:
        from proactive_hri.statecharts.loader import load

        from ..charts import search_path

        load(chart, require_bound=False, search=search_path())  # a file that is no chart says so first, at its line
    if not props.is_file():
        raise UserError(f"{props}: no such properties file" + ("" if args.properties else " (name one with --properties)"))
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise UserError(f"--out {out}: not a folder")
    writable_folder(args.out, "--out")  # a read-only folder found now, not after the search
    if args.database:
        writable_folder(args.database, "--database")
    _some_properties(props, chart)
    if args.estimate:
        return run_estimate(args, chart, props, out)
    if args.shrink is not None:
        return run_shrink(args, chart, props, out)
    print(f"verify {args.chart} against {props}", file=sys.stderr)
    report = verify(chart, props, args.examples, args.workers, args.seed, args.database or None, out,
                    not args.no_plot, Progress(sys.stderr))
    if args.json:
        print(json.dumps(report.to_dict()))
    else:
        for r in report.results:
            if r.status == "passed":
                print(f"passed  {r.name} ({counted(r.examples, 'example')})")
            elif r.status == "vacuous":
                print(f"VACUOUS {r.name}: {r.violation}")
            else:
                _failed(r, f"after {counted(r.examples, 'example')}")
        passed = sum(r.status == "passed" for r in report.results)
        print(f"{passed} of {counted(len(report.results), 'property')} held ({report.seconds:.1f} s, seed {report.seed})")
    return 1 if report.failed else 0


def _some_properties(props: Path, chart: Path) -> None:
    """A file of no properties would be 'held' or estimated over trials that check nothing: refused, at its line."""
    from proactive_hri.config.source import SourceError

    from ..verify.properties import load_properties

    pf = load_properties(props, chart)  # every problem of the file, one line each, before any trial
    if not pf.properties:
        raise SourceError(f"{props} declares no properties: nothing to verify (name one under `properties:`)",
                          pf.listed_at)


def _failed(r, found: str) -> None:
    """A failed property's lines: the search's and the shrink's alike."""
    print(f"FAILED  {r.name} ({found}; shrunk, {counted(r.trials, 'trial')} in all)")
    print(f"        {r.violation}")
    print(f"        counterexample: {r.counterexample}" + (f", plot: {r.plot}" if r.plot else "")
          + ("" if r.reproduced else " (NOT reproduced from the file)"))


def _shrink_flags(args) -> None:
    from .kinds import expect_kind

    if args.estimate:
        raise UserError("--shrink goes without --estimate (a shrink reruns one failing trial's simpler neighbours; "
                        "an estimate draws trials from the population)")
    for flag, given in (("examples", args.examples is not None),
                        ("workers", args.workers != 1), ("seed", args.seed != 0),
                        ("database", args.database != ".proactive/hypothesis")):
        if given:
            raise UserError(f"--{flag} goes with the search, not --shrink (a shrink draws nothing: it runs the "
                            "trial's simpler neighbours one after another)")
    expect_kind(args.shrink, "trial", "verify --shrink", "--shrink")
    if not Path(args.shrink).is_file():
        raise UserError(f"--shrink {args.shrink}: no such file")


def run_shrink(args, chart: Path, props: Path, out: Path) -> int:
    """`--shrink TRIAL`: the trial run again; each property it violates shrunk and written."""
    from ..verify.properties import load_fresh
    from ..verify.runner import Report
    from ..verify.shrink import shrink_failure

    pf = load_fresh(props, chart)  # every problem of the properties, before the trial's
    print(f"shrink {args.shrink} against {props}", file=sys.stderr)
    started = time.perf_counter()
    results = shrink_failure(pf, Path(args.shrink), out, not args.no_plot, Progress(sys.stderr))
    report = Report(str(args.chart), str(props), 0, 0, 1, round(time.perf_counter() - started, 2), results)
    if args.json:
        print(json.dumps({**report.to_dict(), "shrunk_from": str(args.shrink)}))
        return 1 if report.failed else 0
    if not report.failed:
        print(f"{args.shrink}: holds every property of {props} on its trial: nothing to shrink")
        return 0
    for r in results:
        if r.status == "failed":
            _failed(r, f"on {args.shrink}")
        else:
            print(f"{r.status:<7} {r.name} (on this trial; nothing to shrink)")
    failed = sum(r.status == "failed" for r in results)
    print(f"{failed} of {counted(len(results), 'property')} failed on {args.shrink}, each shrunk to its smallest failing "
          f"scenario ({report.seconds:.1f} s)")
    return 1


def _percent(x: float) -> str:
    return f"{100 * x:.1f} %" if x >= 0.001 or x == 0 else f"{100 * x:.2g} %"


def run_estimate(args, chart: Path, props: Path, out: Path) -> int:
    """`--estimate`: each property's failure rate over the population, with its interval."""
    from ..study.executors import ExecutorError
    from ..verify.estimate import SHOWN, estimate

    if args.trials is not None and not 1 <= args.trials <= MAX_TRIALS:
        raise UserError(f"--trials must be in [1, {MAX_TRIALS}], got {args.trials}")
    if args.width is not None and not 0 < args.width < 1:
        raise UserError(f"--width must be in (0, 1) (a fraction: 0.02 is two percentage points), got {args.width}")
    if not 0 < args.confidence < 1:
        raise UserError(f"--confidence must be in (0, 1), got {args.confidence}")
    if args.executor == "dask" and not args.scheduler:
        raise UserError("--executor dask needs --scheduler ADDRESS (e.g. tcp://127.0.0.1:8786)")
    if args.scheduler and args.executor != "dask":
        raise UserError("--scheduler goes with --executor dask")
    if args.database != ".proactive/hypothesis" or args.examples is not None:
        flag = "examples" if args.examples is not None else "database"
        raise UserError(f"--{flag} goes with the search, not --estimate")
    print(f"estimate {args.chart} against {props}", file=sys.stderr)
    try:
        report = estimate(chart, props, args.trials, args.width, args.confidence, args.workers, args.seed,
                          args.executor, args.scheduler, out, args.write,
                          lambda line: print(f"  {line}", file=sys.stderr, flush=True))
    except ExecutorError as exc:
        raise UserError(str(exc)) from None
    if args.json:
        print(json.dumps(report.to_dict()))
        return 0
    c = f"{100 * report.confidence:g} %"
    print(f"{counted(report.trials, 'trial')} of {report.chart} drawn from the population of {report.properties} "
          f"(seed {report.seed}; {report.refused} refused by the plant and left out); stopped: {report.stopped}")
    print("the population (given:):")
    for line in report.population:
        print(f"  {line}")
    for r in report.results:
        scope = f"the {counted(r.trials, 'trial')} its where: admits" if r.where else counted(r.trials, "trial")
        if not r.trials:
            print(f"{r.name}: no trial met its where: ({r.where}); nothing estimated" if r.where else
                  f"{r.name}: no trial ran; nothing estimated")
            continue
        lo, hi = r.interval
        print(f"{r.name}: fails in {_percent(r.fraction)} of {scope} [{_percent(lo)}, {_percent(hi)}] at {c}, "
              f"over the stated population ({r.failures} failed)")
        for i in r.violating[:SHOWN]:
            print(f"    trial {i}: {r.messages[i]}" + (f" -> {r.written[i]}" if i in r.written else ""))
        if len(r.violating) > SHOWN:
            print(f"    ... {len(r.violating) - SHOWN} more (--json lists them all)")
    if any(r.violating for r in report.results) and not args.write:
        print(f"the violating trials as trial configs: the same command with --write (into {out}/)")
    print(f"interval: {report.procedure}")
    print(f"{report.seconds:.1f} s, {report.workers} worker(s), {report.cpu_seconds:.1f} s CPU, "
          f"{report.periods} trial-steps")
    return 0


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
