"""The baseline config (`specs/baseline/hh.yaml`): checked against its declaration, then resolved."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from proactive_hri.plant.goals import GoalLayout
from proactive_hri.plant.humans import Population
from proactive_hri.plant.tray import TrayParams
from proactive_hri.config import fields
from proactive_hri.config import provenance
from proactive_hri.config.source import LocDict, Where, load_yaml

from ..config import ConfigError
from ..partner_files import load_population
from ..study.rests_on import check_sources_named
from ..schemas import BASELINE

DT = 0.002  # s, the physics step the dyads run at (500 Hz, as the robot study's loop)


@dataclass(frozen=True)
class Pairing:
    a: str
    b: str
    goals: str | None  # "different" | "same"; None when a partner has no goal

    @property
    def label(self) -> str:
        return f"{self.a} vs {self.b}" + (f", {self.goals} goals" if self.goals else "")


@dataclass(frozen=True)
class BaselineConfig:
    path: Path
    name: str
    doc: str
    population: Population
    seed: int
    trials: int
    duration: float
    body_damping: float  # N s/m per partner
    layout: GoalLayout
    tray: TrayParams
    pairings: tuple[Pairing, ...]
    facts: dict  # human_human: {fact: {low/median/high: number, source: text}}


def _where(tree, key) -> Where:
    return tree.at(key) if isinstance(tree, LocDict) else Where("<baseline>", 1, 1)


def _check_body_damping(damping: float, tray: TrayParams, where: Where) -> None:
    """The partners' body damping acts explicitly, once per physics step: past half what the tray's mass (and,
    about its centre, its inertia over the handle's lever) takes in one step, it reverses the motion it resists
    and the tray's velocity grows every step until it is not finite."""
    inertia = tray.mass * (tray.length ** 2 + tray.width ** 2) / 12.0
    lever = max(tray.handle_offset, tray.grip_offset)
    bound = min(tray.mass, inertia / lever ** 2 if lever > 0 else math.inf) / (2 * DT)  # 2: two partners
    if damping > bound:
        raise ConfigError(f"body_damping: {damping!r} N s/m per partner is more than this tray can take at the "
                          f"{1 / DT:g} Hz physics step ({bound:.4g} N s/m: two partners' damping over one step at most "
                          "the tray's mass, and its inertia over the handle's lever)", where, key="body_damping")


def load_baseline_config(path: str | Path) -> BaselineConfig:
    """Read and check a baseline config: its declaration (runtime/schemas.py, BASELINE) first, then
    what the values name: the population, and goals that two partners can share or not."""
    path = Path(path)
    tree = load_yaml(path)
    fields.require(BASELINE, tree, Where(str(path), 1, 1))
    goals = tree.get("goals") or {}
    try:
        layout = GoalLayout(float(goals.get("distance", 0.5)), tuple(float(a) for a in goals.get("angles_deg", (-40, 0, 40))),
                            float(goals.get("site_radius", 0.05)))
        tray = TrayParams(**{k: float(v) for k, v in (tree.get("tray") or {}).items()})
    except ValueError as exc:  # PlantConfigError is a ValueError: a layout or tray the plant cannot use
        raise ConfigError(f"goals/tray: {exc}", _where(tree, "goals")) from None
    _check_body_damping(float(tree["body_damping"]), tray, _where(tree, "body_damping"))
    population = load_population(tree["population"], path.parent, _where(tree, "population"), key="population")
    if population.size < 2:
        raise ConfigError("population: a dyad needs at least 2 subjects", _where(tree, "population"), key="population")
    pairings = []
    for entry in tree["pairings"]:
        both_goals = entry["a"] != "none" and entry["b"] != "none"
        goals_kind = entry.get("goals")
        if both_goals and goals_kind is None:
            raise ConfigError("pairings.goals: two partners with goals need goals: different | same",
                              _where(entry, "a"), key="goals")
        if not both_goals and goals_kind is not None:
            raise ConfigError("pairings.goals: a partner with commitment none has no goal (remove goals)",
                              _where(entry, "goals"), key="goals")
        if not both_goals and entry["a"] == entry["b"]:
            raise ConfigError("pairings: two partners without a goal have nothing to negotiate", _where(entry, "a"), key="a")
        if goals_kind == "different" and len(layout.positions) < 2:
            raise ConfigError("pairings.goals: different goals need a layout of at least two goals (goals.angles_deg "
                              "has one)", _where(entry, "goals"), key="goals")
        pairings.append(Pairing(entry["a"], entry["b"], goals_kind))
    for name, fact in tree["human_human"].items():  # a range that contradicts itself is a typo
        given = [k for k in ("low", "median", "high") if k in fact]
        for lower, upper in zip(given, given[1:]):
            if fact[lower] > fact[upper]:
                raise ConfigError(f"human_human.{name}: {lower} {fact[lower]!r} s is above {upper} {fact[upper]!r} s",
                                  fact.at(lower), key=f"human_human.{name}.{lower}")
    check_sources_named(tree)
    facts = {k: {**dict(v), "source": _source_text(v)} for k, v in tree["human_human"].items()}
    return BaselineConfig(path, str(tree.get("baseline", path.stem)), str(tree.get("doc", "")), population,
                          tree["seed"], tree["trials"], float(tree["duration"]), float(tree["body_damping"]), layout,
                          tray, tuple(pairings), facts)


def _source_text(fact) -> str:
    """A human-human figure's `source:` as one line, `class: text` (checked by the schema already)."""
    source, _ = provenance.read(fact["source"], fact.at("source"))
    return source.line()
