"""The runtime's laws against their closed-form answers."""

import math

import numpy as np
import pytest
from scipy import signal

from proactive_hri.runtime.control.action_force import ActionForce
from proactive_hri.runtime.control.admittance import Admittance, AdmittanceGains
from proactive_hri.runtime.control.filters import WrenchFilter, design_lowpass
from proactive_hri.runtime.control.force_levels import ForceLevels

BIG = (1e9, 1e9, 1e9)


def gains(M=(8.0, 8.0, 0.6), B=(30.0, 30.0, 2.5), v_max=BIG, a_max=BIG):
    return AdmittanceGains(M, B, v_max, a_max)


@pytest.mark.parametrize("axis", [0, 1, 2])
def test_admittance_step_response_reaches_F_over_B_with_time_constant_M_over_B(axis):
    g = gains()
    dt = 1 / 500
    adm = Admittance(g, dt)
    force = [0.0, 0.0, 0.0]
    force[axis] = 6.0
    M, B = g.M[axis], g.B[axis]
    tau = M / B
    steady = 6.0 / B
    v_tau = v_end = None
    for k in range(1, int(10 * tau / dt) + 1):
        v = adm.step(*force)[axis]
        if k == round(tau / dt):
            v_tau = v
        v_end = v
    assert v_end == pytest.approx(steady, rel=0.01)
    assert v_tau == pytest.approx((1 - math.exp(-1)) * steady, rel=0.01)


def test_admittance_matches_the_discrete_law_exactly():
    g = gains()
    dt = 0.002
    adm = Admittance(g, dt)
    rng = np.random.default_rng(3)
    v = np.zeros(3)
    for _ in range(200):
        f = rng.normal(0, 5, 3)
        a = (f - np.array(g.B) * v) / (np.array(g.M) + dt * np.array(g.B))
        v = v + dt * a
        out = adm.step(*f)
        assert np.allclose(out, v, rtol=0, atol=1e-12)


def test_admittance_saturates_speed_and_acceleration():
    adm = Admittance(gains(v_max=(0.1, 0.2, 0.3), a_max=(1.0, 1.0, 1.0)), 0.002)
    first = adm.step(1000.0, -1000.0, 1000.0)
    assert first == pytest.approx((0.002, -0.002, 0.002))  # a_max * dt
    for _ in range(2000):
        out = adm.step(1000.0, -1000.0, 1000.0)
    assert out == pytest.approx((0.1, -0.2, 0.3))


def test_a_scaled_down_twist_is_reached_no_faster_than_a_max():
    adm = Admittance(gains(a_max=(2.0, 2.0, 4.0)), 0.002)
    previous = (0.3, -0.2, -0.9)
    target = (0.0, 0.0, 0.0)  # the abort ramp's scale dropping under a moving tray
    assert adm.toward(previous, target) == pytest.approx((0.296, -0.196, -0.892))  # a_max * dt per axis
    assert adm.toward(previous, (0.299, -0.2, -0.9)) == pytest.approx((0.299, -0.2, -0.9))  # within reach: exact


def test_admittance_rejects_non_positive_gains():
    with pytest.raises(ValueError, match="M.x must be > 0"):
        gains(M=(-1.0, 8.0, 0.6))


def test_action_force_reaches_one_minus_e_inverse_in_T_transient():
    dt, T = 1 / 500, 0.2
    af = ActionForce(T, 2.0, 12.0, dt)
    af.aim(0)
    af.set_magnitude(10.0)
    for _ in range(round(T / dt)):
        fx, fy = af.step(1.0, 0.0, on_goal=False)
    assert fx == pytest.approx((1 - math.exp(-1)) * 10.0, rel=0.02)
    # the discrete law exactly: 1 - (1 - dt/T)^n
    assert fx == pytest.approx(10.0 * (1 - (1 - dt / T) ** round(T / dt)), rel=1e-12)


def test_action_force_clips_the_reference_and_is_zero_on_a_goal_site():
    af = ActionForce(0.2, 2.0, 12.0, 0.002)
    af.aim(1)
    af.set_magnitude(50.0)
    assert af.magnitude == 12.0
    af.set_magnitude(0.5)
    assert af.magnitude == 2.0
    for _ in range(100):
        af.step(0.0, 1.0, on_goal=False)
    assert af.fy > 1.0
    assert af.step(0.0, 1.0, on_goal=True) == (0.0, 0.0)
    af.release()
    assert af.magnitude == 0.0 and af.goal is None


