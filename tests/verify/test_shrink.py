"""`proactive verify CHART --shrink TRIAL`: a written failure run again and shrunk over `given:`.

The closed form: `at_end: not (robot_goal == g3 and time_limit > 2)` with `robot_goal` one of
g1, g2, g3, `duration` in [1, 3] and `F_abort` in [20, 36] fails exactly when the robot's goal is g3
and the trial is longer than 2 s, whatever the trial does, so its smallest failing scenario is
known: g3 (g1 and g2 hold), F_abort 20 (the range's value nearest zero), seed 0, and a duration
just above 2 s.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from proactive_hri.config.source import parse_yaml
from proactive_hri.runtime.verify import load_properties
from proactive_hri.runtime.verify.estimate import estimate
from proactive_hri.runtime.verify.sampling import Sampler
from proactive_hri.runtime.verify.scenario import trial_text
from proactive_hri.runtime.verify.shrink import RESOLUTION, Slot, Space
from proactive_hri.config.source import Where

from .in_process import proactive, verify

PROPS = """\
behaviour: hard
given:
  robot_goal: [g1, g2, g3]
  partner: {kind: none}
  overrides: {F_abort: {uniform: [20, 36]}}
  duration: [1, 3]
properties:
  g3_long:
    at_end: not (robot_goal == g3 and time_limit > 2)
  fine:
    at_end: F_abort >= 20
