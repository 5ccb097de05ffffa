"""Files a partner config names, loaded before the plant is built (plant/ reads no files).

`partner: {kind: human, population: NAME_OR_PATH, ...}`: a bare name is a population shipped in
`specs/humans/` (`population` -> specs/humans/population.yaml); a path (with `/` or `.yaml`) is
relative to the trial config. The file is read with source positions and checked whole, so a
bad entry is reported at its own `file:line:col`. Each entry's `source:` (paper, literature or
assumption) is read off here: the simulated subjects get it as one line of text, which is all
they keep of it. A properties file's `given.partner.subject` is checked here against the
population it names (`subject_problems`): the properties declaration (property_schema.py), which
`schemas.py` builds on, loads no file.
"""

from __future__ import annotations

import errno
import os
from pathlib import Path
from stat import S_ISREG

from proactive_hri.plant.humans import HumanConfigError, Population
from proactive_hri.config import fields, provenance
from proactive_hri.config.source import LocDict, LocList, SourceError, Where, load_yaml

from .config import ConfigError, TrialConfig
from .files import version
from .paths import specs_dir
from .schemas import POPULATION


def population_path(name: str, relative_to: Path) -> Path:
    if _by_path(name):
        path = Path(name)
        return path if path.is_absolute() else relative_to / path
    return specs_dir() / "humans" / f"{name}.yaml"


def population_reference(name: str, relative_to: Path) -> str:
    """`name` as a config written elsewhere names the same population: a shipped one by its name, a
    file by its absolute path (a relative one would be read from the new config's folder)."""
    return str(population_path(name, relative_to).resolve()) if _by_path(name) else name


def _by_path(name: str) -> bool:
    return "/" in name or name.endswith((".yaml", ".yml"))


# The file's version (files.version) -> Population, process-wide: each trial of a study (or a worker's share of
# them) is built from its config alone, so no object outlives the trials that load the same file; a changed file
# is a new key. (One stat, where resolving the path cost a lookup per folder: twice a trial in an estimate.)
_POPULATIONS: dict = {}
_MISSING = {errno.ENOENT, errno.ENOTDIR, errno.EBADF, errno.ELOOP}  # what Path.exists calls not there


def load_population(name: str, relative_to: Path, where, key: str = "partner.population") -> Population:
    """The checked population; errors name `key`, the config key that gave `name`."""
    path = population_path(name, relative_to)
    try:
        stat = os.stat(path)
    except OSError as exc:
        if exc.errno not in _MISSING:
            raise
        stat = None
    if stat is not None and not S_ISREG(stat.st_mode):
        raise ConfigError(f"{key}: {str(path)!r} is not a regular file; only regular files are read", where, key=key)
    if stat is None:
        known = sorted(p.stem for p in (specs_dir() / "humans").glob("*.yaml"))
        raise ConfigError(f"{key}: no population file {str(path)!r} (shipped: {', '.join(known)})", where, key=key)
    known = version(stat)
    if known in _POPULATIONS:  # a study loads the same file for every trial
        return _POPULATIONS[known]
    try:
        tree = plain_sources(checked_population(path))
        population = _POPULATIONS[known] = Population(tree, label=f"population {path.stem}")
        return population
    except HumanConfigError as exc:
        raise ConfigError(exc.message, exc.where or where, key=key) from None
    except SourceError:
        raise


def subject_problems(given, relative_to: Path) -> list[SourceError]:
    """Each subject a properties file's `given.partner.subject` names that its population does not have,
    at its line (a subject beyond it would only be found while drawing scenarios, every draw refused)."""
    partner = (given or {}).get("partner") or {}
    subjects = partner.get("subject")
    population_name = partner.get("population", "population")
    if subjects is None or not isinstance(population_name, str):
        return []
    where = partner.value_at("subject") if isinstance(partner, LocDict) else None
    if isinstance(subjects, dict):
        subjects = subjects.get("one_of") or []
    items = subjects if isinstance(subjects, list) else [subjects]
    at = items.at if isinstance(items, LocList) else (lambda i: where)
    numbered = [(i, s) for i, s in enumerate(items) if isinstance(s, int) and not isinstance(s, bool)]
    if not numbered:
        return []
    population = load_population(population_name, relative_to, where, "given.partner.population")
    return [SourceError(f"given.partner.subject: population {population.name!r} has subjects 0 to "
                        f"{population.size - 1}, not {s}", at(i), key="given.partner.subject")
            for i, s in numbered if s >= population.size]


def checked_population(path: Path):
    """The population file's tree, checked against its declaration (sources still as written)."""
    tree = load_yaml(path)
    fields.require(POPULATION, tree, Where(str(path), 1, 1))
    return tree


def plain_sources(tree):
    """The population tree with each entry's `source:` as one line of text (`literature: Fitts 1954 ...`),
    what the simulated subjects take; the tree is changed in place (positions kept) and returned."""
    parameters = tree.get("parameters") if isinstance(tree, dict) else None
    for entry in parameters.values() if isinstance(parameters, dict) else ():
        source = entry.get("source") if isinstance(entry, dict) else None
        if isinstance(source, dict):
            read = provenance.read(source, getattr(entry, "value_at", lambda key: None)("source"))[0]
            entry["source"] = read.line() if read else ""  # an unchecked tree's bad source: Population refuses it
    return tree


def population_rows(path: Path) -> list[provenance.Row]:
    """The sources table of a population file: each parameter, its distribution, where it comes from."""
    parameters = checked_population(path)["parameters"]
    rows = []
    for name, entry in parameters.items():
        where = parameters.at(name)
        source = provenance.read(entry["source"], entry.value_at("source"))[0]
        rows.append(provenance.Row(name, _distribution(entry), source, where))
    return rows


def _distribution(entry) -> str:
    """`lognormal(median 0.35, gsd 1.25) in [0.2, 0.8] s`, `fixed 0.1 m`."""
    shown = provenance.value_text
    keys = [k for k in ("value", "mean", "sd", "median", "gsd") if k in entry]
    if entry["dist"] == "fixed":
        text = f"fixed {shown(entry['value'])}"
    elif entry["dist"] == "uniform":
        text = f"uniform [{shown(entry['low'])}, {shown(entry['high'])}]"
    else:
        text = f"{entry['dist']}({', '.join(f'{k} {shown(entry[k])}' for k in keys)})"
        if "low" in entry or "high" in entry:
            low, high = (shown(entry[k]) if k in entry else d for k, d in (("low", "-inf"), ("high", "inf")))
            text += f" in [{low}, {high}]"
    unit = entry["unit"]
    return text + (f" {unit}" if unit not in ("", "1") else "")


def resolve_partner_files(config: TrialConfig) -> None:
    """Replace a human partner's `population` name by the loaded, checked `Population`."""
    partner = config.partner
    if not partner or partner.get("kind") != "human" or not isinstance(partner.get("population"), str):
        return
    partner["population"] = load_population(partner["population"], config.path.parent, config.where("partner", "population"))


NEW_SUBJECTS = 2**31  # subject numbers a new subject is drawn under (the file's own are 0 .. size-1)


def new_subject(population: str, folder: Path, number: int) -> dict | None:
    """The values of a new subject of a population (by name or path from `folder`), numbered
    `number`, as the population draws its own; None when the human model refuses them."""
    path = str(population_path(population, folder))
    return load_population(population, folder, Where(path, 1, 1), "given.partner.population").new_subject(number)
