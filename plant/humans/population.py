"""A population of subjects: one seeded distribution per parameter, subjects drawn from them.

A population file (`specs/humans/population.yaml`) is read by the runtime and handed here as a
mapping:

    population: lab
    seed: 2024            # every draw derives from it
    size: 10              # subjects 0 .. size-1
    parameters:
      reaction_time: {dist: lognormal, median: 0.25, gsd: 1.2, low: 0.15, high: 0.4,
                      unit: s, source: "..."}
      gait_frequency: {dist: fixed, value: 1.8, unit: Hz, source: "..."}

Distributions: `fixed` (value), `uniform` (low, high), `normal` (mean, sd), `lognormal`
(median, gsd: geometric standard deviation > 1). `low`/`high` clip a draw (optional for normal
and lognormal). Each entry must state its `unit` (checked against the model's) and `source`.

Subject `i`'s value of parameter `name` comes from its own stream,
`numpy.random.default_rng([seed, i, crc32(name)])`: a subject does not change when the
population grows, nor a parameter when another is added.
"""

from __future__ import annotations

import math
import zlib
from typing import Mapping

import numpy as np

from .errors import HumanConfigError, located
from .params import DECLARED, HumanParams

POPULATION_KEYS = ("population", "doc", "seed", "size", "parameters")
DISTRIBUTIONS = {
    "fixed": ("value",),
    "uniform": ("low", "high"),
    "normal": ("mean", "sd"),
    "lognormal": ("median", "gsd"),
}
ENTRY_KEYS = {"dist", "unit", "source", "low", "high", "value", "mean", "sd", "median", "gsd"}


def _number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


NEW_KEPT = 4096  # new subjects a population keeps drawn (a few hundred bytes each)


