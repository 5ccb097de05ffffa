"""`proactive replay`: a recorded trial, or a study folder's trials, fed open-loop through a chart.

Parsing and printing only; the replay itself is `runtime/replay/`.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from .errors import UserError
from .outputs import distinct, image_formats, writable_file

# Each handler imports its command's modules when it runs: a command loads only what it needs.


def add_arguments(p) -> None:
    p.add_argument("source", metavar="RECORDING|DIR",
                   help="a recording (.mcap, from `proactive run --record` or a robot session), or a study folder")
    p.add_argument("--behaviour", metavar="CHART",
                   help="replay through this chart (a name or a path) instead of the recorded one (a study folder needs "
                        "it or --overrides)")
    p.add_argument("--overrides", metavar="K=V", nargs="+", default=[],
                   help="chart parameters on top of the trial's, e.g. F_abort=25 common.F_C=20 (values read as YAML; "
                        "robot_goal=g1 is the trial's robot goal); put them after RECORDING")
    p.add_argument("--plot", metavar="PNG", help="draw both state timelines over the recorded forces, the divergence marked")
    p.add_argument("--json", action="store_true",
                   help="print `proactive run --json`'s fields for the replay, plus what the replay found (`replay`)")
    p.add_argument("--resimulate", action="store_true",
                   help="from the first divergence on, go on closed-loop in the simulated tray with a simulated partner "
                        "read from the recording (labelled as simulated)")
    p.add_argument("--map", metavar="FILE",
                   help="a channel map: which topics of another program's MCAP file (a ROS 2 bag converted) hold the "
                        "wrenches, the pose and the twist")


def _check_outputs(args, source: Path) -> None:
    if args.plot:
        writable_file(args.plot, "--plot", image_formats())
        distinct({"--plot": args.plot}, {"RECORDING": source, "--map": args.map})


def run(args) -> int:
    from ..replay import ReplayError

    from .kinds import expect_recording

    source = Path(args.source)
    expect_recording(source, "replay", "a recording (.mcap) or a study folder")
    _check_outputs(args, source)
    try:
        if source.is_dir():
            return _folder(args, source)
        return _recording(args, source)
    except ReplayError as exc:
        raise UserError(str(exc)) from None


def _overrides(args):
    from ..replay.rebuild import parse_overrides

    return parse_overrides(args.overrides)


def _recording(args, source: Path) -> int:
    from ..replay import read, run_replay

    overrides = _overrides(args)
    if args.map:
        from ..replay.mapping import load_map, read_mapped

        if not args.behaviour:
            raise UserError("--map: a recording of another program holds no chart; name one with --behaviour CHART")
        if args.resimulate:
            raise UserError("--resimulate: a recording of another program holds no decisions to diverge from")
        channel_map = load_map(args.map)
        recorded = read_mapped(source, channel_map)
        replay = run_replay(recorded, args.behaviour, overrides, config=channel_map.trial_config())
    else:
        recorded = read(source)
        replay = run_replay(recorded, args.behaviour, overrides)
    simulated = None
    if args.resimulate:
        from ..replay.resimulate import resimulate

        simulated = resimulate(replay)
        if simulated is None and not args.json:
            print("--resimulate: the replay decided as recorded throughout; nothing to simulate")
    if args.plot:
        from ..replay.plot import plot_replay

        plot_replay(replay, args.plot, simulated)
    if args.json:
        out = replay.summary()
        if simulated is not None:
            out["replay"]["resimulated"] = simulated.summary()
        print(json.dumps(out))
        return 0
    for line in describe(replay, simulated):
        print(line)
    if args.plot:
        print(f"plot written to {args.plot}")
    return 0


def _what(replay) -> str:
    asked = replay.asked
    chart = replay.result.behaviour
    said = f"through {chart}" + (" (the recorded chart)" if asked.get("behaviour") is None else "")
    if asked.get("overrides"):
        said += " with " + " ".join(f"{k}={json.dumps(v)}" for k, v in asked["overrides"].items())
    elif asked.get("behaviour") is None and not replay.recorded.external:
        said += " with the recorded parameters"
    return said


def _outcome(summary: dict) -> str:
    goal = summary.get("goal_reached") or "no goal site"
    verdict = summary.get("class")
    return (f"{summary.get('outcome')}, tray on {goal}, {summary.get('duration_s', 0):.2f} s"
            + (f"; {verdict}" if verdict else "") + (f": {summary.get('reason')}" if summary.get("reason") else ""))


SIGNALS = {"Fref": "F_ref", "Fact": "F_act", "Fstr": "the stretch", "intent": "the intent"}


def describe(replay, simulated=None) -> list[str]:
    """The replay in lines, as the terminal shows it."""
    from ..replay import LIMIT

    rec = replay.recorded
    dt = 1.0 / float(replay.result.parameters.get("control_rate", 500.0))
    summary = replay.result.summary()
    start = replay.result.grasp_s
    periods = len(replay.states)
    lines = [f"{rec.path}: replayed {periods} of {len(rec)} periods {_what(replay)}"]
    if rec.external or rec.states is None:
        lines.append("(a recording without decisions to compare: the replay's timeline only)")
    elif replay.faithful:
        same = [SIGNALS.get(name, name) for name, k in replay.signals.items() if k is None]
        differ = [f"{SIGNALS.get(name, name)} from period {k} ({k * dt - start:.3f} s)"
                  for name, k in replay.signals.items() if k is not None]
        forces = f"; {', '.join(same)} equal bit for bit in every period" if same else ""
        asked = replay.asked.get("behaviour") is not None or replay.asked.get("overrides")
        lines.append(f"{'decided as recorded' if asked else 'faithful'}: the {len(rec.transitions)} recorded "
                     f"transitions again, at the same periods, and the same state in every period{forces}")
        if differ:
            lines.append(f"  but differ: {', '.join(differ)}")
    else:
        d = replay.divergence
        if d is not None:
            i = d.inputs
            first = {"state": "", "F_ref": " on F_ref (another chart: compared by what the robot did)",
                     "end": " on the end"}[d.on]
            lines.append(f"diverged at period {d.period} ({d.t - start:.3f} s from the grasp){first}: recorded "
                         f"{d.recorded_state or '(the recording had ended)'}, replay {d.replayed_state or '(the replay had ended)'}")
            lines.append(f"  inputs then: stretch {i['stretch_N']:.2f} N, intent {i['intent']}, |F_H| {i['human_force_N']:.2f} N "
                         f"({'active' if i['human_active'] else 'idle'}), |F_ref| {i['f_ref_N']:.2f} N, "
                         f"tray at ({i['tray'][0]:.3f}, {i['tray'][1]:.3f}) m, {i['tray'][2]:.3f} rad, "
                         f"{'on ' + i['on_goal'] if i['on_goal'] else 'on no goal site'}")
        else:
            lines.append("the same state in every period, but the transitions differ")
    lines.append(f"replay: {_outcome(summary)}")
    cut = None if replay.divergence is None else replay.divergence.t - start
    if summary["transitions"]:
        lines.append("state timeline (s from the grasp; |F_ref|, |F_act| the chart commanded then"
                     + ("; * after the divergence, counterfactual)" if cut is not None else ")"))
        forces = {round(t, 4): (math.hypot(rx, ry), math.hypot(ax, ay)) for t, rx, ry, ax, ay in replay.commanded(1)}
        for t, a, b in summary["transitions"]:
            mark = "*" if cut is not None and t >= cut - 1e-9 else " "
            ref, act = forces.get(round(t, 4), (math.nan, math.nan))
            lines.append(f"  {mark} {t:7.3f}  {a} -> {b}   ({ref:.1f} N, {act:.1f} N)")
    peak = max((math.hypot(ax, ay) for _, _, _, ax, ay in replay.commanded(1)), default=0.0)
    lines.append(f"  the replay's |F_act| peaked at {peak:.1f} N")
    recorded = rec.summary
    if recorded is not None and not replay.faithful:
        lines.append(f"recorded: {_outcome(recorded)}")
        for t, a, b in recorded.get("transitions", []):
            lines.append(f"    {t:7.3f}  {a} -> {b}")
    if simulated is not None:
        lines += simulated.describe()
    for note in replay.notes:
        lines.append(f"note: {note}")
    if cut is not None or rec.external:
        lines.append(f"limit: {LIMIT}")
    return lines


def _folder(args, folder: Path) -> int:
    from ..replay.study import replay_folder, table_lines

    if not args.behaviour and not args.overrides:
        raise UserError(f"{folder}: a study folder is replayed through another chart or parameters: "
                        "name one with --behaviour CHART (or give --overrides)")
    if args.resimulate or args.map or args.plot:
        flag = "--resimulate" if args.resimulate else "--map" if args.map else "--plot"
        raise UserError(f"{flag}: replays one recording; a study folder gives a table (and --json per trial)")
    report = replay_folder(folder, args.behaviour, _overrides(args))
    if args.json:
        for row in report.rows:
            print(json.dumps(row))
        return 0
    for line in table_lines(report):
        print(line)
    return 0
