"""Values a trial config accepted though wrong, and problems it located in the shipped charts
instead of the user's own line: each is now one error at the user's override line."""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from proactive_hri.runtime.check import check_file

SETTINGS = settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])


def _check(tmp_path: Path, overrides: str, behaviour: str = "kcg") -> list[str]:
    path = tmp_path / "trial.yaml"
    goal = "robot_goal: g2" if behaviour != "follower" else "doc: the follower has no goal of its own"
    path.write_text(f"behaviour: {behaviour}\n{goal}\npartner: {{kind: none}}\noverrides:\n{overrides}")
    return check_file(path)[1]


def _at_line(errors: list[str], line: int) -> str:
    assert len(errors) >= 1, errors
    assert errors[0].startswith(f"{errors[0].split(':')[0]}:{line}:"), errors
    assert Path(errors[0].split(":")[0]).name == "trial.yaml", errors
    return errors[0]


@SETTINGS
@given(f_abort=st.floats(min_value=-1e6, max_value=12.0), behaviour=st.sampled_from(["kcg", "hard", "soft", "follower"]))
def test_an_abort_threshold_at_or_below_the_robots_push_is_refused_at_the_override(tmp_path, f_abort, behaviour):
    """F_abort <= F_max (12 N): every trial aborts on the robot's own push (at <= 0, the moment it is held)."""
    errors = _check(tmp_path, f"  F_C: {min(f_abort - 1, 0)!r}\n  F_abort: {f_abort!r}\n", behaviour)
    message = _at_line(errors, 6)
    assert "constraint `F_abort >" in message and "common.yaml" in message


def test_F_C_and_F_abort_both_zero_is_refused(tmp_path):
    errors = _check(tmp_path, "  F_C: 0\n  F_abort: 0\n", "soft")
    assert errors and all(re.search(r"constraint `(F_abort > 0|F_C < F_abort|F_abort > F_max)`", e) for e in errors), errors


@SETTINGS
@given(rate=st.integers(1001, 10**9))
def test_a_control_rate_no_trial_can_serve_is_refused(tmp_path, rate):
    message = _at_line(_check(tmp_path, f"  control_rate: {rate}\n"), 5)
    assert "control_rate <= 1000" in message


spellings = st.sampled_from([("F_C", "common.F_C"), ("common.F_C", "F_C"), ("kcg_odds", "kcg.kcg_odds"),
                             ("kcg_odds", "kcg_odds.weak"), ("kcg.kcg_odds.weak", "kcg_odds.weak")])


@SETTINGS
@given(pair=spellings)
def test_one_parameter_set_twice_in_one_overrides_map_names_both_lines(tmp_path, pair):
    first, second = pair
    value = lambda key: "{weak: 1.0}" if key.endswith("kcg_odds") else "0.5" if key.endswith("weak") else "20"
    errors = _check(tmp_path, f"  {first}: {value(first)}\n  {second}: {value(second)}\n")
    message = _at_line(errors, 6)
    assert f"override {second!r}" in message and re.search(rf"{re.escape(repr(first))} is at \S*trial.yaml:5:3", message)


def test_two_entries_of_one_table_are_not_a_clash(tmp_path):
    assert _check(tmp_path, "  kcg_odds.weak: 0.5\n  kcg_odds.medium: 0.4\n  kcg_odds.strong: 0.1\n") == []


@SETTINGS
@given(weak=st.floats(min_value=0.0, max_value=10.0).filter(lambda w: abs(w - 0.8) > 1e-3))
def test_odds_overridden_into_a_table_are_refused_at_the_override_not_in_the_chart(tmp_path, weak):
    """kcg_odds is {weak: 0.8, medium: 0.15, strong: 0.05}: changing one entry breaks its sum."""
    message = _at_line(_check(tmp_path, f"  kcg_odds.weak: {weak!r}\n"), 5)
    assert "is odds" in message


