"""Where the runtime looks for a chart given by name, after the folder of the file that names it.

A trial's `behaviour:`, a study's `behaviours:` and every `uses:`/`include:` of the charts they
reach look in order: the naming file's own folder, the config's `charts:` folders (relative to
the config), the folders of PROACTIVE_CHARTS (separated by os.pathsep), the shipped behaviours.
The first folder holding a chart of that name wins (README, "Charts by name").
"""

from __future__ import annotations

import os
from pathlib import Path

from proactive_hri.statecharts.search import folders_of

from .paths import behaviours_dir

ENV = "PROACTIVE_CHARTS"


def env_folders() -> list[Path]:
    """The folders of PROACTIVE_CHARTS, read when asked (so a test or a shell can change it)."""
    return [Path(f).expanduser() for f in os.environ.get(ENV, "").split(os.pathsep) if f.strip()]


def search_path(config: Path | None = None, charts=()) -> tuple[Path, ...]:
    """The folders after the naming file's own: `charts` (relative to `config`), PROACTIVE_CHARTS, the shipped ones."""
    base = Path(config).parent if config is not None else Path()
    return tuple(folders_of([*(base / Path(str(c)).expanduser() for c in charts), *env_folders(), behaviours_dir()]))
