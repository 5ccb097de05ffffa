"""A study folder's results log: one owner at a time, append-only, every row verifiable.

The protocol, which is what makes a crash or a second process unable to lose or falsify a row:

- **One owner.** A study takes `DIR/study.lock` with `flock` before it reads or writes anything
  else in DIR and holds it until it exits; the kernel releases it when the process dies, however
  it dies. A second study on DIR is refused (naming the holder's pid, which the owner writes
  into the lock file). The lock file is never deleted: deleting it would let two processes lock
  two different files of the same name. It is opened without following a symlink and must be a
  regular file of one link, so a lock path planted to point at a file of the user's (a symlink, a
  hard link) is refused, never truncated; a FIFO or a folder there is refused without blocking.
- **Append-only while running.** Each finished trial is one line, `json.dumps(row)`, written
  with one `os.write` on an `O_APPEND` descriptor and `fsync`ed before the next; a line is whole
  on disk or, if a crash cuts it, the torn last line.
- **Verifiable rows.** Each row carries `checksum`: the sha256 of its canonical JSON (sorted keys,
  no spaces) without that field. A line is accepted only if it is UTF-8 JSON, an object, names a
  planned trial, matches its checksum, holds what the plan fixed for that trial (its seed, roles,
  goals, subject, sweep point: a row of another study or seed under the same id is not this
  trial's), and is the first such line for that trial.
- **Repair only by the owner, before appending.** When a study (re)starts, under the lock, it
  verifies the log. Rejected lines (torn, damaged, unknown, duplicated) are appended to
  `DIR/results.rejected.jsonl` with their line number and reason, then the accepted lines are
  written to a temporary file, synced, and renamed over `results.jsonl`. Nobody else can be
  appending at that moment, because appending needs the lock too; then the owner opens the new
  file for appending. Rejected trials without an accepted row simply run again.
"""

from __future__ import annotations

import fcntl
import hashlib
import json
import os
import stat
from collections.abc import Collection, Mapping
from dataclasses import dataclass, field
from pathlib import Path

RESULTS = "results.jsonl"
REJECTED = "results.rejected.jsonl"
LOCK = "study.lock"

from proactive_hri.config.errors import InputError


class LogError(InputError):
    """The folder is locked by another study, or its log cannot be used (one line, exit 2)."""


# ---------------------------------------------------------------- the lock


class FolderLock:
    """`flock` on DIR/study.lock, held from `acquire` until `release` or the process's death."""

    def __init__(self, folder: Path):
        self.path = folder / LOCK
        self.fd: int | None = None

    def acquire(self) -> None:
        refuse_special(self.path)
        try:  # O_NONBLOCK: a FIFO swapped in after the check must not block the open
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW | os.O_NONBLOCK | os.O_CLOEXEC, 0o644)
        except OSError as exc:
            raise LogError(f"{self.path}: cannot open the study's lock: {exc.strerror}") from None
        try:
            info = os.fstat(fd)
            if not stat.S_ISREG(info.st_mode) or info.st_nlink != 1:
                raise LogError(_not_ours(self.path, info))
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.read(fd, 32).decode(errors="replace").strip() or "unknown"
            os.close(fd)
            raise LogError(f"{self.path.parent} is in use by another study (pid {holder}); "
                           "wait for it to finish or choose another --out") from None
        except BaseException:
            os.close(fd)
            raise
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode())
        self.fd = fd

    def release(self) -> None:
        if self.fd is not None:
            os.close(self.fd)  # closing the last descriptor releases the flock
            self.fd = None


def _not_ours(path: Path, info: os.stat_result) -> str:
    mode = info.st_mode
    what = ("a symlink" if stat.S_ISLNK(mode) else "a folder" if stat.S_ISDIR(mode) else
            "a FIFO" if stat.S_ISFIFO(mode) else "a regular file with other names (a hard link)"
            if stat.S_ISREG(mode) else "not a regular file")
    return f"{path} is {what}, not a file of this study's; remove it or choose another --out"


def refuse_special(path: Path) -> None:
    """A LogError unless `path` is missing or a regular file of one link (never followed if a symlink)."""
    try:
        info = os.lstat(path)
    except FileNotFoundError:
        return
    if not stat.S_ISREG(info.st_mode) or info.st_nlink != 1:
        raise LogError(_not_ours(path, info))


# ---------------------------------------------------------------- rows


def checksum(row: dict) -> str:
    content = {k: v for k, v in row.items() if k != "checksum"}
    return hashlib.sha256(json.dumps(content, sort_keys=True, separators=(",", ":")).encode()).hexdigest()


def seal(row: dict) -> dict:
    """The row with its checksum as its last field (its other fields, and their order, unchanged)."""
    return {**{k: v for k, v in row.items() if k != "checksum"}, "checksum": checksum(row)}


@dataclass
class Rejected:
    line: int
    reason: str
    text: str  # the line as it was, undecodable bytes escaped


