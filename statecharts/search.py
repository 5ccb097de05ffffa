"""Finding a chart by name: in the folder of the file that names it, then along a search path.

A name (`common`) is `common.yaml` in the first folder that holds a *chart* of that name (a file
whose top-level key is `statechart:`; a trial config called `kcg.yaml` beside the trial is not
one). A path (with a `/` or a `.yaml` suffix) is that file, relative to the first folder. The
framework knows no folders of its own: whoever loads a chart hands it the search path.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

from ..config.errors import InputError
from .language import did_you_mean
from ..config.source import SourceError, read_source

# A top-level `statechart:` key: at the start of a line, so not inside an indented block.
_CHART_KEY = re.compile(r"^statechart[ \t]*:", re.M)


def is_path(name: str) -> bool:
    return "/" in name or os.sep in name or name.endswith((".yaml", ".yml"))


def shown(text: str) -> str:
    """A name as an error line shows it: quoted when it holds a newline or another control character."""
    return text if text.isprintable() else repr(text)


def is_chart(path: Path) -> bool:
    """The file exists and is a chart (a cheap look at its text; loading it checks the rest)."""
    if not path.is_file():
        return False
    try:
        return _CHART_KEY.search(read_source(path)) is not None
    except SourceError:
        return False


def folders_of(folders) -> list[Path]:
    """The folders in order, each once (the same folder reached twice is looked in once)."""
    seen, out = set(), []
    for folder in folders:
        folder = Path(folder).expanduser()
        key = os.path.normcase(os.path.abspath(folder))
        if key not in seen:
            seen.add(key)
            out.append(folder)
    return out


def charts_in(folders) -> list[str]:
    """Names of the charts in these folders (sorted, each once): what a 'no such chart' hint lists."""
    names = set()
    for folder in folders:
        if Path(folder).is_dir():
            names.update(p.stem for p in Path(folder).glob("*.yaml") if is_chart(p))
    return sorted(names)


class ChartNotFound(LookupError, InputError):
    """No chart of that name along the search path; says where it looked and what is there."""

    def __init__(self, name: str, folders: list[Path], hint: str | None = None):
        self.name = name
        self.folders = folders
        target = Path(name).name if is_path(name) else f"{name}.yaml"
        self.looked = f"looked for {shown(target)} in {', '.join(shown(str(f)) for f in folders) or 'no folder'}"
        known = [] if is_path(name) else charts_in(folders)
        self.hint = hint or did_you_mean(name, known) or (f"charts there: {', '.join(known)}" if known else None)
        super().__init__(f"no such chart ({self.looked})")


def find_chart(name: str, folders) -> Path:
    """The chart `name` names: a path relative to `folders[0]`, or a name looked up along `folders`."""
    folders = folders_of(folders)
    if is_path(name):
        path = Path(name).expanduser()
        path = path if path.is_absolute() or not folders else folders[0] / path
        if not path.is_file():
            raise ChartNotFound(name, [path.parent], f"{shown(str(path))} is a folder, not a chart file" if path.is_dir() else None)
        return path
    for folder in folders:
        path = folder / f"{name}.yaml"
        if is_chart(path):
            return path
    raise ChartNotFound(name, folders)
