"""Trials from config: behaviour spec -> compiled chart -> loop over a plant -> TrialResult.

`run_trials` is the one way trials run: simulated trials together in the lock-step engine
(control/lockstep.py), a narrow batch, a single trial and a UR trial in the scalar loop
(control/loop.py); `run_trial` is a batch of one.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from proactive_hri import statecharts
from proactive_hri.plant.errors import PlantConfigError
from proactive_hri.plant.factory import make_plant
from proactive_hri.plant.goals import GoalLayout
from proactive_hri.plant.partners import PartnerConfigError
from proactive_hri.plant.protocol import Pose
from proactive_hri.plant.tray import TrayWorld

from .config import ConfigError, TrialConfig, copy_located, load_trial_config
from .control.action_force import ActionForce
from .control.admittance import Admittance, AdmittanceGains
from .control.errors import ParameterError
from .control.filters import WrenchFilter, design_lowpass
from .control.force_levels import ForceLevels
from .control.interface import RobotInterface
from .control.lockstep import LockStep, batch_key
from .control.loop import Clock, ControlLoop, LoopEnd, Rates, uncollected
from .control.recorder import Recorder
from .control.safety import SafetySupervisor
from .control.vocabulary import ROBOT_VOCABULARY
from .intent import IntentModelError, make_recognizer
from .outcome import Outcome, judgement, summary_fields
from .partner_files import resolve_partner_files


def _goal_name(index: int | None) -> str | None:
    return None if index is None else f"g{index + 1}"


@dataclass
class TrialResult:
    """One trial's result. Goals are names (`g1`...; None: no goal) as every file a user writes them;
    `outcome` is the final state's name or the loop's end, with `outcome.class_` and `outcome.reason`
    by the chart's `outcomes:` (runtime/outcome.py). `summary()` is the JSON `proactive run --json`
    prints; `runtime.outcome.summary_fields(result)` its judged part alone (class, reason, who led,
    time per tag, switches, peak stretch). Times in `trace` and the events are on the loop's clock (the
    recording's `t`), from its start; the summary's, as `duration_s`, from the grasp (`grasp_s` on that clock)."""

    name: str
    behaviour: str
    seed: int
    robot_goal_index: int | None  # the robot's goal as the runtime counts it (g1 is 0)
    outcome: Outcome  # "nominal", "forced", "abort", ... or the loop's end ("timeout", "no-grasp"); .class_, .reason
    final_state: str | None  # dotted path of the final state, None if none was reached
    goal_reached_index: int | None  # goal site the tray ended on (g1 is 0)
    duration_s: float  # from grasp detection to the end
    end: LoopEnd
    recorder: Recorder | None
    trace: list = field(default_factory=list)  # (t, source, target) of every transition
    robot_events: list = field(default_factory=list)
    partner_events: list = field(default_factory=list)
    parameters: dict = field(default_factory=dict)
    config: TrialConfig | None = None
    layout: GoalLayout | None = None
    chart: statecharts.Chart | None = None  # the compiled behaviour: what its states and ends mean
    plant_report: dict = field(default_factory=dict)  # what the plant says of the trial (UR: sensor datagrams refused)

    @property
    def robot_goal(self) -> str | None:
        """The robot's goal, `g1`... (None: the trial gave it none)."""
        return _goal_name(self.robot_goal_index)

    @property
    def goal_reached(self) -> str | None:
        """The goal site the tray ended on, `g1`... (None: none)."""
        return _goal_name(self.goal_reached_index)

    @property
    def grasp_s(self) -> float:
        """When the partner grasped the tray (the trial's start), on the loop's clock (0 if never)."""
        return self.end.grasp_t or 0.0

    def summary(self) -> dict:
        """The JSON-ready outcome; every time in it in seconds from the grasp, as `duration_s`."""
        start = self.grasp_s
        return {
            "trial": self.name,
            "behaviour": self.behaviour,
            "seed": self.seed,
            "robot_goal": self.robot_goal,
            "outcome": str(self.outcome),
            "final_state": self.final_state,
            "goal_reached": self.goal_reached,
            "duration_s": round(self.duration_s, 4),
            "grasp_s": round(start, 4),
            "end": self.end.reason,
            "safety": self.end.safety_reason,
            "transitions": [[round(t - start, 4), a, b] for t, a, b in self.trace],
            **summary_fields(self),  # class and reason, who led, tagged time, switches, peak stretch (runtime/outcome.py)
            **({"plant": self.plant_report} if self.plant_report else {}),
        }


