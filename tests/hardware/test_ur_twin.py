"""The emulator's twin (plant/ur/twin.py): the simulated tray and participant stepped in the
emulated controller's period, its wrenches driven by the adapter's own speedL commands.

The first tests step a `Twin` against a bare `SimController` (no network, deterministic). The
others run whole trials through the real runtime, ur_rtde and an emulator carrying a twin, on
its own loopback address: a rehearsal trial ends on a goal, and shipped pairings run on the
simulated plant and on the twin end in the same outcome class and goal (not bit-identical: the
twin runs in real time over RTDE and UDP). Only the class and the goal are compared, never
timing; the silence checks are FREEZE_TOLERANT, as in every whole-trial test here.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from .conftest import EMULATOR_CONFIG, FREEZE_TOLERANT, population_spec, start_twin

ROOT = Path(__file__).resolve().parents[2]
TRIALS = ROOT / "specs" / "trials"
TWIN_HOST = os.environ.get("PROACTIVE_UR_TWIN_HOST", "127.0.0.43")  # apart from conftest's emulator
PAIRINGS = sorted(p.stem for p in TRIALS.glob("*.yaml") if not p.stem.startswith("ur10e"))  # every shipped sim pairing
QUICK = ("hard_vs_soft_same", "soft_vs_none")  # two in the default suite (the abort test runs a third)
STOPPED = ("abort", "stalemate")  # classes where the tray was stopped: where it came to rest is no outcome


# ---------------------------------------------------------------- the twin alone


class Arm:
    """A SimController whose program runs, as ur_rtde's control script leaves it."""

    def __init__(self):
        from proactive_hri.plant.ur.sim_controller import SimController

        self.c = SimController()
        self.c.start_program("")
        self.sensors = {0: np.zeros(6), 1: np.zeros(6)}

    def arm_watchdog(self):
        self.c.watchdog = ("input_int_register_0", 50.0)
        self.c.input_times["input_int_register_0"] = self.c.t

    def run(self, twin, periods: int) -> list:
        out = []
        for _ in range(periods):
            self.c.tick()
            self.c.input_times["input_int_register_0"] = self.c.t  # a client that kicks every period
            fresh = twin.step(self.c, self.sensors)
            out.append((fresh, self.sensors[0].copy(), self.sensors[1].copy(), self.c.external_wrench.copy()))
        return out


@pytest.fixture(scope="module")
def spec():
    return population_spec()


def test_the_participant_starts_when_the_watchdog_is_armed_and_reads_at_200_hz(spec):
    from proactive_hri.plant.ur.twin import make_twin

    twin = make_twin({"population": spec}, 200.0)
    arm = Arm()
    twin.assign("hard", "g1", subject=3, seed=7)
    assert all(fresh is None for fresh, *_ in arm.run(twin, 250))  # the bias phase: nobody holds the tray
    assert not arm.sensors[1].any()
    arm.arm_watchdog()
    steps = arm.run(twin, 1000)  # 2 s with the arm held still
    assert sum(fresh for fresh, *_ in steps) == 400  # the tray's own 200 Hz latch, not the loop's 500
    _, robot, human, tcp = steps[-1]
    assert np.hypot(*human[:2]) > 1.0  # the hand grasped and pushes
    # The arm holds the tray still: the robot's push on it balances the hand's, and the TCP feels it.
    np.testing.assert_allclose(robot[:2], -human[:2], atol=1e-6)
    np.testing.assert_allclose(tcp[:2], human[:2], atol=1e-6)
    assert twin.state()["events"][1][1] == "grasp"


def test_the_same_seed_gives_the_same_participant(spec):
    from proactive_hri.plant.ur.twin import make_twin

    def readings(seed):
        twin = make_twin({"population": spec, "tray": {"sensor_noise": 0.2}}, 200.0)
        arm = Arm()
        arm.arm_watchdog()
        twin.assign("soft", "g3", subject=1, seed=seed)
        return np.array([h for _, _, h, _ in arm.run(twin, 600)])

    same, again, other = readings(7), readings(7), readings(8)
    np.testing.assert_array_equal(same, again)
    assert not np.array_equal(same, other)