def test_a_sensor_rate_below_the_filters_nyquist_is_the_sensors_error(tmp_path):
    path = tmp_path / "trial.yaml"
    path.write_text("behaviour: kcg\nrobot_goal: g2\npartner: {kind: none}\nplant:\n  kind: sim\n"
                    "  tray: {sensor_rate: 0.5}\n")
    errors = check_file(path)[1]
    assert len(errors) == 1 and ":6:" in errors[0] and "plant.tray.sensor_rate" in errors[0], errors


@pytest.mark.parametrize("goals, key", [("{site_radius: 1.0}", "site_radius"), ("{site_radius: 0.2}", "site_radius"),
                                        ("{angles_deg: [-40, 0, 0]}", "angles_deg")])
def test_goal_sites_that_overlap_or_hold_the_start_are_refused_at_the_layout(tmp_path, goals, key):
    path = tmp_path / "trial.yaml"
    path.write_text(f"behaviour: kcg\nrobot_goal: g2\npartner: {{kind: none}}\ngoals: {goals}\n")
    errors = check_file(path)[1]
    assert len(errors) == 1 and ":4:" in errors[0] and f"goals.{key}" in errors[0], errors


def _props(tmp_path: Path, given: str) -> list[str]:
    path = tmp_path / "x.props.yaml"
    path.write_text(f"behaviour: kcg\ngiven:\n{given}properties:\n  p:\n    at_end: true\n")
    return check_file(path)[1]


@SETTINGS
@given(subjects=st.lists(st.integers(0, 9_999) | st.just("typical"), min_size=1, max_size=6))
def test_verify_subjects_beyond_the_population_are_refused_by_check(tmp_path, subjects):
    """The shipped population has subjects 0 to 9; a subject beyond it made every scenario draw fail."""
    errors = _props(tmp_path, f"  partner:\n    kind: human\n    subject: {subjects}\n")
    beyond = [s for s in subjects if s != "typical" and s > 9]
    assert len(errors) == len(beyond), errors
    assert all(":5:" in e and "has subjects 0 to 9" in e for e in errors), errors


@SETTINGS
@given(duration=st.floats(min_value=0.0, max_value=1.0, exclude_max=True))
def test_verify_durations_too_short_to_record_a_period_are_refused(tmp_path, duration):
    errors = _props(tmp_path, f"  duration: {duration!r}\n")
    assert len(errors) == 1 and ":3:" in errors[0] and "given.duration" in errors[0], errors


ROOT = Path(__file__).resolve().parents[2]
PROTOCOL = (ROOT / "specs" / "intent" / "train.yaml").read_text()
TRIALS_DIR = ROOT / "specs" / "trials"
hostile = st.sampled_from([".inf", "-.inf", ".nan", "-1", "0", "1.0e-300", "1.0e+999", "x", "[1, 2]", "{a: 1}", "null"])


def _protocol(tmp_path: Path, text: str) -> list[str]:
    """`text` as a protocol in a copy of the shipped layout (check builds its charts, which use the behaviours)."""
    specs = tmp_path / "specs"
    (specs / "intent").mkdir(parents=True, exist_ok=True)
    (specs / "humans").mkdir(exist_ok=True)
    if not (tmp_path / "behaviours").exists():
        (tmp_path / "behaviours").symlink_to(ROOT / "behaviours")
    for name in ("passive.yaml", "active.yaml"):
        (specs / "intent" / name).write_text((ROOT / "specs" / "intent" / name).read_text())
    (specs / "humans" / "population.yaml").write_text((ROOT / "specs" / "humans" / "population.yaml").read_text())
    path = specs / "intent" / "protocol.yaml"
    path.write_text(text)
    return check_file(path)[1]


def _line_of(text: str, fragment: str) -> int:
    return next(i for i, line in enumerate(text.splitlines(), 1) if fragment in line)


@SETTINGS
@given(value=hostile, where=st.sampled_from(["duration: 20.0", "swap_prob: 0.0", "tray: {length: 0.61",
                                              "goals: {distance: 0.5", "action_force: 1.5", "seed: 5"]))
