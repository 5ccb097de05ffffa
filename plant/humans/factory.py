"""`partner: {kind: human, ...}` in a trial config -> a `HumanPartner`.

Keys (relative to the trial's `partner:` mapping):

    kind: human
    commitment: hard | soft | none
    goal: g1 | g2 | g3          # required for hard and soft, absent for none
    population: <Population>    # a loaded population file (or its mapping); the runtime loads
                                # the path written in the trial (plant/ reads no files)
    subject: 3 | typical        # which subject of the population (default: typical)
    parameters: {name: value}   # explicit values; without a population they must be complete,
                                # with one they override the subject's
    restart: true               # a hard human stops and restarts in a standoff (restart.py); default false

Every bad value raises `HumanConfigError` (a `PartnerConfigError`) naming the key.
"""

from __future__ import annotations

from typing import Mapping

from ..goals import GoalLayout
from .errors import HumanConfigError
from .model import HumanPartner
from .params import HumanParams, check_commitment
from .population import Population

HUMAN_KEYS = ("kind", "commitment", "goal", "population", "subject", "parameters", "restart")


def human_params(config: Mapping) -> HumanParams:
    """The subject's parameters from `population`/`subject` and `parameters`."""
    explicit = config.get("parameters") or {}
    if not isinstance(explicit, Mapping):
        raise HumanConfigError("partner.parameters: must be a mapping of parameter -> value", "parameters")
    spec = config.get("population")
    if spec is None:
        if "subject" in config:
            raise HumanConfigError("partner.subject: needs a population to choose from", "subject")
        return HumanParams.from_mapping(explicit, label="partner.parameters", key="parameters.{name}")
    if isinstance(spec, Population):
        population = spec
    elif isinstance(spec, Mapping):
        population = Population(spec)
    else:
        raise HumanConfigError(
            f"partner.population: expected a loaded population, got {spec!r} (the runtime loads the file)", "population"
        )
    values = population.values(config.get("subject", "typical"))
    for name in explicit:
        values[name] = explicit[name]
    sources = {name: population.parameters for name in values if name not in explicit}
    unknown = [name for name in explicit if name not in values]
    if unknown:
        raise HumanConfigError(
            f"partner.parameters.{unknown[0]}: unknown human parameter", f"parameters.{unknown[0]}"
        )
    return HumanParams.from_mapping(values, label="partner.parameters", key="parameters.{name}", sources=sources)


def make_human(config: Mapping, goals: GoalLayout, tray) -> HumanPartner:
    for key in config:
        if key not in HUMAN_KEYS:
            raise HumanConfigError(f"partner.{key}: unknown key for a human partner (expected: {', '.join(HUMAN_KEYS)})", str(key))
    commitment = check_commitment(config.get("commitment"), config)
    goal = config.get("goal")
    if commitment == "none":
        if goal is not None:
            raise HumanConfigError("partner.goal: a partner with commitment none has no goal (remove it)", "goal")
    else:
        if goal is None:
            raise HumanConfigError(f"partner.goal: a {commitment} partner needs a goal ({', '.join(goals.names)})", "goal")
        try:
            goal = goals.index(goal)
        except ValueError as exc:
            raise HumanConfigError(f"partner.goal: {exc}", "goal") from None
    params = human_params(config)
    human = HumanPartner(params, commitment, goal, getattr(tray, "handle_offset", 0.2275))
    restart = config.get("restart", False)
    if not isinstance(restart, bool):
        raise HumanConfigError(f"partner.restart: must be true or false, got {restart!r}", "restart")
    human.restarts = restart
    return human


__all__ = ["make_human", "human_params", "HUMAN_KEYS"]