def test_the_grip_follows_the_tcp_and_the_participant_lets_go_when_the_program_ends(spec):
    from proactive_hri.plant.ur.twin import make_twin

    twin = make_twin({"population": spec}, 200.0)
    arm = Arm()
    twin.assign("none", subject="typical", seed=1)
    arm.arm_watchdog()
    arm.c.speed_target = np.array([0.1, 0.0, 0, 0, 0, 0.0])
    arm.c.speeding, arm.c.speed_acceleration = True, 1.0
    arm.run(twin, 500)
    x, y, _ = twin.state()["pose"]  # the tray centre in the task frame
    assert x == pytest.approx(arm.c.pose[0] - 0.6, abs=1e-6) and y == pytest.approx(0.0, abs=1e-3)
    arm.c.stop_program("stopScript")
    assert arm.run(twin, 1)[0][0] is None
    assert not arm.sensors[0].any() and not arm.sensors[1].any() and not arm.c.external_wrench.any()
    assert twin.state()["running"] is False and twin.trials == 1


@pytest.mark.parametrize("config, why", [
    ({}, "missing 'population'"),
    ({"population": {}}, "missing key"),
    ({"population": "x", "colour": 1}, "unknown key 'colour'"),
    ({"seed": -1, "population": "x"}, "seed must be an integer"),
])
def test_a_bad_twin_option_is_one_line(config, why):
    from proactive_hri.plant.ur.twin import make_twin

    if config.get("population") == "x":
        config = {**config, "population": population_spec()}
    with pytest.raises(ValueError, match=why) as exc:
        make_twin(config, 200.0)
    assert "\n" not in str(exc.value)


@pytest.mark.parametrize("request_, why", [
    ({"goal": "g1"}, "missing 'commitment'"),
    ({"commitment": "stubborn", "goal": "g1"}, "commitment"),
    ({"commitment": "hard", "goal": "g7"}, "g7"),
    ({"commitment": "hard"}, "needs a goal"),
    ({"commitment": "none", "goal": "g1"}, "has no goal"),
    ({"commitment": "soft", "goal": "g1", "subject": 99}, "subject"),
    ({"commitment": "soft", "goal": "g1", "seed": -3}, "seed"),
    ({"commitment": "soft", "goal": "g1", "seed": True}, "seed"),
    ({"commitment": "soft", "goal": "g1", "card": 1}, "unknown argument 'card'"),
    ({"kind": "robot", "goal": "g1"}, "kind must be human or scripted"),
    ({"kind": "scripted", "goal": "g1", "profile": [[0.0, -3.0]]}, "forces must be >= 0"),
    ({"kind": "scripted", "goal": "g1", "profile": [[0.0, float("nan")]]}, "profile must be"),
    ({"kind": "scripted", "goal": "g1", "profile": [[1.0, 3.0], [0.5, 3.0]]}, "must not decrease"),
    ({"kind": "scripted", "goal": "g9", "profile": [[0.0, 3.0]]}, "g9"),
    ({"kind": "scripted", "commitment": "hard", "goal": "g1", "profile": [[0.0, 3.0]]}, "no commitment"),
    ({"commitment": "hard", "goal": "g1", "profile": [[0.0, 3.0]]}, "profile is for kind scripted"),
])
def test_the_participant_request_is_checked(spec, request_, why):
    import json

    from proactive_hri.plant.ur.emulator import BadRequest, Emulator, EmulatorOptions, parse_request

    emulator = Emulator(EmulatorOptions(host=TWIN_HOST, twin={"population": spec}))  # no servers: control() only
    with pytest.raises(BadRequest, match=why):
        emulator.control(parse_request(json.dumps({"op": "participant", **request_}).encode()))
    assert emulator.twin.assignment is None  # nothing half-assigned


