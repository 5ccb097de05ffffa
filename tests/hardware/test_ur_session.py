"""A robot study's session, run as an experimenter runs it -- `proactive study CONFIG --plant ur ...`
in a process of its own -- against the twin on loopback (`--participant emulated --yes`): the
emulated UR10e carrying the simulated tray, the card of each trial handed to the simulated
participant. A 4-trial study of subject 0 gives 4 verified rows with `plant: ur`, 4 MCAP recordings
with a wrench message in every recorded 500 Hz period, and a report with the simulated study's
figures beside (`--compare`); killed mid-trial and resumed, it ends with the same 4 rows, none
duplicated; the live page follows the trials; the folder replays from its recordings, each trial
deciding as it did (F_abort raised above every stretch: no decision changes)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from .conftest import EMULATOR_CONFIG, FREEZE_TOLERANT, start_twin

HOST = os.environ.get("PROACTIVE_UR_SESSION_HOST", "127.0.0.47")  # apart from the other modules' emulators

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
overrides: {sensor_timeout: %(stale)s}   # the runtime's own age check, as tolerant as the adapter's here
trial:
  limits: {duration: 15.0}
"""


@pytest.fixture(scope="module")
def twin():
    yield from start_twin(HOST)


@pytest.fixture
def folder(tmp_path, twin):
    """A folder outside the checkout with the study and a hardware config pointed at the twin."""
    hardware = yaml.safe_load(EMULATOR_CONFIG.read_text())
    hardware["robot"]["host"] = HOST
    hardware["sensor_stream"]["port"] = twin.sensor_port
    hardware["sensor_stream"]["source"]["host"] = HOST
    hardware["sensor_stream"]["stale_after"] = FREEZE_TOLERANT["sensor_stream.stale_after"]
    hardware["watchdog"]["min_frequency"] = FREEZE_TOLERANT["watchdog.min_frequency"]
    hardware["checks"]["stale_cycles"] = FREEZE_TOLERANT["checks.stale_cycles"]
    (tmp_path / "twin.yaml").write_text(yaml.safe_dump(hardware, sort_keys=False))
    (tmp_path / "rehearsal.yaml").write_text(STUDY % {"stale": FREEZE_TOLERANT["sensor_stream.stale_after"]})
    return tmp_path


def session(folder: Path, *extra: str) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "proactive_hri", "study", "rehearsal.yaml", "--plant", "ur", "--host", HOST,
         "--hardware", "twin.yaml", "--subject", "0", "--participant", "emulated", "--yes", "--out", "robot", *extra],
        cwd=folder, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def events(out: Path) -> list[dict]:
    log = out / "session.jsonl"
    return [json.loads(line) for line in log.read_text().splitlines() if line.endswith("}")] if log.exists() else []


def check_recording(path: Path) -> None:
    """Readable by the `mcap` package; a wrench message in every period the loop recorded, 2 ms apart."""
    from mcap.reader import make_reader

    stamps: dict[str, list[int]] = {}
    with open(path, "rb") as f:
        for _, channel, message in make_reader(f).iter_messages():
            stamps.setdefault(channel.topic, []).append(message.log_time)
    periods = stamps["/tray/pose"]
    assert len(periods) > 500  # a trial of more than a second
    for topic in ("/wrench/robot/raw", "/wrench/human/raw", "/wrench/robot/filtered", "/wrench/human/filtered"):
        assert stamps[topic] == periods, topic  # one message per recorded period, at its time
    steps = {b - a for a, b in zip(periods, periods[1:])}
    assert all(step % 2_000_000 == 0 and step > 0 for step in steps), sorted(steps)[:5]  # whole 500 Hz periods


def check_rows(out: Path, config_path: Path) -> dict:
    from proactive_hri.runtime.study.config import load_study_config
    from proactive_hri.runtime.study.log import check_log
    from proactive_hri.runtime.study.runner import Planned

    config = load_study_config(config_path)
    check = check_log(out / "results.jsonl", Planned(config))
    assert not check.rejected, check.rejected
    assert list(check.rows) == [t.id for t in config.subject_tasks(0)]
    for row in check.rows.values():
        assert row["plant"] == "ur" and row["host"] == HOST and row["participant"] == "emulated", row
        assert row["error"] is None and row["class"] is not None, row  # judged by the card's partner
        check_recording(out / row["recording"])
    return check.rows


def free_tcp_port() -> int:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def live_state(port: int) -> dict | None:
    import urllib.request

    try:
        with urllib.request.urlopen(f"http://127.0.0.1:{port}/state", timeout=1.0) as answer:
            return json.loads(answer.read())
    except OSError:
        return None