def test_force_levels_means_spread_uniformly_and_draws_follow_the_odds():
    levels = ForceLevels(["weak", "medium", "strong"], 2.0, 11.0, 0.6)
    assert levels.means == {"weak": 3.5, "medium": 6.5, "strong": 9.5}
    rng = np.random.default_rng(0)
    draws = [levels.sample({"weak": 0.2, "medium": 0.0, "strong": 0.8}, rng) for _ in range(4000)]
    strong = [m for lvl, m in draws if lvl == "strong"]
    assert len(strong) / len(draws) == pytest.approx(0.8, abs=0.03)
    assert not any(lvl == "medium" for lvl, _ in draws)
    assert np.std(strong) == pytest.approx(0.6, rel=0.1)
    assert all(2.0 <= m <= 11.0 for _, m in draws)


def test_force_levels_are_reproducible_from_a_seed():
    levels = ForceLevels(["weak", "medium", "strong"], 2.0, 12.0, 0.6)
    odds = {"weak": 0.3, "medium": 0.3, "strong": 0.4}
    a = [levels.sample(odds, np.random.default_rng(9)) for _ in range(3)]
    b = [levels.sample(odds, np.random.default_rng(9)) for _ in range(3)]
    assert a == b


@pytest.mark.parametrize("odds, message", [
    ({"weak": 0.5, "medium": 0.6}, "sum to 1"),
    ({"weak": 1.2, "medium": -0.2}, r"in \[0, 1\]"),
    ({"huge": 1.0}, "unknown levels"),
])
def test_force_levels_reject_bad_odds(odds, message):
    levels = ForceLevels(["weak", "medium", "strong"], 2.0, 12.0, 0.6)
    with pytest.raises(ValueError, match=message):
        levels.sample(odds, np.random.default_rng(0))


@pytest.mark.parametrize("order", [1, 2, 4])
def test_sample_by_sample_filter_equals_scipy_sosfilt(order):
    sos = design_lowpass(5.0, 200.0, order)
    rng = np.random.default_rng(1)
    x = np.cumsum(rng.normal(0, 1, (2000, 3)), axis=0) + rng.normal(0, 3, (2000, 3))  # F_x, F_y, T_z
    expected = signal.sosfilt(np.array(sos), x, axis=0)
    f = WrenchFilter(sos)
    got = np.array([f.update(0.005 * (i + 1), tuple(row)) for i, row in enumerate(x.tolist())])
    assert np.max(np.abs(got - expected)) <= 1e-12


def test_filter_design_is_a_5_hz_butterworth():
    sos = np.array(design_lowpass(5.0, 200.0, 2))
    w, h = signal.sosfreqz(sos, worN=[5.0, 0.01], fs=200.0)
    assert abs(h[0]) == pytest.approx(1 / math.sqrt(2), rel=1e-6)  # -3 dB at the cutoff
    assert abs(h[1]) == pytest.approx(1.0, rel=1e-6)


def test_filter_rejects_a_cutoff_above_nyquist():
    with pytest.raises(ValueError, match="Nyquist"):
        design_lowpass(150.0, 200.0, 2)


def test_wrench_filter_filters_new_readings_only_and_holds_between():
    sos = design_lowpass(5.0, 200.0, 2)
    wf = WrenchFilter(sos)
    readings = [(0.0025 * (i + 1), float(i % 7)) for i in range(40)]
    expected = signal.sosfilt(np.array(sos), [v for _, v in readings]).tolist()
    seen = []
    for k in range(100):  # 500 Hz loop over a 200 Hz stream: each reading seen 2 or 3 times
        t = 0.002 * k
        i = max(0, min(len(readings) - 1, int(t / 0.0025) - 1))
        ts, v = readings[i]
        seen.append(wf.update(ts, (v, 0.0, 0.0))[0])
    assert sorted(set(seen)) == sorted(set(expected[: len(set(seen))]))
    assert seen[-1] == expected[len(set(seen)) - 1]


def test_filter_designs_are_cached_exactly_and_a_bad_cache_is_ignored(tmp_path, monkeypatch):
    import proactive_hri.runtime.control.filters as filters

    monkeypatch.setenv("PROACTIVE_CACHE", str(tmp_path))
    monkeypatch.setattr(filters, "_DESIGNS", {})
    expected = [tuple(row) for row in signal.butter(3, 7.0, fs=250.0, output="sos")]
    assert design_lowpass(7.0, 250.0, 3) == expected  # designed by scipy, written to the cache
    assert (tmp_path / "filters.json").exists()
    monkeypatch.setattr(filters, "_DESIGNS", {})
    assert design_lowpass(7.0, 250.0, 3) == expected  # read back bit for bit
    (tmp_path / "filters.json").write_text("{not json")
    monkeypatch.setattr(filters, "_DESIGNS", {})
    assert design_lowpass(7.0, 250.0, 3) == expected