def test_an_emulator_without_a_twin_refuses_a_participant():
    from proactive_hri.plant.ur.emulator import BadRequest, Emulator, EmulatorOptions

    with pytest.raises(BadRequest, match="--partner human"):
        Emulator(EmulatorOptions(host=TWIN_HOST)).control({"op": "participant", "commitment": "none"})


# ---------------------------------------------------------------- whole trials on the twin


@pytest.fixture(scope="module")
def twin_emulator():
    yield from start_twin(TWIN_HOST)


TRIES = 3  # a trial whose real time broke (below) is run again, as an experimenter repeats a trial
# Of the adapter's cycles longer than checks.overrun_factor periods. On two shared cores (a test
# suite beside it) a quarter of them miss and the twin still ends as the simulation does.
MISSED_AT_MOST = 0.5


def on_the_twin(em, config, participant: dict, overrides: dict | None = None):
    """`config` run on the emulated UR10e, `participant` handed to the twin first (the card);
    the result judged as a simulated trial is, with the participant it was assigned and its events.

    Both ends run in real time on a machine the test shares: a trial during which the emulator fell
    behind its controller period (its `overruns`) or the adapter missed more than MISSED_AT_MOST of
    its cycles ran another controller than the chart's, and is run again, up to TRIES times."""
    from proactive_hri.plant.ur import UrFault
    from proactive_hri.runtime.outcome import Outcome, judgement
    from proactive_hri.runtime.trial import run_trial

    judged_by = ({"kind": "scripted", "goal": participant["goal"], "profile": participant["profile"]}
                 if participant.get("kind") == "scripted" else
                 {"kind": "human", **{k: v for k, v in participant.items() if k in ("commitment", "goal")}})
    config.plant = {"kind": "ur", "hardware": str(EMULATOR_CONFIG), "host": TWIN_HOST,
                    "overrides": {"sensor_stream.port": em.sensor_port, "sensor_stream.source.host": TWIN_HOST,
                                  **FREEZE_TOLERANT, **(overrides or {})}}
    config.overrides["sensor_timeout"] = FREEZE_TOLERANT["sensor_stream.stale_after"]
    broken = []
    for _ in range(TRIES):
        em.control.request("participant", **participant)
        config.partner = None  # on the UR the partner is whoever holds the handle: here, the twin
        behind = em.control.state()["overruns"]
        try:
            result = run_trial(config)
        except UrFault as fault:
            pytest.fail(f"{fault}; emulator log: {em.control.state()['log'][-8:]}")
        twin = em.control.state()
        report = result.plant_report
        missed = report.get("missed_cycles", 0) / max(1, report.get("cycles", 1))
        if twin["overruns"] == behind and missed <= MISSED_AT_MOST:
            break
        broken.append(f"emulator {twin['overruns'] - behind} periods behind, adapter missed {missed:.1%} of cycles")
    else:
        pytest.fail(f"real time did not hold in {TRIES} tries ({'; '.join(broken)}): the machine is too busy")
    config.partner = judged_by
    result.partner_events = [tuple(e) for e in twin["twin"]["events"]]
    result.outcome = Outcome(str(result.outcome), *judgement(result))
    return result


def pairing(em, name: str, overrides: dict | None = None):
    from proactive_hri.runtime.config import load_trial_config
    from proactive_hri.runtime.trial import run_trial

    sim = run_trial(load_trial_config(TRIALS / f"{name}.yaml"))
    config = load_trial_config(TRIALS / f"{name}.yaml")
    p = config.partner
    if p["kind"] == "scripted":  # the twin's scripted participant: the same goal and force profile
        participant = {"kind": "scripted", "goal": p["goal"], "profile": [list(point) for point in p["profile"]],
                       "seed": config.seed}
    else:
        participant = {"commitment": p["commitment"], "goal": p.get("goal"), "subject": p.get("subject", "typical"),
                       "seed": config.seed}
    return sim, on_the_twin(em, config, participant, overrides)


