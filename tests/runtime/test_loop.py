"""The loop over the pymunk plant, with a passive robot (F_act = 0)."""

import math

import numpy as np
import pytest

from proactive_hri.plant.goals import GoalLayout
from proactive_hri.plant.protocol import Pose, Wrench
from proactive_hri.plant.scripted import ScriptedPartner
from proactive_hri.plant.tray import TrayParams, TrayWorld
from proactive_hri.runtime.control.action_force import ActionForce
from proactive_hri.runtime.control.admittance import Admittance, AdmittanceGains
from proactive_hri.runtime.control.filters import WrenchFilter, design_lowpass
from proactive_hri.runtime.control.force_levels import ForceLevels
from proactive_hri.runtime.intent import ForceDirectionRecognizer
from proactive_hri.runtime.control.interface import RobotInterface
from proactive_hri.runtime.control.loop import Clock, ControlLoop, Rates
from proactive_hri.runtime.control.recorder import Recorder
from proactive_hri.runtime.control.safety import SafetySupervisor

class PassiveMachine:
    """A test double for a compiled chart: releases F_ref on start and never ends."""

    def __init__(self, bindings):
        self.bindings = bindings
        self.done = False
        self.final = None
        self.trace = []
        self.leaf = "passive"
        self.ticks = 0
        bindings.actions["release"]()

    def tick(self):
        self.ticks += 1


class PassiveChart:
    def start(self, bindings):
        return PassiveMachine(bindings)


M, B = (8.0, 8.0, 0.6), (30.0, 30.0, 2.5)


def make_loop(partner, layout=None, rates=Rates(500, 250, 50), v_max=(5.0, 5.0, 5.0)):
    layout = layout or GoalLayout(distance=5.0)  # goals far away: nothing ends the trial
    tray = TrayParams()
    plant = TrayWorld(tray, layout, partner, np.random.default_rng(0))
    dt = rates.dt
    force = ActionForce(0.2, 2.0, 12.0, dt)
    clock = Clock()
    iface = RobotInterface(force, ForceLevels(["weak"], 2.0, 12.0, 0.6), layout, 1 / rates.hlc,
                           np.random.default_rng(1), clock)
    sos = design_lowpass(5.0, tray.sensor_rate, 2)
    loop = ControlLoop(plant, PassiveChart(), rates, Admittance(AdmittanceGains(M, B, v_max, (50.0, 50.0, 50.0)), dt),
                       iface, WrenchFilter(sos), WrenchFilter(sos), ForceDirectionRecognizer(layout.positions, 1.5),
                       SafetySupervisor(1.0, 0.05), 1.5, 1.0, Recorder(), clock)
    plant.reset(Pose())
    return loop


def test_constant_push_with_passive_robot_moves_the_tray_at_the_admittance_steady_state():
    push = 6.0
    loop = make_loop(ScriptedPartner(1, [(0.0, push)]))
    end = loop.run(3.0)
    assert end.reason == "timeout"
    rec = loop.recorder
    vx = rec.column("vx")
    # Rigid grip: (M + m) a + B v = F_H, so v -> F/B with time constant (M + m)/B ~ 0.34 s.
    assert vx[-1] == pytest.approx(push / B[0], rel=0.01)
    assert np.max(np.abs(rec.column("vy"))) < 1e-6
    # The robot-side sensor reads the push once the tray stops accelerating.
    assert rec.column("FR_x")[-1] == pytest.approx(push, rel=0.01)
    # Quasi-static: stretch F_H - F_R = F_H + F_R^S ~ 2 F_H along the tray.
    assert rec.column("Fstr_x")[-1] == pytest.approx(2 * push, rel=0.02)
    assert np.all(rec.column("Fact_x") == 0.0)


def test_rates_tick_the_hlc_every_tenth_period_and_the_clock_is_the_loops():
    loop = make_loop(ScriptedPartner(1, [(0.0, 3.0)]))
    loop.run(1.0)
    assert loop.k == 500
    # grasp is detected at the first HLC tick where |F_H| >= 1 N; from then on one tick per 10 periods
    grasp = next(t for t, name, _ in loop.interface.events if name == "grasp detected")
    assert loop.machine.ticks == pytest.approx((1.0 - grasp) * 50 - 1, abs=1)


def test_rates_must_divide_the_control_rate():
    with pytest.raises(ValueError, match="whole number"):
        Rates(500, 300, 50)


class NaNPartner(ScriptedPartner):
    def act(self, t, handle, handle_velocity, felt):
        return Wrench(math.nan, 0.0, 0.0) if t > 0.5 else Wrench(3.0, 0.0, 0.0)


def test_non_finite_sensor_data_trips_the_safety_ramp_to_rest():
    loop = make_loop(NaNPartner(1, [(0.0, 3.0)]))
    end = loop.run(5.0)
    assert end.reason == "abort"
    assert end.safety_reason == "non-finite sensor data"
    rec = loop.recorder
    assert np.all(np.isfinite(rec.column("cmd_vx")))
    assert rec.column("cmd_vx")[-1] == 0.0
    # the ramp: the commanded speed falls to zero over abort_stop_time (1 s)
    assert end.t == pytest.approx(0.5 + 1.0, abs=0.02)
