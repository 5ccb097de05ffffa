"""What a property may read of a trial: the signals, declared with types and units, and `Trace`.

A trial is read one recorded control period (500 Hz) at a time. Per-period signals (`t`,
`stretch`, `F_act`, the active state, ...) change from row to row; per-trial values (the
scenario's goals, the chart's parameters, the subject's parameters, the outcome) are the same on
every row. Names are declared as a `statecharts.vocabulary.Vocabulary`, so properties compile
with the chart compiler: unknown names and wrong types are located errors.

Chart parameters appear under their own names (`F_abort`); a table of numbers is flattened
(`v_max: {x: ...}` -> `v_max_x`). Subject parameters carry a `human_` prefix (`human_swap_prob`;
0 when the partner is no human).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from proactive_hri.plant.humans.params import DECLARED
from proactive_hri.statecharts.expressions import type_of_value
from proactive_hri.statecharts.vocabulary import Arg, FunctionDecl, InputDecl, Vocabulary

WAITING = "waiting for grasp"  # the recorder's state before the chart starts

ROW_SIGNALS = (
    InputDecl("t", "number", "s", "The loop's clock (0 at the first beep)."),
    InputDecl("since_grasp", "number", "s", "Time since the grasp started the trial (negative before it)."),
    InputDecl("x", "number", "m", "Tray centre, task frame."),
    InputDecl("y", "number", "m", "Tray centre, task frame."),
    InputDecl("yaw", "number", "rad", "Tray orientation."),
    InputDecl("vx", "number", "m/s", "Tray velocity."),
    InputDecl("vy", "number", "m/s", "Tray velocity."),
    InputDecl("speed", "number", "m/s", "Tray speed |(vx, vy)|."),
    InputDecl("yaw_rate", "number", "rad/s", "Tray angular velocity."),
    InputDecl("cmd_vx", "number", "m/s", "Commanded grip twist."),
    InputDecl("cmd_vy", "number", "m/s", "Commanded grip twist."),
    InputDecl("cmd_wz", "number", "rad/s", "Commanded grip twist."),
    InputDecl("cmd_ax", "number", "m/s^2", "Change of cmd_vx over the control period."),
    InputDecl("cmd_ay", "number", "m/s^2", "Change of cmd_vy over the control period."),
    InputDecl("cmd_awz", "number", "rad/s^2", "Change of cmd_wz over the control period."),
    InputDecl("stretch", "number", "N", "|F_str|, the planar stretch force F_H - F_R."),
    InputDecl("F_H", "number", "N", "|F_H|, the filtered human force."),
    InputDecl("F_R", "number", "N", "|F_R|, the filtered robot-side force."),
    InputDecl("F_ref", "number", "N", "|F_ref|, the action force's reference."),
    InputDecl("F_act", "number", "N", "|F_act|, the action force applied."),
    InputDecl("intent", "goal", doc="The goal the recogniser reads from the human, none when idle."),
    InputDecl("partner_heading", "goal", doc="Where the partner is heading (after leads, help and swaps)."),
    InputDecl("tick", "bool", doc="The high-level controller ticked on this period (states change only then)."),
    InputDecl("final", "bool", doc="The active state is a final state of the chart."),
)

# The recorder columns each per-period signal is made from (Trace.arrays); every trace reads `t` and `state`.
ROW_COLUMNS = {
    "t": (), "since_grasp": (), "x": ("x",), "y": ("y",), "yaw": ("yaw",), "vx": ("vx",), "vy": ("vy",),
    "speed": ("vx", "vy"), "yaw_rate": ("wz",), "cmd_vx": ("cmd_vx",), "cmd_vy": ("cmd_vy",), "cmd_wz": ("cmd_wz",),
    "cmd_ax": ("cmd_vx",), "cmd_ay": ("cmd_vy",), "cmd_awz": ("cmd_wz",), "stretch": ("Fstr_x", "Fstr_y"),
    "F_H": ("FH_x", "FH_y"), "F_R": ("FR_x", "FR_y"), "F_ref": ("Fref_x", "Fref_y"), "F_act": ("Fact_x", "Fact_y"),
    "intent": ("intent",), "partner_heading": (), "tick": (), "final": (),
}
TRACE_COLUMNS = ("t", "state")


def columns_read(names) -> tuple:
    """The recorder columns that the signals `names` are made from, with those every trace reads."""
    return tuple(dict.fromkeys((*TRACE_COLUMNS, *(c for n in names for c in ROW_COLUMNS.get(n, ())))))


TRIAL_SIGNALS = (
    InputDecl("robot_goal", "goal", doc="The robot's goal (none for a follower)."),
    InputDecl("partner_goal", "goal", doc="The partner's assigned goal (none: no goal, or no human)."),
    InputDecl("goal_reached", "goal", doc="The goal site the tray ended on, none if none."),
    InputDecl("abort", "bool", doc="The trial aborted."),
    InputDecl("swapped", "bool", doc="The human swapped goals by mistake."),
    InputDecl("indecisive", "bool", doc="The human was indecisive this trial."),
    InputDecl("partner_errs", "bool", doc="The human may err: its swap or indecision probability is above 0."),
    InputDecl("grasp_t", "number", "s", "When the grasp started the trial (0 if it never did)."),
    InputDecl("end_t", "number", "s", "When the trial ended, on the loop's clock."),
    InputDecl("duration", "number", "s", "From the grasp to the end."),
    InputDecl("time_limit", "number", "s", "The trial's limit (limits.duration)."),
    InputDecl("peak_stretch", "number", "N", "The largest |F_str| after the grasp."),
    InputDecl("seed", "number", doc="The trial's seed."),
)
_GOAL_VALUES = {d.name for d in TRIAL_SIGNALS if d.type == "goal"}  # held as indices, -1 for none

# Per-trial values a `where:` may read: the scenario, not what the trial came to.
SCENARIO_NAMES = {"robot_goal", "partner_goal", "partner_errs", "time_limit", "seed"}

FUNCTIONS = (
    FunctionDecl("in_state", (Arg("state", "text"),), "bool",
                 "The active state is this one or inside it: in_state('negotiate.disagreement')."),
    FunctionDecl("was_in", (Arg("state", "text"),), "bool", "in_state on the previous period."),
    FunctionDecl("entered", (Arg("state", "text"),), "bool", "The state became active on this period."),
    FunctionDecl("happened", (Arg("event", "text"),), "bool",
                 "The partner logged this event by now: happened('goal_swap'), happened('indecisive')."),
    FunctionDecl("partner_is", (Arg("kind", "text"),), "bool",
                 "The partner's commitment: 'hard', 'soft', 'none' (a goal-less human); 'nobody': no human."),
    FunctionDecl("outcome_is", (Arg("outcome", "text"),), "bool",
                 "The trial's outcome: a final state's name, or 'timeout', 'goal site', 'no-grasp'."),
)
PARTNER_KINDS = ("hard", "soft", "none", "nobody")
PARTNER_EVENTS = ("start_signal", "grasp", "lead", "follow", "help", "escalate", "escalate_stop", "goal_swap",
                  "indecisive", "decide_lead", "decide_follow", "decide_help", "decide_give_up")
OTHER_OUTCOMES = ("timeout", "goal site", "no-grasp", "abort")
SCENARIO_FUNCTIONS = {"partner_is"}


@dataclass
class ChartShape:
    """A chart's states as dotted paths, and which are final."""

    name: str
    states: set[str] = field(default_factory=set)
    finals: set[str] = field(default_factory=set)


