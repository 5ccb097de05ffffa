"""A file of the wrong kind, told apart as `proactive check` tells kinds apart (`schemas.kind_of`).

Every command that takes a file checks its kind first, so `proactive run wary.yaml` on a chart
says, in one line, what it got, what it wanted and which commands take what it got — instead
of a list of unknown keys. A file that cannot be read, or whose kind cannot be told, is left to
the command's own loader: it names the problem at its line.
"""

from __future__ import annotations

from pathlib import Path

from proactive_hri.statecharts.source import SourceError, load_yaml

from ..schemas import kind_of
from .errors import UserError

# kind (as `kind_of` names it) -> how a user calls it, and the commands (and flags) that take it
NAMES = {
    "chart": "chart", "trial": "trial config", "study": "study config", "properties": "properties file",
    "population": "population", "hardware": "hardware config", "protocol": "intent protocol",
    "intent model": "intent model", "baseline": "baseline config", "JSON schema": "JSON schema",
}
TAKERS = {
    "chart": ("check", "diagram", "verify"),
    "trial": ("run", "check"),
    "study": ("study", "check", "bench --study"),
    "properties": ("verify --properties", "check"),
    "population": ("check", "a trial's partner.population", "ur-emulator --population"),
    "hardware": ("run --hardware", "check"),
    "protocol": ("intent collect", "check"),
    "intent model": ("intent evaluate --model", "check"),
    "baseline": ("baseline", "check"),
    "JSON schema": ("your editor",),
}


def _a(noun: str) -> str:
    return f"a{'n' if noun[0] in 'aeiou' else ''} {noun}"


def _file(noun: str) -> str:
    return noun if noun.endswith("file") else f"{noun} file"


def _takers(kind: str, command: str) -> str:
    others = [c for c in TAKERS.get(kind, ()) if c != command]
    if not others:
        return ""
    said = others[0] if len(others) == 1 else f"{', '.join(others[:-1])} or {others[-1]}"
    return f"; {said} take{'s' if len(others) == 1 else ''} {_a(NAMES[kind])}"


def expect_kind(name: str | Path, wanted: str, command: str, flag: str | None = None) -> None:
    """Raise a one-line UserError when the file `name` is of another kind than `wanted`.

    `command` is how the user called it (`run`, `verify --properties`); `flag`, if the file came
    through one, is named first. A missing or unreadable file, and one of no kind `check` knows,
    pass: the command's loader says what is wrong with it, at its line."""
    path = Path(name)
    what = NAMES[wanted]
    blame = f"{flag} {name}" if flag else str(name)
    if path.is_dir():
        raise UserError(f"{blame}: is a folder, not {_a(what)} ({command} takes {_a(_file(what))})")
    if path.exists() and not path.is_file():  # a FIFO would block the read; a device is no config
        raise UserError(f"{blame}: is not a regular file ({command} takes {_a(_file(what))})")
    if not path.is_file():
        return
    try:
        tree = load_yaml(path)
    except SourceError:
        return
    if tree is None or tree == {} or tree == []:
        raise UserError(f"{blame}: the file is empty, not {_a(what)} ({command} takes {_a(what)})")
    if not isinstance(tree, dict):
        got = "a list" if isinstance(tree, list) else f"a single value ({type(tree).__name__})"
        raise UserError(f"{blame}: this is {got}, not {_a(what)} ({command} takes {_a(what)}, a mapping of keys)")
    kind = kind_of(tree)
    if kind is None or kind == wanted:
        return
    raise UserError(f"{blame}: this is {_a(NAMES[kind])}, not {_a(what)} ({command} takes {_a(what)}{_takers(kind, command)})")
