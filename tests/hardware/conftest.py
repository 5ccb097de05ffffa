"""Fixtures for the UR adapter tests: one loopback emulator per module, on its own loopback address.

The emulator binds the UR's fixed ports (ur_rtde cannot be pointed elsewhere) on
`PROACTIVE_UR_TEST_HOST` (127.0.0.42 by default), so it does not collide with an emulator a
developer runs on 127.0.0.1. Tests that need it skip, with the reason, when ur_rtde is not
importable or the ports are taken. Every hardware test runs under a hard deadline
(faulthandler): a call stuck inside ur_rtde holds the GIL, so nothing softer could end it.
"""

from __future__ import annotations

import faulthandler
import importlib.util
import os
import socket
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
EMULATOR_CONFIG = ROOT / "specs" / "hardware" / "ur10e_emulator.yaml"
HOST = os.environ.get("PROACTIVE_UR_TEST_HOST", "127.0.0.42")
UNREACHABLE = "127.0.0.50" if HOST != "127.0.0.50" else "127.0.0.49"  # a loopback address nothing serves
TEST_DEADLINE = 25.0  # s, per test
PORTS_WAIT = 5.0  # s a test waits for its loopback ports (an emulator that just stopped may still hold them) before it skips
# A virtual machine on a CPU quota is frozen whole, now and then, for up to its host's 100 ms
# accounting period (measured here: a 1 ms sleep loop in an idle process sees 100 ms gaps on
# 100 ms boundaries while the suite runs). Emulator and client freeze together, but a real robot
# never does, so its silence checks fire; and on a loaded machine either can wait longer than
# 20 ms for a core. Tests get checks that outlast both: those that time the watchdog time it at
# these values, and a test that needs a tight value (a stale sensor within 100 ms) passes its own.
FREEZE_TOLERANT = {"watchdog.min_frequency": 4.0, "checks.stale_cycles": 150, "sensor_stream.stale_after": 0.3}


def free_udp_port() -> int:
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


def _skip_reason(host: str) -> str | None:
    if importlib.util.find_spec("rtde_control") is None:
        return "ur_rtde is not installed (pip install 'proactive-hri[hardware]')"
    from proactive_hri.plant.ur.emulator import ports_free

    problem = ports_free(host, within=PORTS_WAIT)
    return f"UR emulator ports unavailable: {problem}" if problem else None


def population_spec() -> dict:
    """The shipped population as plain JSON values, as `ur-emulator --partner human` hands it to the twin."""
    from proactive_hri.runtime.cli.ur import _plain
    from proactive_hri.runtime.partner_files import load_population

    return _plain(load_population("population", ROOT, None).spec)


def start_twin(host: str):
    """An emulator carrying the twin (the population's participants) on `host`, its sensor stream sent to a
    free loopback port (`.sensor_port`); for a module fixture: `yield from start_twin(HOST)`."""
    reason = _skip_reason(host)
    if reason:
        pytest.skip(reason)
    from proactive_hri.plant.ur.emulator import EmulatorOptions, EmulatorProcess

    port = free_udp_port()
    em = EmulatorProcess(EmulatorOptions(host=host, sensor_target=("127.0.0.1", port),
                                         twin={"population": population_spec()})).start()
    em.sensor_port = port
    try:
        yield em
    finally:
        em.stop()


@pytest.fixture(autouse=True)
def _hard_deadline(request):
    if request.node.get_closest_marker("hardware") is None:
        yield
        return
    longer = request.node.get_closest_marker("deadline")  # a whole session of trials: @pytest.mark.deadline(120)
    faulthandler.dump_traceback_later(longer.args[0] if longer else TEST_DEADLINE, exit=True)
    try:
        yield
    finally:
        faulthandler.cancel_dump_traceback_later()


@pytest.fixture(scope="module")
def emulator():
    reason = _skip_reason(HOST)
    if reason:
        pytest.skip(reason)
    from proactive_hri.plant.ur.emulator import EmulatorOptions, EmulatorProcess

    sensor_port = free_udp_port()
    em = EmulatorProcess(EmulatorOptions(host=HOST, sensor_target=("127.0.0.1", sensor_port))).start()
    em.sensor_port, em.host, em.config_path = sensor_port, HOST, EMULATOR_CONFIG
    try:
        yield em
    finally:
        em.stop()


@pytest.fixture
def emu(emulator):
    """The module's emulator, back to a clean state: no stops, no forces, link up, sensors on."""
    c = emulator.control
    c.request("clear_stops")
    c.request("set_tcp_force", wrench=[0.0] * 6)
    for sensor in (0, 1):
        c.request("set_sensor", sensor=sensor, wrench=[0.0] * 6)
    c.request("pause_sensor", seconds=0.0)
    return emulator


@pytest.fixture
def ur_config(emu):
    """`ur_config({"limits.speed": 0.2, ...})`: the emulator's hardware config, pointed at it, with
    silence checks that outlast a frozen machine unless the overrides say otherwise."""
    from proactive_hri.plant.ur.config import load_hardware_config

    def make(overrides: dict | None = None):
        values = {"robot.host": HOST, "sensor_stream.port": emu.sensor_port, "sensor_stream.source.host": HOST,
                  **FREEZE_TOLERANT}
        values.update(overrides or {})
        return load_hardware_config(EMULATOR_CONFIG, values)

    return make


@pytest.fixture
def kcg_with_a_person(emu, monkeypatch):
    """`kcg_with_a_person.run()`: the shipped KCG trial on the module's emulator (silence checks
    that outlast a frozen machine: a whole trial through the runtime is the point, not their 20 ms), and
    a person who pushes 6 N toward g2 once the plant has reset (its bias is taken then), however long
    that takes (`.config` to change it first). An adapter stop fails the test with what the emulated
    controller saw."""
    import threading
    from types import SimpleNamespace

    from proactive_hri.plant.ur import UrFault, UrPlant
    from proactive_hri.runtime.config import load_trial_config
    from proactive_hri.runtime.trial import run_trial

    reset_done = threading.Event()
    real_reset = UrPlant.reset

    def reset(self, start):
        sample = real_reset(self, start)
        reset_done.set()
        return sample

    monkeypatch.setattr(UrPlant, "reset", reset)
    config = load_trial_config(EMULATOR_CONFIG.parents[1] / "trials" / "ur10e_kcg.yaml")
    config.plant = {"kind": "ur", "hardware": str(EMULATOR_CONFIG), "host": HOST,
                    "overrides": {"sensor_stream.port": emu.sensor_port, "sensor_stream.source.host": HOST,
                                  **FREEZE_TOLERANT}}
    config.overrides["sensor_timeout"] = FREEZE_TOLERANT["sensor_stream.stale_after"]  # the runtime's own age check
    config.duration = 10.0

    def person():
        reset_done.wait(20)
        emu.control.request("set_sensor", sensor=1, wrench=[6.0, 0, 0, 0, 0, 0])  # pushes toward g2

    def run():
        emu.control.request("set_sensor", sensor=1, wrench=[0.0] * 6)  # no hand on the tray before the reset
        threading.Thread(target=person, daemon=True).start()
        try:
            return run_trial(config)
        except UrFault as fault:
            pytest.fail(f"{fault}; emulator log: {emu.control.state()['log'][-8:]}")

    return SimpleNamespace(config=config, run=run)