def chart_shape(spec) -> ChartShape:
    shape = ChartShape(spec.name)

    def walk(states: dict, prefix: str) -> None:
        for name, state in states.items():
            path = f"{prefix}{name}"
            shape.states.add(path)
            if state.final:
                shape.finals.add(path)
            walk(state.children, path + ".")

    walk(spec.states, "")
    return shape


def chart_values(parameters: dict) -> dict:
    """A chart's parameters as signals: numbers, booleans and goals by name, tables flattened."""
    out = {}
    for name, value in parameters.items():
        if isinstance(value, dict):
            for key, item in value.items():
                if type_of_value(item) in ("number", "bool") and str(key).isidentifier():
                    out[f"{name}_{key}"] = item
        elif type_of_value(value) in ("number", "bool"):
            out[name] = value
    return out


def vocabulary_for(parameters: dict) -> Vocabulary:
    """The signals of a chart's trials: the fixed ones, its parameters, the subject's."""
    taken = {d.name for d in ROW_SIGNALS + TRIAL_SIGNALS}
    chart = [InputDecl(n, type_of_value(v), doc="chart parameter") for n, v in chart_values(parameters).items()
             if n not in taken]
    human = [InputDecl(f"human_{n}", "number", d.unit, d.doc) for n, d in DECLARED.items()]
    return Vocabulary.of(*ROW_SIGNALS, *TRIAL_SIGNALS, *chart, *human, *FUNCTIONS)


