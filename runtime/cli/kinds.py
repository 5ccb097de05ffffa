"""A file of the wrong kind, told apart as `proactive check` tells kinds apart (`schemas.kind_of`).

Every command that takes a file checks its kind first, so `proactive run wary.yaml` on a chart
says, in one line, what it got, what it wanted and which commands take what it got — instead
of a list of unknown keys. A file that cannot be read, or whose kind cannot be told, is left to
the command's own loader: it names the problem at its line.
"""

from __future__ import annotations

from pathlib import Path

from proactive_hri.config.source import SourceError, load_yaml

from ..check import is_recording, own_output
from ..schemas import kind_of
from .errors import UserError

# kind (as `kind_of` names it) -> how a user calls it, and the commands (and flags) that take it
NAMES = {
    "chart": "chart", "trial": "trial config", "study": "study config", "properties": "properties file",
    "population": "population", "hardware": "hardware config", "protocol": "intent protocol",
    "intent model": "intent model", "baseline": "baseline config", "JSON schema": "JSON schema",
    "recording": "recording",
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
    "recording": ("replay", "view", "export"),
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
    if is_recording(path):  # no YAML reader should be handed a recording: it names the size or the bytes
        raise UserError(f"{blame}: this is a recording, not {_a(what)} ({command} takes {_a(what)}"
                        f"{_takers('recording', command)})")
    try:
        tree = load_yaml(path)
    except SourceError:
        return
    if tree is None or tree == {} or tree == []:
        raise UserError(f"{blame}: the file is empty, not {_a(what)} ({command} takes {_a(what)})")
    if not isinstance(tree, dict):
        got = "a list" if isinstance(tree, list) else f"a single value ({type(tree).__name__})"
        raise UserError(f"{blame}: this is {got}, not {_a(what)} ({command} takes {_a(what)}, a mapping of keys)")
    own = own_output(path, tree)
    if own is not None:  # its keys would read as a config's unknown ones
        raise UserError(f"{blame}: this is {own}, not {_a(what)} ({command} takes {_a(what)})")
    kind = kind_of(tree)
    if kind is None or kind == wanted:
        return
    raise UserError(f"{blame}: this is {_a(NAMES[kind])}, not {_a(what)} ({command} takes {_a(what)}{_takers(kind, command)})")




def expect_recording(name: str | Path, command: str, takes: str = "a recording (.mcap)") -> None:
    """Raise a one-line UserError when the file `name`, given where a recording goes, is a config
    or an output `check` knows (a chart, a trial's --json result): the reader would only say it is
    no MCAP file. Anything else, an MCAP file among it, is left to the reader."""
    path = Path(name)
    if not path.is_file() or is_recording(path):
        return
    try:
        tree = load_yaml(path)
    except (SourceError, UnicodeDecodeError, ValueError):  # binary or no YAML: the reader names it
        return
    own = own_output(path, tree)
    kind = kind_of(tree)
    if own is not None:
        raise UserError(f"{name}: this is {own}, not a recording ({command} takes {takes})")
    if kind is not None:
        raise UserError(f"{name}: this is {_a(NAMES[kind])}, not a recording ({command} takes {takes}"
                        f"{_takers(kind, command)})")
