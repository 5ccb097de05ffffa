"""`plant: {kind: ur, ...}` in a trial config -> a `UrPlant`.

Keys: `hardware` (the hardware config, default specs/hardware/ur10e.yaml; relative paths are
tried from the working directory, then from the project root), `host` (overrides robot.host),
`overrides` (dotted hardware-config keys, e.g. {limits.speed: 0.2}), `limits` (the trial's own
speed / acceleration / yaw_rate, which must fit within the hardware limits). The partner is the
person at the handle: a simulated partner is refused.
"""

from __future__ import annotations

from pathlib import Path

from ..errors import PlantConfigError
from .config import check_limits, load_hardware_config

DEFAULT_HARDWARE = "specs/hardware/ur10e.yaml"
KEYS = ("kind", "hardware", "host", "overrides", "limits")
PROJECT_ROOT = Path(__file__).resolve().parents[2]


def hardware_path(name: str) -> Path:
    path = Path(name)
    if path.is_absolute() or path.exists():
        return path
    return PROJECT_ROOT / path


def load_for_trial(config: dict):
    """The checked hardware config a trial's `plant` section asks for (connects to nothing)."""
    unknown = sorted(set(config) - set(KEYS))
    if unknown:
        raise PlantConfigError(f"unknown key {unknown[0]!r} (expected: {', '.join(KEYS)})", unknown[0])
    overrides = dict(config.get("overrides") or {})
    if config.get("host"):
        overrides["robot.host"] = str(config["host"])
    hardware = load_hardware_config(hardware_path(str(config.get("hardware") or DEFAULT_HARDWARE)), overrides)
    check_limits(hardware, config.get("limits") or None)
    return hardware


def make_ur_plant(config: dict, goals, partner_config: dict | None, rng=None):
    if partner_config and partner_config.get("kind", "none") != "none":
        raise PlantConfigError("on the UR the partner is the person at the handle: use `partner: {kind: none}` "
                               f"(got kind {partner_config.get('kind')!r})", "kind")
    from .plant import UrPlant  # the adapter only for a UR plant

    return UrPlant(load_for_trial(config), goals)
