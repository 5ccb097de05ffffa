"""A trial on the (emulated) robot replays as it ran: the UR twin's recording -- its wrenches from the
UDP sensor stream at the robot's clock, its pose from RTDE -- fed back through the trial's chart
decides as recorded, period by period. Loopback only, on an address of its own."""

import importlib.util
import os
import socket
from pathlib import Path

import pytest

from proactive_hri.runtime.paths import specs_dir

HOST = os.environ.get("PROACTIVE_UR_REPLAY_HOST", "127.0.0.44")  # apart from the hardware tests' emulators
EMULATOR_CONFIG = specs_dir() / "hardware" / "ur10e_emulator.yaml"
FREEZE_TOLERANT = {"watchdog.min_frequency": 4.0, "checks.stale_cycles": 150, "sensor_stream.stale_after": 0.3}

pytestmark = [pytest.mark.hardware, pytest.mark.slow]


def _free_udp_port() -> int:
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


@pytest.fixture(scope="module")
def twin():
    if importlib.util.find_spec("rtde_control") is None:
        pytest.skip("ur_rtde is not installed")
    from proactive_hri.plant.ur.emulator import EmulatorOptions, EmulatorProcess, ports_free
    from proactive_hri.runtime.cli.ur import _plain
    from proactive_hri.runtime.partner_files import load_population

    problem = ports_free(HOST)
    if problem:
        pytest.skip(f"UR emulator ports unavailable: {problem}")
    spec = _plain(load_population("population", specs_dir(), None).spec)
    port = _free_udp_port()
    em = EmulatorProcess(EmulatorOptions(host=HOST, sensor_target=("127.0.0.1", port), twin={"population": spec})).start()
    em.sensor_port = port
    try:
        yield em
    finally:
        em.stop()


def test_a_twin_trial_replays_as_it_ran(twin, tmp_path):
    from proactive_hri.runtime.config import load_trial_config
    from proactive_hri.runtime.recording.metadata import trial_record
    from proactive_hri.runtime.replay import read, run_replay
    from proactive_hri.runtime.trial import run_trial

    config = load_trial_config(specs_dir() / "trials" / "ur10e_kcg.yaml")  # KCG toward g2
    twin.control.request("participant", commitment="soft", goal="g2", subject=1, seed=3)
    config.plant = {"kind": "ur", "hardware": str(EMULATOR_CONFIG), "host": HOST,
                    "overrides": {"sensor_stream.port": twin.sensor_port, "sensor_stream.source.host": HOST,
                                  **FREEZE_TOLERANT}}
    config.partner = None  # on the robot the partner is whoever holds the handle: the twin's participant
    config.overrides["sensor_timeout"] = FREEZE_TOLERANT["sensor_stream.stale_after"]
    result = run_trial(config)
    path = Path(tmp_path) / "ur.mcap"
    result.recorder.write(path, *trial_record(result))
    recorded = read(path)
    assert float(recorded.config["sensor_rate_hz"]) == 200.0  # the UDP stream's rate, as the adapter filtered it
    replay = run_replay(recorded)
    assert replay.faithful, replay.summary()["replay"]
    assert all(k is None for k in replay.signals.values()), replay.signals
    assert replay.result.summary()["transitions"] == result.summary()["transitions"]


STUDY = """study: rehearsal
doc: four trials of subject 0 on the twin
population: population
trials_per_subject: 4
seed: 5
roles:
  - {robot: hard, human: soft, trials: 1, different_goals: 0.0}
  - {robot: soft, human: soft, trials: 1, different_goals: 1.0}
  - {robot: soft, human: none, trials: 1}
  - {robot: follower, human: hard, trials: 1}
overrides: {sensor_timeout: 0.3}   # the runtime's own age check, as tolerant as the adapter's here
trial:
  limits: {duration: 15.0}
"""


@pytest.mark.deadline(300)
def test_a_robot_study_folder_replays_from_its_recordings(twin, tmp_path, cli):
    """A session on the twin, as an experimenter runs it, leaves a recording per trial; the folder
    replays from them, each trial as it ran."""
    import json
    import subprocess
    import sys

    import yaml

    hardware = yaml.safe_load(EMULATOR_CONFIG.read_text())
    hardware["robot"]["host"] = HOST
    hardware["sensor_stream"]["port"] = twin.sensor_port
    hardware["sensor_stream"]["source"]["host"] = HOST
    hardware["sensor_stream"]["stale_after"] = FREEZE_TOLERANT["sensor_stream.stale_after"]
    hardware["watchdog"]["min_frequency"] = FREEZE_TOLERANT["watchdog.min_frequency"]
    hardware["checks"]["stale_cycles"] = FREEZE_TOLERANT["checks.stale_cycles"]
    (tmp_path / "twin.yaml").write_text(yaml.safe_dump(hardware, sort_keys=False))
    (tmp_path / "rehearsal.yaml").write_text(STUDY)
    done = subprocess.run(
        [sys.executable, "-m", "proactive_hri", "study", "rehearsal.yaml", "--plant", "ur", "--host", HOST,
         "--hardware", "twin.yaml", "--subject", "0", "--participant", "emulated", "--yes", "--out", "robot"],
        cwd=tmp_path, capture_output=True, text=True, timeout=280)
    assert done.returncode == 0, done.stderr
    rows = [json.loads(line) for line in (tmp_path / "robot" / "results.jsonl").read_text().splitlines()]
    assert len(rows) == 4 and all(r.get("recording") for r in rows)
    code, out, err = cli("replay", tmp_path / "robot", "--overrides", "common.F_abort=32.0", "--json")
    assert code == 0, err
    replayed = [json.loads(line) for line in out.splitlines()]
    assert sorted(r["id"] for r in replayed) == sorted(r["id"] for r in rows)
    for r in replayed:
        assert r["replay"]["faithful"], (r["id"], r["replay"]["divergence"], r["replay"]["notes"])
    code, out, err = cli("replay", tmp_path / "robot", "--overrides", "common.F_abort=32.0")
    assert "(from their recordings)" in out and "0 would have decided differently" in out
