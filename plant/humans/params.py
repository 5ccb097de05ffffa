"""One subject's parameters: names, units, accepted ranges, and the check that enforces them.

Values come from a population file (`specs/humans/population.yaml`, drawn per subject) or a
trial's explicit `parameters:`; the file says where each value comes from. This module only
declares what a parameter *is* and what it accepts, so a typo or an impossible value fails with
the parameter's dotted key before a trial starts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Mapping

from .errors import HumanConfigError, located

COMMITMENTS = ("hard", "soft", "none")


@dataclass(frozen=True)
class Declared:
    unit: str
    low: float
    high: float
    doc: str
    low_open: bool = False  # True: the value must be > low, not >= low

    def accepts(self, value: float) -> bool:
        above = value > self.low if self.low_open else value >= self.low
        return above and value <= self.high

    def range_text(self) -> str:
        return f"{'(' if self.low_open else '['}{self.low:g}, {self.high:g}]"


def _p(unit, low, high, doc, low_open=False):
    return Declared(unit, low, high, doc, low_open)


# name -> declaration, in the order the population file lists them.
DECLARED: dict[str, Declared] = {
    # ---- protocol timing ----
    "grasp_reaction": _p("s", 0.0, 5.0, "start signal (first beep) to grasping the handle"),
    "reaction_time": _p("s", 0.0, 2.0, "a perceptual decision to the hand acting on it"),
    "onset_delay": _p("s", 0.0, 10.0, "grasp (the start beep) to moving; the arm is relaxed meanwhile"),
    "move_duration": _p("s", 0.1, 30.0, "minimum-jerk duration of a move over the layout's mean goal distance, from rest", True),
    "target_width": _p("m", 0.001, 1.0, "width of the goal mark aimed at: shorter moves take less time, as Fitts' law has it", True),
    # ---- arm: spring-damper toward a virtual hand target ----
    "stiffness": _p("N/m", 0.0, 5000.0, "hand stiffness toward the virtual target", True),
    "damping": _p("N s/m", 0.0, 500.0, "hand damping toward the target's velocity"),
    "force_limit": _p("N", 0.0, 200.0, "largest spring-damper (comfortable) hand force, before any escalation", True),
    "wrist_stiffness": _p("N m/rad", 0.0, 50.0, "holds the tray at its start orientation"),
    "wrist_damping": _p("N m s/rad", 0.0, 20.0, "resists tray rotation"),
    "follow_damping": _p("N s/m", 0.0, 100.0, "a compliant (following) hand's residual drag"),
    # ---- perception of the partner ----
    "perception_rate": _p("Hz", 1.0, 500.0, "how often the partner's intent is re-read"),
    "perception_tau": _p("s", 0.0, 5.0, "low-pass time constant of the perceived partner force", True),
    "perception_noise": _p("N", 0.0, 50.0, "std dev of the noise on the perceived partner force"),
    "partner_damping": _p("N s/m", 0.0, 500.0, "what the subject believes moving the partner costs"),
    "decisive_force": _p("N", 0.0, 100.0, "perceived partner force below this reads as no intent", True),
    "perceive_time": _p("s", 0.0, 30.0, "consistent evidence needed to decide the partner's goal", True),
    "initiative_after": _p("s", 0.0, 120.0, "a follower left without a lead this long takes initiative", True),
    # ---- commitment ----
    "escalation_rate": _p("N/s", 0.0, 200.0, "hard, soft: growth of the escalated push while resisted"),
    "release_time": _p("s", 0.0, 5.0, "hard, soft: no longer resisted, the escalated push is let go over this time", True),
    "force_limit_max": _p("N", 0.0, 300.0, "hard, soft: the whole hand force, escalation included, never exceeds this", True),
    "patience_time": _p("s", 0.0, 60.0, "soft: persistent resistance before giving up", True),
    "patience_force": _p("N", 0.0, 200.0, "soft: own push that makes one give up at once", True),
    # ---- what bodies do ----
    "grasp_force": _p("N", 0.0, 50.0, "internal force along the tray from holding the handle"),
    "stretch_prob": _p("1", 0.0, 1.0, "chance per trial that the grasp stretches (pulls back) rather than squeezes"),
    "gait_amplitude": _p("N", 0.0, 20.0, "force ripple from walking, along the motion"),
    "gait_frequency": _p("Hz", 0.0, 5.0, "step frequency of that ripple", True),
    "walking_speed": _p("m/s", 0.0, 1.0, "tray speed above which the subject walks (and ripples)"),
    # ---- mistakes ----
    "swap_prob": _p("1", 0.0, 1.0, "chance per trial of heading to the mirrored goal"),
    "indecision_prob": _p("1", 0.0, 1.0, "chance per trial of being indecisive"),
    "indecision_scale": _p("1", 0.0, 1.0, "an indecisive trial's force limits are scaled by this", True),
    # ---- restarting (hard, only where a study turns `restart:` on: plant/humans/restart.py) ----
    "restart_prob": _p("1", 0.0, 1.0, "hard: chance per trial of stopping to restart in a standoff rather than pushing on"),
    "restart_after": _p("s", 0.0, 120.0, "hard: a standoff this long (resisted, easing off as fast when not) before stopping", True),
    "restart_pause": _p("s", 0.0, 60.0, "hard: the pause, the hand relaxed, before leading to its goal again"),
}


@dataclass(frozen=True)
class HumanParams:
    """A subject, fully specified. Build with `HumanParams.from_mapping`, which checks each value."""

    grasp_reaction: float
    reaction_time: float
    onset_delay: float
    move_duration: float
    target_width: float
    stiffness: float
    damping: float
    force_limit: float
    wrist_stiffness: float
    wrist_damping: float
    follow_damping: float
    perception_rate: float
    perception_tau: float
    perception_noise: float
    partner_damping: float
    decisive_force: float
    perceive_time: float
    initiative_after: float
    escalation_rate: float
    release_time: float
    force_limit_max: float
    patience_time: float
    patience_force: float
    grasp_force: float
    stretch_prob: float
    gait_amplitude: float
    gait_frequency: float
    walking_speed: float
    swap_prob: float
    indecision_prob: float
    indecision_scale: float
    restart_prob: float
    restart_after: float
    restart_pause: float

    @classmethod
    def from_mapping(
        cls, values: Mapping, label: str = "parameters", key: str | None = "parameters.{name}", sources: Mapping | None = None
    ) -> "HumanParams":
        """Check and build.

        `label` names the values in messages (`partner.parameters`, `population subject 3`);
        `key` is the error's key relative to the trial's partner mapping, `{name}` filled in;
        `sources` maps a parameter name to the mapping it was written in (a population file's
        entry), so the error carries that file's `file:line:col`.
        """
        sources = sources or {}

        def error(name: str, message: str) -> HumanConfigError:
            return HumanConfigError(
                f"{label}.{name}: {message}",
                key.format(name=name) if key else None,
                located(sources.get(name, values), name),
            )

        for name in values:
            if name not in DECLARED:
                raise error(name, f"unknown human parameter (known: {', '.join(DECLARED)})")
        missing = [name for name in DECLARED if name not in values]
        if missing:
            raise HumanConfigError(f"{label}: missing human parameters {', '.join(missing)}", key.format(name="").rstrip(".") if key else None)
        checked = {}
        for name, decl in DECLARED.items():
            value = values[name]
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise error(name, f"must be a number in {decl.unit}, got {value!r}")
            if not decl.accepts(value):
                what = "a probability" if decl.unit == "1" and decl.high == 1.0 else f"in {decl.unit}"
                raise error(name, f"must be {what} within {decl.range_text()}, got {value!r}")
            checked[name] = float(value)
        if checked["force_limit_max"] < checked["force_limit"]:
            raise error("force_limit_max", f"must be >= force_limit ({checked['force_limit']!r} N), got {checked['force_limit_max']!r}")
        return cls(**checked)

    def as_dict(self) -> dict[str, float]:
        return {f.name: getattr(self, f.name) for f in fields(self)}


assert [f.name for f in fields(HumanParams)] == list(DECLARED), "HumanParams and DECLARED must list the same names"


def check_commitment(value, mapping=None, key: str = "commitment") -> str:
    """`value` if it is a commitment; else the one-line error for `partner.<key>`."""
    if value not in COMMITMENTS:
        raise HumanConfigError(
            f"partner.{key}: unknown commitment {value!r} (expected: {', '.join(COMMITMENTS)})",
            key,
            located(mapping, key) if mapping is not None else None,
        )
    return value
