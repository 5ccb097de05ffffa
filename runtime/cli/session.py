"""`proactive study CONFIG --plant ur --host H [--hardware HW] --subject N [--out DIR] [--resume]
[--participant person|emulated] [--yes]`: one subject's session of a study on the robot.

The session's logic is runtime/study/session.py; here are its flags, the console (console.py) and
`RobotTrials`, which runs one planned trial on the UR: the study's trial config on the UR plant, the
card's partner for judging it (the person at the handle is no simulated partner), every period
recorded to the session's `recordings/`. With `--participant emulated` each card goes to the UR
emulator's twin (`proactive ur-emulator --partner human`) over its control port instead, and the
twin's events (when its participant led, followed) are the partner's events of the trial.
"""

from __future__ import annotations

import signal
import sys
from pathlib import Path

from proactive_hri.config.wording import among

from .errors import UserError

# Each handler imports its command's modules when it runs: a command loads only what it needs.


def add_session_options(p) -> None:
    p.add_argument("--plant", choices=("sim", "ur"), help="ur: run one subject's session of the study on the robot")
    p.add_argument("--host", help="the UR's address (with --plant ur)")
    p.add_argument("--hardware", metavar="YAML", help="hardware config (default specs/hardware/ur10e.yaml)")
    p.add_argument("--subject", metavar="N", help="with --plant ur: the subject whose planned trials the session runs")
    p.add_argument("--participant", choices=("person", "emulated"), default=None,
                   help="person (default): the console shows each card to the participant; emulated: each card "
                        "goes to the UR emulator's twin over its control port (rehearsals, tests)")
    p.add_argument("--yes", action="store_true", help="with --plant ur: start each trial without waiting for a key")
    p.add_argument("--live", metavar="[HOST:]PORT", help="with --plant ur: every trial of the session on a live page "
                   "(loopback unless --allow-remote), with a Stop button (a convenience, not a safety function)")
    p.add_argument("--allow-remote", action="store_true", help="with --live: let HOST be an address other than loopback")
    p.add_argument("--compare", metavar="SIMDIR", help="a simulated study's folder of the same plan: its figures "
                                                       "in a column beside this study's")


def on_the_robot(args, config) -> bool:
    """The study runs on the robot: `--plant ur`, or a config whose trials' plant is the UR. Robot-only flags
    without it are refused here."""
    plant = config.trial.get("plant") or {}
    robot = args.plant == "ur" or (args.plant is None and isinstance(plant, dict) and plant.get("kind") == "ur")
    if not robot:
        given = [flag for flag, value in (("--host", args.host), ("--hardware", args.hardware),
                                          ("--subject", args.subject), ("--participant", args.participant),
                                          ("--yes", args.yes), ("--live", args.live),
                                          ("--allow-remote", args.allow_remote)) if value]
        if given:
            raise UserError(f"{given[0]}: for a session on the robot (--plant ur)")
    return robot


class RobotTrials:
    """Runs a study's planned trials on the UR (`session.TrialRunner`)."""

    def __init__(self, config, host: str, hardware: str, emulated: bool, unattended: bool, view=None):
        from proactive_hri.runtime.study.session import file_digest
        from proactive_hri.plant.ur.factory import hardware_path

        self.config, self.host, self.hardware = config, host, hardware
        self.unattended = unattended
        self.view = view  # a LiveView (runtime/live), or None
        self.control = None
        self._where = {"host": host, "hardware": file_digest(hardware_path(hardware)),
                       "participant": "emulated" if emulated else "person"}
        if emulated:
            self.control = _twin_control(host)

    def where(self) -> dict:
        return dict(self._where)

    def trial_config(self, task):
        from ..config import trial_config_from

        config = trial_config_from(self.config.trial_raw(task), self.config.path)
        plant = dict(config.plant) if config.plant.get("kind") == "ur" else {"kind": "ur"}
        plant.update(host=self.host, hardware=self.hardware)
        config.plant, config.partner = plant, None  # on the UR the partner is whoever holds the handle
        return config

    def run(self, task, recording: Path) -> tuple[dict, bool]:
        from proactive_hri.plant.ur import UrFault

        from ..outcome import Outcome, judgement
        from ..recording.metadata import trial_record
        from ..study.runner import trial_row
        from ..study.session import Interrupted
        from ..trial import run_trial
        from .export import too_little_room

        config = self.trial_config(task)
        short = too_little_room(recording, round(config.duration * 500))
        if short:  # before the trial: a full disk never costs a trial
            raise Interrupted(f"{recording.parent}: {short}", stop_session=True)
        if self.control is not None:
            self.control.request("participant", commitment=task.human, goal=task.human_goal,
                                 subject=task.subject, seed=task.seed % 2 ** 63)
        publisher = self.view.attach(config, robot=True) if self.view is not None else None
        try:
            result = run_trial(config, record=True, observer=publisher)
        except UrFault as fault:  # the adapter already stopped the arm
            self._live_end(publisher, {"stopped": f"the robot stopped: {fault}"})
            raise Interrupted(f"the robot stopped: {fault}", stop_session=self.unattended) from None
        except KeyboardInterrupt:  # Ctrl-C ends the session; the page's Stop button, only the trial
            from_page = self.view is not None and self.view.stop_requested.is_set()
            self._live_end(publisher, {"stopped": "from the live page" if from_page else "interrupted (Ctrl-C)"})
            if not from_page:
                raise
            raise Interrupted("stopped from the live page", stop_session=self.unattended) from None
        events = self.control.state()["twin"]["events"] if self.control is not None else []
        config.partner = {"kind": "human", "commitment": task.human,  # the card: what the rules judge the trial by
                          **({"goal": task.human_goal} if task.human_goal else {})}
        result.partner_events = [tuple(e) for e in events]
        result.outcome = Outcome(str(result.outcome), *judgement(result))
        self._live_end(publisher, result.summary())
        try:
            result.recorder.write(recording, *trial_record(result))
            recorded = True
        except OSError as exc:  # the disk filled during the trial: the trial's row is kept all the same
            print(f"proactive study: cannot write {recording}: {exc.strerror}", file=sys.stderr)
            recorded = False
        return trial_row(task, result), recorded

    def _live_end(self, publisher, outcome: dict) -> None:
        if publisher is not None:
            publisher.finish(outcome)

    def close(self) -> None:
        if self.control is not None:
            self.control.close()
        if self.view is not None:
            self.view.close()