def test_a_protocol_value_that_no_trial_can_use_is_one_line_at_the_protocols_own_line(tmp_path, value, where):
    key, old = where.split(": ", 1)
    if key == "tray":
        text = PROTOCOL.replace("tray: {length: 0.61", f"tray: {{length: {value}")
    elif key == "goals":
        text = PROTOCOL.replace("goals: {distance: 0.5", f"goals: {{distance: {value}")
    else:
        text = PROTOCOL.replace(where, f"{key}: {value}", 1)
    errors = _protocol(tmp_path, text)
    if value == "1.0e-300" and key in ("swap_prob",) or value == "0" and key in ("swap_prob", "seed"):
        return  # in range
    assert errors, (where, value)
    assert all("protocol.yaml:" in e for e in errors), errors
    line = _line_of(text, f"{key}: {{" if key in ("tray", "goals") and value.startswith(("[", "{")) else f"{key}: ")
    assert any(f":{line}:" in e for e in errors), (line, errors)


@SETTINGS
@given(subjects=st.lists(st.integers(-5, 200) | st.sampled_from(["x", "typical"]), min_size=1, max_size=5))
def test_a_protocols_subjects_are_its_populations(tmp_path, subjects):
    text = PROTOCOL.replace("subjects: [0, 1]", f"subjects: {subjects}")
    errors = _protocol(tmp_path, text)
    bad = [s for s in subjects if not (isinstance(s, int) and 0 <= s <= 9)]
    assert bool(errors) == bool(bad), errors
    line = _line_of(text, "subjects: ")
    assert all(f":{line}:" in e for e in errors), errors


def test_a_protocols_parameters_that_make_no_subject_are_its_own_line(tmp_path):
    text = PROTOCOL.replace("    indecision_prob: 0.0", "    indecision_prob: 0.0\n    force_limit_max: 1.0")
    errors = _protocol(tmp_path, text)
    assert len(errors) == 1 and f":{_line_of(text, 'force_limit_max')}:" in errors[0], errors


def test_the_shipped_protocol_checks(tmp_path):
    assert _protocol(tmp_path, PROTOCOL) == []


PAPER = (ROOT / "specs" / "studies" / "paper.yaml").read_text()


def _study(tmp_path: Path, sweep: str) -> list[str]:
    path = tmp_path / "study.yaml"
    path.write_text(PAPER.replace("overrides: {}", f"overrides: {{}}\nsweep: {sweep}", 1))
    return check_file(path)[1]


@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(sizes=st.lists(st.integers(1, 200), min_size=2, max_size=3).filter(lambda s: math.prod(s) > 200))
def test_a_sweep_of_more_points_than_check_can_serve_is_refused_at_once(tmp_path, sizes):
    keys = ["F_abort", "F_C", "stalemate_time"]
    sweep = "{" + ", ".join(f"{k}: [{', '.join(str(40 + i) for i in range(n))}]" for k, n in zip(keys, sizes)) + "}"
    errors = _study(tmp_path, sweep)
    assert len(errors) == 1 and f"the sweep has {math.prod(sizes):,} points" in errors[0], errors


def test_every_sweep_point_is_still_checked(tmp_path):
    """Points are checked once per distinct set of overrides, never skipped: a bad value at the last
    point is found, and one combination that breaks a constraint is found."""
    assert any("F_abort > F_max" in e for e in _study(tmp_path, "{F_abort: [32, 33, 10]}"))
    assert any("F_C < F_abort" in e for e in _study(tmp_path, "{F_abort: [30, 40], F_C: [20, 35]}"))


BASELINE = (ROOT / "specs" / "baseline" / "hh.yaml").read_text()


def _baseline(tmp_path: Path, old: str, new: str) -> Path:
    assert old in BASELINE
    path = tmp_path / "baseline.yaml"
    path.write_text(BASELINE.replace(old, new, 1).replace("population: population ", "population: population ", 1))
    return path


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(damping=st.floats(0.0, 400.0), mass=st.sampled_from([0.5, 2.1, 10.0]))
def test_body_damping_that_check_accepts_runs_a_dyad_to_a_finite_end(tmp_path, damping, mass):
    """Accepted by check, a dyad with that damping runs; at 1000 N s/m (the old maximum) it did not."""
    from proactive_hri.runtime.baseline.config import load_baseline_config
    from proactive_hri.runtime.baseline.runner import run_trial

    path = _baseline(tmp_path, "body_damping: 15.0", f"body_damping: {damping!r}")
    path.write_text(path.read_text().replace("mass: 2.1}", f"mass: {mass!r}}}").replace("duration: 30.0", "duration: 3.0"))
    errors = check_file(path)[1]
    if errors:
        assert len(errors) == 1 and "body_damping" in errors[0] and ":13:" in errors[0], errors
        return
    row = run_trial(load_baseline_config(path), 0, 0)
    assert math.isfinite(row["duration_s"] if row.get("duration_s") is not None else 0.0), row