def _layout(config: TrialConfig) -> GoalLayout:
    goals = dict(config.goals)
    if "angles_deg" in goals:
        goals["angles_deg"] = tuple(goals["angles_deg"])
    try:
        return GoalLayout(**goals)
    except PlantConfigError as exc:
        raise ConfigError(str(exc), config.where("goals", exc.key), key=f"goals.{exc.key}") from None


# Compiled charts by what they are compiled from (the content of their files, the overrides but their
# numbers): a memo by content, never stale, shared by every run in the process (a verify search runs a
# trial per example; a study's worker a batch per task).
_COMPILED: dict = {}
_BINDS: dict = {}  # and which override keys each compiled shape binds per trial (`_binds`)


def _once(reads: dict | None, key: tuple, find):
    """`find()`, found once per run of trials for the same `key`: `reads` is the run's (None: no run, found now)."""
    if reads is None:
        return find()
    if key not in reads:
        reads[key] = find()
    return reads[key]


def _yaml_files(folder, reads: dict | None) -> tuple:
    """(name, content) of every YAML file in `folder`, sorted."""
    def read():
        return tuple(sorted((str(p), p.read_bytes()) for p in Path(folder).glob("*.yaml")
                            if p.is_file()))  # a FIFO beside a chart would block the read forever

    return _once(reads, ("yaml", str(folder)), read)


def compiled_behaviour(path: Path, overrides, search=(), reads: dict | None = None):
    """Load and compile a behaviour, once per process for the same files and the same overrides but
    their numbers: a numeric parameter is bound per trial (`Chart.bind`), so trials that draw
    F_abort share one compiled chart. Values the compiled chart cannot take (a broken constraint)
    are compiled for, which reports them as any compile does.

    The key holds the content of every YAML file beside the behaviour and along `search` (its
    `uses` and `include`s live there), so an edited spec is compiled afresh. `reads`: what a run of
    trials has read of those files already (`_once`).
    """
    path = Path(path)
    files = tuple(_yaml_files(folder, reads) for folder in (path.parent, *search))
    resolved = _once(reads, ("resolved", str(path)), lambda: str(path.resolve()))
    numbers = {k: v for k, v in overrides.items() if isinstance(v, (int, float)) and not isinstance(v, bool)}
    rest = {k: v for k, v in overrides.items() if k not in numbers}
    shape = (resolved, hash(files), json.dumps(rest, sort_keys=True, default=repr), tuple(sorted(numbers)))
    keys = _BINDS.get(shape)  # override key -> the (chart, parameter) it binds, None: it is compiled in
    if keys is not None:
        fixed = tuple(sorted((k, numbers[k]) for k, b in keys.items() if b is None))
        template = _COMPILED.get((shape, fixed))
        if template is not None:
            at = overrides.at if hasattr(overrides, "at") else (lambda k: None)
            bound = template[1].bind({keys[k]: v for k, v in numbers.items() if keys[k] is not None},
                                     {keys[k]: at(k) for k in numbers if keys[k] is not None})
            if bound is not None:
                return bound.spec, bound
    spec = statecharts.load(path, overrides=overrides, search=search)
    chart = statecharts.compile(spec, ROBOT_VOCABULARY)
    if keys is None:
        keys = _BINDS[shape] = {k: _binds(spec, chart, k) for k in numbers}
    fixed = tuple(sorted((k, numbers[k]) for k, b in keys.items() if b is None))
    _COMPILED.setdefault((shape, fixed), (spec, chart))
    for cache in (_COMPILED, _BINDS):
        if len(cache) > 64:
            cache.pop(next(iter(cache)))
    return spec, chart


def _binds(spec, chart, key: str):
    """The (declaring chart, parameter) an override key sets, if the chart binds it per trial."""
    parts = key.split(".")
    if parts[0] in spec.params:  # bare: the trial's own chart's parameter (an entry of a table is compiled in)
        found = (spec.params[parts[0]].origin, parts[0]) if len(parts) == 1 else None
    else:
        found = tuple(parts) if len(parts) == 2 else None
    return found if found in chart.values else None


