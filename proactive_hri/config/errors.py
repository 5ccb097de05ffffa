"""The root of every error proactive raises on purpose, and its two branches the command line maps.

- `InputError`: what a user handed proactive cannot be used -- a file (located at its
  `file:line:col`), a flag, a folder, a request to the emulator. The command prints it as one
  line and exits 2; nothing was written.
- `RobotStopped`: the robot adapter stopped the arm (a fault, a stop, a lost link). Exit 1.
- `WriteRefused`: the disk refused a write (full, a size limit, a quota, read-only); the line says
  what was kept and how to go on. Exit 1, as for any write the disk refuses: the input was fine.

Every other `ProactiveError` is a fault of a run (a chart that never settles, a side process that
died): the command says so in one line too. Errors that are also a built-in kind (`ValueError`,
`LookupError`, `RuntimeError`) keep it, so callers that catch those still do.
"""

from __future__ import annotations


class ProactiveError(Exception):
    """Raised by proactive on purpose; never a bug's traceback."""


class InputError(ProactiveError):
    """An input that cannot be used: one line, exit 2."""


class RobotStopped(ProactiveError):
    """The robot adapter stopped the arm: exit 1."""


class WriteRefused(ProactiveError):
    """A write the disk refused, with what was kept: exit 1."""