def test_different_goals_with_one_goal_are_refused_in_a_baseline(tmp_path):
    path = _baseline(tmp_path, "angles_deg: [-40, 0, 40]", "angles_deg: [0]")
    errors = check_file(path)[1]
    assert len(errors) == 1 and "different goals need a layout of at least two goals" in errors[0], errors


@pytest.mark.parametrize("default, line", [("0.0", 18), ("0.6667", 11)])
def test_different_goals_with_one_goal_are_refused_in_a_study(tmp_path, default, line):
    """Line 18: the soft-vs-soft role's own 1.0; line 11: the study's default, for roles without their own."""
    text = PAPER.replace("angles_deg: [-40, 0, 40]", "angles_deg: [0]").replace("different_goals: 0.6667", f"different_goals: {default}")
    if line == 11:
        text = text.replace(", different_goals: 1.0}", "}")
    path = tmp_path / "study.yaml"
    path.write_text(text)
    errors = check_file(path)[1]
    assert len(errors) == 1 and f":{line}:" in errors[0] and "the layout has one goal" in errors[0], errors


@SETTINGS
@given(names=st.lists(st.sampled_from(["weak", "medium", "strong", "huge", "tiny"]), min_size=1, max_size=3, unique=True),
       key=st.sampled_from(["kcg_odds", "kcg.kcg_odds"]))
def test_odds_that_name_an_unknown_force_level_are_refused_at_the_override(tmp_path, names, key):
    odds = {n: round(1 / len(names), 6) for n in names}
    odds[names[0]] = round(1 - sum(list(odds.values())[1:]), 6)
    text = "{" + ", ".join(f"{n}: {p!r}" for n, p in odds.items()) + "}"
    errors = _check(tmp_path, f"  {key}: {text}\n")
    unknown = sorted(set(names) - {"weak", "medium", "strong"})
    if not unknown:
        assert errors == [], errors
    else:
        message = _at_line(errors, 5)
        assert f"unknown levels {unknown}" in message


def test_levels_overridden_away_from_the_odds_are_blamed_on_the_levels_override(tmp_path):
    message = _at_line(_check(tmp_path, "  levels: [weak, strong]\n"), 5)
    assert "kcg_odds" in message and "unknown levels ['medium']" in message


@SETTINGS
@given(field=st.sampled_from(["success: 16", "failure: 4", "trials: 20"]), value=st.integers(0, 100))
def test_reference_figures_that_contradict_themselves_are_refused(tmp_path, field, value):
    """The follower's published row: trials 20, success 16, failure 4, causes 3 + 1."""
    name = field.split(":")[0]
    text = PAPER.replace(f"follower: {{trials: 20, success: 16, failure: 4,",
                         "follower: {trials: 20, success: 16, failure: 4,".replace(field, f"{name}: {value}"))
    path = tmp_path / "study.yaml"
    path.write_text(text)
    errors = check_file(path)[1]
    numbers = {"trials": 20, "success": 16, "failure": 4, name: value}
    wrong = (numbers["success"] + numbers["failure"] > numbers["trials"]) or numbers["failure"] < 4
    assert bool(errors) == wrong, errors
    assert all("reference.roles.follower" in e and f":{_line_of(text, 'follower: {trials')}:" in e for e in errors)


