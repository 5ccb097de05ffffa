"""`--resimulate`: from the first divergence on, the trial goes on closed-loop in the simulated tray,
with a simulated partner standing in for the recorded person.

Up to the divergence the replay is the recording's (open loop, as `driver.py` runs it). At the
divergence period the same loop -- its machine, filters, action force, clock -- goes on
(`ControlLoop.run(resume=...)`) over a pymunk tray started where the recorded tray was (pose and
twist), holding the recorded readings until its own first one. The partner is the simulated human
of plant/humans, taken from what the recording shows the person doing up to then:

- goal: the goal the recogniser read most often from the person while active in the last second
  before the divergence (none read, as at the grasp: the goal the recording gives the partner);
- commitment: the recorded partner's (a simulated partner's config, or a session's card), else soft;
- force level: the 90th percentile of |F_H| while active in that second, as the hand's comfortable
  force (none active: the subject's own);
- the rest of the person: the recorded subject's parameters when the recording names a population
  the runtime can load, else the shipped population's typical subject.

The partner takes the handle at the divergence, already grasping and leading (no start signal, no
goal swap, no indecision). Its draws come from a generator seeded by the trial's seed. Everything
from the divergence on is simulated, and said to be.
"""

from __future__ import annotations

import copy
import dataclasses
from collections import Counter
from dataclasses import dataclass, field

import numpy as np

from proactive_hri.plant.humans import HumanPartner, human_params
from proactive_hri.plant.protocol import Pose, Twist, Wrench
from proactive_hri.plant.tray import TrayParams, TrayWorld

from ..control.loop import Resume
from ..control.recorder import COLUMNS, Recorder
from ..partner_files import resolve_partner_files
from ..trial import _result
from .driver import config_rate, prepare
from .playback import Playback
from .recorded import ReplayError


WINDOW = 1.0  # s before the divergence the person's goal and force level are read from: what they were doing then
LEVEL_PERCENTILE = 90  # of the active |F_H| there: the level the hand reached (the model's comfortable force)


class TakeOver(HumanPartner):
    """A simulated human who takes the handle mid-trial, at `t0`: grasping and leading from there."""

    def __init__(self, params, commitment: str, goal, handle_offset: float, t0: float):
        super().__init__(params, commitment, goal, handle_offset)
        self.t0 = t0

    def reset(self, goals, rng) -> None:
        super().reset(goals, rng)
        self.events = [(self.t0, "take_over", "a simulated partner takes the recorded person's place")]
        self.swapped, self.indecisive = False, False
        self.lead_goal = self.goal
        self.limit, self.limit_max = self.params.force_limit, self.params.force_limit_max
        self.grasp_t = self.onset_t = self.t0


@dataclass
class Resimulated:
    result: object  # the TrialResult of the whole trial: recorded up to the divergence, simulated after
    states: list
    from_t: float  # s on the loop's clock
    partner: dict
    notes: list = field(default_factory=list)

    def summary(self) -> dict:
        out = self.result.summary()
        out["simulated_from_s"] = round(self.from_t - self.result.grasp_s, 4)
        out["simulated_partner"] = self.partner
        out["label"] = "simulated: a plausible outcome, not what the person would have done"
        return out

    def describe(self) -> list[str]:
        s = self.summary()
        p = self.partner
        goal = s.get("goal_reached") or "no goal site"
        lines = [f"resimulated from {s['simulated_from_s']:.3f} s (SIMULATED, closed loop, a simulated {p['commitment']} "
                 f"partner toward {p['goal']} at {p['force_limit_N']:.1f} N: {p['from']}):",
                 f"  {s['outcome']}, tray on {goal}, {s['duration_s']:.2f} s"
                 + (f"; {s.get('class')}: {s.get('reason')}" if s.get("class") else "")]
        for t, a, b in s["transitions"]:
            if t >= s["simulated_from_s"] - 1e-9:
                lines.append(f"  ~ {t:7.3f}  {a} -> {b}")
        return lines + [f"  note: {n}" for n in self.notes]


def _partner_seen(replay, k: int, idle: float) -> dict:
    """The person as the recording shows them before period `k`: goal, force level, commitment."""
    rec = replay.recorded
    t0 = k / float(replay.result.parameters["control_rate"])
    rows = [r for r in replay.result.recorder.rows[:k] if r[0] >= t0 - WINDOW]
    fh = np.array([(r[COLUMNS.index("FH_x")], r[COLUMNS.index("FH_y")]) for r in rows]).reshape(-1, 2)
    active = np.hypot(fh[:, 0], fh[:, 1]) >= idle
    intents = [int(r[COLUMNS.index("intent")]) for r, on in zip(rows, active) if on and r[COLUMNS.index("intent")] >= 0]
    partner = dict(replay.result.config.partner or {}) if replay.result.config is not None else {}
    if intents:
        goal, read = Counter(intents).most_common(1)[0][0], "the goal read most often"
    elif partner.get("goal"):  # diverged before the person showed a goal (at the grasp): the one they were given
        goal, read = int(str(partner["goal"])[1:]) - 1, "the recorded partner's goal"
    else:
        raise ReplayError(f"{rec.path}: --resimulate: the person was not read heading anywhere before the "
                          "divergence and the recording names no goal of theirs: no goal to give a simulated partner")
    forces = np.hypot(fh[active, 0], fh[active, 1])
    level = float(np.percentile(forces, LEVEL_PERCENTILE)) if len(forces) else None  # None: the subject's own
    commitment = partner.get("commitment") if partner.get("commitment") in ("hard", "soft") else "soft"
    said = "commitment as recorded" if partner.get("commitment") in ("hard", "soft") else "commitment assumed soft"
    return {"goal": f"g{goal + 1}", "commitment": commitment, "force_limit_N": None if level is None else round(level, 3),
            "from": f"{read} and the {LEVEL_PERCENTILE}th percentile of |F_H| while active in the last {WINDOW:g} s "
                    f"before" + ("" if len(forces) else " (none active: the subject's own)") + f", {said}"}


