"""The open-loop replay: the trial's own runtime -- the filters, the recogniser, the compiled chart,
the action force, the safety supervisor, the loop -- built by `trial.build` as for a run, then run
by `ControlLoop` over the recording played back as its plant, period by period.

With the recorded chart and parameters the replay must decide exactly as the trial did: the same
states at every period, the same transitions at the same periods, the same F_ref and F_act bit for
bit. With another chart or overrides, the first period whose state differs is the divergence;
from there on the replay is counterfactual (the recorded person's forces, held fixed, answer a
robot that decided otherwise).
"""

from __future__ import annotations

import hashlib
import json
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from proactive_hri.plant.tray import TrayParams
from proactive_hri.config.source import SourceError

from ..config import TrialConfig
from ..control.loop import LoopEnd
from ..control.recorder import Recorder, goal_name
from ..intent.factory import DEFAULT_MODEL
from ..trial import TrialResult, _result, build  # _result: the one way a loop's end becomes a TrialResult
from .divergence import Divergence, first_difference, first_divergence, periods_of
from .inputs import unsupplied
from .playback import Playback
from .recorded import Recorded, ReplayError, check_periods
from .rebuild import replay_config

RECORDING_ENDED = "recording ended"  # the loop's end when the recording ran out before the chart ended the trial
LIMIT = ("open-loop replay holds the person's forces fixed: after the first divergence the recorded person would "
         "have reacted differently, so everything after it is counterfactual")


@dataclass
class Replay:
    recorded: Recorded
    result: TrialResult  # the replay's own trial: `summary()` is what `proactive run --json` prints
    states: list[str]  # the replay's active state per period
    divergence: Divergence | None
    transitions_equal: bool  # the same transitions at the same periods
    signals: dict = field(default_factory=dict)  # name -> first period it differs from the recording (None: equal)
    asked: dict = field(default_factory=dict)  # the chart and overrides the replay was asked for
    notes: list = field(default_factory=list)  # what the user should know (a changed intent model, ...)
    again: tuple = ()  # (behaviour, overrides, config) as asked: what a resimulation builds the runtime from again

    @property
    def faithful(self) -> bool:
        """Decided as recorded: every period's state and every transition, at the same periods."""
        return self.divergence is None and self.transitions_equal

    def summary(self) -> dict:
        """`proactive run --json`'s fields for the replay's trial, plus what the replay found."""
        out = self.result.summary()
        start = self.result.grasp_s
        recorded = self.recorded.summary
        out["replay"] = {
            "recording": str(self.recorded.path),
            "behaviour": self.asked.get("behaviour"),
            "overrides": self.asked.get("overrides", {}),
            "periods": len(self.recorded),
            "faithful": self.faithful,
            "divergence": None if self.divergence is None else self.divergence.to_dict(start),
            "counterfactual_from_s": None if self.divergence is None else round(self.divergence.t - start, 4),
            "first_difference": {name: None if k is None else {"period": k, "t_s": round(k * self._dt - start, 4)}
                                 for name, k in self.signals.items()},
            "recorded": None if recorded is None else {
                key: recorded.get(key) for key in ("outcome", "class", "final_state", "goal_reached", "duration_s",
                                                   "transitions")},
            "commanded": self.commanded(),
            "limit": LIMIT,
            "notes": self.notes,
        }
        return out

    def commanded(self, every: int | None = None) -> list[list[float]]:
        """[t in s from the grasp, F_ref x, y, F_act x, y in N] of the replay, at each HLC tick (every
        `every` periods), from the grasp on: the forces the chart would have commanded."""
        rec = self.result.recorder
        every = every or round(float(self.result.parameters.get("control_rate", 500.0))
                               / float(self.result.parameters.get("hlc_rate", 50.0)))
        start = self.result.grasp_s
        cols = [rec.column(c) for c in ("t", "Fref_x", "Fref_y", "Fact_x", "Fact_y")]
        return [[round(cols[0][k] - start, 4), *(round(float(c[k]), 4) for c in cols[1:])]
                for k in range(0, len(cols[0]), every) if cols[0][k] >= start - 1e-9]

    @property
    def _dt(self) -> float:
        return 1.0 / float(self.result.parameters.get("control_rate", 500.0))


