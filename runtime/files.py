"""Files as the runtime writes and knows them. Written beside their place and renamed over it: a
write the disk refuses (full, gone) leaves the file as it was, or absent, never torn, and no part
file behind. Known by their version (`version`): what a process keeps of a file it read (a
population, an intent model, a chart) is kept under it, so an edited file is read again."""

from __future__ import annotations

import os
from pathlib import Path
from typing import BinaryIO, Callable


def replace_file(path: str | Path, write: Callable[[BinaryIO], None]) -> Path:
    """`write(stream)` into `path`'s part file, then renamed over `path` (through a symlink, onto
    its target). A device or a pipe (`/dev/null`) is written in place: it cannot be renamed over."""
    target = Path(os.path.realpath(path))
    if target.exists() and not target.is_file():
        with target.open("wb") as out:
            write(out)
        return Path(path)
    part = target.with_name(target.name + ".part")
    try:
        with part.open("wb") as out:
            write(out)
        os.replace(part, target)
    finally:
        part.unlink(missing_ok=True)
    return Path(path)


def write_atomic(path: str | Path, content: str | bytes) -> Path:
    data = content if isinstance(content, bytes) else content.encode()
    return replace_file(path, lambda out: out.write(data))


def version(stat: os.stat_result) -> tuple:
    """A file's version from one stat, followed through links: (device, inode, mtime, size). Writing
    the file or renaming another over it changes it."""
    return stat.st_dev, stat.st_ino, stat.st_mtime_ns, stat.st_size


def versions(paths) -> tuple:
    """The `version` of each file (None: not there, or not readable as a file)."""
    found = []
    for path in paths:
        try:
            found.append(version(os.stat(path)))
        except OSError:
            found.append(None)
    return tuple(found)
