"""The one chart resolver: where the runtime finds a chart, and how it loads one.

A trial's `behaviour:`, a study's `behaviours:`, a properties file's `behaviour:`, the chart named
on a command line and every `uses:`/`include:` of the charts they reach look in order: the naming
file's own folder (the current directory for a command line), the config's `charts:` folders
(relative to the config), the folders of PROACTIVE_CHARTS (separated by os.pathsep), the shipped
behaviours. The first folder holding a chart of that name wins (README, "Charts by name").

Every command and API that loads a chart (`check`, `run`, `study`, `verify`, `diagram`, the
properties files, the scenario strategies, the pytest plugin) goes through `resolve` and `load`
here, or hands the loader `search_path()`, so a chart that works in one works in all.
"""

from __future__ import annotations

import os
from pathlib import Path

from proactive_hri import statecharts
from proactive_hri.statecharts.search import ChartNotFound, find_chart, folders_of

from .paths import behaviours_dir

ENV = "PROACTIVE_CHARTS"


def env_folders() -> list[Path]:
    """The folders of PROACTIVE_CHARTS, read when asked (so a test or a shell can change it)."""
    return [Path(f).expanduser() for f in os.environ.get(ENV, "").split(os.pathsep) if f.strip()]


def search_path(config: Path | None = None, charts=()) -> tuple[Path, ...]:
    """The folders after the naming file's own: `charts` (relative to `config`), PROACTIVE_CHARTS, the shipped ones."""
    base = Path(config).parent if config is not None else Path()
    return tuple(folders_of([*(base / Path(str(c)).expanduser() for c in charts), *env_folders(), behaviours_dir()]))


def resolve(name: str, relative_to: Path, search=None) -> Path:
    """A chart by name (`kcg`) in the folder `relative_to`, then along `search` (default: `search_path()`),
    or a path (with / or .yaml) relative to that folder. LookupError says where it looked."""
    try:
        return find_chart(str(name), [Path(relative_to), *(search_path() if search is None else search)])
    except ChartNotFound as exc:
        raise LookupError(f"unknown behaviour {name!r} ({exc.looked}" + (f"; {exc.hint})" if exc.hint else ")")) from None


def load(path: str | Path, overrides=None, *, require_bound: bool = True, search=None):
    """A chart file loaded as a `Spec`, its `uses`/`include` found along `search` (default: `search_path()`)."""
    return statecharts.load(Path(path), overrides, require_bound=require_bound,
                            search=search_path() if search is None else search)


def chart_files(spec) -> list[str]:
    """The files a loaded chart came from: its own, its libraries' and its included charts' (in that
    order, a library reached twice listed twice)."""
    files = [spec.file]
    for lib in spec.uses:
        files += chart_files(lib)
    for include in spec.includes():
        files += chart_files(include.spec)
    return files