"""


def written_failure(tmp_path: Path) -> Path:
    """A violation of g3_long that `verify --estimate --write` wrote (cheap: the robot alone, 1-3 s)."""
    (tmp_path / "k.props.yaml").write_text(PROPS)
    report = estimate("hard", tmp_path / "k.props.yaml", trials=12, seed=0, out=tmp_path / "found", write=True)
    g3 = next(r for r in report.results if r.name == "g3_long")
    assert g3.violating, "seed 0 draws no violation in 12 trials"
    return (Path.cwd() / g3.written[g3.violating[0]]).resolve()  # written relative to the current folder


def test_a_written_failure_shrinks_to_the_known_smallest_scenario_end_to_end(tmp_path):
    failing = written_failure(tmp_path)
    drawn = yaml.safe_load(failing.read_text())
    assert drawn["robot_goal"] == "g3" and drawn["limits"]["duration"] > 2 and drawn["seed"] != 0
    done = subprocess.run([sys.executable, "-m", "proactive_hri", "verify", "hard", "--properties", "k.props.yaml",
                           "--shrink", failing, "--out", "shrunk", "--no-plot"],
                          capture_output=True, text=True, timeout=600, cwd=tmp_path)
    assert done.returncode == 1, done.stderr
    lines = done.stdout.splitlines()
    assert lines[0].startswith(f"FAILED  g3_long (on {failing}; shrunk, ") and "trials in all)" in lines[0]
    assert lines[2] == "        counterexample: shrunk/hard-g3_long.yaml"  # reproduced from the file
    assert "held    fine (on this trial; nothing to shrink)" in lines
    shrunk = yaml.safe_load((tmp_path / "shrunk" / "hard-g3_long.yaml").read_text())
    assert shrunk["robot_goal"] == "g3" and shrunk["seed"] == 0 and shrunk["overrides"] == {"F_abort": 20.0}
    assert 2 < shrunk["limits"]["duration"] <= 2 + 2 / RESOLUTION  # the bound's neighbourhood
    assert shrunk["partner"] == {"kind": "none"}
    # the shrunk file is an ordinary counterexample: plain `proactive run` reproduces the failure
    run = proactive("run", "shrunk/hard-g3_long.yaml", "--json", cwd=tmp_path)
    assert run.returncode == 0 and json.loads(run.stdout)["robot_goal"] == "g3"


def test_json_and_a_config_that_holds(tmp_path):
    failing = written_failure(tmp_path)
    done = verify("hard", "--properties", "k.props.yaml", "--shrink", failing, "--json", "--no-plot", cwd=tmp_path)
    assert done.returncode == 1
    report = json.loads(done.stdout)
    assert report["shrunk_from"] == str(failing) and report["failed"]
    assert [r["status"] for r in report["results"]] == ["failed", "held"]
    holds = failing.parent / "holds.yaml"
    holds.write_text(failing.read_text().replace("robot_goal: g3", "robot_goal: g2"))
    done = verify("hard", "--properties", "k.props.yaml", "--shrink", holds, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines() == [f"{holds}: holds every property of k.props.yaml on its trial: nothing to shrink"]


# ---------------------------------------------------------------- the shrinker itself, closed form


@settings(max_examples=60)
@given(st.floats(-50, 50), st.floats(0.1, 100), st.floats(0, 1), st.floats(0, 1))
def test_a_range_shrinks_to_the_failing_side_of_its_bound(lo, span, where, start):
    """fails(x) = x > b on [lo, lo + span]: the shrunk value fails and lies within a step of b (or is
    the range's value nearest zero, when that fails)."""
    hi = lo + span
    b = lo + where * span
    slot = Slot(("x",), [lo, hi], Where("p", 1, 1), lo=lo, hi=hi)
    current = b + (hi - b) * start
    if not current > b:
        return
    calls = []
    shrunk = slot.shrink(current, lambda x: calls.append(x) or x > b)
    target = slot.simplest()  # the range's value nearest zero
    assert shrunk > b and min(target, current) <= shrunk <= max(target, current)
    if target > b:
        assert shrunk == target
    else:
        assert shrunk - b <= span / RESOLUTION + 1e-9
    assert len(calls) < 60


@given(st.integers(-1000, 1000), st.integers(0, 5000), st.data())
def test_an_integer_range_shrinks_to_its_bound_exactly(lo, span, data):
    hi = lo + span
    b = data.draw(st.integers(lo, hi))
    current = data.draw(st.integers(b, hi))
    slot = Slot(("n",), [lo, hi], Where("p", 1, 1), lo=lo, hi=hi, integer=True)
    target = min(max(0, lo), hi)
    assert slot.shrink(current, lambda n: n >= b) == (target if target >= b else b)


def test_a_choice_shrinks_to_its_first_failing_option():
    slot = Slot(("g",), ["g1", "g2", "g3", "same"], Where("p", 1, 1), options=["g1", "g2", "g3", "same"])
    assert slot.shrink("same", lambda g: g in ("g2", "same")) == "g2"
    assert slot.shrink("g2", lambda g: g == "g2") == "g2"


# ---------------------------------------------------------------- every written config is in the space


def test_every_drawn_scenario_reads_back_as_itself(tmp_path):
    """A trial config the estimate writes (hard's shipped space: `same`, subjects, parameters, seeds;
    and a population's new subjects) is in its space and is the same scenario read back."""
    shipped = Path(__file__).resolve().parents[2] / "behaviours" / "hard.props.yaml"
    population = tmp_path / "pop.props.yaml"
    population.write_text("behaviour: hard\ngiven:\n  partner:\n    subject: [population, typical]\n"
                          "    parameters: {force_limit_max: {normal: [30, 5], within: [18, 40]}}\n"
                          "  seed: 7\nproperties:\n  ends:\n    at_end: final\n")
    for props in (shipped, population):
        pf = load_properties(props)
        sampler, space = Sampler(pf.space, pf.path.parent), Space(pf)
        for i in range(40):
            drawn = sampler.draw(3, i)
            at = tmp_path / f"t{i}.yaml"
            raw = parse_yaml(trial_text(drawn, str(pf.chart), at.stem, at=at), str(at))
            assert space.scenario(space.values_of(raw)) == drawn, (props.name, i)


# ---------------------------------------------------------------- hostile input: one line, exit 2


def _error(done) -> str:
    lines = [line for line in done.stderr.splitlines() if line.startswith("proactive verify: ")]
    assert done.returncode == 2 and len(lines) == 1 and "Traceback" not in done.stderr, done.stderr
    return lines[0]


def test_a_config_outside_the_space_is_one_located_line(tmp_path):
    failing = written_failure(tmp_path)
    text = failing.read_text()
    for old, new, where, said in [
        ("robot_goal: g3", "robot_goal: g3\ncharts: [.]", ":6:1:", "charts: not part of a scenario of given:"),
        ("seed: ", "seed: 70000\nx_seed: ", None, None),
        ("partner: {kind: none}", "partner: {kind: human, commitment: hard, goal: g1}", ":8:17:",
         "partner.kind: 'human' lies outside the properties' given: space (given.partner.kind is fixed at none, "
         "at k.props.yaml:4:"),
        ("{F_abort: ", "{F_abort: 50, F_C: 3, x: ", ":6:12:", "overrides: sets F_C, x, not the keys"),
    ]:
        bad = failing.parent / "bad.yaml"  # beside it: its behaviour's relative path still resolves
        bad.write_text(text.replace(old, new, 1))
        line = _error(verify("hard", "--properties", "k.props.yaml", "--shrink", bad, cwd=tmp_path))
        assert "bad.yaml:" in line, line
        if where:
            assert f"bad.yaml{where} {said}" in line, line
    bad.write_text(text.replace("limits: {duration: ", "limits: {duration: 7.5} #"))
    line = _error(verify("hard", "--properties", "k.props.yaml", "--shrink", bad, cwd=tmp_path))
    assert "limits.duration: 7.5 lies outside the properties' given: space (given.duration is uniform on [1, 3]" in line


def test_a_folder_a_damaged_file_another_chart_and_stray_flags_are_one_line(tmp_path):
    failing = written_failure(tmp_path)
    args = ("hard", "--properties", "k.props.yaml", "--shrink")
    assert "is a folder" in _error(verify(*args, tmp_path, cwd=tmp_path))
    assert "no such file" in _error(verify(*args, "nothing.yaml", cwd=tmp_path))
    damaged = failing.parent / "damaged.yaml"
    damaged.write_text(failing.read_text()[:-25] + "\n  - [unclosed")
    assert "damaged.yaml:" in _error(verify(*args, damaged, cwd=tmp_path))
    other = failing.parent / "other.yaml"
    other.write_text(failing.read_text().replace("behaviours/hard.yaml", "behaviours/soft.yaml"))
    assert "not the chart verified" in _error(verify(*args, other, cwd=tmp_path))
    for flag in (["--examples", "3"], ["--workers", "2"], ["--seed", "4"], ["--database", "db"]):
        assert f"{flag[0]} goes with the search, not --shrink" in _error(verify(*args, failing, *flag, cwd=tmp_path))
    assert "--shrink goes without --estimate" in _error(verify(*args, failing, "--estimate", cwd=tmp_path))
    assert not (tmp_path / "counterexamples").exists()


def test_its_own_output_is_not_written_over_it(tmp_path):
    failing = written_failure(tmp_path)
    target = failing.parent / "hard-g3_long.yaml"
    target.write_text(failing.read_text())
    line = _error(verify("hard", "--properties", "k.props.yaml", "--shrink", target, "--out", failing.parent,
                         cwd=tmp_path))
    assert "would be written over it" in line and target.read_text() == failing.read_text()


WRITTEN: list = []  # the text of one written failure, made once


@settings(max_examples=20, deadline=None)
@given(st.sampled_from(["robot_goal", "seed", "F_abort", "duration", "partner", "plant", "goals"]),
       st.one_of(st.none(), st.booleans(), st.integers(-10**6, 10**6), st.floats(allow_nan=True),
                 st.text(max_size=8), st.lists(st.integers(), max_size=3), st.just("{kind: human}"),
                 st.sampled_from(["g1", "g2", "g3", "g9", "2.5", "same"])))
def test_a_hostile_value_is_shrunk_held_or_refused_in_one_line(tmp_path_factory, key, value):
    if not WRITTEN:
        WRITTEN.append(written_failure(tmp_path_factory.mktemp("hostile")).read_text())
    tmp_path = tmp_path_factory.mktemp("hostile")  # a sibling: the written behaviour path still resolves
    (tmp_path / "k.props.yaml").write_text(PROPS)
    (tmp_path / "found").mkdir()
    raw = yaml.safe_load(WRITTEN[0])
    put = {"robot_goal": raw, "seed": raw, "partner": raw, "plant": raw, "goals": raw, "F_abort": raw["overrides"],
           "duration": raw["limits"]}[key]
    put[key] = yaml.safe_load(value) if value == "{kind: human}" else value
    bad = tmp_path / "found" / "bad.yaml"
    bad.write_text(yaml.safe_dump(raw))
    done = verify("hard", "--properties", "k.props.yaml", "--shrink", bad, "--no-plot", cwd=tmp_path)
    assert "Traceback" not in done.stderr
    if done.returncode == 2:
        _error(done)
    else:
        assert done.returncode in (0, 1) and done.stdout, done.stderr


def test_the_readme_commands_parse():
    from proactive_hri.runtime.cli.main import parser

    readme = (Path(__file__).resolve().parents[2] / "README.md").read_text()
    block = readme[readme.index("- `--shrink TRIAL` starts from"):].split("```\n")[1]
    argvs = [line.split("#")[0].split()[1:] for line in block.splitlines() if line.strip()]
    assert any("--shrink" in argv for argv in argvs)
    for argv in argvs:
        parser(argv).parse_args(argv)


def test_a_population_subject_shrinks_to_the_first_new_subject(tmp_path):
    from proactive_hri.runtime.partner_files import new_subject
    from proactive_hri.runtime.verify.shrink import SUBJECT_VALUES

    path = tmp_path / "pop.props.yaml"
    path.write_text("behaviour: hard\ngiven:\n  partner:\n    subject: population\n    parameters: {swap_prob: 0.0}\n"
                    "properties:\n  ends:\n    at_end: final\n")
    pf = load_properties(path)
    space = Space(pf)
    drawn = Sampler(pf.space, tmp_path).draw(1, 5)
    at = tmp_path / "t.yaml"
    values = space.values_of(parse_yaml(trial_text(drawn, str(pf.chart), "t", at=at), str(at)))
    slot = next(s for s in space.slots if s.path == SUBJECT_VALUES)
    first = {k: v for k, v in new_subject("population", tmp_path, 0).items() if k != "swap_prob"}
    assert space.shrink_slot(slot, values[SUBJECT_VALUES], lambda v: True) == first
    assert space.shrink_slot(slot, values[SUBJECT_VALUES], lambda v: v == values[SUBJECT_VALUES]) == \
        values[SUBJECT_VALUES]  # the first subject holds: the drawn one is kept
    shrunk = space.scenario({**values, SUBJECT_VALUES: first})
    assert shrunk.partner["subject"] == "typical" and shrunk.partner["parameters"] == {**first, "swap_prob": 0.0}