def same_outcome(sim, twin) -> None:
    got = (twin.outcome.class_, twin.summary()["goal_reached"])
    want = (sim.outcome.class_, sim.summary()["goal_reached"])
    assert want[0] is not None, sim.outcome.reason
    if want[0] in STOPPED:
        assert got[0] == want[0], (twin.summary(), sim.summary())
    else:
        assert got == want, (twin.summary(), sim.summary())


@pytest.mark.hardware
def test_a_rehearsal_trial_against_the_twin_ends_on_a_goal(twin_emulator):
    from proactive_hri.runtime.config import load_trial_config

    config = load_trial_config(TRIALS / "ur10e_kcg.yaml")  # the robot's goal is g2: the card says so too
    result = on_the_twin(twin_emulator, config, {"commitment": "soft", "goal": "g2", "subject": 1, "seed": 3})
    summary = result.summary()
    assert summary["outcome"] == "nominal" and summary["goal_reached"] == "g2", summary
    state = twin_emulator.control.state()
    assert state["twin"]["on_goal"] == summary["goal_reached"]
    assert not state["program_running"] and max(map(abs, state["speed"])) < 0.05  # the arm stopped


@pytest.mark.hardware
def test_a_hard_participant_pushing_past_f_abort_aborts_on_the_twin(twin_emulator):
    sim, twin = pairing(twin_emulator, "hard_vs_hard_diff")
    assert sim.outcome.class_ == "abort" and twin.outcome.class_ == "abort", twin.summary()
    assert twin.summary()["safety"] == "behaviour abort"  # the chart's abort (stretch > F_abort), not a fault
    assert twin.end.peak_stretch > twin.parameters["F_abort"]


@pytest.mark.hardware
@pytest.mark.parametrize("name", QUICK)
def test_a_pairing_ends_alike_on_the_sim_and_on_the_twin(twin_emulator, name):
    same_outcome(*pairing(twin_emulator, name))


@pytest.mark.slow
@pytest.mark.hardware
@pytest.mark.parametrize("name", [n for n in PAIRINGS if n not in QUICK])
def test_every_pairing_ends_alike_on_the_sim_and_on_the_twin(twin_emulator, name):
    same_outcome(*pairing(twin_emulator, name))


@pytest.mark.slow
@pytest.mark.hardware
def test_the_ur_tcp_force_drives_a_pairing_on_the_twin_as_the_tray_sensor_does(twin_emulator):
    """The robot-side wrench from the UR's own TCP force (RTDE) instead of the tray's sensor 0."""
    same_outcome(*pairing(twin_emulator, "hard_vs_soft_same", {"forces.robot": {"source": "ur_tcp", "sign": 1.0}}))


LINK_DROP_CHILD = r"""
import json, sys
from proactive_hri.plant.ur import UrFault, UrPlant
from proactive_hri.runtime.config import load_trial_config
from proactive_hri.runtime.trial import run_trial
config_path, plant = sys.argv[1], json.loads(sys.argv[2])
real_reset = UrPlant.reset
def reset(self, start):
    sample = real_reset(self, start)
    print("reset", flush=True)
    return sample
UrPlant.reset = reset
config = load_trial_config(config_path)
config.plant, config.partner = plant, None
config.overrides["sensor_timeout"] = plant["overrides"]["sensor_stream.stale_after"]
try:
    result = run_trial(config)
    print("ended", result.summary()["outcome"], flush=True)
except UrFault as fault:
    print("fault", fault.kind, flush=True)
"""


