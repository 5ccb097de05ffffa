"""Output paths, checked before any work starts: a result is never lost to a typo in `--plot`.

A missing folder, a folder where a file is wanted (or the reverse), a folder that cannot be
written to, an image format matplotlib cannot write, an output that is one of the command's inputs
or another of its outputs: one line, exit 2, before the trial or study.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

from .errors import UserError

# Each handler imports its command's modules when it runs: a command loads only what it needs.


def _first_existing(path: Path) -> Path:
    while not path.exists() and path != path.parent:
        path = path.parent
    return path


def writable_file(name: str, flag: str, formats: tuple[str, ...] | None = None, made_parents: bool = False) -> Path:
    """`name` can be written as a file; with `formats`, its suffix is one of them; `made_parents`: the
    command creates missing folders on the way (so only the first existing one must be writable)."""
    path = Path(name)
    if path.is_dir():
        raise UserError(f"{flag} {name}: is a folder, not a file")
    parent = path.parent if str(path.parent) else Path(".")
    if made_parents:
        writable_folder(str(parent), flag)
        parent = _first_existing(parent)
    elif not parent.is_dir():
        raise UserError(f"{flag} {name}: no folder {str(parent)!r} to write it in")
    if not os.access(parent, os.W_OK):
        raise UserError(f"{flag} {name}: cannot write in {str(parent)!r}")
    if formats is not None and path.suffix.lower().lstrip(".") not in formats:
        raise UserError(f"{flag} {name}: unknown format {path.suffix or '(no suffix)'!r} "
                        f"(one of: {', '.join('.' + f for f in formats)})")
    return path


def writable_folder(name: str, flag: str) -> Path:
    """`name` is a folder, or can be made one (its first existing ancestor is a writable folder)."""
    path = Path(name)
    existing = _first_existing(path)
    if existing.exists() and not existing.is_dir():
        raise UserError(f"{flag} {name}: {str(existing)!r} is a file, not a folder")
    if not os.access(existing, os.W_OK):
        raise UserError(f"{flag} {name}: cannot write in {str(existing)!r}")
    return path


def image_formats() -> tuple[str, ...]:
    """What matplotlib can write (its own table; no figure or backend is made)."""
    from matplotlib.backend_bases import FigureCanvasBase

    return tuple(sorted(FigureCanvasBase.get_supported_filetypes()))


def _identity(path: Path) -> tuple[tuple, bool]:
    """(what makes two paths one file, whether it is a device any number of outputs may share): an
    existing file by device and inode, so a symlink or a hard link to it is the same file; a file
    still to be made by its resolved path."""
    try:
        info = os.stat(path)
    except OSError:
        return ("path", str(path.resolve())), False
    return ("inode", info.st_dev, info.st_ino), stat.S_ISCHR(info.st_mode)


def distinct(outputs, inputs=None) -> None:
    """No output is one of the inputs, and no two outputs are one file. `outputs` and `inputs` map
    what names each (a flag, an argument) to its path, as a dict or (name, path) pairs (None, ""
    or "-": not given); an output to /dev/null (a character device) may be shared. One line naming
    both, before any work."""
    seen: dict[tuple, str] = {}
    for name, path in _pairs(inputs):
        key, device = _identity(Path(str(path)))
        if not device:
            seen.setdefault(key, name)
    read = set(seen)
    for name, path in _pairs(outputs):
        key, device = _identity(Path(str(path)))
        if device:
            continue
        if key in read:
            raise UserError(f"{name} {path}: is {seen[key]}, which the command reads; "
                            "name another file for the output")
        if key in seen:
            raise UserError(f"{name} {path}: is also {seen[key]}; one file cannot hold both, name two")
        seen[key] = f"{name} {path}"


def _pairs(named) -> list[tuple[str, object]]:
    items = named.items() if isinstance(named, dict) else (named or ())
    return [(name, path) for name, path in items if path not in (None, "", "-")]


def own_folder(name: str, flag: str, marker: str, what: str) -> Path:
    """`name` is a folder a command may fill: it can be written, and it is new, empty or already
    one of the command's own (`marker` in it). A folder of the user's other files is refused,
    never written into: the command's file names are ones a user might keep."""
    path = writable_folder(name, flag)
    if path.is_dir() and not (path / marker).exists():
        theirs = sorted(p.name for p in path.iterdir())
        if theirs:
            shown = ", ".join(theirs[:3]) + (f" and {len(theirs) - 3} more" if len(theirs) > 3 else "")
            raise UserError(f"{flag} {name}: holds files that are not {what} ({shown}); choose a new or empty folder")
    return path
