"""What a trial came to: its class and reason, who led, where the tray ended, time in each tagged
state, switches, peak stretch force, duration.

The chart says what its ends mean (`outcomes:`, `tags:`); this module only reads a trial
against that. Where the trial ended:

- a final state of the chart: the chart's rules judge it, the first whose `final:`, `goal:` and
  `human:` all hold giving the class (success, failure, abort, stalemate) and the reason;
- on a goal site before a final state (the protocol's third beep): the rules without `final:`;
- the safety supervisor stopped the robot (bad or stale sensor data, not the chart's own
  `abort_ramp`): abort, whatever the chart says;
- the time limit ran out first: stalemate;
- the partner never grasped the tray, no rule holds, or the chart declares no `outcomes:`:
  not judged (class and success null, the reason says why).

Goals in the rules: `robot` is the trial's robot goal; `human` the goal the partner was
*assigned* (a human who mistakenly swapped goals fails, as in the paper), for a partner with
none the goal it chose itself (its last lead or help), and any goal if it never chose; `any` any
goal site; `none` no goal site.

Time in a tag is the time the active configuration carried it (the recorder's per-period leaf
gives exact dwell times; without a recording they are rebuilt from the transition trace). A
switch is a transition from a state tagged `agreement` to one tagged `disagreement`, or back (the
paper's count). A tag's visits count how often it became active (an episode: from a state without
it, or the trial's start, into one with it), so time in a tag over its visits is the mean length of
an episode. Peak stretch is the loop's own running maximum at the control rate.
"""

from __future__ import annotations

import math
import re
from dataclasses import asdict, dataclass, field

import numpy as np

from .control.loop import BEHAVIOUR_ABORT

SWITCH = ("agreement", "disagreement")  # the tags whose alternation the paper counts as switches
STOPPED = ("abort", "stalemate")  # classes in which the tray was stopped: nobody led it anywhere
_GOAL = re.compile(r"\bg(\d+)\b")
ANY = "any"  # the goal a partner with no goal of its own is satisfied by


class Outcome(str):
    """How a trial ended, as `TrialResult.outcome`: the string is where it ended (the final state's
    name, "nominal", "abort", or the loop's end, "timeout", "no-grasp"); `class_` is what that means
    by the chart's `outcomes:` (success, failure, abort, stalemate; None: not judged) and `reason`
    says why in one line."""

    class_: str | None
    reason: str

    def __new__(cls, end: str, class_: str | None, reason: str):
        self = super().__new__(cls, end)
        self.class_, self.reason = class_, reason
        return self

    def __getnewargs__(self):  # pickled whole (results cross process boundaries)
        return str(self), self.class_, self.reason

    @property
    def success(self) -> bool | None:
        return None if self.class_ is None else self.class_ == "success"


@dataclass
class TrialOutcome:
    trial: str
    behaviour: str
    robot_goal: str | None
    human_kind: str | None
    human_commitment: str | None
    human_goal: str | None  # assigned
    human_heading: str | None  # where the human was last heading (after swaps, help, initiative)
    tray_goal: str | None  # goal site the tray ended on
    led_by: str  # robot | human | both | neither | none
    class_: str | None  # success | failure | abort | stalemate; None: not judged
    reason: str
    success: bool | None  # class == success; None when not judged
    abort: bool  # class == abort (a safety abort; a stalemate is not one)
    outcome: str
    final_state: str | None
    dwell_s: dict  # tag -> seconds the active states carried it, for every tag of the chart
    visits: dict  # tag -> episodes: how often the tag became active, for every tag of the chart
    switches: int
    peak_stretch_N: float | None
    duration_s: float
    human_mistakes: list[str] = field(default_factory=list)
    human_events: list[list] = field(default_factory=list)  # [t, name, detail], t in s from the grasp, as duration_s

    def to_dict(self) -> dict:
        out = asdict(self)
        out["class"] = out.pop("class_")
        return out


def _name(goal: int | None) -> str | None:
    return None if goal is None else f"g{goal + 1}"


def _goal_in(detail: str) -> int | None:
    match = _GOAL.search(detail or "")
    return int(match.group(1)) - 1 if match else None


# ---------------------------------------------------------------- judging


def _goal_holds(word: str, tray, robot_goal, human_goal) -> bool:
    if word == "none":
        return tray is None
    if tray is None:
        return False
    if word == "robot":
        return tray == robot_goal
    if word == "human":
        return human_goal == ANY or tray == human_goal
    return True  # any


def rule_holds(judgement, final: str | None, tray, robot_goal, human_goal, commitment) -> bool:
    """Does one rule (a `statecharts.meaning.Judgement`) hold for a trial that ended in `final`
    (None: on a goal site before any final) with the tray on `tray`?"""
    rule = judgement.rule
    if not judgement.covers(final):
        return False
    if rule.humans and commitment not in rule.humans:
        return False
    return not rule.goals or any(_goal_holds(w, tray, robot_goal, human_goal) for w in rule.goals)


