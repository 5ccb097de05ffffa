"""No value in a hardware config (or a chart's abort ramp) can switch a stop off: every value that
bounds how soon the arm stops has a floor or a ceiling, and past it is an error at file:line:col,
from the loader (`run`, `--dry-run`) and from `proactive check` alike (exit 2, one line). And the
sensor stream's own settings: the source, the interface bound, the shared key file."""

from __future__ import annotations

import os
import re
import subprocess
import sys

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from proactive_hri.plant.ur import HardwareConfigError, load_hardware_config
from proactive_hri.plant.ur import config as bounds

from .conftest import EMULATOR_CONFIG, FREEZE_TOLERANT, ROOT

UR10E = ROOT / "specs" / "hardware" / "ur10e.yaml"

# key -> (values past its bound, given the shipped limits.speed 0.3 m/s and 500 Hz)
PAST = {
    "watchdog.min_frequency": st.floats(1e-300, bounds.MIN_WATCHDOG * (1 - 1e-6)),
    "limits.stop_deceleration": st.floats(1e-300, 1.0 * (1 - 1e-6)),
    "limits.acceleration": st.floats(1e-300, 0.3 * (1 - 1e-6)),
    "limits.workspace_radius": st.floats(bounds.MAX_WORKSPACE_RADIUS * (1 + 1e-6), 99.0),
    "sensor_stream.stale_after": st.floats(bounds.PROMPT * (1 + 1e-6), 59.0),
    "checks.stale_cycles": st.integers(151, 100_000),
    "robot.frequency": st.one_of(st.floats(1.0, 124.9), st.floats(500.1, 9999.0)),
}


def _written(tmp_path, key: str, value) -> "os.PathLike":
    """ur10e.yaml with `key` set to `value` in the file itself, so `check` reads it too."""
    section, name = key.split(".")
    lines = UR10E.read_text().splitlines()
    inside = False
    for i, line in enumerate(lines):
        if not line.startswith(" "):
            inside = line.startswith(f"{section}:")
        elif inside and line.startswith(f"  {name}:"):
            lines[i] = f"  {name}: {value!r}"
            break
    else:
        raise AssertionError(f"{key} not in {UR10E}")
    path = tmp_path / "hw.yaml"
    path.write_text("\n".join(lines) + "\n")
    return path


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.data())
def test_a_value_past_its_stop_bound_is_an_error_at_its_line_and_column(tmp_path, data):
    key = data.draw(st.sampled_from(sorted(PAST)))
    value = data.draw(PAST[key])
    path = _written(tmp_path, key, value)
    with pytest.raises(HardwareConfigError) as info:
        load_hardware_config(path)
    message = str(info.value)
    assert re.match(rf"{re.escape(str(path))}:\d+:\d+: {re.escape(key)}: ", message), message
    assert info.value.hardware_key == key and "\n" not in message


@pytest.mark.parametrize("key, value", [("watchdog.min_frequency", 0.001), ("limits.stop_deceleration", 1.0e-12),
                                        ("sensor_stream.stale_after", 60.0), ("checks.stale_cycles", 100_000)])
def test_check_refuses_what_the_audit_found(tmp_path, key, value):
    path = _written(tmp_path, key, value)
    out = subprocess.run([sys.executable, "-c", "import sys; from runtime.cli.main import main; sys.exit(main())",
                          "check", str(path)], capture_output=True, text=True, cwd=ROOT, timeout=60)
    assert out.returncode == 2, out
    first = out.stdout.strip().splitlines()[0] if out.stdout.strip() else out.stderr.strip().splitlines()[0]
    assert re.match(rf"{re.escape(str(path))}:\d+:\d+: {re.escape(key)}: ", first), (out.stdout, out.stderr)
    assert "Traceback" not in out.stdout + out.stderr


@pytest.mark.parametrize("key, value", [("watchdog.min_frequency", 0.001), ("limits.stop_deceleration", 1.0e-12)])
def test_dry_run_refuses_them_before_connecting(tmp_path, key, value):
    path = _written(tmp_path, key, value)
    out = subprocess.run([sys.executable, "-c", "import sys; from runtime.cli.main import main; sys.exit(main())",
                          "run", str(ROOT / "specs" / "trials" / "ur10e_kcg.yaml"), "--hardware", str(path),
                          "--host", "127.0.0.1", "--dry-run"], capture_output=True, text=True, cwd=ROOT, timeout=60)
    assert out.returncode == 2 and key in out.stderr and "Traceback" not in out.stderr, out


def test_the_stop_deceleration_is_never_gentler_than_the_drive():
    with pytest.raises(HardwareConfigError, match="limits.stop_deceleration"):
        load_hardware_config(UR10E, {"limits.acceleration": 3.0, "limits.stop_deceleration": 2.5})
    with pytest.raises(HardwareConfigError, match="limits.stop_deceleration"):  # 0.6 m/s from limits.speed 0.6
        load_hardware_config(UR10E, {"safety.tool_speed": 0.8, "limits.speed": 0.6, "limits.stop_deceleration": 1.5})
    load_hardware_config(UR10E, {"safety.tool_speed": 0.8, "limits.speed": 0.6, "limits.stop_deceleration": 2.0})


def test_the_tests_freeze_tolerant_values_are_within_the_bounds():
    config = load_hardware_config(EMULATOR_CONFIG, FREEZE_TOLERANT)
    assert config.watchdog_min_frequency == FREEZE_TOLERANT["watchdog.min_frequency"]