@dataclass
class LogCheck:
    """What a results file holds: accepted rows, by id, and the lines rejected."""

    rows: dict[str, dict] = field(default_factory=dict)
    raw: list[bytes] = field(default_factory=list)  # accepted lines, byte for byte
    rejected: list[Rejected] = field(default_factory=list)
    tidy: bool = True  # the file is exactly its accepted lines, each ending in a newline


def _judge(line: bytes, number: int, last: bool, planned, accepted: dict[str, int]) -> tuple[dict | None, str]:
    """(row, "") if the line is accepted, else (None, why not)."""
    row, why = _judge_line(line, last, planned, accepted)
    if row is not None and isinstance(planned, Mapping):
        for key, value in planned[row["id"]].items():
            if key not in row:
                return None, f"trial {row['id']}: no {key} (the plan's is {value!r})"
            if row[key] != value:
                return None, f"trial {row['id']}: {key} is {row[key]!r}, the plan's is {value!r}"
    return row, why


def _judge_line(line: bytes, last: bool, planned, accepted: dict[str, int]) -> tuple[dict | None, str]:
    """`_judge` without the plan's fields: the line is whole, sealed, planned and the first."""
    try:
        text = line.decode("utf-8")
    except UnicodeDecodeError:
        return None, "not UTF-8 text"
    try:
        row = json.loads(text)
    except ValueError:
        return None, "cut short (no newline at the end)" if last else "not JSON"
    if not isinstance(row, dict):
        return None, f"a JSON {type(row).__name__}, not an object"
    trial = row.get("id")
    if not isinstance(trial, str):
        return None, "no trial id"
    if planned is not None and trial not in planned:
        return None, f"trial {trial!r} is not in this study"
    if row.get("checksum") != checksum(row):
        return None, f"trial {trial}: no checksum" if "checksum" not in row else f"trial {trial}: checksum does not match"
    if trial in accepted:
        return None, f"trial {trial}: duplicate of line {accepted[trial]}"
    return row, ""


def check_log(path: Path, planned: Collection[str] | Mapping[str, dict] | None = None) -> LogCheck:
    """Verify a results file line by line; `planned`: the trial ids a row may name (None: any), or
    a mapping from each to the fields its row must hold, as JSON gives them back."""
    check = LogCheck()
    if path.exists() and not path.is_file():  # a FIFO would block the read; only the owner's appends need more
        raise LogError(f"{path} is not a regular file; remove it or choose another --out")
    if not path.exists():
        return check
    data = path.read_bytes()
    lines = data.split(b"\n")
    ends_cleanly = lines[-1] == b""
    if ends_cleanly:
        lines.pop()
    first_line: dict[str, int] = {}
    for number, line in enumerate(lines, start=1):
        if not line.strip():
            continue
        row, why = _judge(line, number, number == len(lines) and not ends_cleanly, planned, first_line)
        if row is None:
            check.rejected.append(Rejected(number, why, line.decode("utf-8", errors="backslashreplace")))
        else:
            first_line[row["id"]] = number
            check.rows[row["id"]] = row
            check.raw.append(line)
    check.tidy = data == b"".join(line + b"\n" for line in check.raw)
    return check


def read_rows(path: Path) -> list[dict]:
    """The accepted rows of a results file, in file order (any trial id; damage skipped)."""
    return list(check_log(path).rows.values())


def repair(folder: Path, check: LogCheck, results: str = RESULTS, rejected: str = REJECTED) -> None:
    """Move rejected lines to results.rejected.jsonl and leave results.jsonl its accepted lines (or
    those of another log of the folder's, `results`, and its `rejected`). Only the lock's holder may
    call this (see the module docstring)."""
    if check.tidy:
        return
    if check.rejected:
        refuse_special(folder / rejected)
        fd = os.open(folder / rejected, os.O_WRONLY | os.O_APPEND | os.O_CREAT | os.O_NOFOLLOW | os.O_CLOEXEC, 0o644)
        with os.fdopen(fd, "a", encoding="utf-8") as out:
            for r in check.rejected:
                out.write(json.dumps({"line": r.line, "reason": r.reason, "text": r.text}) + "\n")
            out.flush()
            os.fsync(out.fileno())
    tmp = folder / (results + ".tmp")
    tmp.unlink(missing_ok=True)  # a leftover (or a planted symlink) goes; the new file is made afresh
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW | os.O_CLOEXEC, 0o644)
    with os.fdopen(fd, "wb") as out:
        out.write(b"".join(line + b"\n" for line in check.raw))
        out.flush()
        os.fsync(out.fileno())
    os.replace(tmp, folder / results)
    _sync_dir(folder)


def _sync_dir(folder: Path) -> None:
    fd = os.open(folder, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


class Appender:
    """Appends sealed rows to results.jsonl, each whole and synced before the next."""

    def __init__(self, path: Path):
        refuse_special(path)
        self.fd = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_CREAT | os.O_NOFOLLOW | os.O_CLOEXEC, 0o644)

    def append(self, row: dict) -> None:
        data = memoryview((json.dumps(seal(row)) + "\n").encode())
        while data:  # one call for a regular file, short only if the disk is full
            data = data[os.write(self.fd, data):]
        os.fsync(self.fd)

    def close(self) -> None:
        os.close(self.fd)
