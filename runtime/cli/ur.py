"""The CLI's UR pieces: `proactive ur-emulator`, `proactive ur-bench`, and `run`'s
`--plant ur --host HOST [--hardware FILE] [--dry-run]`.

Each command is a pair `(add arguments, run)` in `main.COMMANDS`; `run` adds `add_run_options`,
applies them with `apply_run_options` after loading the config, and hands `--dry-run` to
`dry_run_trial`.
Hardware problems before anything moves are `HardwareError`s (ValueError): one line, exit 2.
"""

from __future__ import annotations

import re
import sys

# Each handler imports its command's modules when it runs: a command loads only what it needs.

def _user_error(exc: Exception):
    from .errors import UserError

    return UserError(str(exc))


# ---- proactive ur-emulator ----
def add_emulator_arguments(p) -> None:
    from proactive_hri.plant.ur.emulator import add_arguments

    add_arguments(p)
    p.add_argument("--partner", default="none", metavar="KIND",
                   help="human: the emulator carries the simulated tray and a simulated participant (the twin), "
                        "whose goal and commitment each trial's `participant` control request sets; none (default): "
                        "no tray, wrenches only as the control port sets them")
    p.add_argument("--population", default=None, metavar="NAME",
                   help="the twin's population: a file in specs/humans/ by name, or a path (default: population)")
    p.add_argument("--subject", default=None, metavar="N",
                   help="the twin's participant when a request names none: a subject of the population, or typical")
    p.add_argument("--seed", default=None, metavar="S", help="the seed when a request names none (default 0)")
    p.add_argument("--sensor-noise", default=None, metavar="N",
                   help="the twin's sensor noise: std per force channel of each reading, N (default 0)")
    p.add_argument("--sensor-torque-noise", default=None, metavar="NM",
                   help="the twin's sensor noise on each torque reading, N m (default 0)")


def twin_options(args) -> dict | None:
    """The `twin` emulator option the flags ask for (the population loaded and checked here:
    plant/ reads no files), or None without `--partner human`; UserError (one line) otherwise."""
    from pathlib import Path

    twin_flags = [f for f, v in (("--population", args.population), ("--subject", args.subject),
                                 ("--seed", args.seed), ("--sensor-noise", args.sensor_noise),
                                 ("--sensor-torque-noise", args.sensor_torque_noise)) if v is not None]
    if args.partner not in ("none", "human"):
        raise _user_error(ValueError(f"--partner expects human or none, got {args.partner!r}"))
    if args.partner == "none":
        if twin_flags:
            raise _user_error(ValueError(f"{twin_flags[0]} needs --partner human"))
        return None
    from proactive_hri.config.source import SourceError

    from ..partner_files import load_population, population_path
    from .kinds import expect_kind

    name = args.population or "population"
    expect_kind(population_path(name, Path.cwd()), "population", "ur-emulator --partner human", "--population")
    try:
        population = load_population(name, Path.cwd(), None, key="--population")
    except SourceError as exc:  # a missing file, or a bad entry at its file:line:col
        raise _user_error(exc) from None
    twin = {"population": _plain(population.spec)}
    if args.subject is not None:
        if args.subject != "typical" and not (args.subject.isdigit() and int(args.subject) < population.size):
            raise _user_error(ValueError(f"--subject expects typical or a subject from 0 to {population.size - 1} "
                                         f"of population {population.name!r}, got {args.subject!r}"))
        twin["subject"] = args.subject if args.subject == "typical" else int(args.subject)
    if args.seed is not None:
        if not args.seed.isdigit() or int(args.seed) >= 2 ** 63:
            raise _user_error(ValueError(f"--seed expects an integer from 0 to 2^63 - 1, got {args.seed!r}"))
        twin["seed"] = int(args.seed)
    tray = {}
    for flag, key, value in (("--sensor-noise", "sensor_noise", args.sensor_noise),
                             ("--sensor-torque-noise", "sensor_torque_noise", args.sensor_torque_noise)):
        if value is not None:
            tray[key] = _number(flag, value, float, 0.0, 100.0)
    if tray:
        twin["tray"] = tray
    return twin


def _plain(value):
    """A loaded YAML tree as plain JSON values: the emulator's options cross to its process as JSON."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if value is None or isinstance(value, bool):
        return value
    if isinstance(value, int):
        return int(value)
    if isinstance(value, float):
        return float(value)
    return str(value)


def run_emulator(args) -> int:
    from proactive_hri.plant.ur.emulator import check_options, options_from_args, serve_checked

    try:
        options = options_from_args(args)
        options.twin = twin_options(args)
        check_options(options)
    except ValueError as exc:
        raise _user_error(exc) from None
    return serve_checked(options)


# ---- proactive ur-bench ----
def add_bench_arguments(p) -> None:
    from proactive_hri.plant.ur.bench import MAX_RUNS, MAX_SECONDS

    p.add_argument("--seconds", default="10",
                   help=f"how long to run the 500 Hz loop (default 10, at most {MAX_SECONDS:g}); then as long again of "
                        "UR trials (2 s each at most), unrecorded and recorded alternately: what recording costs a cycle")
    p.add_argument("--link-drop", metavar="N", default=None,
                   help=f"instead: kill the emulator mid-trial N times (at most {MAX_RUNS}) and time the adapter's stop")
    p.add_argument("--live", action="store_true",
                   help="also as long again of UR trials without and with the live view's publisher, a client "
                        "reading its stream or none: what publishing costs a cycle")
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
        if runs:
            figures = run_link_drop_bench(runs)
        else:
            from ..bench.record import ur_record_figures

            figures = {**run_ur_bench(seconds), **ur_record_figures(seconds)}
            if args.live:
                from ..live.bench import ur_live_figures

                figures.update(ur_live_figures(seconds))
    except UrFault as fault:
        print(f"proactive ur-bench: the robot stopped: {fault}", file=sys.stderr)
        return 1
    except RuntimeError as exc:
        raise _user_error(exc) from None
    from ..bench.loop import print_figures

    print_figures(figures, args.json)
    return 0


# ---- proactive run --plant ur ----
HOST = re.compile(r"[A-Za-z0-9]([A-Za-z0-9.:-]{0,251}[A-Za-z0-9])?")  # a host name, an IPv4 or an IPv6 address


def check_host(flag: str, host: str) -> None:
    """`host` as the hardware config's `robot.host` declares it, and a host name or an address; else one line."""
    from proactive_hri.config import fields
    from proactive_hri.config.source import Where

    from ..schemas import UR_PLANT

    problems = fields.check(UR_PLANT.fields["host"], host, Where(flag, 1, 1))
    if problems:
        raise _user_error(ValueError(f"{flag}: {problems[0].message}"))
    if not HOST.fullmatch(host):
        raise _user_error(ValueError(f"{flag}: needs a host name or an IP address (letters, digits, '.', ':', '-'), "
                                     f"got {host!r}"))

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