def sensor_rate(recorded: Recorded) -> float:
    """The rate the trial's filter was designed for: recorded, or read from the readings' stamps
    (their median spacing, to a whole Hz) for a recording that does not say."""
    said = recorded.config.get("sensor_rate_hz")
    if said:
        try:
            return float(said)
        except ValueError:
            pass
    try:  # an older recording: its plant config says, if its hardware file still loads
        from ..recording.metadata import plant_sensor_rate  # an older recording's fallback only

        rate = plant_sensor_rate(json.loads(recorded.config.get("plant") or "null"))
    except ValueError:
        rate = None
    if rate is not None:
        return rate
    stamps = np.unique(recorded.force_t)
    steps = np.diff(stamps)
    steps = steps[steps > 0]
    if not len(steps):
        raise ReplayError(f"{recorded.path}: its wrench readings carry one time stamp only: no sensor rate to read")
    return float(round(1.0 / float(np.median(steps))))


def _parameters_note(recorded: Recorded, spec, behaviour, overrides) -> str | None:
    """A line if the recorded chart, rebuilt, resolves other parameters than the trial recorded."""
    if behaviour is not None or overrides or not recorded.config.get("parameters"):
        return None
    try:
        ran = json.loads(recorded.config["parameters"])
    except ValueError:
        return None
    now = json.loads(json.dumps(spec.parameters, sort_keys=True, default=str))
    differ = sorted(k for k in set(ran) | set(now) if ran.get(k) != now.get(k))
    if differ:
        return f"the recorded chart, rebuilt, resolves {', '.join(differ[:3])} otherwise than the trial recorded"
    return None


def _model_note(recorded: Recorded) -> str | None:
    """A line if the intent model the trial ran with is not the one installed now."""
    try:
        model = json.loads(recorded.config.get("intent_model") or "null")
    except ValueError:
        return None
    if not model or not model.get("sha256"):
        return None

    try:
        now = hashlib.sha256(Path(DEFAULT_MODEL).read_bytes()).hexdigest()
    except OSError:
        return None
    if now != model["sha256"]:
        return "the intent model installed now is not the one the trial ran with (its sha256 differs)"
    return None


def _decisions(fref, states) -> list:
    """Per period, what a robot did that any chart can be compared on: F_ref, and whether it had ended."""
    if fref is None:
        return list(states)
    return [(tuple(f), s is None) for f, s in zip(np.asarray(fref).tolist(), states)]


def _compare(recorded: Recorded, loop, result, states, idle_force: float, layout):
    """(the first divergence, whether the transitions are the recorded ones at the same periods, and
    the first period each recorded signal differs) of a replay against its recording."""
    recorder, rate = loop.recorder, loop.rates.control
    # A chart of the recorded shape is compared state by state; another chart, whose states are
    # named otherwise, by what the robot did: F_ref, and where the trial ended.
    shaped = all(s in loop.chart.by_path or s == "waiting for grasp" for s in set(recorded.states) if s)
    mine_fref = np.stack([recorder.column("Fref_x"), recorder.column("Fref_y")], axis=1)
    decided = None if shaped else (_decisions(recorded.recorded.get("Fref"), recorded.states),
                                   _decisions(mine_fref, states))
    divergence = first_divergence(recorded.states, states, recorder.rows, loop.rates.dt, idle_force, layout, decided)
    transitions_equal = periods_of(recorded.transitions, rate) == periods_of(result.trace, rate)
    signals = {}
    for name, cols in (("Fref", ("Fref_x", "Fref_y")), ("Fact", ("Fact_x", "Fact_y")),
                       ("Fstr", ("Fstr_x", "Fstr_y", "Fstr_tz"))):
        if name in recorded.recorded:
            signals[name] = first_difference(recorded.recorded[name],
                                             np.stack([recorder.column(c) for c in cols], axis=1))
    if "intent" in recorded.recorded:
        mine = [goal_name(int(i)) for i in recorder.column("intent")]
        theirs = recorded.recorded["intent"]
        n = min(len(mine), len(theirs))
        k = next((i for i in range(n) if mine[i] != theirs[i]), None)
        signals["intent"] = k if k is not None else (None if len(mine) == len(theirs) else n)
    return divergence, transitions_equal, signals


