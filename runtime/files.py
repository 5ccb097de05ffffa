"""Files written beside their place and renamed over it: a write the disk refuses (full, gone)
leaves the file as it was, or absent, never torn, and no part file behind."""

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