def _twin_control(host: str):
    from proactive_hri.plant.ur.emulator import EmulatorControl

    try:
        control = EmulatorControl(host)
        twin = control.state().get("twin")
    except (OSError, ValueError, RuntimeError) as exc:
        raise UserError(f"--participant emulated: no UR emulator's control port at {host}: {exc}") from None
    if not twin:
        control.close()
        raise UserError(f"--participant emulated: the emulator at {host} has no twin; start it with "
                        "`proactive ur-emulator --partner human`")
    return control


def _subject(args, config) -> int:
    if args.subject is None:
        raise UserError("--subject: a session on the robot is one subject's; give --subject N")
    text = str(args.subject)
    if not text.isdigit() or int(text) >= config.subjects:
        raise UserError(f"--subject: expects a subject from 0 to {config.subjects - 1} of study "
                        f"{config.name!r}, got {text!r}")
    return int(text)


def run_session(args, config) -> int:
    from ..study.inputs import inputs_of
    from ..study.log import LogError
    from ..study.runner import StudyError
    from ..study.session import Session
    from .console import TerminalConsole
    from .kinds import expect_kind
    from .ur import check_host

    subject = _subject(args, config)
    if args.executor != "process" or args.scheduler:
        raise UserError("--executor/--scheduler: a session on the robot runs one trial at a time, here")
    plant = config.trial.get("plant") or {}
    plant = dict(plant) if isinstance(plant, dict) and plant.get("kind") == "ur" else {}
    host = args.host or plant.get("host")
    if not host:
        raise UserError("--host: a session on the robot needs the UR's address")
    check_host("--host", host)
    from proactive_hri.plant.ur.factory import DEFAULT_HARDWARE

    hardware = args.hardware or plant.get("hardware") or DEFAULT_HARDWARE
    if args.hardware:
        expect_kind(args.hardware, "hardware", "study --hardware", "--hardware")
    out = Path(args.out) if args.out else Path("out") / f"{config.name}-{inputs_of(config).digest[:8]}-ur"
    angles = dict(zip(config.goal_names(), ((config.trial.get("goals") or {}).get("angles_deg") or (-40, 0, 40))))
    console = TerminalConsole(yes=args.yes, goal_angles=angles)
    view = _live_view(args)
    runner = None
    try:
        runner = RobotTrials(config, host, hardware, args.participant == "emulated", unattended=args.yes, view=view)
        with Session(config, out, subject, runner, console, resume=args.resume) as session:
            session.open()
            from proactive_hri.plant.ur.native_output import divert

            divert()  # ur_rtde's console chatter goes to a log, not between the cards (after every check of the flags)
            try:
                how = session.run()
            except KeyboardInterrupt as exc:
                code = 128 + signal.SIGTERM if type(exc).__name__ == "_Terminated" else 130
                print(f"\nproactive study: interrupted; {among(len(session.rows()), config.trial_count(), 'trial')} "
                      f"counted in {out / 'results.jsonl'}; continue with --resume", file=sys.stderr)
                return code
            report = _report(args, config, out, session)
    except (StudyError, LogError) as exc:
        raise UserError(str(exc)) from None
    finally:
        if runner is not None:
            runner.close()
        elif view is not None:
            view.close()
    left = len(session.pending())
    print(f"session of subject {subject}: {how}; {len(session.rows())} of {config.trial_count()} planned trials "
          f"counted in {out / 'results.jsonl'}" + (f", {left} of this subject's still to run: continue with --resume"
                                                   if left else ""))
    if report:
        print(f"report: {out / 'report.md'}")
    return 1 if how == "stopped" else 0


def _live_view(args):
    """The session's live page (`--live`), started once for every trial, or None."""
    if args.live is None:
        if args.allow_remote:
            raise UserError("--allow-remote: needs --live")
        return None
    from ..live import LiveError, LiveView, parse_address

    try:
        view = LiveView(*parse_address(args.live), allow_remote=args.allow_remote)
    except LiveError as exc:
        raise UserError(str(exc)) from None
    print(f"live view: {view.url} (its Stop button is a convenience, not a safety function)", file=sys.stderr, flush=True)
    return view


def _report(args, config, out: Path, session) -> dict | None:
    """The simulated study's report over the robot's counted rows, with the session's head (and `--compare`)."""
    from ..study.figures import ReportFigures
    from ..study.report import write_report

    rows = session.rows()
    if not rows:
        return None
    extra = {"session": session.summary()}
    if args.compare:
        from ..study.compare import load_compare

        extra["compare"] = load_compare(config, Path(args.compare))
    figures = ReportFigures(config, out, beside=False)
    try:
        figures.draw(rows, examples=False)
        return write_report(config, rows, out, figures.write(), session.study.inputs.digest, **extra)
    finally:
        figures.close()