def config_rate(config: TrialConfig) -> float:
    """A simulated trial's sensor rate, from its config (what its recording would say)."""

    return float(TrayParams(**dict((config.plant or {}).get("tray") or {})).sensor_rate)


def prepare(recorded: Recorded | None, behaviour, overrides, config: TrialConfig | None, rate: float):
    """(the config the outcome is judged by, and `build`'s parts) of a replay: the chart compiled with
    its overrides, every error one line (an override's names its flag)."""
    try:
        with tempfile.TemporaryDirectory(prefix="proactive-replay-") as scratch:
            build_config, judged = replay_config(recorded, Path(scratch), behaviour, overrides, rate, config)
            parts = build(build_config)  # compiled here, while the recorded charts exist
    except SourceError as exc:
        if exc.where is not None and exc.where.file.startswith("--overrides"):
            raise ReplayError(f"{exc.where.file}: {exc.message}" + (f" ({exc.hint})" if exc.hint else "")) from None
        raise
    parts[3].close()  # the plant it made: the playback stands in for it
    return judged, parts


def run_replay(recorded: Recorded, behaviour: str | None = None, overrides=None,
               config: TrialConfig | None = None) -> Replay:
    """Replay `recorded` through its own chart (default) or `behaviour`, with `overrides` on top of
    the trial's. `config`: the trial's config when the caller has it (a study's trials)."""
    rate = sensor_rate(recorded)
    judged, (spec, layout, robot_goal, plant, loop) = prepare(recorded, behaviour, overrides, config, rate)
    lacking = unsupplied(spec, recorded.missing())
    if lacking:
        raise ReplayError(f"{recorded.path}: {lacking}")
    check_periods(recorded, loop.rates.control)
    playback = Playback(recorded, rate)
    loop.plant = playback
    loop.recorder = Recorder()
    dt = loop.rates.dt
    end = loop.run(len(recorded) * dt)
    summary = recorded.summary or {}
    if end.reason in ("timeout", "no-grasp") and not (summary.get("end") == end.reason):
        end = LoopEnd(RECORDING_ENDED if end.reason == "timeout" else end.reason, end.t, end.steps, end.grasp_t,
                      end.safety_reason, end.peak_stretch)
    result = _result(judged, spec, layout, robot_goal, playback, loop, end, playback.read().pose)
    states = loop.recorder.state_names()
    divergence, transitions_equal, signals = None, True, {}
    if recorded.states is not None:
        divergence, transitions_equal, signals = _compare(recorded, loop, result, states,
                                                          float(spec.parameters["idle_force"]), layout)
    asked = {"behaviour": behaviour, "overrides": {str(k): v for k, v in (overrides or {}).items()}}
    notes = [n for n in (_model_note(recorded), _parameters_note(recorded, spec, behaviour, overrides)) if n]
    if not recorded.config.get("sensor_rate_hz") and not recorded.external:
        notes.append(f"the recording does not say its sensor rate: the filter designed for {rate:g} Hz, "
                     "read from its plant config or its readings' stamps")
    return Replay(recorded, result, states, divergence, transitions_equal, signals, asked, notes,
                  (behaviour, overrides, config))
