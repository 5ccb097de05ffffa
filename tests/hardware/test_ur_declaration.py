"""The hardware config is declared once (plant/ur/config.py, HARDWARE): the loader that `run` and
`--dry-run` use reads every key by it, and `check` and the JSON Schema are made from it, so a value
past a declared bound is refused by both at its key, and both know the same keys."""

from __future__ import annotations

import pytest

from proactive_hri.plant.ur import HardwareConfigError, load_hardware_config
from proactive_hri.plant.ur.config import _HELD, HARDWARE
from proactive_hri.runtime.schemas import KINDS
from proactive_hri.config import fields
from proactive_hri.config.fields import Map, Num
from proactive_hri.config.source import load_yaml

from .conftest import ROOT

UR10E = ROOT / "specs" / "hardware" / "ur10e.yaml"


def _numbers(declared: Map, tree: dict, prefix: str = ""):
    """(dotted key, its declaration) of every number the shipped config sets."""
    for name, item in declared.fields.items():
        key = f"{prefix}{name}"
        if isinstance(item, Map) and isinstance(tree.get(name), dict):
            yield from _numbers(item, tree[name], key + ".")
        elif isinstance(item, Num) and name in tree:
            yield key, item


SHIPPED = load_yaml(UR10E)
PAST = []  # (key, a value past one of its declared bounds that no limit check holds)
for key, declared in _numbers(HARDWARE, SHIPPED):
    held = _HELD.get(key, ())
    if declared.maximum is not None and "maximum" not in held:
        PAST.append((key, declared.maximum * 2 + 1))
    low = declared.above if declared.above is not None else declared.minimum
    if low is not None and "minimum" not in held:
        PAST.append((key, low - 1))


def test_the_schema_kind_is_the_loaders_declaration():
    assert KINDS["hardware"][0] is HARDWARE
    assert len(PAST) > 40  # every number of the shipped config is bounded on some side


@pytest.mark.parametrize("key, value", PAST, ids=[f"{k}={v:g}" for k, v in PAST])
def test_a_value_past_a_declared_bound_is_refused_by_the_loader_and_by_check_at_its_key(key, value):
    if key.endswith(".id") or key in ("robot.controller.max_major", "sensor_stream.port", "sensor_stream.source.port",
                                      "sensor_stream.bias_samples", "checks.stale_cycles"):
        value = int(value)
    with pytest.raises(HardwareConfigError) as info:
        load_hardware_config(UR10E, {key: value})
    assert info.value.hardware_key == key, str(info.value)
    tree = load_yaml(UR10E)
    *parents, last = key.split(".")
    node = tree
    for part in parents:
        node = node[part]
    node[last] = value
    assert key in {p.key for p in fields.check(HARDWARE, tree)}


def test_every_declared_key_is_one_the_loader_knows():
    """An unknown key is refused by the loader naming the declared keys of its section, all of them."""
    with pytest.raises(HardwareConfigError) as info:
        load_hardware_config(UR10E, {"limits.bogus": 1.0})
    assert f"expected one of: {', '.join(sorted(HARDWARE.fields['limits'].fields))}" in str(info.value)
