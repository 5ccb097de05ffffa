"""Plain seeded Monte Carlo over a properties file's `given:`: scenarios drawn as a distribution.

Hypothesis searches a scenario space (its draws lean toward edges and repeat what failed); an
estimate of how often a property fails needs draws from a stated distribution instead. Here every
value of `given:` is a distribution: a fixed value, a choice (even, or `weights:`), a range or
`{uniform: [lo, hi]}` (uniform; integers for seeds and integer parameters), `{normal: [mean, sd],
within: [lo, hi]}` (the normal truncated to the range, drawn by inverting its CDF), and
`partner.subject: population`, a new subject each trial drawn as the population file draws its
own (`Population.draw`, its seeded streams, under a subject number past the file's `size`).

Trial `i` of seed `s` draws from its own generator, `numpy.random.default_rng([s, i])`, field by
field in a fixed order, so a trial's scenario depends on (s, i) alone: not on the batch, the
worker or the executor that ran it, nor on how many trials were drawn before it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.special import ndtr, ndtri

from proactive_hri.plant.humans.params import DECLARED
from proactive_hri.config.errors import InputError
from proactive_hri.config.source import Where, is_number

from ..partner_files import NEW_SUBJECTS, load_population, new_subject, population_path, population_reference
from .scenario import DEFAULT_DURATION, DEFAULT_SEEDS, Scenario

TRIES = 100  # new subjects drawn before giving up on a population whose draws its model refuses


class SamplingError(InputError):
    """The `given:` space's draws are refused (by the human model, or the plant) too often to draw a
    scenario: the file's population cannot be built, a user's input to fix."""


# ---------------------------------------------------------------- one value


def _weights(value) -> np.ndarray | None:
    weights = value.get("weights")
    if weights is None:
        return None
    w = np.asarray(weights, dtype=float)
    return np.cumsum(w / w.sum())


def draw_value(value, rng: np.random.Generator, numeric: bool = False, integer: bool = False, open_low: bool = False):
    """One draw of a declared value (already checked). `numeric`: a list `[lo, hi]` is a range, else a
    choice; `integer`: a range of whole numbers; `open_low`: the range's low end is excluded (a
    declared bound that is open)."""
    if isinstance(value, dict) and "one_of" in value:
        options = list(value["one_of"])
        cumulative = _weights(value)
        u = rng.random()
        index = int(u * len(options)) if cumulative is None else int(np.searchsorted(cumulative, u, side="right"))
        return options[min(index, len(options) - 1)]
    if isinstance(value, dict) and "normal" in value:
        mean, sd = (float(v) for v in value["normal"])
        lo, hi = (float(v) for v in value["within"])
        u = rng.random()
        if sd == 0:
            x = min(max(mean, lo), hi)
        else:  # the truncated normal by its inverse CDF: one uniform draw, any tail
            a, b = ndtr((lo - mean) / sd), ndtr((hi - mean) / sd)
            x = mean + sd * float(ndtri(a + u * (b - a))) if b > a else (lo if abs(lo - mean) < abs(hi - mean) else hi)
            x = min(max(x, lo), hi)
        return int(round(x)) if integer else x
    if isinstance(value, dict) and "uniform" in value:
        value = list(value["uniform"])
    elif isinstance(value, list) and not numeric:
        return value[min(int(rng.random() * len(value)), len(value) - 1)]  # a list of names: an even choice
    if isinstance(value, list):
        lo, hi = value
        if integer:
            return int(rng.integers(int(lo), int(hi), endpoint=True))
        u = 1.0 - rng.random() if open_low else rng.random()  # (0, 1] keeps an open low end out
        return float(lo) + (float(hi) - float(lo)) * u
    return value


# ---------------------------------------------------------------- one scenario


class Sampler:
    """Draws trial `i` of seed `s` from a checked `ScenarioSpace`'s `given:` (`folder`: where the
    properties file lies, for a population named by path)."""

    def __init__(self, space, folder: Path):
        self.space, self.folder = space, Path(folder)
        self.given = space.given or {}
        self.parameters = space.parameters

    def draw(self, seed: int, i: int) -> Scenario:
        rng = np.random.default_rng([seed, i])
        given = self.given
        all_goals = [f"g{k + 1}" for k in range(self.space.n_goals)]
        robot_goal = draw_value(given.get("robot_goal", all_goals), rng) if "robot_goal" in self.parameters else None
        partner = self._partner(given.get("partner") or {}, all_goals, rng)
        if partner.get("goal") == "same":
            partner["goal"] = robot_goal
        tray = {k: draw_value(v, rng, numeric=True) for k, v in (given.get("tray") or {}).items()}
        overrides = {}
        for key, value in (given.get("overrides") or {}).items():
            current = self.parameters.get(str(key).rsplit(".", 1)[-1])
            integer = isinstance(current, int) and not isinstance(current, bool)
            numeric = not isinstance(value, list) or len(value) == 2 and all(is_number(v) for v in value)
            overrides[key] = draw_value(value, rng, numeric=numeric, integer=integer)
        trial_seed = draw_value(given.get("seed", list(DEFAULT_SEEDS)), rng, numeric=True, integer=True)
        duration = float(draw_value(given.get("duration", DEFAULT_DURATION), rng, numeric=True))
        return Scenario(robot_goal, partner, tray, overrides, trial_seed, duration, self.space.goals)

    def _partner(self, given: dict, all_goals: list, rng) -> dict:
        # Every field is drawn whether or not it is used, so one trial's draws never shift another's.
        kind = draw_value(given.get("kind", "human"), rng)
        commitment = draw_value(given.get("commitment", ["hard", "soft", "none"]), rng)
        goal = draw_value(given.get("goal", all_goals), rng)
        subject = draw_value(given.get("subject", "typical"), rng)
        population = given.get("population", "population")
        values = {}
        for name, value in (given.get("parameters") or {}).items():
            values[name] = draw_value(value, rng, numeric=True, open_low=DECLARED[name].low_open)
        if subject == "population":
            for _ in range(TRIES):
                drawn = new_subject(population, self.folder, int(rng.integers(NEW_SUBJECTS)))
                if drawn is not None:
                    break
            else:
                raise SamplingError(f"population {population!r}: {TRIES} new subjects in a row were refused by the "
                                    "human model (their values break its ranges)")
            subject, values = "typical", {**drawn, **values}
        if kind == "none":
            return {"kind": "none"}
        out = {"kind": "human", "commitment": commitment}
        if commitment != "none":
            out["goal"] = goal
        out["population"] = population_reference(population, self.folder)  # the trial's config is written elsewhere
        out["subject"] = subject
        if values:
            out["parameters"] = values
        return out

    # ---- what the estimate is about, in words
    def describe(self) -> list[str]:
        """The population the trials are drawn from, a line per drawn part of `given:`."""
        given = self.given
        lines = []
        if "robot_goal" in self.parameters:
            every = [f"g{k + 1}" for k in range(self.space.n_goals)]
            lines.append(f"robot goal: {_shown(given.get('robot_goal', every))}")
        partner = given.get("partner") or {}
        lines.append(f"partner kind: {_shown(partner.get('kind', 'human'))}")
        if partner.get("kind", "human") != "none":  # (nobody at the other end: no human's fields to state)
            for key, default in (("commitment", ["hard", "soft", "none"]), ("goal", "every goal"), ("subject", "typical")):
                value = partner.get(key, default)
                if key == "subject" and value == "population":
                    value = self._population_text(partner.get("population", "population"))
                lines.append(f"partner {key}: {_shown(value)}")
            for name, value in (partner.get("parameters") or {}).items():
                unit = DECLARED[name].unit if DECLARED[name].unit not in ("", "1") else ""
                lines.append(f"partner {name}: {_shown(value)} {unit}".rstrip())
        for section in ("tray", "overrides"):
            for key, value in (given.get(section) or {}).items():
                lines.append(f"{'chart ' if section == 'overrides' else 'tray '}{key}: {_shown(value)}")
        lines.append(f"trial seed: {_shown(given.get('seed', list(DEFAULT_SEEDS)))}")
        lines.append(f"duration: {_shown(given.get('duration', DEFAULT_DURATION))} s")
        return lines

    def _population_text(self, name: str) -> str:
        path = population_path(name, self.folder)
        pop = load_population(name, self.folder, Where(str(path), 1, 1), "given.partner.population")
        return (f"a new subject each trial, drawn from population {pop.name!r} ({path.name}: "
                f"{len(pop.parameters)} parameters, each its distribution as the file states it)")


def _shown(value) -> str:
    """A distribution as the file writes it, in a line."""
    if isinstance(value, dict) and "one_of" in value:
        options = ", ".join(map(str, value["one_of"]))
        if "weights" in value:
            total = float(sum(value["weights"]))
            options = ", ".join(f"{o} ({w / total:.3g})" for o, w in zip(value["one_of"], value["weights"]))
            return f"one of {options}"
        return f"one of {options} (even)"
    if isinstance(value, dict) and "uniform" in value:
        return f"uniform on [{value['uniform'][0]}, {value['uniform'][1]}]"
    if isinstance(value, dict) and "normal" in value:
        (m, sd), (lo, hi) = value["normal"], value["within"]
        return f"normal (mean {m}, sd {sd}) truncated to [{lo}, {hi}]"
    if isinstance(value, list) and len(value) == 2 and all(is_number(v) for v in value):
        return f"uniform on [{value[0]}, {value[1]}]"
    if isinstance(value, list):
        return f"one of {', '.join(map(str, value))} (even)"
    return str(value)

