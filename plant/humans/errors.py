"""The one error a human-partner config can raise, located when the caller's mapping knows where.

`plant/` reads no chart or trial file (it may import only the config layer, `proactive_hri.config`); the runtime hands it `config.source.LocDict`s,
which answer `at(key)` with a `file:line:col`. The error asks the mapping duck-typed, so a plain
dict gives a key-only message and a loaded file gives `file:line:col: key: message`.
"""

from __future__ import annotations

from ..errors import PartnerConfigError


class HumanConfigError(PartnerConfigError):
    """A human-partner parameter that cannot be used.

    `key` is dotted and relative to the trial's `partner:` mapping (`commitment`,
    `parameters.stiffness`), as `PartnerConfigError` has it, so the runtime can point at the
    trial file; `where` is the position (a `config.source.Where`, or anything whose `str()`
    is `file:line:col`) when the value came from elsewhere (a line of the population file). The message names the offending key itself; `str()` is one line."""

    def __init__(self, message: str, key: str | None = None, where=None):
        self.message = message
        self.where = where
        super().__init__(message, key)
        self.args = (self.line(),)

    def line(self) -> str:
        return f"{self.where}: {self.message}" if self.where else self.message


def located(mapping, key):
    """The position of `key` in `mapping` if the mapping records positions, else None."""
    at = getattr(mapping, "at", None)
    if at is None:
        return None
    try:
        return at(key)
    except Exception:  # a mapping that records positions differently: no location, still an error
        return None