def _params(replay, level: float):
    """The recorded subject's parameters if its population loads, else the shipped typical subject's."""

    config = copy.copy(replay.result.config)
    partner = dict(config.partner or {})
    notes = []
    if partner.get("kind") != "human" or not partner.get("population"):
        partner = {"kind": "human", "population": "population", "subject": "typical"}
        notes.append("the shipped population's typical subject stands in for the person")
    config.partner = partner
    try:
        resolve_partner_files(config)
        params = human_params(config.partner)
    except Exception:  # noqa: BLE001 - any population that does not load: the typical subject instead
        config.partner = {"kind": "human", "population": "population", "subject": "typical"}
        resolve_partner_files(config)
        params = human_params(config.partner)
        notes.append("the recorded population does not load: the shipped typical subject stands in")
    if level is None:  # the person never pushed before the divergence: the subject's own comfortable force
        return params, notes
    return dataclasses.replace(params, force_limit=level, force_limit_max=max(level, params.force_limit_max)), notes


def resimulate(replay) -> Resimulated | None:
    """The replay's trial from its divergence on, closed loop; None if it did not diverge."""
    d = replay.divergence
    if d is None:
        return None
    k = d.period
    rec = replay.recorded
    if k >= len(rec):
        raise ReplayError(f"{rec.path}: --resimulate: the replay diverged only where the recording had ended")
    behaviour, overrides, config = replay.again
    rate = config_rate(replay.result.config) if config is not None else float(replay.recorded.config.get(
        "sensor_rate_hz") or 200.0)
    judged, (spec, layout, robot_goal, _, loop) = prepare(rec if config is None else None, behaviour, overrides,
                                                          config, rate)
    p = spec.parameters
    seen = _partner_seen(replay, k, float(p["idle_force"]))
    params, notes = _params(replay, seen["force_limit_N"])
    seen["force_limit_N"] = round(params.force_limit, 3)
    dt = loop.rates.dt
    playback = Playback(rec, rate)
    loop.plant = playback

    loop.recorder = Recorder()
    loop.run(k * dt)  # the recorded periods before the divergence, open loop
    rows = loop.recorder.rows
    last = rows[-1]
    col = COLUMNS.index
    idle2 = float(p["idle_force"]) ** 2
    grasp = loop.grasp_t
    peak2 = max((r[col("Fstr_x")] ** 2 + r[col("Fstr_y")] ** 2 for r in rows if grasp is not None and r[0] > grasp),
                default=0.0)
    intent_at = max(i for i in range(len(rows)) if round(rows[i][0] * loop.rates.control) % loop.rates.intent_every == 0)
    fh = rows[intent_at]
    resume = Resume(k, tuple(last[col("FR_x"):col("FR_x") + 3]) + tuple(last[col("FH_x"):col("FH_x") + 3]),
                    float(rec.force_t[k - 1]) if k else None,
                    None if last[col("intent")] < 0 else int(last[col("intent")]),
                    fh[col("FH_x")] ** 2 + fh[col("FH_y")] ** 2 >= idle2, peak2, loop.commanded)
    tray_config = dict((replay.result.config.plant or {}).get("tray") or {}) \
        if (replay.result.config.plant or {}).get("kind", "sim") == "sim" else {}
    tray = TrayParams(**{**tray_config, "sensor_rate": rate})
    t0 = k * dt
    goal = layout.index(seen["goal"])
    partner = TakeOver(params, seen["commitment"], goal, tray.handle_offset, t0)
    seed = int(judged.seed)
    world = TrayWorld(tray, layout, partner, np.random.default_rng(np.random.SeedSequence([seed, 1])))
    world.reset(Pose(*rec.pose[k]))
    partner.events[:0] = [e for e in rec.partner_events if e[0] < t0]  # the person's own, up to the take-over
    world.body.velocity = (float(rec.twist[k][0]), float(rec.twist[k][1]))
    world.body.angular_velocity = float(rec.twist[k][2])
    world.t, world._twist = t0, Twist(*rec.twist[k])  # the simulated tray's clock and state: the recorded ones
    world._sensed_robot, world._sensed_human = Wrench(*rec.robot_wrench[k]), Wrench(*rec.human_wrench[k])
    world._force_t, world._next_sensor_t = t0, t0 + 1.0 / rate
    loop.plant = world
    end = loop.run(judged.duration, resume)
    result = _result(judged, spec, layout, robot_goal, world, loop, end, world.read().pose)
    world.close()
    return Resimulated(result, loop.recorder.state_names(), t0, seen, notes)