@pytest.mark.hardware
def test_a_link_drop_mid_trial_on_the_twin_stops_the_arm(twin_emulator):
    """The trial runs in a child process (ur_rtde has been seen to crash in speedL when the link
    dies mid-call, see test_ur_emulator); the arm must stop by the adapter's fault or the watchdog."""
    import json
    import subprocess
    import sys
    import time

    em = twin_emulator
    em.control.request("participant", commitment="hard", goal="g3", subject=2, seed=5)
    plant = {"kind": "ur", "hardware": str(EMULATOR_CONFIG), "host": TWIN_HOST,
             "overrides": {"sensor_stream.port": em.sensor_port, "sensor_stream.source.host": TWIN_HOST,
                           **FREEZE_TOLERANT}}
    child = subprocess.Popen([sys.executable, "-c", LINK_DROP_CHILD, str(TRIALS / "ur10e_kcg.yaml"),
                              json.dumps(plant)], stdout=subprocess.PIPE, text=True, cwd=os.getcwd())
    try:
        assert child.stdout.readline().strip() == "reset"
        deadline = time.monotonic() + 10.0
        while em.control.state()["twin"]["mode"] in ("wait", "hold") and time.monotonic() < deadline:
            time.sleep(0.05)  # until the participant leads: the arm is moving with the tray
        down = 8 / FREEZE_TOLERANT["watchdog.min_frequency"]  # far longer than the watchdog
        em.control.request("drop_link", seconds=down)
        out, _ = child.communicate(timeout=15)
        if child.returncode == 0:
            assert any(line.split()[:2] in (["fault", "link"], ["fault", "stale_timestamp"])
                       for line in out.splitlines()), out
        else:
            assert child.returncode < 0, out  # killed by a signal inside ur_rtde, not a Python error
        deadline = time.monotonic() + down + 2.0
        state = em.control.state()
        while (state["program_running"] or max(map(abs, state["speed"])) > 0.0) and time.monotonic() < deadline:
            time.sleep(0.05)
            state = em.control.state()
        assert not state["program_running"] and max(map(abs, state["speed"])) == 0.0, state["log"][-6:]
        assert state["twin"]["running"] is False  # the program ended: the participant let go
        while em.control.state()["link_dropped"] and time.monotonic() < deadline:
            time.sleep(0.05)
    finally:
        if child.poll() is None:
            child.kill()
            child.wait(5)


# ---------------------------------------------------------------- the command's flags


@pytest.mark.parametrize("args, words", [
    (["--partner", "robot"], "--partner expects human or none"),
    (["--subject", "3"], "--subject needs --partner human"),
    (["--partner", "human", "--population", "nope"], "no population file"),
    (["--partner", "human", "--population", "specs/trials/kcg.yaml"], "this is a trial config, not a population"),
    (["--partner", "human", "--subject", "10"], "--subject expects typical or a subject from 0 to 9"),
    (["--partner", "human", "--seed", "-1"], "--seed"),
    (["--partner", "human", "--sensor-noise", "nan"], "--sensor-noise"),
    (["--partner", "human", "--host", "192.0.2.1"], "not a loopback address"),
])
def test_a_bad_twin_flag_is_one_line_exit_2(args, words):
    import subprocess
    import sys

    result = subprocess.run([sys.executable, "-c", "import sys; from proactive_hri.runtime.cli.main import main; sys.exit(main())",
                             "ur-emulator", *args],
                            capture_output=True, text=True, timeout=20, cwd=ROOT)
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in result.stderr, result.stderr
    assert lines[0].startswith("proactive ur-emulator: ") and words in lines[0], lines[0]


def test_the_twin_flags_become_options_the_emulator_process_takes():
    import argparse
    import json

    from proactive_hri.plant.ur.emulator import EmulatorOptions, check_options
    from proactive_hri.runtime.cli.ur import add_emulator_arguments, twin_options

    parser = argparse.ArgumentParser()
    add_emulator_arguments(parser)
    args = parser.parse_args(["--partner", "human", "--subject", "4", "--seed", "9", "--sensor-noise", "0.2"])
    twin = json.loads(json.dumps(twin_options(args)))  # as it crosses to the emulator's process
    assert (twin["subject"], twin["seed"], twin["tray"]) == (4, 9, {"sensor_noise": 0.2})
    check_options(EmulatorOptions(host=TWIN_HOST, twin=twin))
    assert twin_options(parser.parse_args([])) is None
