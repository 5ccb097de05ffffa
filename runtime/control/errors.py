"""The error a runtime part raises for a parameter it cannot run with.

It names the chart parameters at fault as a field, so whoever built the part from a chart (the trial
assembly) can point at the line that set them without reading the message."""

from __future__ import annotations

from proactive_hri.config.errors import InputError


class ParameterError(InputError, ValueError):
    """A parameter value a runtime part refuses. `parameters`: the chart parameters the message is
    about, the one to blame first (a `ValueError`, as it always was)."""

    def __init__(self, parameters: str | tuple[str, ...], message: str):
        self.parameters = (parameters,) if isinstance(parameters, str) else tuple(parameters)
        super().__init__(message)
