"""Where the shipped YAML data lives: found from this file, never through sys.path.

`behaviours/` and `specs/` sit beside `runtime/`: in a checkout (and an editable install) as the
repository's top-level folders, in a wheel beneath the `proactive_hri` package (pyproject.toml).
Either way no folder of the same name in the current directory or on sys.path can stand in for them.
"""

from __future__ import annotations

import functools
from pathlib import Path

_HOME = Path(__file__).resolve().parent.parent  # the checkout, or the installed proactive_hri/


@functools.lru_cache(maxsize=None)  # where the package is installed does not change while we run
def data_dir(name: str) -> Path:
    """The shipped data folder `name` (`behaviours`, `specs`)."""
    path = _HOME / name
    if not path.is_dir():
        raise FileNotFoundError(f"the shipped {name!r} folder is not installed (looked for {path})")
    return path


def behaviours_dir() -> Path:
    return data_dir("behaviours")


def specs_dir() -> Path:
    return data_dir("specs")