@pytest.mark.parametrize("override, words", [
    ({"common.abort_stop_time": 1.5}, "abort_stop_time <= 1.0"),
    ({"common.sensor_timeout": 0.5}, "sensor_timeout <= 0.3"),
])
def test_the_abort_ramp_and_the_runtime_stale_check_are_bounded(override, words):
    from proactive_hri.runtime.config import load_trial_config
    from proactive_hri.runtime.trial import trial_behaviour

    config = load_trial_config(ROOT / "specs" / "trials" / "ur10e_kcg.yaml")
    config.overrides.update({k.split(".", 1)[1]: v for k, v in override.items()})
    with pytest.raises(Exception, match=re.escape(words)):
        trial_behaviour(config)


# ---- the sensor stream's settings ----
def test_binding_every_interface_needs_saying_so(tmp_path):
    path = tmp_path / "hw.yaml"
    path.write_text(UR10E.read_text().replace("  bind: 192.168.1.2 ", "  bind: 0.0.0.0     "))
    with pytest.raises(HardwareConfigError, match=r"hw.yaml:\d+:\d+: sensor_stream.bind: 0.0.0.0 listens on every"):
        load_hardware_config(path)
    config = load_hardware_config(UR10E, {"sensor_stream.bind": "0.0.0.0", "sensor_stream.allow_any_interface": True})
    assert config.sensor_stream.bind == "0.0.0.0"


@given(st.one_of(st.text(max_size=20), st.integers(), st.just("localhost"), st.just("::1"), st.just("256.1.1.1")))
def test_addresses_are_ipv4_literals_never_names(value):
    for key in ("sensor_stream.bind", "sensor_stream.source.host"):
        with pytest.raises(HardwareConfigError, match=re.escape(key)):
            load_hardware_config(UR10E, {key: value})


def _key_file(tmp_path, text: str, mode: int = 0o600):
    path = tmp_path / "sensor.key"
    path.write_text(text)
    os.chmod(path, mode)
    return path


def test_a_key_file_is_read_and_never_shown(tmp_path):
    key = "a1" * 32
    config = load_hardware_config(UR10E, {"sensor_stream.key_file": str(_key_file(tmp_path, key + "\n"))})
    assert config.sensor_stream.key == bytes.fromhex(key)
    assert key not in repr(config) and key not in repr(config.sensor_stream)


@pytest.mark.parametrize("text, mode, words", [
    ("a1" * 32, 0o644, "can be read by others"),
    ("a1" * 7, 0o600, "hex digits"),
    ("zz" * 32, 0o600, "other than hex"),
])
def test_a_bad_key_file_is_one_line_without_its_content(tmp_path, text, mode, words):
    _key_file(tmp_path, text, mode)
    config = tmp_path / "hw.yaml"
    config.write_text(UR10E.read_text().replace("  key_file: null", "  key_file: sensor.key"))
    with pytest.raises(HardwareConfigError, match=rf"^{re.escape(str(config))}:\d+:\d+: sensor_stream.key_file: ") as info:
        load_hardware_config(config)
    assert words in str(info.value) and text not in str(info.value)


def test_an_overridden_value_is_not_blamed_on_the_file():
    with pytest.raises(HardwareConfigError) as info:
        load_hardware_config(UR10E, {"watchdog.min_frequency": 0.001})
    assert str(info.value).startswith(f"{UR10E}: watchdog.min_frequency: ") and "set by an override" in str(info.value)
    assert info.value.key == "overrides.watchdog.min_frequency"  # where a trial's plant section locates it


def test_a_key_file_that_is_a_fifo_or_missing_is_refused_without_blocking(tmp_path):
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo, 0o600)
    with pytest.raises(HardwareConfigError, match="not a regular file"):
        load_hardware_config(UR10E, {"sensor_stream.key_file": str(fifo)})
    with pytest.raises(HardwareConfigError, match="cannot read"):
        load_hardware_config(UR10E, {"sensor_stream.key_file": str(tmp_path / "nope")})


def test_a_relative_key_file_is_found_beside_the_config(tmp_path):
    key = "0f" * 16
    _key_file(tmp_path, key)
    path = tmp_path / "hw.yaml"
    path.write_text(UR10E.read_text().replace("  key_file: null", "  key_file: sensor.key"))
    assert load_hardware_config(path).sensor_stream.key == bytes.fromhex(key)


@pytest.mark.parametrize("command", ["check", "run"])
def test_a_trials_override_past_a_bound_is_located_at_the_override(tmp_path, command):
    trial = tmp_path / "trial.yaml"
    text = (ROOT / "specs" / "trials" / "ur10e_kcg.yaml").read_text()
    trial.write_text(text.replace("  hardware: specs/hardware/ur10e.yaml",
                                  f"  hardware: {EMULATOR_CONFIG}\n  overrides: {{watchdog.min_frequency: 0.001}}"))
    line = next(i for i, text in enumerate(trial.read_text().splitlines(), 1) if "overrides:" in text)
    args = ["check", str(trial)] if command == "check" else ["run", str(trial), "--dry-run"]
    out = subprocess.run([sys.executable, "-c", "import sys; from runtime.cli.main import main; sys.exit(main())",
                          *args], capture_output=True, text=True, cwd=ROOT, timeout=60)
    assert out.returncode == 2, out
    text = out.stdout + out.stderr
    assert f"{trial}:{line}:3: " in text and "watchdog.min_frequency" in text and "Traceback" not in text, text