class Population:
    """A checked population spec; `subject(i)` and `typical()` give parameter dicts."""

    def __init__(self, spec: Mapping, label: str = "population"):
        self.label = label
        self.spec = spec
        if not isinstance(spec, Mapping):
            raise HumanConfigError(f"{label}: a population must be a mapping, got {type(spec).__name__}")
        for key in spec:
            if key not in POPULATION_KEYS:
                raise self._error(spec, key, f"{label}.{key}: unknown key (expected: {', '.join(POPULATION_KEYS)})")
        for key in ("seed", "size", "parameters"):
            if key not in spec:
                raise self._error(spec, key, f"{label}: missing key {key!r}")
        self.name = str(spec.get("population", label))
        seed, size = spec["seed"], spec["size"]
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            raise self._error(spec, "seed", f"{label}.seed: must be an integer >= 0, got {seed!r}")
        if isinstance(size, bool) or not isinstance(size, int) or size < 1:
            raise self._error(spec, "size", f"{label}.size: must be an integer >= 1, got {size!r}")
        self.seed, self.size = seed, size
        params = spec["parameters"]
        if not isinstance(params, Mapping):
            raise self._error(spec, "parameters", f"{label}.parameters: must be a mapping of parameter -> distribution")
        self.parameters = params
        for name in params:
            if name not in DECLARED:
                raise self._error(params, name, f"{label}.parameters.{name}: unknown human parameter (known: {', '.join(DECLARED)})")
        missing = [name for name in DECLARED if name not in params]
        if missing:
            raise self._error(spec, "parameters", f"{label}.parameters: missing {', '.join(missing)}")
        for name, entry in params.items():
            self._check_entry(name, entry)
        self._drawn: dict[int, dict[str, float]] = {}  # subject -> values (the draws are seeded: the same each time)
        self._new: dict[int, dict[str, float] | None] = {}  # new subject -> values, None: refused (`new_subject`)
        # Every subject must be a valid subject: fail at load, not in trial 173. Where every draw is
        # within its declared range by the distributions' own bounds, no subject needs drawing for it
        # (drawing costs ~0.7 ms a subject: a minute for 100,000).
        if not self._every_draw_valid():
            for i in range(self.size):
                self.params(i)
        self.params("typical")

    # ---- checks ----
    def _error(self, mapping, key, message: str) -> HumanConfigError:
        return HumanConfigError(message, "population", located(mapping, key))

    def _check_entry(self, name: str, entry) -> None:
        where = f"{self.label}.parameters.{name}"
        if not isinstance(entry, Mapping):
            raise self._error(self.parameters, name, f"{where}: must be a mapping with dist, unit, source")
        for key in entry:
            if key not in ENTRY_KEYS:
                raise self._error(entry, key, f"{where}.{key}: unknown key (expected: {', '.join(sorted(ENTRY_KEYS))})")
        dist = entry.get("dist")
        if dist not in DISTRIBUTIONS:
            raise self._error(entry, "dist", f"{where}.dist: unknown distribution {dist!r} (expected: {', '.join(DISTRIBUTIONS)})")
        unit = DECLARED[name].unit
        if entry.get("unit") != unit:
            raise self._error(entry, "unit", f"{where}.unit: must be {unit!r} (the model's unit), got {entry.get('unit')!r}")
        source = entry.get("source")
        if not isinstance(source, str) or not source.strip():
            raise self._error(entry, "source", f"{where}.source: say where the value comes from (paper, HH, KocHHI, lit, assumption)")
        allowed = set(DISTRIBUTIONS[dist]) | {"dist", "unit", "source"} | ({"low", "high"} if dist in ("normal", "lognormal") else set())
        for key in entry:
            if key not in allowed:
                raise self._error(entry, key, f"{where}.{key}: not a {dist} key (expected: {', '.join(sorted(allowed))})")
        for key in DISTRIBUTIONS[dist]:
            if key not in entry:
                raise self._error(entry, "dist", f"{where}: a {dist} distribution needs {key!r}")
        for key in ("value", "low", "high", "mean", "sd", "median", "gsd"):
            if key in entry and not _number(entry[key]):
                raise self._error(entry, key, f"{where}.{key}: must be a number, got {entry[key]!r}")
        if dist == "normal" and entry["sd"] < 0:
            raise self._error(entry, "sd", f"{where}.sd: must be >= 0, got {entry['sd']!r}")
        if dist == "lognormal":
            if not entry["median"] > 0:
                raise self._error(entry, "median", f"{where}.median: must be > 0, got {entry['median']!r}")
            if not entry["gsd"] >= 1:
                raise self._error(entry, "gsd", f"{where}.gsd: a geometric sd must be >= 1, got {entry['gsd']!r}")
        if "low" in entry and "high" in entry and entry["low"] > entry["high"]:
            raise self._error(entry, "low", f"{where}: low ({entry['low']}) must not exceed high ({entry['high']})")

    def _support(self, name: str) -> tuple[float, float]:
        """The smallest and largest value a subject can draw for `name` (clipped to low/high)."""
        entry = self.parameters[name]
        dist = entry["dist"]
        if dist == "fixed":
            lo = hi = float(entry["value"])
        elif dist == "uniform":
            lo, hi = float(entry["low"]), float(entry["high"])
        else:
            lo = 0.0 if dist == "lognormal" else -math.inf  # a lognormal draw is > 0
            lo, hi = max(lo, float(entry.get("low", -math.inf))), float(entry.get("high", math.inf))
        return lo, hi

    def _every_draw_valid(self) -> bool:
        """Whether every subject's values pass `HumanParams`'s checks whatever is drawn: each
        parameter's support within its declared range, and force_limit_max never below force_limit."""
        for name, declared in DECLARED.items():
            lo, hi = self._support(name)
            if not (math.isfinite(hi) and hi <= declared.high):
                return False
            entry = self.parameters[name]
            if entry["dist"] == "lognormal" and "low" not in entry:  # (0, hi]: draws come arbitrarily near 0
                if declared.low > 0:
                    return False
            elif not (math.isfinite(lo) and declared.accepts(lo)):
                return False
        return self._support("force_limit_max")[0] >= self._support("force_limit")[1]

    # ---- draws ----
    def draw(self, name: str, subject: int) -> float:
        entry = self.parameters[name]
        dist = entry["dist"]
        if dist == "fixed":
            return float(entry["value"])
        rng = np.random.default_rng([self.seed, subject, zlib.crc32(name.encode())])
        if dist == "uniform":
            value = float(rng.uniform(entry["low"], entry["high"]))
        elif dist == "normal":
            value = float(rng.normal(entry["mean"], entry["sd"]))
        else:
            value = float(entry["median"] * math.exp(math.log(entry["gsd"]) * rng.standard_normal()))
        return self._clip(entry, value)

    def centre(self, name: str) -> float:
        entry = self.parameters[name]
        dist = entry["dist"]
        value = {
            "fixed": lambda: entry["value"],
            "uniform": lambda: 0.5 * (entry["low"] + entry["high"]),
            "normal": lambda: entry["mean"],
            "lognormal": lambda: entry["median"],
        }[dist]()
        return self._clip(entry, float(value))

    @staticmethod
    def _clip(entry, value: float) -> float:
        if "low" in entry:
            value = max(value, float(entry["low"]))
        if "high" in entry:
            value = min(value, float(entry["high"]))
        return value

    def values(self, subject) -> dict[str, float]:
        """Parameter values of subject `i` (0 .. size-1), or of the `typical` subject (every
        distribution's centre: value, mid-range, mean or median)."""
        if subject == "typical":
            return {name: self.centre(name) for name in DECLARED}
        if isinstance(subject, bool) or not isinstance(subject, int) or not 0 <= subject < self.size:
            raise HumanConfigError(
                f"partner.subject: must be 'typical' or an integer in [0, {self.size - 1}] of population {self.name!r}, got {subject!r}",
                "subject",
            )
        if subject not in self._drawn:  # a study asks for the same few subjects in every trial
            self._drawn[subject] = {name: self.draw(name, subject) for name in DECLARED}
        return dict(self._drawn[subject])

    def new_subject(self, number: int) -> dict[str, float] | None:
        """The values of new subject `number` (>= 0), drawn as this population draws its own (as
        subject size + number); None when the human model refuses them. The last NEW_KEPT are kept
        (a search draws a subject again as it replays and shrinks)."""
        if number not in self._new:
            values = {name: self.draw(name, self.size + number) for name in DECLARED}
            try:
                HumanParams.from_mapping(values, label=f"{self.label} new subject {number}")
            except HumanConfigError:
                values = None
            if len(self._new) >= NEW_KEPT:
                self._new.pop(next(iter(self._new)))
            self._new[number] = values
        return self._new[number]

    def params(self, subject) -> HumanParams:
        label = f"{self.label} subject {subject}"
        return HumanParams.from_mapping(
            self.values(subject), label=label, key="population", sources={name: self.parameters for name in DECLARED}
        )

    def table(self) -> list[dict[str, float]]:
        return [self.values(i) for i in range(self.size)]
