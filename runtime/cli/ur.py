"""The CLI's UR pieces: `proactive ur-emulator`, `proactive ur-bench`, and `run`'s
`--plant ur --host HOST [--hardware FILE] [--dry-run]`.

Each command is a pair `(add arguments, run)` in `main.COMMANDS`; `run` adds `add_run_options`,
applies them with `apply_run_options` after loading the config, and hands `--dry-run` to
`dry_run_trial`.
Hardware problems before anything moves are `HardwareError`s (ValueError): one line, exit 2.
"""

from __future__ import annotations

import sys

def _user_error(exc: Exception):
    from .errors import UserError

    return UserError(str(exc))


# ---- proactive ur-emulator ----
def add_emulator_arguments(p) -> None:
    from proactive_hri.plant.ur.emulator import add_arguments

    add_arguments(p)


def run_emulator(args) -> int:
    from proactive_hri.plant.ur.emulator import options_from_args, serve_checked

    try:
        options = options_from_args(args)
    except ValueError as exc:
        raise _user_error(exc) from None
    return serve_checked(options)


# ---- proactive ur-bench ----
def add_bench_arguments(p) -> None:
    from proactive_hri.plant.ur.bench import MAX_RUNS, MAX_SECONDS

    p.add_argument("--seconds", default="10", help=f"how long to run the 500 Hz loop (default 10, at most {MAX_SECONDS:g})")
    p.add_argument("--link-drop", metavar="N", default=None,
                   help=f"instead: kill the emulator mid-trial N times (at most {MAX_RUNS}) and time the adapter's stop")
    p.add_argument("--json", action="store_true", help="print the figures as one JSON object")


def _number(flag: str, text: str, kind, low, high):
    """`text` as int/float within [low, high], or a one-line UserError."""
    try:
        value = kind(text)
    except (TypeError, ValueError):
        value = None
    if value is None or not (low <= value <= high):  # NaN fails both comparisons
        raise _user_error(ValueError(f"{flag} expects a number from {low:g} to {high:g}, got {text!r}"))
    return value


def run_bench(args) -> int:
    from proactive_hri.plant.ur.bench import MAX_RUNS, MAX_SECONDS, MIN_SECONDS, run_link_drop_bench, run_ur_bench
    from proactive_hri.plant.ur.native_output import divert
    from proactive_hri.plant.ur.plant import UrFault, import_ur_rtde

    runs = _number("--link-drop", args.link_drop, int, 1, MAX_RUNS) if args.link_drop is not None else None
    seconds = _number("--seconds", args.seconds, float, MIN_SECONDS, MAX_SECONDS)
    try:
        import_ur_rtde()
    except ValueError as exc:
        raise _user_error(exc) from None
    divert()
    try:
        figures = run_link_drop_bench(runs) if runs else run_ur_bench(seconds)
    except UrFault as fault:
        print(f"proactive ur-bench: the robot stopped: {fault}", file=sys.stderr)
        return 1
    except RuntimeError as exc:
        raise _user_error(exc) from None
    from ..bench.loop import print_figures

    print_figures(figures, args.json)
    return 0


# ---- proactive run --plant ur ----
def add_run_options(p) -> None:
    p.add_argument("--plant", choices=("sim", "ur"), help="override the config's plant kind")
    p.add_argument("--host", help="the UR's address (with --plant ur, or a config whose plant is ur)")
    p.add_argument("--hardware", metavar="YAML", help="hardware config (default specs/hardware/ur10e.yaml)")
    p.add_argument("--dry-run", action="store_true",
                   help="UR only: connect, check limits, read and command zero twist for 2 s; nothing moves")


def apply_run_options(args, config):
    """The trial config with `--plant/--host/--hardware` applied (the UR's partner is the person)."""
    kind = args.plant or config.plant.get("kind", "sim")
    for flag, value in (("--host", args.host), ("--hardware", args.hardware)):
        if value is not None and (not value.strip() or value != value.strip()):
            raise _user_error(ValueError(f"{flag} expects a non-empty value without spaces, got {value!r}"))
    if kind == "sim":
        if args.host or args.hardware or args.dry_run:
            raise _user_error(ValueError("--host, --hardware and --dry-run need --plant ur"))
        return config
    from proactive_hri.plant.ur.native_output import divert

    divert()  # ur_rtde's console chatter goes to a log, not into the one-line error
    plant = dict(config.plant) if config.plant.get("kind") == "ur" else {"kind": "ur"}
    if args.host:
        plant["host"] = args.host
    if args.hardware:
        plant["hardware"] = args.hardware
    config.plant = plant
    config.partner = None
    return config


def dry_run_trial(config, seconds: float = 2.0) -> int:
    from proactive_hri.plant.goals import GoalLayout
    from proactive_hri.plant.ur.dryrun import dry_run
    from proactive_hri.plant.ur.factory import load_for_trial

    try:
        hardware = load_for_trial(config.plant)
        goals = GoalLayout(**{k: tuple(v) if k == "angles_deg" else v for k, v in (config.goals or {}).items()})
        report = dry_run(hardware, seconds, goals)
    except ValueError as exc:
        key = getattr(exc, "key", None)  # a hardware override's error: located at the trial's override
        raise _user_error(ValueError(f"{config.where('plant', *key.split('.'))}: {exc}" if key else exc)) from None
    print(f"dry run on {report['host']}: UR {report['model']}, PolyScope {report['controller']}; "
          f"{report['cycles']} cycles at {report['period_median_ms']} ms median, {report['missed_cycles']} missed; "
          f"tray at {report['pose']}, robot wrench {report['robot_wrench']}, human wrench {report['human_wrench']}"
          + (f"; sensor datagrams refused: {report['sensor_rejected']}" if report.get("sensor_rejected") else ""))
    return 0