@pytest.mark.hardware
@pytest.mark.deadline(240)
def test_a_session_on_the_twin_killed_mid_trial_and_resumed_ends_with_every_row_once(folder):
    out = folder / "robot"
    port = free_tcp_port()
    first = session(folder, "--live", f"127.0.0.1:{port}")
    times = []
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and sum(e["event"] == "begin" for e in events(out)) < 2:
            assert first.poll() is None, first.communicate()
            state = live_state(port)
            if state and state.get("signals"):
                times.append(state["t"])
            time.sleep(0.05)
        assert len(set(times)) > 3, times  # the live page followed the trial: its time advanced
        time.sleep(1.0)  # the second trial under way: the arm moves with the tray
        first.send_signal(signal.SIGKILL)
        first.wait(10)
    finally:
        if first.poll() is None:
            first.kill()
    assert [e["event"] for e in events(out)][-1] == "begin"  # killed mid-trial, its end never logged
    sim = subprocess.run([sys.executable, "-m", "proactive_hri", "study", "rehearsal.yaml", "--out", "sim", "--quiet",
                          "--workers", "1"], cwd=folder, capture_output=True, text=True, timeout=120)
    assert sim.returncode == 0, sim.stderr  # the same plan in simulation, for the report's comparison column
    resumed = session(folder, "--resume", "--compare", "sim")
    stdout, stderr = resumed.communicate(timeout=180)
    assert resumed.returncode == 0, stdout + stderr
    rows = check_rows(out, folder / "rehearsal.yaml")
    assert "session of subject 0: done; 4 of 4 planned trials counted" in stdout, stdout
    interrupted = [e for e in events(out) if e["event"] == "interrupted"]
    assert len(interrupted) == 1 and "killed" in interrupted[0]["reason"]
    assert rows[interrupted[0]["trial"]]["attempt"] == 2  # the killed trial ran again, once
    report = json.loads((out / "report.json").read_text())
    assert report["complete"] is True and report["compare"], report.keys()
    text = (out / "report.md").read_text()
    assert "robot study" in text.lower() and "simulated" in text, text[:800]
    replay = subprocess.run([sys.executable, "-m", "proactive_hri", "replay", "robot", "--overrides",
                             "common.F_abort=32.0", "--json"], cwd=folder, capture_output=True, text=True, timeout=120)
    assert replay.returncode == 0, replay.stderr
    replayed = [json.loads(line) for line in replay.stdout.splitlines()]
    assert sorted(r["id"] for r in replayed) == sorted(rows)  # from each trial's recording, as it ran:
    assert all(r["replay"]["faithful"] for r in replayed), [r["replay"] for r in replayed]


@pytest.mark.hardware
@pytest.mark.deadline(180)
def test_an_experimenter_at_the_console_repeats_skips_and_quits(folder):
    """Keys typed at the console (standard input), as an experimenter types them, against the twin."""
    out = folder / "robot"
    keys = "s\nr\nshe let go too early\nk\nthe participant asked for a break\ns\nq\n"
    run = subprocess.run(
        [sys.executable, "-m", "proactive_hri", "study", "rehearsal.yaml", "--plant", "ur", "--host", HOST,
         "--hardware", "twin.yaml", "--subject", "0", "--participant", "emulated", "--out", "robot"],
        cwd=folder, input=keys, capture_output=True, text=True, timeout=150)
    assert run.returncode == 0, run.stdout + run.stderr
    assert "1 of this subject's still to run: continue with --resume" in run.stdout, run.stdout
    assert run.stdout.count("==== TRIAL") == 5 and "for the participant:" in run.stdout  # t0, t1 (repeat), t1 (skip), t2, t3 (quit)
    from proactive_hri.runtime.study.config import load_study_config
    from proactive_hri.runtime.study.log import check_log
    from proactive_hri.runtime.study.runner import Planned

    t0, t1, t2, _ = (t.id for t in load_study_config(folder / "rehearsal.yaml").subject_tasks(0))
    rows = check_log(out / "results.jsonl", Planned(load_study_config(folder / "rehearsal.yaml"))).rows
    assert {t: r["attempt"] for t, r in rows.items()} == {t0: 2, t2: 1}
    marks = [(e["event"], e["trial"], e.get("reason")) for e in events(out) if e["event"] in ("repeat", "skip")]
    assert marks == [("repeat", t0, "she let go too early"), ("skip", t1, "the participant asked for a break")]