def trial_behaviour(config: TrialConfig, reads: dict | None = None):
    """(spec, chart, goal layout, robot goal index) of a trial: its chart compiled with the trial's
    bindings (`reads`: as `compiled_behaviour`'s)."""
    layout = _layout(config)
    overrides = copy_located(config.overrides)
    robot_goal = None
    if config.robot_goal is not None:
        if "robot_goal" in config.overrides:
            raise ConfigError("overrides.robot_goal: the trial's robot_goal already binds it; keep one of the two",
                              config.where("overrides", "robot_goal"), key="overrides.robot_goal")
        robot_goal = layout.index(config.robot_goal)  # checked against the layout by trial_config_from
        overrides["robot_goal"] = robot_goal
    spec, chart = compiled_behaviour(config.behaviour_path, overrides, config.search, reads)
    n_goals = len(layout.positions)
    if chart.max_goal is not None and chart.max_goal >= n_goals:
        where = chart.goal_literals[chart.max_goal]
        for key in config.overrides:  # a goal the trial bound: point at the trial's line, not the chart's
            name = str(key).rsplit(".", 1)[-1]
            if name in spec.params and spec.params[name].where == where:
                where = config.where("overrides", key)
        raise ConfigError(f"goal g{chart.max_goal + 1} is not a goal of this trial's layout (it has g1 to g{n_goals})",
                          where, key="goals")
    return spec, chart, layout, robot_goal


def _check_level_odds(spec, levels: ForceLevels) -> None:
    """Every table `sample_force` draws from names only the chart's levels (else the first draw raises, mid-trial),
    blamed on the line that set it: an override of the odds or of `levels`, else the chart's declaration."""
    charts, seen = [spec], set()
    while charts:
        chart = charts.pop()
        charts += [inc.spec for inc in chart.includes()]
        states = list(chart.states.values())
        while states:
            state = states.pop()
            states += state.states.values()
            for call in (*state.enter, *state.during, *state.exit):
                name = call.args[0].text if call.name == "sample_force" and call.args else None
                param = chart.params.get(name)
                if param is None or not isinstance(param.value, dict) or id(param) in seen:
                    continue
                seen.add(id(param))
                try:
                    levels.check_odds(param.value)
                except ValueError as exc:
                    levels_param = spec.params.get("levels")
                    where = param.override_where or (levels_param and levels_param.override_where) or param.where
                    raise ConfigError(f"parameter {name}: {exc}", where, key=name) from None