def judge(judgements, end: str, final: str | None, tray, robot_goal, human_goal, commitment,
          safety: str | None = None, chart: str = "the chart") -> tuple[str | None, str]:
    """(class or None, reason) of a trial. `end`: the loop's end reason (final, goal site, abort,
    timeout, no-grasp); `human_goal`: the goal the rules call `human` (an index, ANY or None)."""
    if safety is not None and safety != BEHAVIOUR_ABORT:
        return "abort", f"the safety supervisor stopped the robot ({safety})"
    if end == "timeout":
        return "stalemate", "the time limit ran out before the chart reached a final state"
    if end == "no-grasp":
        return None, "not judged: the partner never grasped the tray"
    if final is None and end != "goal site":  # pragma: no cover - the loop has no other end
        return None, f"not judged: the trial ended by {end!r}"
    if judgements is None:
        return None, f"not judged: {chart} declares no outcomes"
    for j in judgements:
        if rule_holds(j, final, tray, robot_goal, human_goal, commitment):
            return j.rule.cls, j.rule.reason
    where = f"in {final!r}" if final else "on a goal site before a final state"
    goal = f"on {_name(tray)}" if tray is not None else "on no goal site"
    return None, f"not judged: no outcome rule of {chart} holds for a trial ending {where}, tray {goal}, " \
                 f"{commitment or 'no'} human"


def who_led(robot_goal, human_goal, chosen, reached, stopped: bool, human_took_initiative: bool) -> str:
    """robot / human: the tray ended on that party's own goal; both: on their common goal;
    neither: on a goal neither wanted; none: no goal reached, or the robot stopped (abort,
    stalemate). A goal-less human who chose a goal itself (initiative) counts as wanting it."""
    if stopped or reached is None:
        return "none"
    robot = reached == robot_goal
    human = reached == human_goal or (human_goal is None and human_took_initiative and reached == chosen)
    if robot and human:
        return "both"
    if robot:
        return "robot"
    if human:
        return "human"
    return "neither"


# ---------------------------------------------------------------- tagged time and switches


def dwell_from_states(t: np.ndarray, states: list[str], start: float, tags: dict) -> dict[str, float]:
    """Seconds each tag was active, one recorded period per row (`states`: the active leaf's
    path), from `start` on. `tags`: path -> tags active there."""
    totals = {tag: 0.0 for tag in sorted(set().union(*tags.values()))} if tags else {}
    if len(t) < 2:
        return totals
    dt = np.diff(t, append=t[-1] + (t[-1] - t[-2]))
    dt = np.where(t >= start - 1e-9, dt, 0.0)
    paths, which = np.unique(np.array(states), return_inverse=True)
    per_path = np.bincount(which, weights=dt, minlength=len(paths))  # seconds in each recorded leaf
    for path, seconds in zip(paths, per_path):
        for tag in tags.get(str(path), ()):
            totals[tag] += float(seconds)
    return totals


def dwell_from_trace(trace, start: float, end: float, first_leaf: str, landing, tags: dict) -> dict[str, float]:
    """The same from the (t, source, target) transitions: `first_leaf` is active from `start`,
    each transition lands in `landing(target)`."""
    totals = {tag: 0.0 for tag in sorted(set().union(*tags.values()))} if tags else {}
    leaf, since = first_leaf, start
    for t, _, target in [*trace, (end, None, None)]:
        for tag in tags.get(leaf, ()):
            totals[tag] += t - since
        if target is not None:
            leaf, since = landing(target), t
    return totals


def count_visits(trace, first_leaf: str, landing, tags: dict) -> dict[str, int]:
    """How often each tag became active: `first_leaf` (active from the start) counts for its tags,
    then every transition into a leaf carrying a tag the leaf before it did not carry."""
    totals = {tag: 0 for tag in sorted(set().union(*tags.values()))} if tags else {}
    before: tuple = ()
    for leaf in [first_leaf, *(landing(target) for _, _, target in trace)]:
        now = tags.get(leaf, ())
        for tag in now:
            if tag not in before:
                totals[tag] += 1
        before = now
    return totals


def count_switches(trace, tags: dict) -> int:
    """Transitions from a state tagged agreement to one tagged disagreement, or back."""
    a, d = SWITCH

    def switch(source, target) -> bool:
        s, g = tags.get(source, ()), tags.get(target, ())
        return (a in s and d in g) or (d in s and a in g)

    return sum(1 for _, source, target in trace if switch(source, target))


# ---------------------------------------------------------------- a trial


