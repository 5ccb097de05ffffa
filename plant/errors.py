"""The errors a plant, goal layout or partner raises for a config it cannot use."""

from proactive_hri.config.errors import InputError


class PlantConfigError(ValueError, InputError):
    """`key` is the offending key, dotted, relative to the config section being read
    (e.g. `tray.mass` under `plant`, `distance` under `goals`, `goal` under `partner`)."""

    def __init__(self, message: str, key: str | None = None):
        self.key = key
        super().__init__(message)


class PartnerConfigError(PlantConfigError):
    """A partner config that cannot be used; `key` is the offending key (dotted, under `partner`)."""
