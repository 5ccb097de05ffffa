"""The UR10e adapter: a `Plant` over ur_rtde, its force sources and frames, and a loopback
emulator of the UR controller. ur_rtde is imported only when a `UrPlant` is made, and the
hardware config (whose YAML reader brings the statecharts package) only when asked for: the
emulator's own process needs neither, and a loaded machine makes a test wait for its start."""

from importlib import import_module

_MODULES = {"HardwareConfig": "config", "HardwareConfigError": "config", "HardwareError": "config",
            "check_limits": "config", "load_hardware_config": "config",
            "UrPlant": "plant", "UrFault": "plant", "make_ur_plant": "factory"}

__all__ = list(_MODULES)


def __getattr__(name):
    if name not in _MODULES:
        raise AttributeError(name)
    return getattr(import_module(f".{_MODULES[name]}", __name__), name)
