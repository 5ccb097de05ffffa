"""The `proactive` command.

Each subcommand is a pair (add its arguments, run it) in `COMMANDS`. User errors (a bad
config or spec, a missing file) print one line and exit 2, with no traceback.
"""

from __future__ import annotations

import argparse
import errno
import importlib
import json
import os
import signal
import sys
from pathlib import Path

from proactive_hri.config import fields
from proactive_hri.config.errors import InputError, RobotStopped, WriteRefused
from proactive_hri.config.source import Where
from proactive_hri.config.wording import among

from . import baseline as baseline_cli
from . import export as export_cli
from . import intent as intent_cli
from . import session as session_cli
from . import ur as ur_cli
from . import verify as verify_cli
from ..study.executors import cpu_count
from .errors import EXIT_ROBOT_STOPPED, EXIT_USER_ERROR, UserError
from .kinds import expect_kind
from .outputs import distinct, image_formats, writable_file

# Each handler imports its command's modules when it runs: a command loads only what it needs.


def _add_run(p: argparse.ArgumentParser) -> None:
    p.add_argument("config", help="a trial config, e.g. specs/trials/kcg.yaml")
    p.add_argument("--plot", metavar="PNG", help="plot pose, forces and the active state over time")
    p.add_argument("--record", metavar="FILE",
                   help="record the trial: FILE.mcap every channel, config and outcome (MCAP); FILE.csv the rows as CSV")
    p.add_argument("--json", action="store_true", help="print the outcome as one JSON object")
    p.add_argument("--seed", type=int, help="override the config's seed (an integer >= 0)")
    p.add_argument("--live", metavar="[HOST:]PORT",
                   help="watch the trial in a browser at http://HOST:PORT/ (HOST 127.0.0.1 unless given; PORT 0: any free one)")
    p.add_argument("--allow-remote", action="store_true", help="with --live: let HOST be an address other than loopback")
    p.add_argument("--pace", metavar="X", help="with --live, a simulated trial: X simulated seconds per second "
                                               "(default 1, real time; 0: as fast as it runs)")
    ur_cli.add_run_options(p)


def checked_flag(flag: str, declared, value) -> None:
    """A flag's value checked by the declaration of the config key it replaces, and blamed on the flag."""
    problems = fields.check(declared, value, Where(flag, 1, 1))
    if problems:
        raise UserError(f"{flag}: {problems[0].message}")