@SETTINGS
@given(low=st.floats(0, 30), median=st.floats(0, 30), high=st.floats(0, 30))
def test_human_human_figures_whose_range_contradicts_itself_are_refused(tmp_path, low, median, high):
    path = _baseline(tmp_path, "duration_s: {low: 7.9, median: 10.3, high: 13.8,",
                     f"duration_s: {{low: {low!r}, median: {median!r}, high: {high!r},")
    errors = check_file(path)[1]
    assert bool(errors) == (not low <= median <= high), errors
    assert all("human_human.duration_s" in e for e in errors), errors


@pytest.mark.parametrize("text", ["properties:\n", "properties: {}\n", "behaviour: kcg\nproperties:\n"])
def test_the_smallest_properties_file_checks_and_verifies(tmp_path, text):
    from proactive_hri.runtime.verify import verify

    (tmp_path / "kcg.yaml").write_text((ROOT / "behaviours" / "kcg.yaml").read_text())
    path = tmp_path / "kcg.props.yaml"
    path.write_text(text)
    assert check_file(path)[1] == []
    report = verify(tmp_path / "kcg.yaml", path, examples=1, database=None, out=tmp_path / "out", plot=False)
    assert report.results == [] and not report.failed


@SETTINGS
@given(goal=st.integers(1, 999))
def test_a_goal_literal_beyond_the_layout_is_refused_by_a_studys_check(tmp_path, goal):
    (tmp_path / "mine.yaml").write_text(
        "statechart: mine\nuses: common\nparameters:\n  robot_goal: null\ninitial: a\nstates:\n  a:\n"
        f"    enter: aim(g{goal})\n    transitions:\n      - {{to: done, after: 2}}\n  done: {{final: true}}\n")
    path = tmp_path / "study.yaml"
    path.write_text(PAPER.replace("hard: hard", "hard: mine.yaml").replace("behaviours: {follower: follower, hard: hard",
                                                                         "behaviours: {follower: follower, hard: mine.yaml"))
    assert "mine.yaml" in path.read_text()
    errors = check_file(path)[1]
    if goal <= 3:
        assert not [e for e in errors if "not a goal" in e], errors
    else:
        assert len(errors) == 1 and "mine.yaml:8:" in errors[0] and f"goal g{goal} is not a goal" in errors[0], errors


@SETTINGS
@given(ulps=st.integers(1, 10**9))
def test_a_trial_limit_just_past_the_robots_is_shown_with_the_digits_that_differ(tmp_path, ulps):
    speed = 0.3 + ulps * 2**-54  # the hardware config's limits.speed is 0.3 m/s
    assume(speed > 0.3 + 1e-12)  # what the adapter tolerates
    text = (TRIALS_DIR / "ur10e_kcg.yaml").read_text().replace(
        "  hardware: specs/hardware/ur10e.yaml", f"  hardware: {ROOT / 'specs/hardware/ur10e.yaml'}\n  limits: {{speed: {speed!r}}}")
    path = tmp_path / "trial.yaml"
    path.write_text(text)
    errors = check_file(path)[1]
    assert len(errors) == 1 and "exceeds this limit" in errors[0], errors
    shown = re.search(r"the trial's speed (\S+) exceeds this limit \((\S+)\)", errors[0])
    assert float(shown[1]) == speed and shown[1] != shown[2]


@SETTINGS
@given(goal=st.integers(1, 999))
def test_a_goal_literal_beyond_the_scenarios_layout_is_refused_by_a_properties_check(tmp_path, goal):
    tmp_path = tmp_path / f"g{goal}"  # a folder per example: verify keeps a loaded chart per path
    tmp_path.mkdir(exist_ok=True)
    (tmp_path / "mine.yaml").write_text(
        "statechart: mine\nuses: common\nparameters:\n  robot_goal: null\ninitial: a\nstates:\n  a:\n"
        f"    enter: aim(g{goal})\n    transitions:\n      - {{to: done, after: 2}}\n  done: {{final: true}}\n")
    path = tmp_path / "mine.props.yaml"
    path.write_text("behaviour: mine.yaml\nproperties:\n  p:\n    at_end: final\n")
    errors = check_file(path)[1]
    assert bool(errors) == (goal > 3), errors
    assert all("mine.yaml:8:" in e and f"goal g{goal} is not a goal" in e for e in errors), errors