def build(config: TrialConfig, reads: dict | None = None):
    """Everything a trial needs, checked, before anything moves (`reads`: as `compiled_behaviour`'s)."""
    spec, chart, layout, robot_goal = trial_behaviour(config, reads)
    p = spec.parameters

    def checked(make, *names):
        """Build a runtime part from parameters; a bad value is an error at its YAML line."""
        try:
            return make()
        except KeyError as exc:
            raise ConfigError(
                f"behaviour {spec.name!r} lacks parameter {exc.args[0]!r}",
                config.where("behaviour"), hint="inherit behaviours/common.yaml with `uses: common`",
            ) from None
        except (TypeError, ValueError) as exc:
            # a ParameterError names the parameters it is about, the one the trial overrode first; else the first named
            blamed = exc.parameters if isinstance(exc, ParameterError) else names[:1]
            name = next((n for n in blamed if n in config.overrides), blamed[0])
            if name in config.overrides:
                where = config.where("overrides", name)
            else:
                where = spec.params[name].where if name in spec.params else config.where("behaviour")
            raise ConfigError(f"parameter {name}: {exc}", where, key=name) from None

    rates = checked(lambda: Rates(float(p["control_rate"]), float(p["intent_rate"]), float(p["hlc_rate"])),
                    "control_rate", "intent_rate", "hlc_rate")
    dt = rates.dt
    gains = checked(lambda: AdmittanceGains.from_parameters(p), "M", "B", "v_max", "a_max")
    force = checked(lambda: ActionForce(float(p["T_transient"]), float(p["F_min"]), float(p["F_max"]), dt),
                    "T_transient", "F_min", "F_max")
    levels = checked(lambda: ForceLevels(list(p["levels"]), force.F_min, force.F_max, float(p["level_sigma"])),
                     "levels", "level_sigma")
    _check_level_odds(spec, levels)
    safety = checked(lambda: SafetySupervisor(float(p["abort_stop_time"]), float(p["sensor_timeout"])),
                     "abort_stop_time", "sensor_timeout")

    seeds = np.random.SeedSequence(config.seed).spawn(2)
    plant_rng, robot_rng = (np.random.default_rng(s) for s in seeds)
    resolve_partner_files(config)  # a human partner's population file (runtime/partner_files.py)
    try:
        plant = make_plant(config.plant, layout, config.partner, plant_rng)
    except PlantConfigError as exc:
        section = "partner" if isinstance(exc, PartnerConfigError) else "plant"
        keys = exc.key.split(".") if exc.key else []
        raise ConfigError(str(exc), config.where(section, *keys), key=".".join([section, *keys])) from None

    clock = Clock()
    interface = RobotInterface(force, levels, layout, 1.0 / rates.hlc, robot_rng, clock)
    sensor_rate = getattr(plant, "sensor_rate", None)
    if not sensor_rate:
        raise ConfigError(f"plant {config.plant.get('kind', 'sim')!r} does not declare its force sensor rate",
                          config.where("plant"), key="plant")
    if (config.plant.get("tray") or {}).get("sensor_rate") and not float(p["filter_cutoff"]) < sensor_rate / 2:
        # the plant's sensor is the odd value here, not the chart's cutoff: say so where the trial sets it
        raise ConfigError(f"plant.tray.sensor_rate: {sensor_rate!r} Hz cannot carry the force filter's "
                          f"{p['filter_cutoff']!r} Hz cutoff (filter_cutoff): a sensor rate must be more than twice it "
                          "(Nyquist)", config.where("plant", "tray", "sensor_rate"), key="plant.tray.sensor_rate")
    sos = checked(lambda: design_lowpass(float(p["filter_cutoff"]), sensor_rate, _whole(p["filter_order"])),
                  "filter_cutoff", "filter_order")
    try:
        recognizer = make_recognizer(p, layout)  # the shipped LDA model (runtime/intent/models/default.json)
    except IntentModelError as exc:
        if exc.where is not None:  # a problem of the model file itself
            raise
        raise ConfigError(exc.message, config.where("goals"), key="goals") from None  # a layout the model does not fit
    loop = ControlLoop(
        plant, chart, rates, Admittance(gains, dt), interface, WrenchFilter(sos), WrenchFilter(sos),
        recognizer, safety, float(p["idle_force"]), float(p["grasp_force"]), Recorder(), clock,
    )
    return spec, layout, robot_goal, plant, loop


BATCH = 1024  # trials running at once in a lock-step batch at most: as they end, the group's next trials take their lanes
NARROWEST = 48  # fewer trials than this run the scalar loop, one by one: the engine's fixed cost per period is more than they save


def run_trial(config: TrialConfig | str | Path, record: bool = True, record_every: int = 1,
              observer=None) -> TrialResult:
    """Run one trial (a batch of one). `record_every`: keep one control period in that many
    (studies record at the HLC rate, 1 in 10: states change only on HLC ticks, so dwell times
    stay exact). `observer`: the loop's (ControlLoop.observer), e.g. a live view's publisher."""
    (result,) = run_trials([config], record, record_every, observer=observer)
    if isinstance(result, BaseException):
        raise result
    return result