def _run(args) -> int:
    from proactive_hri.plant.ur import UrFault  # stdlib-only until a UrPlant is made

    from ..config import load_trial_config
    from ..schemas import TRIAL
    from ..trial import run_trial

    if args.seed is not None:
        checked_flag("--seed", TRIAL.fields["seed"], args.seed)
    if args.host is not None:
        ur_cli.check_host("--host", args.host)
    expect_kind(args.config, "trial", "run")
    if args.hardware:
        expect_kind(args.hardware, "hardware", "run --hardware", "--hardware")
    if args.record:
        writable_file(args.record, "--record", export_cli.RECORD_FORMATS)
    if args.plot:
        writable_file(args.plot, "--plot", image_formats())
    distinct({"--record": args.record, "--plot": args.plot}, {"CONFIG": args.config, "--hardware": args.hardware})
    pace = _live_flags(args)
    overrides = {"seed": args.seed} if args.seed is not None else None
    config = ur_cli.apply_run_options(args, load_trial_config(args.config, overrides))
    robot = config.plant.get("kind") == "ur"
    if robot and args.pace is not None:
        raise UserError("--pace: a robot trial runs on the robot's own clock")
    if args.record:
        export_cli.check_record(args.record, round(config.duration * 500))  # room for the longest trial at 500 Hz
    if args.dry_run and args.live is not None:
        raise UserError("--live: a dry run moves nothing to watch")
    view = publisher = None
    if args.live is not None:
        from ..live import LiveError, LiveView, parse_address
        from ..partner_files import resolve_partner_files

        resolve_partner_files(config)  # a bad population is one line, before the page's address
        try:
            view = LiveView(*parse_address(args.live), allow_remote=args.allow_remote)
        except LiveError as exc:
            raise UserError(str(exc)) from None
        publisher = view.attach(config, robot=robot, pace=pace)
        if signal.getsignal(signal.SIGINT) is not signal.default_int_handler:
            # Started with Ctrl-C ignored (a script's `&`, a test runner's worker): the page's Stop
            # interrupts as Ctrl-C does, and without Python's handler that interrupt does nothing.
            signal.signal(signal.SIGINT, signal.default_int_handler)
        print(f"live view: {view.url}" + (" (its Stop button is a convenience, not a safety function)" if robot else ""),
              file=sys.stderr, flush=True)
    try:
        if args.dry_run:
            return ur_cli.dry_run_trial(config)
        result = run_trial(config, record=bool(args.plot or args.record), observer=publisher)
    except UrFault as exc:  # the adapter already stopped the arm (speedStop, script stopped)
        _live_end(view, publisher, {"stopped": f"the robot stopped: {exc}"})
        print(f"proactive run: the robot stopped: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:  # Ctrl-C, or the page's Stop button (which interrupts as Ctrl-C does)
        if view is None:
            raise
        from_page = view.stop_requested.is_set()
        _live_end(view, publisher, {"stopped": "from the live page" if from_page else "interrupted (Ctrl-C)"})
        if not from_page:
            raise
        print("proactive run: stopped from the live page", file=sys.stderr)
        return 130
    except BaseException:  # any other failure (a config's, the plant's): the page is told, the server closed
        _live_end(view, publisher, {"stopped": "the trial failed"}, wait=0.0)
        raise
    _live_end(view, publisher, result.summary())
    unrecorded = None
    if args.record:
        from ..recording.metadata import trial_record

        try:
            result.recorder.write(args.record, *trial_record(result))
        except OSError as exc:  # the disk filled during the trial: its outcome is still printed below
            unrecorded = f"proactive run: cannot write {args.record}: {exc.strerror}"
    if args.plot:
        from ..plot import plot_trial

        plot_trial(result, args.plot)
    summary = result.summary()
    if args.json:
        print(json.dumps(summary))
    else:
        goal = summary["goal_reached"] or "no goal site"
        judged = result.outcome
        print(
            f"{summary['trial']}: {summary['outcome']} ({summary['final_state'] or summary['end']}), "
            f"tray on {goal}, {summary['duration_s']:.2f} s"
            + (f", safety: {summary['safety']}" if summary["safety"] else "")
            + (f"; {judged.class_}: {judged.reason}" if judged.class_ else f"; {judged.reason}")
        )
        if args.record and unrecorded is None:
            print(f"recorded {len(result.recorder)} samples to {args.record}")
        if args.plot:
            print(f"plot written to {args.plot}")
    if unrecorded is not None:
        print(unrecorded, file=sys.stderr)
        return 1
    return 0


def _live_flags(args) -> float:
    """The pace `run --live` runs a simulated trial at (--pace, default 1), its flags checked."""
    if args.live is None:
        for flag, value in (("--pace", args.pace), ("--allow-remote", args.allow_remote or None)):
            if value is not None:
                raise UserError(f"{flag}: needs --live")
        return 0.0
    if args.pace is None:
        return 1.0
    try:
        pace = float(args.pace)
    except ValueError:
        pace = float("nan")
    if not 0 <= pace <= 1e6:  # NaN fails too
        raise UserError(f"--pace: expects a number from 0 (no pacing) to 1e6 simulated seconds per second, got {args.pace!r}")
    return pace


def _live_end(view, publisher, outcome: dict, wait: float = 3.0) -> None:
    """Tell the live page how the trial ended, give it `wait` s to hear it, and close the server."""
    if view is None:
        return
    publisher.finish(outcome)
    view.wait_for_pages(wait)
    view.close()


def _add_bench(p: argparse.ArgumentParser) -> None:
    p.add_argument("--json", action="store_true", help="print the figures as one JSON object")
    p.add_argument("--repeat", type=int, default=None,
                   help="repetitions per figure (medians are reported; default 5, with --study 3)")
    p.add_argument("--study", metavar="CONFIG", nargs="?", const="",
                   help="time a whole study run as `proactive study` runs it (default: the paper's, specs/studies/paper.yaml)")
    p.add_argument("--workers", type=int, default=2, help="with --study: worker processes (default 2)")
    p.add_argument("--check", action="store_true",
                   help="time `proactive check` on the worst-case charts, the shipped configs and hostile inputs")
    p.add_argument("--batch", action="store_true",
                   help="the lock-step engine against the scalar loop: CPU per trial-step at batch sizes 1, 7 and 240, "
                        "the cost of each part, and a single trial's real-time factor")
    p.add_argument("--sweep", metavar="POINTS", type=int, nargs="?", const=10,
                   help="time the paper's study swept over POINTS values of F_abort (default 10: 2,400 trials), "
                        "run as `proactive study` runs it")
    p.add_argument("--record", action="store_true",
                   help="what recording a trial costs per 500 Hz period: in the loop, and writing MCAP and CSV after it")
    p.add_argument("--live", action="store_true",
                   help="what watching a trial live costs its real-time factor (no page, a page, a client that never reads, one reading)")
    p.add_argument("--verify", metavar="CHART", nargs="?", const="hard",
                   help="time `proactive verify` on a behaviour's shipped properties (200 examples each, default hard) "
                        "and the shrinking of a planted failure")
    p.add_argument("--estimate", metavar="TRIALS", type=int, nargs="?", const=1000,
                   help="time `proactive verify hard --estimate` on TRIALS trials (default 1000), on 1 and --workers workers")


def _bench(args) -> int:
    from ..bench.loop import print_figures, run_bench

    repeat = args.repeat if args.repeat is not None else (3 if args.study is not None else 5)
    if repeat < 1:
        raise UserError("--repeat must be >= 1")
    if args.verify is not None:
        from ..bench.verify import verify_figures

        print_figures(verify_figures(args.verify, workers=args.workers), args.json)
        return 0
    if args.estimate is not None:
        from ..bench.estimate import estimate_figures

        if args.estimate < 1 or args.workers < 1:
            raise UserError("--estimate needs >= 1 trial" if args.estimate < 1 else "--workers must be >= 1")
        print_figures(estimate_figures(args.estimate, args.workers, args.repeat or 1), args.json)
        return 0
    if args.live:
        from ..live.bench import live_figures

        print_figures(live_figures(repeat if args.repeat is not None else 9), args.json)
        return 0
    if args.record:
        from ..bench.record import record_figures

        print_figures(record_figures(repeat), args.json)
        return 0
    if args.batch:
        from ..bench.batch import batch_figures

        print_figures(batch_figures(repeat=args.repeat or 3), args.json)
        return 0
    if args.sweep is not None:
        from ..bench.study import StudyBenchError, sweep_figures

        if args.sweep < 1:
            raise UserError(f"--sweep must be >= 1 point, got {args.sweep}")
        try:
            print_figures(sweep_figures(args.sweep, args.workers, args.repeat or 1), args.json)
        except StudyBenchError as exc:
            raise UserError(str(exc)) from None
        return 0
    if args.check:
        from ..bench.check import check_bench

        print_figures(check_bench(), args.json)
        return 0
    if args.study is None:
        print_figures(run_bench(repeat=repeat), args.json)
        return 0

    from ..bench.study import StudyBenchError, study_figures
    from ..paths import specs_dir

    config = Path(args.study) if args.study else specs_dir() / "studies" / "paper.yaml"
    expect_kind(config, "study", "bench --study", "--study")
    if not config.is_file():
        raise UserError(f"{config}: no such study config")
    if args.workers < 1:
        raise UserError(f"--workers must be >= 1, got {args.workers}")
    try:
        print_figures(study_figures(config, args.workers, repeat), args.json)
    except StudyBenchError as exc:
        raise UserError(str(exc)) from None
    return 0


def _add_study(p: argparse.ArgumentParser) -> None:
    p.add_argument("config", help="a study config, e.g. specs/studies/paper.yaml")
    p.add_argument("--workers", type=int, default=cpu_count(),
                   help="worker processes (default: all cores; never more than the study has trials)")
    p.add_argument("--out", metavar="DIR", help="results directory (default: out/<study name>-<inputs digest>)")
    p.add_argument("--resume", action="store_true", help="continue a study in DIR, skipping finished trials")
    p.add_argument("--executor", choices=("process", "dask"), default="process")
    p.add_argument("--scheduler", metavar="ADDRESS", help="Dask scheduler address for --executor dask")
    p.add_argument("--json", action="store_true", help="print the report as one JSON object")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    session_cli.add_session_options(p)


class _Terminated(KeyboardInterrupt):
    """SIGTERM, raised where the study is, so it stops as on Ctrl-C."""


def _terminate(signum, frame):
    raise _Terminated


def _study(args) -> int:
    previous = signal.signal(signal.SIGTERM, _terminate)
    try:
        return _run_study(args)
    except _Terminated:  # before the study got going: nothing to keep
        print("proactive study: terminated", file=sys.stderr)
        return 128 + signal.SIGTERM
    finally:
        signal.signal(signal.SIGTERM, previous)


def _run_study(args) -> int:
    from ..study.config import load_study_config
    from ..study.executors import ExecutorError
    from ..study.inputs import inputs_of
    from ..study.log import LogError
    from ..study.runner import StudyError, StudyRun

    expect_kind(args.config, "study", "study")
    config = load_study_config(args.config)
    if session_cli.on_the_robot(args, config):
        return session_cli.run_session(args, config)
    out = Path(args.out) if args.out else Path("out") / f"{config.name}-{inputs_of(config).digest[:8]}"
    with StudyRun(config, out, args.workers, args.executor, args.scheduler, args.resume, not args.quiet) as run:
        try:
            compare = None
            if args.compare:  # checked before any trial runs
                from ..study.compare import load_compare

                compare = load_compare(config, Path(args.compare))
            run.validate()  # before anything is written to out
            pending = run.prepare()
            run.execute(pending)
            report = run.finish(compare)
        except (StudyError, ExecutorError, LogError) as exc:
            raise UserError(str(exc)) from None
        except KeyboardInterrupt as exc:
            how, code = ("terminated", 128 + signal.SIGTERM) if isinstance(exc, _Terminated) else ("interrupted", 130)
            print(f"\nproactive study: {how}; {among(len(run.rows()), config.trial_count(), 'trial')} in "
                  f"{out / 'results.jsonl'}; continue with --resume", file=sys.stderr)
            return code
        rows = run.rows()
    if args.json:
        print(json.dumps(report))
    else:
        print((out / "report.md").read_text())
        print(f"report: {out / 'report.md'}")
    errors = sum(1 for row in rows if row.get("error"))
    if errors:  # the study went on and the report counts them, but a script must not take this for a clean run
        print(f"proactive study: {errors} of {config.trial_count()} trials raised errors; "
              f"see the rows with an `error` in {out / 'results.jsonl'}", file=sys.stderr)
        return 1
    return 0


def _add_check(p: argparse.ArgumentParser) -> None:
    p.add_argument("files", nargs="+", metavar="FILE",
                   help="configs of any kind (charts, trials, studies, populations, hardware, intent protocols and "
                        "models) or folders of them")
    p.add_argument("--sources", action="store_true",
                   help="instead, where each number and rule comes from: item, value, class, source, per chart and population")
    p.add_argument("--json", action="store_true", help="with --sources, the table as one JSON object")


def _check(args) -> int:
    from . import check

    return check.run(args.files, sources=args.sources, as_json=args.json)


def _add_diagram(p: argparse.ArgumentParser) -> None:
    p.add_argument("file", metavar="CHART", help="a chart: a name (`hard`, found as verify finds it) or a path to one")
    p.add_argument("--format", choices=("mermaid", "dot", "svg", "png"), default="mermaid")
    p.add_argument("-o", "--output", metavar="OUT", help="write here instead of stdout")


def _diagram(args) -> int:
    from proactive_hri import statecharts

    from ..charts import resolve, search_path
    from ..control.vocabulary import ROBOT_VOCABULARY

    if not Path(args.file).exists():  # a chart by name, along the search path every command uses
        try:
            args.file = str(resolve(args.file, Path.cwd()))
        except LookupError as exc:
            raise UserError(str(exc)) from None
    expect_kind(args.file, "chart", "diagram")
    if args.output not in (None, "-"):
        writable_file(args.output, "-o")
        distinct({"-o": args.output}, {"FILE": args.file})
    return statecharts.cli_diagram(args.file, args.format, args.output, ROBOT_VOCABULARY, search=search_path())


def _add_vocabulary(p: argparse.ArgumentParser) -> None:
    p.add_argument("--json", action="store_true", help="print it as one JSON object")
    p.add_argument("--properties", metavar="CHART", nargs="?", const="",
                   help="instead, every signal and function a property may read (type, unit, doc); "
                        "with a chart, its parameters and states too")


def _vocabulary(args) -> int:
    from proactive_hri.statecharts.reference import reference, reference_text

    from ..control.vocabulary import ROBOT_VOCABULARY

    if args.properties is not None:
        return verify_cli.vocabulary(args.properties, args.json)
    if args.json:
        print(json.dumps(reference(ROBOT_VOCABULARY), indent=1))
    else:
        sys.stdout.write(reference_text(ROBOT_VOCABULARY))
    return 0


SCHEMA_KINDS = ("chart", "trial", "study", "population", "hardware", "properties", "baseline")


def _add_schema(p: argparse.ArgumentParser) -> None:
    p.add_argument("--kind", choices=SCHEMA_KINDS, default="chart", help="which kind of file (default: chart)")
    p.add_argument("-o", "--output", metavar="FILE", help="write here instead of stdout")


def _schema(args) -> int:
    from proactive_hri import statecharts

    if args.output not in (None, "-"):
        writable_file(args.output, "-o")
    if args.kind == "chart":
        return statecharts.cli_schema(args.output)
    from ..schemas import schema_text

    text = schema_text(args.kind)
    if args.output is None or args.output == "-":
        sys.stdout.write(text)
    else:
        Path(args.output).write_text(text, encoding="utf-8")
    return 0


def _lazy(module: str, name: str):
    """A function of the command module `runtime/cli/<module>.py`, imported when first called."""
    def call(*args):
        return getattr(importlib.import_module(f"{__package__}.{module}"), name)(*args)

    return call


COMMANDS = {
    "run": (_add_run, _run, "run one trial from its config and print the outcome"),
    "bench": (_add_bench, _bench, "measure the loop's speed"),
    "check": (_add_check, _check, "check configs of any kind, or folders of them: file:line:col errors, exit 2 on any"),
    "diagram": (_add_diagram, _diagram, "draw a behaviour's statechart (mermaid, dot, svg, png)"),
    "vocabulary": (_add_vocabulary, _vocabulary,
                   "list every input, function and action a chart may use (type, unit, doc) and the language's names"),
    "export": (export_cli.add_arguments, export_cli.run,
               "a study's trials (one row each) or a recording's periods as a Parquet or CSV table, unit-named columns"),
    "schema": (_add_schema, _schema, "print the JSON Schema of a kind of file (charts by default), for editors"),
    "study": (_add_study, _study, "run a study from its config, in parallel, resumable; write its report"),
    "baseline": (baseline_cli.add_arguments, baseline_cli.run,
                 "run the simulated human-human baseline (two simulated partners) beside the human-human study"),
    "verify": (verify_cli.add_arguments, verify_cli.run,
               "let hypothesis try to break a behaviour's properties over the plant; failures shrunk to trial configs"),
    "intent": (intent_cli.add_arguments, intent_cli.run, "collect data for, train and evaluate the intent recogniser"),
    "replay": (_lazy("replay", "add_arguments"), _lazy("replay", "run"),
               "feed a recorded trial through a chart, open-loop, and show where it would have decided otherwise"),
    "view": (_lazy("view", "add_arguments"), _lazy("view", "run"),
             "watch a recording in a browser: the chart's active state, the forces and the tray, with play and seek"),
    "ur-emulator": (ur_cli.add_emulator_arguments, ur_cli.run_emulator,
                    "serve a loopback UR controller (RTDE, dashboard, script ports) for ur_rtde, without a robot"),
    "ur-bench": (ur_cli.add_bench_arguments, ur_cli.run_bench,
                 "time the UR adapter's 500 Hz loop against the emulator through the real ur_rtde"),
}


def parser(argv: list[str] | None = None) -> argparse.ArgumentParser:
    """The command line's parser; of the commands, only the one `argv` names (all, without argv)
    gets its arguments: adding them imports that command's modules, the UR emulator's among them."""
    from ..version import version

    named = None if argv is None else next((a for a in argv if not a.startswith("-")), "")
    top = argparse.ArgumentParser(prog="proactive", description="Proactive robot control for collaborative manipulation.")
    top.add_argument("--version", action="version", version=f"proactive {version()}")
    sub = top.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name, (add, _, help_text) in COMMANDS.items():
        command = sub.add_parser(name, help=help_text, description=help_text)
        if named is None or name == named:
            add(command)
    return top


WRITE_ERRORS = (errno.ENOSPC, errno.EFBIG, errno.EDQUOT, errno.EROFS)  # a full disk, a file size limit, a quota


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    for stream in (sys.stdout, sys.stderr):  # a name the terminal's encoding cannot show is escaped, not fatal
        if hasattr(stream, "reconfigure"):
            stream.reconfigure(errors="backslashreplace")
    args = parser(argv).parse_args(argv)
    _, run, _ = COMMANDS[args.command]
    try:
        code = run(args)
    except OSError as exc:
        return _write_failed(args.command, exc, exc.filename or "an output (a file or standard output)")
    except InputError as exc:  # a file, a flag, a folder that cannot be used (proactive_hri/config/errors.py)
        for line in str(exc).splitlines() or [""]:  # one line per problem
            print(f"proactive {args.command}: {line}", file=sys.stderr)
        return EXIT_USER_ERROR
    except RobotStopped as exc:  # the adapter has stopped the arm
        print(f"proactive {args.command}: the robot stopped: {exc}", file=sys.stderr)
        return EXIT_ROBOT_STOPPED
    except WriteRefused as exc:  # the disk refused a write; the line says what was kept
        print(f"proactive {args.command}: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"proactive {args.command}: interrupted", file=sys.stderr)
        return 130
    try:
        sys.stdout.flush()  # stdout on a full disk fails here, where it can be told, not at exit
    except OSError as exc:
        return _write_failed(args.command, exc, "standard output")
    return code


def _write_failed(command: str, exc: OSError, where: str) -> int:
    """A write the disk refused (full, a size limit, a quota, read-only): one line, exit 1; anything
    else is a fault and keeps its traceback. A reader that left (a closed pipe) is told nothing."""
    if isinstance(exc, BrokenPipeError):  # `proactive vocabulary | head`
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 128 + 13  # as a shell reports SIGPIPE
    if exc.errno not in WRITE_ERRORS:
        raise exc
    print(f"proactive {command}: cannot write {where}: {exc.strerror}", file=sys.stderr)
    os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # what stdout still holds goes nowhere
    return 1


if __name__ == "__main__":
    sys.exit(main())