def _goal(value) -> int | None:
    return None if value is None or value < 0 else int(value)


def _norm(rec, a: str, b: str) -> np.ndarray:
    return np.hypot(rec.column(a), rec.column(b))


class _Lazy(Mapping):
    """name -> array, each made by its maker when first read."""

    def __init__(self, makers: dict):
        self._makers, self._made = makers, {}

    def __getitem__(self, name):
        made = self._made.get(name)
        if made is None:
            made = self._made[name] = self._makers[name]()
        return made

    def __contains__(self, name) -> bool:
        return name in self._makers

    def __iter__(self):
        return iter(self._makers)

    def __len__(self) -> int:
        return len(self._makers)


class Trace:
    """One trial as signals: numpy arrays per recorded period and per-trial values, with typed accessors.

    `trace.stretch`, `trace.F_act`, `trace.t` ... are arrays; `trace.in_state('abort')` a boolean
    array; `trace.value('F_abort')` a per-trial value; `trace.result` the `TrialResult`.
    """

    def __init__(self, result, shape: ChartShape, human: dict | None = None):
        rec = result.recorder
        if rec is None or len(rec) == 0:
            raise ValueError("a trace needs a recorded trial (run_trial(config, record=True))")
        self.result, self.shape = result, shape
        p = result.parameters
        rate = float(p["control_rate"])
        hlc_every = round(rate / float(p["hlc_rate"]))
        t = rec.column("t")
        end = result.end
        grasp = end.grasp_t if end.grasp_t is not None else 0.0
        self.state_names = list(rec.states)
        self.state_ids = rec.column("state").astype(int)
        final_ids = [i for i, s in enumerate(self.state_names) if s in shape.finals]

        def accel(c: str):
            return lambda: np.diff(np.concatenate([[0.0], rec.column(c)])) * rate

        def norm(a: str, b: str):
            return lambda: _norm(rec, a, b)

        def column(c: str):
            return lambda: rec.column(c)

        # Made when first read: an estimate's checks read a few of them, of every trial.
        self.arrays = _Lazy({
            "t": lambda: t, "since_grasp": lambda: t - grasp, "x": column("x"), "y": column("y"),
            "yaw": column("yaw"), "vx": column("vx"), "vy": column("vy"), "speed": norm("vx", "vy"),
            "yaw_rate": column("wz"), "cmd_vx": column("cmd_vx"), "cmd_vy": column("cmd_vy"),
            "cmd_wz": column("cmd_wz"), "cmd_ax": accel("cmd_vx"), "cmd_ay": accel("cmd_vy"),
            "cmd_awz": accel("cmd_wz"), "stretch": norm("Fstr_x", "Fstr_y"), "F_H": norm("FH_x", "FH_y"),
            "F_R": norm("FR_x", "FR_y"), "F_ref": norm("Fref_x", "Fref_y"), "F_act": norm("Fact_x", "Fact_y"),
            "intent": column("intent"), "partner_heading": lambda: self._heading(result, t),
            "tick": lambda: np.rint(t * rate).astype(int) % hlc_every == 0,
            "final": lambda: np.isin(self.state_ids, final_ids),
        })
        config = result.config
        partner = dict(config.partner or {}) if config is not None else {}
        names = [f"g{i + 1}" for i in range(len(result.layout.positions))]
        events = [(et, name) for et, name, _ in result.partner_events]
        self.first_event = {}
        for et, name in events:
            self.first_event.setdefault(name, et)
        human = dict(human or {})
        self.partner_kind = ("nobody" if partner.get("kind") != "human" else partner.get("commitment", "none"))
        errs = human.get("swap_prob", 0.0) > 0 or human.get("indecision_prob", 0.0) > 0
        goal = partner.get("goal") if partner.get("kind") == "human" and partner.get("commitment") != "none" else None
        self.values: dict = {
            **chart_values(p),
            "robot_goal": result.robot_goal_index, "partner_goal": names.index(goal) if goal in names else None,
            "goal_reached": result.goal_reached_index, "abort": result.outcome == "abort" or end.reason == "abort",
            "swapped": "goal_swap" in self.first_event, "indecisive": "indecisive" in self.first_event,
            "partner_errs": bool(errs), "grasp_t": grasp, "end_t": end.t, "duration": result.duration_s,
            "time_limit": config.duration if config is not None else math.inf,
            "peak_stretch": end.peak_stretch if end.peak_stretch is not None and math.isfinite(end.peak_stretch) else 0.0,
            "seed": result.seed,
            **{f"human_{n}": float(human.get(n, 0.0)) for n in DECLARED},
        }
        self.rows = len(t)
        self._columns = None
        inside = []
        for s in self.state_names:
            parts = s.split(".")
            inside.append({".".join(parts[:k]) for k in range(1, len(parts) + 1)})
        self._inside = inside

    @property
    def columns(self) -> dict:
        """Per-row Python lists: a compiled property reads one element at a time (made when first
        read: the estimate's array checks never need them)."""
        if self._columns is None:
            self._columns = {name: [_goal(v) for v in a.tolist()] if name in ("intent", "partner_heading") else a.tolist()
                             for name, a in self.arrays.items()}
        return self._columns

    @staticmethod
    def _heading(result, t: np.ndarray) -> np.ndarray:
        out = np.full(len(t), -1.0)
        config = result.config
        partner = dict(config.partner or {}) if config is not None else {}
        goal = partner.get("goal")
        if isinstance(goal, str) and goal[1:].isdigit():
            out[:] = int(goal[1:]) - 1
        for et, name, detail in result.partner_events:
            if name in ("lead", "help", "goal_swap"):
                words = [w for w in detail.replace(",", " ").split() if w[:1] == "g" and w[1:].isdigit()]
                if words:
                    out[t >= et] = int(words[-1][1:]) - 1
        return out

    # ---- typed accessors for tests
    def __getattr__(self, name: str) -> np.ndarray:
        arrays = self.__dict__.get("arrays", {})
        if name in arrays:
            return arrays[name]
        raise AttributeError(name)

    def signal(self, name: str) -> np.ndarray:
        """A per-period signal as an array (intent and partner_heading: goal index, -1 for none)."""
        return self.arrays[name]

    def value(self, name: str):
        """A per-trial value: scenario, chart or subject parameter, outcome; a goal by its name
        (`g1`, ..., None for none), as every file and output writes it."""
        value = self.values[name]
        if name in _GOAL_VALUES and isinstance(value, (int, float)) and not isinstance(value, bool):
            return None if value < 0 else f"g{int(value) + 1}"
        return value

    @property
    def states(self) -> list[str]:
        return [self.state_names[i] for i in self.state_ids]

    def in_state(self, name: str) -> np.ndarray:
        return np.array([name in self._inside[i] for i in self.state_ids])

    @property
    def outcome(self) -> str:
        return self.result.outcome

    @property
    def transitions(self) -> list:
        return list(self.result.trace)

    def summary(self) -> dict:
        return self.result.summary()

    # ---- the functions properties call, on row i of a cursor
    def functions(self, cursor) -> dict:
        ids, inside, t, first = self.state_ids.tolist(), self._inside, self.columns["t"], self.first_event
        outcome, kind = self.result.outcome, self.partner_kind

        def in_state(name):
            return name in inside[ids[cursor.i]]

        def was_in(name):
            return cursor.i > 0 and name in inside[ids[cursor.i - 1]]

        def entered(name):
            return in_state(name) and not was_in(name)

        def happened(name):
            return t[cursor.i] >= first.get(name, math.inf)

        return {"in_state": in_state, "was_in": was_in, "entered": entered, "happened": happened,
                "partner_is": lambda k: k == kind, "outcome_is": lambda o: o == outcome}


class Cursor:
    """The row a compiled property reads: `env.inputs[name]` is that row's value (or the trial's)."""

    __slots__ = ("i", "columns", "values")

    def __init__(self, trace: Trace):
        self.i = 0
        self.columns = trace.columns
        self.values = trace.values

    def __getitem__(self, name):
        column = self.columns.get(name)
        return self.values[name] if column is None else column[self.i]


@dataclass
class Env:
    """What compiled expressions are bound to (statecharts.expressions reads inputs, functions, slots)."""

    inputs: object
    functions: dict
    slots: list = field(default_factory=list)


def env_of(trace: Trace) -> tuple[Cursor, Env]:
    cursor = Cursor(trace)
    return cursor, Env(cursor, trace.functions(cursor))
