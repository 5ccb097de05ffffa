"""Property-based verification of behaviours: properties as YAML, scenarios as hypothesis strategies.

The public API (imported lazily, so `runtime.schemas` may import the properties declaration):

- `load_properties(path, chart=None)` -> `PropertyFile`: a `*.props.yaml` checked and compiled;
- `scenarios(properties=None, **given)`: a hypothesis strategy of `Scenario`s;
- `run_scenario(scenario, chart)` -> `Trace`: the trial, with typed accessors (`trace.stretch`, ...);
- `check_trace(properties, trace)`: each property's `Violation`, None, or 'n/a';
- `verify(chart, properties=None, ...)` -> `Report`: hypothesis tries to break each property;
- `proactive_hri.runtime.verify.pytest_plugin`: fixtures for a user's own tests.
"""

_EXPORTS = {
    "load_properties": "properties", "PropertyFile": "properties", "Property": "properties",
    "Violation": "properties", "check_trace": "properties",
    "Scenario": "scenario", "scenarios": "scenario", "run_scenario": "scenario",
    "Trace": "signals", "verify": "runner", "Report": "runner",
}
__all__ = sorted(_EXPORTS)


def __getattr__(name):
    if name in _EXPORTS:
        import importlib

        return getattr(importlib.import_module(f".{_EXPORTS[name]}", __name__), name)
    raise AttributeError(name)
