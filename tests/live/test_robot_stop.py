"""A UR trial on the loopback emulator, watched and stopped from the live page in a real browser:
the page has the Stop button and says it is no safety function; pressed, the trial stops as Ctrl-C
stops it (the adapter's speedStop and stopScript, the plant closed), the command says so in one
line and exits 130."""

from __future__ import annotations

import faulthandler
import importlib.util
import ipaddress
import json
import os
import shutil
import signal

import pytest

from .conftest import ROOT, proactive, url_from

pytestmark = [pytest.mark.hardware, pytest.mark.slow]

EMULATOR_CONFIG = ROOT / "specs" / "hardware" / "ur10e_emulator.yaml"
HOST = str(ipaddress.ip_address(os.environ.get("PROACTIVE_UR_TEST_HOST", "127.0.0.42")) + 10)  # beside the others' emulators
SPEED_STOP, STOP_SCRIPT = 15, 255  # the emulator's command numbers (plant/ur/sim_controller.py)
# Silence checks that outlast a frozen, loaded machine (as the hardware tests' conftest has them).
TOLERANT = {"watchdog.min_frequency": 4.0, "checks.stale_cycles": 150, "sensor_stream.stale_after": 0.3}
PORTS_WAIT = 5.0  # s to wait for the ports (an emulator that just stopped may still hold them) before skipping


def _emulator():
    if importlib.util.find_spec("rtde_control") is None:
        pytest.skip("ur_rtde is not installed (pip install -e '.[test]')")
    from proactive_hri.plant.ur.emulator import EmulatorOptions, EmulatorProcess, ports_free

    problem = ports_free(HOST, within=PORTS_WAIT)
    if problem:
        pytest.skip(f"UR emulator ports unavailable: {problem}")
    return EmulatorProcess(EmulatorOptions(host=HOST)).start()


def _trial(tmp_path) -> str:
    """The shipped UR trial on the emulator, forces from the UR's TCP sensor, nobody grasping: the arm
    holds still until stopped."""
    text = (ROOT / "specs" / "trials" / "ur10e_kcg.yaml").read_text()
    overrides = {"forces.robot": {"source": "ur_tcp"}, "forces.human": {"source": "none"}, **TOLERANT}
    text = text.replace("  hardware: specs/hardware/ur10e.yaml",
                        f"  hardware: {EMULATOR_CONFIG}\n  host: {HOST}\n  overrides: {json.dumps(overrides)}")
    text = text.replace("limits: {duration: 30.0}", "limits: {duration: 60.0}")
    path = tmp_path / "trial.yaml"
    path.write_text(text)
    return str(path)


def test_the_page_stops_a_robot_trial_as_ctrl_c_does(page, tmp_path, artifacts):
    trial = _trial(tmp_path)
    emulator = _emulator()
    # Started with Ctrl-C ignored, as a script's `&` starts it (and as a test runner's worker may
    # pass on): the Stop button must work all the same.
    run = proactive("run", trial, "--live", "127.0.0.1:0", cwd=tmp_path, env={**os.environ, "TMPDIR": str(tmp_path)},
                    preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_IGN))
    try:
        url = url_from(run.stderr)
        page.goto(url)
        page.wait_for_selector("#stop", state="visible")
        assert "not a safety function" in page.inner_text("#safety-note")
        assert "emergency stop" in page.inner_text("#safety-note")
        page.wait_for_function("window.proactive.frames.length > 10")  # the 500 Hz loop runs on the robot
        assert emulator.control.state()["program_running"]
        page.wait_for_function("Number(document.querySelector('#traces').dataset.points) > 10")
        assert page.get_attribute("#state", "data-state") == "waiting for grasp"  # nobody holds the tray
        assert "ur" in page.inner_text("#config")
        assert shutil.which("dot") is None or page.is_visible("#chart svg")  # the chart, where Graphviz draws it
        page.click("#stop")
        try:
            page.wait_for_selector("#outcome[data-ended='1']", timeout=30_000)
        except Exception:  # the page never heard the end: say what the command and the emulator did
            run.kill()
            _, err = run.communicate(timeout=10)
            state = emulator.control.state()
            pytest.fail(f"the page saw no end 30 s after Stop; the command's stderr: {err[-2000:]!r}; the emulator: "
                        f"program_running {state['program_running']}, commands {state['commands']}, "
                        f"log {state['log'][-8:]}")
        assert "stopped" in page.inner_text("#outcome").lower()
        page.screenshot(path=str(artifacts / "robot-stopped.png"), full_page=True)
        out, err = run.communicate(timeout=30)
        state = emulator.control.state()
    finally:
        if run.poll() is None:
            run.kill()
            run.wait(10)
        emulator.stop()
    assert run.returncode == 130, err
    assert err.strip().splitlines()[-1] == "proactive run: stopped from the live page", err
    assert "Traceback" not in err
    assert state["commands"].get(str(SPEED_STOP), 0) >= 1 and not state["program_running"], state


def test_ur_bench_times_the_publisher_in_the_500_hz_loop(tmp_path):
    """`proactive ur-bench --live`: the publisher's calls timed inside the adapter's loop, with a
    client reading the stream and without, as finite figures (their size is the benchmark's to tell)."""
    if importlib.util.find_spec("rtde_control") is None:
        pytest.skip("ur_rtde is not installed (pip install -e '.[test]')")
    from proactive_hri.plant.ur.emulator import ports_free

    problem = ports_free(HOST, within=PORTS_WAIT)
    if problem:
        pytest.skip(f"UR emulator ports unavailable: {problem}")
    from proactive_hri.runtime.live.bench import ur_live_figures

    faulthandler.dump_traceback_later(120, exit=True)  # a call stuck in ur_rtde holds the GIL: nothing softer ends it
    try:
        figures = ur_live_figures(seconds=0.9, hosts=(HOST,))
    finally:
        faulthandler.cancel_dump_traceback_later()
    assert figures["ur_live_trials"] == 3 and sum(figures["ur_live_trial_endings"].values()) == 3
    for mode in ("no_client", "client"):
        for key in (f"ur_live_publish_per_cycle_{mode}_us", f"ur_live_publisher_call_{mode}_median_us",
                    f"ur_live_loop_cpu_{mode}_median_us", f"ur_live_python_work_{mode}_median_us"):
            assert isinstance(figures[key], float) and 0 < figures[key] < 1e6, key
    sent, published = map(int, figures["ur_live_frames_sent_of_published"].split(" of "))
    assert 0 < published and sent <= published
