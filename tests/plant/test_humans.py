"""The simulated human against a tiny admittance robot of our own (no runtime, no pymunk).

The harness is a point-mass tray that moves like the paper's robot moves it: `B v = F_H + F_robot`
(first order, damping `B`), the robot's own push toward a goal switchable on and off. The human
holds the handle `L` behind the centre; `felt` is the reaction to its previous push, as in
plant/tray.py.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from proactive_hri.plant.goals import GoalLayout
from proactive_hri.plant.humans import (
    DECLARED,
    HumanConfigError,
    HumanParams,
    HumanPartner,
    MinJerk,
    Population,
    make_human,
)
from proactive_hri.plant.protocol import Pose, Twist, Wrench, ZERO_WRENCH
from proactive_hri.plant.tray import TrayParams
from proactive_hri.config.source import load_yaml, parse_yaml
from proactive_hri.runtime.partner_files import plain_sources  # the sources as the runtime hands a population on

ROOT = Path(__file__).resolve().parents[2]
POPULATION = ROOT / "specs" / "humans" / "population.yaml"
LAYOUT = GoalLayout()
L = 0.2275
DT = 0.002


@pytest.fixture(scope="module")
def population() -> Population:
    return Population(plain_sources(load_yaml(POPULATION)))


def typical(population, **changes) -> HumanParams:
    values = population.values("typical")
    values.update(swap_prob=0.0, indecision_prob=0.0)
    values.update(changes)
    return HumanParams.from_mapping(values)


def simulate(human, duration=20.0, robot_goal=None, robot_force=0.0, B=30.0, seed=0, stop_at_goal=True):
    """Run the harness; returns (end time, goal site reached or None, samples of (t, |F_H|))."""
    human.reset(list(LAYOUT.positions), np.random.default_rng(seed))
    x = y = 0.0
    vx = vy = 0.0
    last = ZERO_WRENCH
    samples = []
    t = 0.0
    while t < duration:
        handle = Pose(x - L, y, 0.0)
        f = human.act(t, handle, Twist(vx, vy, 0.0), Wrench(-last.fx, -last.fy, -last.tz))
        last = f
        rx = ry = 0.0
        if robot_goal is not None and robot_force > 0:
            dx, dy = LAYOUT.direction(robot_goal, x, y)
            rx, ry = robot_force * dx, robot_force * dy
        vx, vy = (f.fx + rx) / B, (f.fy + ry) / B
        x += vx * DT
        y += vy * DT
        t += DT
        samples.append((t, math.hypot(f.fx, f.fy)))
        goal = LAYOUT.at_goal(x, y)
        if stop_at_goal and goal is not None:
            return t, goal, samples
    return t, LAYOUT.at_goal(x, y), samples


def names(human) -> list[str]:
    return [name for _, name, _ in human.events]


# ---- minimum jerk ----
def test_min_jerk_starts_and_ends_at_rest_and_peaks_half_way():
    path = MinJerk(1.0, 2.0, (0.0, 0.0), (0.4, -0.3))
    assert path.at(0.5) == (0.0, 0.0, 0.0, 0.0)
    assert path.at(3.5) == (0.4, -0.3, 0.0, 0.0)
    x, y, vx, vy = path.at(2.0)
    assert x == pytest.approx(0.2) and y == pytest.approx(-0.15)
    assert math.hypot(vx, vy) == pytest.approx(1.875 * 0.5 / 2.0)
    xs = [path.at(1.0 + 0.01 * k)[0] for k in range(201)]
    assert all(b >= a for a, b in zip(xs, xs[1:]))


# ---- the model against the harness ----
def test_no_force_before_the_grasp_then_a_logged_grasp(population):
    params = typical(population)
    human = HumanPartner(params, "hard", 1)
    _, _, samples = simulate(human, duration=2.0, stop_at_goal=False)
    before = [f for t, f in samples if t < params.grasp_reaction - DT]
    assert before and all(f == 0.0 for f in before)
    (t_grasp,) = [t for t, name, _ in human.events if name == "grasp"]
    assert t_grasp == pytest.approx(params.grasp_reaction, abs=DT)
    assert names(human)[0] == "start_signal"


@pytest.mark.parametrize("commitment", ["hard", "soft"])
@pytest.mark.parametrize("goal", [0, 1, 2])
def test_a_committed_human_carries_a_passive_partner_to_its_goal(population, commitment, goal):
    human = HumanPartner(typical(population), commitment, goal)
    t, reached, _ = simulate(human, robot_goal=None)
    assert reached == goal
    assert 3.0 < t < 12.0
    assert "give_up" not in names(human) and "decide_give_up" not in names(human)


def test_soft_gives_up_against_a_strong_partner_then_helps_it(population):
    params = typical(population)
    human = HumanPartner(params, "soft", 0)
    t, reached, _ = simulate(human, robot_goal=2, robot_force=12.0, B=80.0, duration=30.0)
    events = names(human)
    assert reached == 2
    assert events.index("lead") < events.index("decide_give_up") < events.index("follow") < events.index("help")
    (t_decide,) = [t for t, name, _ in human.events if name == "decide_give_up"]
    (t_follow,) = [t for t, name, _ in human.events if name == "follow"]
    assert t_follow - t_decide == pytest.approx(params.reaction_time, abs=0.011)  # acts one reaction time later


def test_hard_never_gives_up_and_escalates_up_to_its_ceiling(population):
    params = typical(population)
    human = HumanPartner(params, "hard", 0)
    _, _, samples = simulate(human, robot_goal=2, robot_force=40.0, duration=15.0, stop_at_goal=False)
    assert "escalate" in names(human)
    assert not any(name.startswith(("decide_give_up", "follow")) for name in names(human))
    assert human.push == pytest.approx(params.force_limit_max)  # the push grew to the ceiling ...
    slack = params.grasp_force + params.gait_amplitude + 1e-9
    peak = max(f for _, f in samples)
    assert params.force_limit_max - slack <= peak <= params.force_limit_max + slack  # ... and so did the hand force


def test_force_stays_within_the_limit_when_not_escalating(population):
    params = typical(population, escalation_rate=0.0)
    human = HumanPartner(params, "hard", 0)
    _, _, samples = simulate(human, robot_goal=2, robot_force=40.0, duration=8.0, stop_at_goal=False)
    assert max(f for _, f in samples) <= params.force_limit + params.grasp_force + params.gait_amplitude + 1e-9


@pytest.mark.parametrize("robot_goal", [0, 1, 2])
def test_none_perceives_where_the_partner_pulls_and_helps(population, robot_goal):
    params = typical(population)
    human = HumanPartner(params, "none", None)
    t, reached, _ = simulate(human, robot_goal=robot_goal, robot_force=4.0)
    assert reached == robot_goal
    helps = [(t, detail) for t, name, detail in human.events if name == "help"]
    assert helps and helps[0][1].endswith(f"g{robot_goal + 1}")
    # it took at least its perception time (after its onset) to decide
    assert helps[0][0] >= params.grasp_reaction + params.onset_delay + params.perceive_time


def test_none_without_a_lead_takes_the_initiative(population):
    params = typical(population)
    human = HumanPartner(params, "none", None)
    t, reached, _ = simulate(human, robot_goal=None)
    assert reached is not None
    (t_init,) = [t for t, name, detail in human.events if name == "decide_help"]
    assert t_init >= params.grasp_reaction + params.onset_delay + params.initiative_after - 0.02


def test_a_goal_swap_heads_to_the_mirrored_goal(population):
    human = HumanPartner(typical(population, swap_prob=1.0), "hard", 0)
    _, reached, _ = simulate(human)
    assert reached == 2
    assert "goal_swap" in names(human)


def test_an_indecisive_trial_pushes_with_scaled_force(population):
    params = typical(population, indecision_prob=1.0, escalation_rate=0.0)
    human = HumanPartner(params, "hard", 1)
    _, _, samples = simulate(human, robot_goal=0, robot_force=20.0, duration=6.0, stop_at_goal=False)
    assert "indecisive" in names(human)
    cap = params.force_limit * params.indecision_scale + params.grasp_force + params.gait_amplitude
    assert max(f for _, f in samples) <= cap + 1e-9


def test_same_seed_same_trial_other_seed_other_noise(population):
    params = typical(population)

    def run(seed):
        human = HumanPartner(params, "soft", 0)
        _, _, samples = simulate(human, robot_goal=2, robot_force=10.0, seed=seed, duration=10.0)
        return samples, list(human.events)

    assert run(3) == run(3)
    assert run(3)[0] != run(4)[0]



# ---- population ----
def test_population_has_ten_documented_subjects(population):
    assert population.size == 10
    raw = load_yaml(POPULATION)
    for name in DECLARED:
        entry = raw["parameters"][name]
        assert entry["unit"] == DECLARED[name].unit
        assert len(entry["source"]) == 1 and set(entry["source"]) <= {"paper", "literature", "assumption"}, name


def test_subjects_are_deterministic_and_independent_of_population_size():
    raw = plain_sources(load_yaml(POPULATION))
    a = Population(raw)
    bigger = dict(raw)
    bigger["size"] = 20
    b = Population(bigger)
    assert a.values(3) == b.values(3) == Population(plain_sources(load_yaml(POPULATION))).values(3)
    assert a.values(3) != a.values(4)


def test_subjects_respect_the_clipping_bounds(population):
    raw = load_yaml(POPULATION)["parameters"]
    for i in range(population.size):
        for name, value in population.values(i).items():
            entry = raw[name]
            assert entry.get("low", -math.inf) <= value <= entry.get("high", math.inf)


# ---- bad input: one line, the key, the file position when known ----
def _human(config, goals=LAYOUT):
    return make_human(config, goals, TrayParams())


def _config(**changes):
    config = {"kind": "human", "commitment": "soft", "goal": "g2", "population": plain_sources(load_yaml(POPULATION)), "subject": 0}
    config.update(changes)
    return {k: v for k, v in config.items() if v is not None}


def test_a_valid_config_builds_a_partner():
    human = _human(_config())
    assert isinstance(human, HumanPartner) and human.goal == 1 and human.commitment == "soft"


@pytest.mark.parametrize(
    "changes, key, words",
    [
        ({"commitment": "firm"}, "commitment", "unknown commitment 'firm'"),
        ({"goal": "g7"}, "goal", "unknown goal 'g7'"),
        ({"commitment": "none"}, "goal", "has no goal"),
        ({"commitment": "hard", "goal": None}, "goal", "needs a goal"),
        ({"subject": 10}, "subject", "[0, 9]"),
        ({"parameters": {"swap_prob": 1.5}}, "parameters.swap_prob", "a probability"),
        ({"parameters": {"reaction_time": -0.1}}, "parameters.reaction_time", "within [0, 2]"),
        ({"parameters": {"reaction_tme": 0.2}}, "parameters.reaction_tme", "unknown human parameter"),
        ({"colour": "red"}, "colour", "unknown key"),
    ],
)
def test_bad_config_names_the_key(changes, key, words):
    with pytest.raises(HumanConfigError) as info:
        _human(_config(**changes))
    assert info.value.key == key
    assert words in str(info.value)
    assert "\n" not in str(info.value)


def test_bad_value_in_a_population_file_is_located():
    text = POPULATION.read_text().replace(
        "swap_prob:\n    {dist: uniform, low: 0.0, high: 0.06,", "swap_prob:\n    {dist: uniform, low: 0.0, high: 1.6,"
    )
    assert "high: 1.6" in text
    spec = plain_sources(parse_yaml(text, "pop.yaml"))
    with pytest.raises(HumanConfigError) as info:
        Population(spec)
    line = next(i for i, l in enumerate(text.splitlines(), 1) if l.startswith("  swap_prob:"))
    assert str(info.value).startswith(f"pop.yaml:{line}:")
    assert "swap_prob" in str(info.value) and "probability" in str(info.value)


def test_population_entry_without_a_source_is_rejected():
    text = POPULATION.read_text()
    spec = plain_sources(parse_yaml(text, "pop.yaml"))
    del spec["parameters"]["damping"]["source"]
    with pytest.raises(HumanConfigError, match="damping.source"):
        Population(spec)


def test_population_unit_must_match_the_model():
    spec = plain_sources(parse_yaml(POPULATION.read_text(), "pop.yaml"))
    spec["parameters"]["stiffness"]["unit"] = "N/mm"
    with pytest.raises(HumanConfigError, match="must be 'N/m'"):
        Population(spec)


SOURCE_KINDS = ("paper", "literature", "assumption")


def test_every_population_source_is_of_a_known_kind():
    """Each entry names where its value comes from: the paper, the literature (the authors' human-human
    study and the Koc HHI dataset included; by author and year, or title), or says it is an assumption."""
    raw = load_yaml(POPULATION)
    for name in DECLARED:
        source = raw["parameters"][name]["source"]
        (kind, text), = [(k, v) for k, v in source.items() if k != "section"]
        assert kind in SOURCE_KINDS, (name, source)
        if kind == "literature":
            assert any(ch.isdigit() for ch in text), (name, "a literature source names its year")


def test_subjects_look_at_multiples_of_the_perception_period_whenever_they_grasp(population):
    """Looks fall on the trial's clock (n / perception_rate), the first at or after the grasp: in
    the very control period of each multiple (the plant's clock and n / rate round apart), so subjects with
    different reaction times, and trials that started at different periods of a batch, look in
    the same periods."""
    seen = {}
    for grasp in (0.2, 0.3371, 0.45):
        human = HumanPartner(typical(population, grasp_reaction=grasp), "soft", 0)
        looks = []
        inner = human._look
        human._look = lambda t, *args, inner=inner, looks=looks: (looks.append(t), inner(t, *args))
        human.reset(list(LAYOUT.positions), np.random.default_rng(1))
        t = 0.0
        for _ in range(3000):
            human.act(t, Pose(-L, 0.0, 0.0), Twist(), ZERO_WRENCH)
            t += DT  # the plant's clock, a running sum (as TrayWorld keeps it), not k * dt
        rate = human.params.perception_rate
        assert looks and looks[0] >= grasp - 1e-9 and looks[0] - grasp < 1.0 / rate
        assert all(abs(t * rate - round(t * rate)) < 1e-6 for t in looks)  # on the period's multiples
        per = round(1.0 / (rate * DT))  # control periods per look
        assert all(round(t / DT) % per == 0 for t in looks)  # not one period late
        seen[grasp] = {round(t / DT) for t in looks}
    late = max(min(s) for s in seen.values())
    assert len({frozenset(k for k in s if k >= late) for s in seen.values()}) == 1  # the same periods
