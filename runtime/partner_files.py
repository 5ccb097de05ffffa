"""Files a partner config names, loaded before the plant is built (plant/ reads no files).

`partner: {kind: human, population: NAME_OR_PATH, ...}`: a bare name is a population shipped in
`specs/humans/` (`population` -> specs/humans/population.yaml); a path (with `/` or `.yaml`) is
relative to the trial config. The file is read with source positions and checked whole, so a
bad entry is reported at its own `file:line:col`.
"""

from __future__ import annotations

from pathlib import Path

from proactive_hri.plant.humans import HumanConfigError, Population
from proactive_hri.statecharts import fields
from proactive_hri.statecharts.source import SourceError, Where, load_yaml

from .config import ConfigError, TrialConfig
from .paths import specs_dir
from .schemas import POPULATION


def population_path(name: str, relative_to: Path) -> Path:
    if "/" in name or name.endswith((".yaml", ".yml")):
        path = Path(name)
        return path if path.is_absolute() else relative_to / path
    return specs_dir() / "humans" / f"{name}.yaml"


_POPULATIONS: dict = {}


def load_population(name: str, relative_to: Path, where, key: str = "partner.population") -> Population:
    """The checked population; errors name `key`, the config key that gave `name`."""
    path = population_path(name, relative_to)
    if path.exists() and not path.is_file():
        raise ConfigError(f"{key}: {str(path)!r} is not a regular file; only regular files are read", where, key=key)
    if not path.is_file():
        known = sorted(p.stem for p in (specs_dir() / "humans").glob("*.yaml"))
        raise ConfigError(f"{key}: no population file {str(path)!r} (shipped: {', '.join(known)})", where, key=key)
    stat = path.stat()
    version = (str(path.resolve()), stat.st_mtime_ns, stat.st_size)
    if version in _POPULATIONS:  # a study loads the same file for every trial
        return _POPULATIONS[version]
    try:
        tree = load_yaml(path)
        fields.require(POPULATION, tree, Where(str(path), 1, 1))
        population = _POPULATIONS[version] = Population(tree, label=f"population {path.stem}")
        return population
    except HumanConfigError as exc:
        raise ConfigError(exc.message, exc.where or where, key=key) from None
    except SourceError:
        raise


def resolve_partner_files(config: TrialConfig) -> None:
    """Replace a human partner's `population` name by the loaded, checked `Population`."""
    partner = config.partner
    if not partner or partner.get("kind") != "human" or not isinstance(partner.get("population"), str):
        return
    partner["population"] = load_population(partner["population"], config.path.parent, config.where("partner", "population"))