def run_trials(configs: list, record: bool = True, record_every: int = 1, batch: int = BATCH,
               narrowest: int = NARROWEST, on_result=None, observer=None,
               columns: tuple | None = None) -> list[TrialResult | Exception]:
    """Run trials together: simulated trials that share their rates, goals and filter order
    advance in lock-step, `batch` running at once, the next taking a lane as one ends
    (runtime/control/lockstep.py); a group of fewer than `narrowest` (a group of one at least), and a trial on another plant (the UR), runs the scalar
    loop (ControlLoop), trial by trial. A trial's result does not depend on which trials share its
    batch, nor on which loop ran it. One entry per config, in order: its result, or the exception
    it raised (the others still run); `on_result(i, entry)` hears of each as soon as it is known.
    With an `observer` (ControlLoop.observer, called every `observer.every` periods with the period's
    row, recorded or not) every trial runs the scalar loop. `columns`: the recorder columns a reader
    of the results needs (None: all); the lock-step engine fills only those, the others are NaN in its
    rows, and it recognises no intent for rows alone when `intent` is not one of them."""
    if batch < 1:
        raise ValueError(f"batch must be >= 1, got {batch}")
    with uncollected():  # a collection would walk the pooled machine engines and the results again and again
        return _run_trials(configs, record, record_every, batch, narrowest, on_result, observer, columns)


def _run_trials(configs, record, record_every, batch, narrowest, on_result, observer=None, columns=None) -> list:
    results: list = [None] * len(configs)

    def known(i: int, entry) -> None:
        results[i] = entry
        if on_result is not None:
            on_result(i, entry)

    built = {}
    groups: dict = {}
    reads: dict = {}  # the behaviours' files, read once for all the trials built here
    for i, config in enumerate(configs):
        try:
            if not isinstance(config, TrialConfig):
                config = load_trial_config(config)
            spec, layout, robot_goal, plant, loop = build(config, reads)
        except Exception as exc:  # noqa: BLE001 - reported per trial
            known(i, exc)
            continue
        loop.recorder = Recorder(record_every) if record else None
        loop.observer, loop.observe_every = observer, getattr(observer, "every", 1)
        built[i] = (config, spec, layout, robot_goal, plant, loop)
        key = batch_key(loop) if isinstance(plant, TrayWorld) and observer is None else ("alone", i)
        groups.setdefault(key, []).append(i)
    for members in groups.values():
        if min(batch, len(members)) < max(narrowest, 2):  # too narrow for the engine
            for i in members:
                known(i, _run_alone(*built[i]))
            continue

        def ended(lane: int, end, last, members=members) -> None:
            i = members[lane]
            known(i, end if isinstance(end, BaseException) else _result(*built[i], end, last))

        LockStep([built[i][-1] for i in members], batch, columns).run([built[i][0].duration for i in members], on_end=ended)
    return results


def _run_alone(config, spec, layout, robot_goal, plant, loop):
    try:
        plant.reset(Pose())
        end = loop.run(config.duration)
        last = plant.read().pose
    except Exception as exc:  # noqa: BLE001 - reported per trial
        return exc
    finally:
        plant.close()
    return _result(config, spec, layout, robot_goal, plant, loop, end, last)


def _result(config, spec, layout, robot_goal, plant, loop, end: LoopEnd, last_pose) -> TrialResult:
    machine = loop.machine
    final = machine.final if machine is not None and machine.done else None
    if end.reason in ("final", "abort") and final is not None:
        outcome = final.rsplit(".", 1)[-1]
    else:
        outcome = end.reason
    result = TrialResult(
        name=config.name,
        behaviour=spec.name,
        seed=config.seed,
        robot_goal_index=robot_goal,
        outcome=outcome,  # judged below, once the result is whole
        final_state=final,
        goal_reached_index=layout.at_goal(last_pose[0], last_pose[1]),
        duration_s=end.t - (end.grasp_t or 0.0),
        end=end,
        recorder=loop.recorder,
        trace=list(machine.trace) if machine is not None else [],
        robot_events=list(loop.interface.events),
        partner_events=list(getattr(getattr(plant, "partner", None), "events", []) or []),
        parameters=dict(spec.parameters),
        config=config,
        layout=layout,
        chart=loop.chart,
        plant_report=plant.report() if hasattr(plant, "report") else {},
    )
    if machine is not None:
        machine.release()  # its engine instance serves the next trial of the same chart shape
    result.outcome = Outcome(outcome, *judgement(result))
    return result


def _whole(value):
    """A whole number as an int (a chart's `2` may arrive as 2.0); anything else as it is, for the
    check that refuses it (int() made a filter_order of 2.5 a 2 without a word)."""
    return int(value) if isinstance(value, (int, float)) and not isinstance(value, bool) and float(value).is_integer() else value