@dataclass
class _Partner:
    """The partner of a trial as the rules see it (goals as indices)."""

    kind: str | None
    commitment: str | None
    goal: int | None  # assigned
    chose: int | None  # the goal it last led to, helped toward or swapped to
    initiative: bool  # a goal-less partner chose a goal itself
    events: list

    @property
    def target(self):
        """The goal the rules call `human`: assigned; else chosen; else any (ANY); None if nobody holds the handle."""
        if self.goal is not None:
            return self.goal
        if self.kind in ("human", "scripted"):
            return self.chose if self.chose is not None else ANY
        return None


def _partner(result) -> _Partner:
    config = result.config
    partner = dict(getattr(config, "partner", None) or {})
    kind = partner.get("kind")
    commitment = partner.get("commitment") if kind == "human" else ("hard" if kind == "scripted" else None)
    names = _goal_names(config)
    goal = partner.get("goal")
    goal = names.index(goal) if goal in names else (goal if isinstance(goal, int) else None)
    events = [list(e) for e in result.partner_events]
    chose, initiative = None, False
    for _, name, detail in events:
        if name in ("lead", "help", "goal_swap"):
            chose = _goal_in(detail)
        if name == "decide_help" and "initiative" in detail:
            initiative = True
    return _Partner(kind, commitment, goal, chose, initiative, events)


def judgement(result) -> tuple[str | None, str]:
    """(class or None, reason) of a `runtime.trial.TrialResult` by its chart's rules (cheap: no dwell times)."""
    chart, partner = result.chart, _partner(result)
    return judge(chart.outcomes, result.end.reason, result.final_state, result.goal_reached_index,
                 result.robot_goal_index, partner.target, partner.commitment, result.end.safety_reason, repr(chart.name))


def summarise(result) -> TrialOutcome:
    """The outcome of a `runtime.trial.TrialResult`."""
    chart = result.chart
    partner = _partner(result)
    kind, commitment, human_goal, events = partner.kind, partner.commitment, partner.goal, partner.events
    chosen = human_goal if partner.chose is None else partner.chose
    mistakes = sorted({name for _, name, _ in events if name in ("goal_swap", "indecisive")})

    reached = result.goal_reached_index
    if isinstance(result.outcome, Outcome):  # judged as the result was made
        cls, reason = result.outcome.class_, result.outcome.reason
    else:
        cls, reason = judgement(result)
    stopped = cls in STOPPED or (cls is None and result.end.reason == "abort")

    start, end = (result.end.grasp_t or 0.0), result.end.t
    recorder = result.recorder
    if recorder is not None and len(recorder) >= 2:
        dwell = dwell_from_states(recorder.column("t"), recorder.state_names(), start, chart.tags)
    else:
        dwell = dwell_from_trace(result.trace, start, end, chart.initial_leaf, chart.landing, chart.tags)
    peak = result.end.peak_stretch  # tracked by the loop at the control rate, recorded or not

    return TrialOutcome(
        trial=result.name,
        behaviour=result.behaviour,
        robot_goal=_name(result.robot_goal_index),
        human_kind=kind,
        human_commitment=commitment,
        human_goal=_name(human_goal),
        human_heading=_name(chosen),
        tray_goal=_name(reached),
        led_by=who_led(result.robot_goal_index, human_goal, chosen, reached, stopped, partner.initiative),
        class_=cls,
        reason=reason,
        success=None if cls is None else cls == "success",
        abort=cls == "abort",
        outcome=str(result.outcome),
        final_state=result.final_state,
        dwell_s={tag: round(s, 4) for tag, s in dwell.items()},
        visits=count_visits(result.trace, chart.initial_leaf, chart.landing, chart.tags),
        switches=count_switches(result.trace, chart.tags),
        peak_stretch_N=None if peak is None or not math.isfinite(peak) else round(peak, 3),
        duration_s=round(result.duration_s, 4),
        human_mistakes=mistakes,
        human_events=[[round(t - start, 4), name, detail] for t, name, detail in events],
    )


def _goal_names(config) -> list[str]:
    goals = dict(getattr(config, "goals", None) or {})
    count = len(goals.get("angles_deg", (-40.0, 0.0, 40.0)))
    return [f"g{i + 1}" for i in range(count)]


# Keys `TrialResult.summary()` already carries under the same meaning.
_SUMMARY_HAS = {"trial", "behaviour", "outcome", "final_state", "duration_s", "robot_goal"}


def summary_fields(result) -> dict:
    """The outcome's fields that `TrialResult.summary()` does not already have (for `--json`): `class`
    and `reason`, `success`, `abort`, who led (`led_by`), the human's kind, commitment, goal, heading,
    mistakes and events, where the tray ended (`tray_goal`), seconds per tag (`dwell_s`), `visits`,
    `switches` and `peak_stretch_N`. Goals are names (g1, ...); times are seconds from the grasp."""
    return {k: v for k, v in summarise(result).to_dict().items() if k not in _SUMMARY_HAS}
