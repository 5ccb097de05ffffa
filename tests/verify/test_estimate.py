"""`proactive verify --estimate`: failure rates whose true value follows from the scenario space alone.

A property decided by the scenario (`at_end: robot_goal != g1`, `robot_goal` drawn evenly from
three goals) fails with probability exactly 1/3; with weights, with their weight; over a uniform or
a truncated normal override, with its CDF. The estimate's interval must cover it, the draws must be
the same on 1 and 2 workers and on Dask, `--width` must stop at its first look where every interval
is narrower than the width, and a bad distribution is one `file:line:col` line, exit 2. The flag
and file checks run the command in this process; one test runs it as a user does, a subprocess.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.stats import beta, binom, norm

from proactive_hri.runtime.verify import load_properties
from proactive_hri.runtime.verify.properties import default_properties
from proactive_hri.runtime.verify.scenario import chart_path
from proactive_hri.runtime.verify.estimate import estimate
from proactive_hri.runtime.verify.intervals import clopper_pearson
from proactive_hri.runtime.verify.sampling import Sampler
from proactive_hri.runtime.verify.sequential import schedule, spent

from .in_process import proactive, verify

# Cheap trials: nobody holds the other end, one second each; every property reads the scenario only.
KNOWN = """\
behaviour: hard
given:
  robot_goal: {robot_goal}
  partner: {{kind: none}}
  overrides: {{F_abort: {f_abort}}}
  duration: 1
properties:
  robot_goal_is_g1:
    at_end: robot_goal == g1
  low_F_abort:
    at_end: F_abort >= 24
  g2_only_low:
    where: robot_goal == g2
    at_end: F_abort >= 24
"""


def known(tmp_path: Path, robot_goal="[g1, g2, g3]", f_abort="{uniform: [20, 36]}") -> Path:
    path = tmp_path / "known.props.yaml"
    path.write_text(KNOWN.format(robot_goal=robot_goal, f_abort=f_abort))
    return path


def test_clopper_pearson_is_the_exact_binomial_interval():
    lo, hi = clopper_pearson(3, 100, 0.95)
    assert (round(lo, 4), round(hi, 4)) == (0.0062, 0.0852)  # the textbook values for 3 in 100
    assert clopper_pearson(0, 10, 0.95)[0] == 0.0 and clopper_pearson(10, 10, 0.95)[1] == 1.0
    assert clopper_pearson(0, 0, 0.95) == (0.0, 1.0)


@given(n=st.integers(1, 20_000), at=st.floats(0, 1), confidence=st.sampled_from([0.5, 0.9, 0.95, 0.99, 0.999]))
def test_the_interval_ends_are_the_beta_quantiles_and_solve_the_binomial_tails(n, at, confidence):
    k = round(at * n)
    lo, hi = clopper_pearson(k, n, confidence)
    alpha = 1 - confidence
    assert lo == (0.0 if k == 0 else beta.ppf(alpha / 2, k, n - k + 1))  # the same bits as scipy.stats'
    assert hi == (1.0 if k == n else beta.ppf(1 - alpha / 2, k + 1, n - k))
    if k > 0:  # at the low end, k or more failures are just alpha/2 likely; at the high end, k or fewer
        assert binom.sf(k - 1, n, lo) == pytest.approx(alpha / 2, rel=1e-6)
    if k < n:
        assert binom.cdf(k, n, hi) == pytest.approx(alpha / 2, rel=1e-6)


def test_the_looks_spend_at_most_alpha():
    looks = schedule(100_000, 256)
    assert looks[:3] == [256, 512, 1024] and looks[-1] == 100_000
    assert sum(1 - spent(0.95, k) for k in range(len(looks))) <= 0.05 + 1e-12


@pytest.mark.parametrize("robot_goal, f_abort, p_goal, p_low", [
    ("[g1, g2, g3]", "{uniform: [20, 36]}", 2 / 3, 0.25),
    ("{one_of: [g1, g2, g3], weights: [1, 2, 1]}", "{normal: [28, 4], within: [20, 36]}", 3 / 4, None),
])
def test_the_interval_covers_the_known_probability(tmp_path, robot_goal, f_abort, p_goal, p_low):
    props = known(tmp_path, robot_goal, f_abort)
    report = estimate("hard", props, trials=300, seed=3, out=tmp_path / "out")
    by = {r.name: r for r in report.results}
    goal = by["robot_goal_is_g1"]
    assert goal.trials == 300 and report.refused == 0
    assert goal.interval[0] <= p_goal <= goal.interval[1]
    low = by["low_F_abort"]
    if p_low is None:  # the normal truncated symmetrically: P(F_abort < 24) from its CDF
        a, b = norm.cdf(-2), norm.cdf(2)
        p_low = (norm.cdf(-1) - a) / (b - a)
    assert low.interval[0] <= p_low <= low.interval[1]
    g2 = by["g2_only_low"]
    assert 0 < g2.trials < 300  # its where: admits the trials of g2 only
    assert g2.interval[0] <= p_low <= g2.interval[1]


def test_95_percent_intervals_cover_one_third_in_at_least_93_percent_of_200_seeds(tmp_path):
    """The coverage of the whole path from the drawn scenarios to the interval, without the
    trials (the property is decided by the scenario: the trials cannot change its verdict)."""
    pf = load_properties(known(tmp_path))
    sampler = Sampler(pf.space, pf.path.parent)
    covered = 0
    for seed in range(200):
        failures = sum(sampler.draw(seed, i).robot_goal != "g1" for i in range(120))
        lo, hi = clopper_pearson(failures, 120, 0.95)
        covered += lo <= 2 / 3 <= hi
    assert covered >= 0.93 * 200


def test_weights_and_normals_are_drawn_with_their_stated_shape(tmp_path):
    props = known(tmp_path, "{one_of: [g1, g2, g3], weights: [1, 2, 1]}", "{normal: [28, 4], within: [26, 36]}")
    pf = load_properties(props)
    sampler = Sampler(pf.space, pf.path.parent)
    draws = [sampler.draw(7, i) for i in range(4000)]
    goals = np.array([d.robot_goal for d in draws])
    for goal, p in (("g1", 0.25), ("g2", 0.5), ("g3", 0.25)):
        lo, hi = clopper_pearson(int((goals == goal).sum()), len(goals), 0.999)
        assert lo <= p <= hi
    f = np.array([d.overrides["F_abort"] for d in draws])
    assert f.min() >= 26 and f.max() <= 36
    a, b = norm.cdf(-0.5), norm.cdf(2)  # the share below the mean of a normal cut at -0.5 and +2 sd
    lo, hi = clopper_pearson(int((f < 28).sum()), len(f), 0.999)
    assert lo <= (norm.cdf(0) - a) / (b - a) <= hi


def test_the_population_states_a_human_partner_s_fields_and_none_for_nobody(tmp_path):
    shipped = load_properties(default_properties(chart_path("hard")))
    lines = Sampler(shipped.space, shipped.path.parent).describe()
    assert "partner kind: human" in lines and "partner commitment: one of hard, soft, none (even)" in lines
    nobody = load_properties(known(tmp_path))
    lines = Sampler(nobody.space, nobody.path.parent).describe()
    assert "partner kind: none" in lines and [line for line in lines if line.startswith("partner")] == ["partner kind: none"]


def test_the_draws_depend_on_the_seed_and_the_trial_number_alone(tmp_path):
    pf = load_properties(known(tmp_path))
    sampler = Sampler(pf.space, pf.path.parent)
    assert sampler.draw(5, 17) == sampler.draw(5, 17)
    assert [sampler.draw(5, i) for i in range(3)] != [sampler.draw(6, i) for i in range(3)]


def test_width_stops_at_the_first_look_where_every_interval_is_narrower(tmp_path):
    props = known(tmp_path)
    report = estimate("hard", props, width=0.3, seed=1, out=tmp_path / "out", first=32)
    assert all(r.interval[1] - r.interval[0] < 0.3 for r in report.results)
    assert report.looks == [32 * 2**k for k in range(len(report.looks))] and len(report.looks) > 1
    assert report.trials == report.looks[-1] and "narrower than 0.3" in report.stopped
    # one look fewer: some interval was not yet narrow enough (the same trials, the same sequence)
    again = estimate("hard", props, trials=report.looks[-2], width=0.3, seed=1, out=tmp_path / "out", first=32)
    assert max(r.interval[1] - r.interval[0] for r in again.results) >= 0.3
    assert "cap" in again.stopped
    for r in report.results:  # the sequence's interval covers the truth too
        p = {"robot_goal_is_g1": 2 / 3, "low_F_abort": 0.25, "g2_only_low": 0.25}[r.name]
        assert r.interval[0] <= p <= r.interval[1]


def figures(report) -> list:
    return [(r.name, r.trials, r.failures, r.interval, r.violating) for r in report.results]


def test_the_same_seed_gives_the_same_figures_on_one_and_two_workers_and_on_dask(tmp_path):
    props = known(tmp_path)
    one = estimate("hard", props, trials=150, seed=11, workers=1, out=tmp_path / "out")
    two = estimate("hard", props, trials=150, seed=11, workers=2, out=tmp_path / "out")
    assert two.workers == 2 and figures(one) == figures(two)
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster:
        dask = estimate("hard", props, trials=150, seed=11, executor="dask", scheduler=cluster.scheduler_address,
                        out=tmp_path / "out")
    assert figures(dask) == figures(one)


def cli(*args, cwd):
    """`proactive verify ARGS` as a user runs it: a subprocess (the end-to-end test below)."""
    return subprocess.run([sys.executable, "-m", "proactive_hri", "verify", *map(str, args)], capture_output=True,
                          text=True, timeout=600, cwd=cwd)


def test_the_command_prints_each_rate_with_its_interval_and_population_and_writes_the_failures(tmp_path):
    known(tmp_path)
    done = cli("hard", "--estimate", "--properties", "known.props.yaml", "--trials", "60", "--write", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    goal = next(line for line in lines if line.startswith("robot_goal_is_g1: fails in "))
    assert "of 60 trials [" in goal and "] at 95 %, over the stated population" in goal
    assert "  robot goal: one of g1, g2, g3 (even)" in lines and "  chart F_abort: uniform on [20, 36]" in lines
    assert "  partner kind: none" in lines and not any(line.startswith("  partner ") for line in lines
                                                          if line != "  partner kind: none")  # no human's fields
    assert any(line.startswith("interval: exact Clopper-Pearson") for line in lines)
    written = sorted((tmp_path / "counterexamples").glob("*-robot_goal_is_g1-*.yaml"))
    assert written
    report = json.loads(verify("hard", "--estimate", "--properties", "known.props.yaml", "--trials", "60", "--json",
                               cwd=tmp_path).stdout)
    by = {r["name"]: r for r in report["results"]}
    assert len(written) == by["robot_goal_is_g1"]["failures"] > 0
    # a written trial is an ordinary config: proactive run reproduces its violation
    first = written[0]
    run = proactive("run", first, "--json", cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    assert json.loads(run.stdout)["robot_goal"] != "g1"


@pytest.mark.parametrize("robot_goal, f_abort, where, message", [
    ("{one_of: [g1, g2], weights: [1, -1]}", "30", "3:47", "given.robot_goal.weights[1]: needs a finite number >= 0"),
    ("[g1, g2, g3]", "{uniform: [36, 20]}", "5:34", "F_abort.uniform: the range [36, 20] is empty (low above high)"),
    ("[g1, g2, g3]", "{gamma: [2, 3]}", "5:24",
     "F_abort: unknown distribution 'gamma' (known: one_of, uniform, normal)"),
    ("{one_of: [g1, g2], weights: [1]}", "30", "3:43", "weights: needs one weight per choice (2), got 1"),
    ("[g1, g2, g3]", "{normal: [28, -1], within: [20, 36]}", "5:33", "F_abort.normal: the sd must be >= 0, got -1"),
    ("[g1, g2, g3]", "{normal: [28, 1]}", "5:24", "F_abort: missing key 'within'"),
    ("{uniform: [g1, g2]}", "30", "3:3", "given.robot_goal: unknown distribution 'uniform' (known: one_of)"),
])
def test_a_bad_distribution_is_one_located_line_and_exit_2(tmp_path, robot_goal, f_abort, where, message):
    known(tmp_path, robot_goal, f_abort)
    done = verify("hard", "--estimate", "--properties", "known.props.yaml", "--trials", "10", cwd=tmp_path)
    assert done.returncode == 2
    errors = [line for line in done.stderr.splitlines() if not line.startswith("estimate ")]
    assert len(errors) == 1 and "Traceback" not in done.stderr, done.stderr
    assert f"known.props.yaml:{where}: " in errors[0] and message in errors[0], errors[0]
    assert not (tmp_path / "counterexamples").exists()


@pytest.mark.parametrize("args, flag", [
    (["--trials", "0"], "--trials"), (["--width", "1.5"], "--width"), (["--confidence", "1"], "--confidence"),
    (["--executor", "dask"], "--executor dask needs --scheduler"), (["--examples", "5"], "--examples"),
])
def test_bad_estimate_flags_name_the_flag(tmp_path, args, flag):
    known(tmp_path)
    done = verify("hard", "--estimate", "--properties", "known.props.yaml", *args, cwd=tmp_path)
    assert done.returncode == 2 and flag in done.stderr and "Traceback" not in done.stderr
    plain = verify("hard", "--properties", "known.props.yaml", "--trials", "5", cwd=tmp_path)
    assert plain.returncode == 2 and "--trials goes with --estimate" in plain.stderr


def readme_section() -> str:
    readme = (Path(__file__).resolve().parents[2] / "README.md").read_text()
    start = readme.index("### How often a property fails: `--estimate`")
    return readme[start:readme.index("\n### ", start + 1)]


def test_the_readme_given_loads_and_its_commands_parse(tmp_path):
    from proactive_hri.runtime.cli.main import parser

    section = readme_section()
    given = next(block for block in section.split("```yaml\n")[1:]).split("```")[0]
    path = tmp_path / "readme.props.yaml"
    path.write_text(f"behaviour: hard\n{given}properties:\n  ends:\n    at_end: final\n")
    pf = load_properties(path)
    sampler = Sampler(pf.space, tmp_path)
    drawn = sampler.draw(0, 0)
    assert drawn.partner["subject"] == "typical" and "stiffness" in drawn.partner["parameters"]
    assert 26 <= drawn.overrides["F_abort"] <= 36
    for line in section.split("```\n")[1].splitlines():  # the first plain block: the commands
        argv = line.split("#")[0].split()[1:]
        args = parser(argv).parse_args(argv)
        assert args.estimate


BY_PATH = """\
behaviour: hard
given:
  robot_goal: [g1, g2, g3]
  partner: {kind: human, commitment: [hard, soft], subject: population, population: pops/lab.yaml}
  duration: 2
properties:
  never_g1:
    at_end: robot_goal != g1
"""


@pytest.mark.parametrize("how", [("--estimate", "--trials", "6", "--write"), ("--examples", "5", "--no-plot")])
def test_a_population_named_by_a_relative_path_draws_its_subjects_and_the_written_trials_find_it(tmp_path, how):
    from proactive_hri.runtime.paths import specs_dir

    (tmp_path / "pops").mkdir()
    (tmp_path / "pops" / "lab.yaml").write_bytes((specs_dir() / "humans" / "population.yaml").read_bytes())
    (tmp_path / "lab.props.yaml").write_text(BY_PATH)
    done = verify("hard", "--properties", "lab.props.yaml", *how, cwd=tmp_path)
    assert done.returncode in (0, 1), done.stderr  # (1: the property failed, as it must in some trials)
    assert "refused by the plant" not in done.stdout or "; 0 refused by the plant" in done.stdout, done.stdout
    written = sorted((tmp_path / "counterexamples").glob("*.yaml"))
    assert written, done.stdout
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    run = proactive("run", written[0], "--json", cwd=elsewhere)  # its population is found from any folder
    assert run.returncode == 0, run.stderr
    assert json.loads(run.stdout)["robot_goal"] == "g1"


REFUSED = """\
behaviour: hard
given:
  robot_goal: [g1, g2, g3]
  partner: {kind: human, commitment: [hard, soft], parameters: {force_limit_max: {uniform: [0.5, 1]}}}
  duration: 2
properties:
  never_g1:
    at_end: robot_goal != g1
"""


@pytest.mark.parametrize("how", [("--estimate", "--trials", "5"), ("--examples", "5", "--no-plot")])
def test_a_population_the_plant_refuses_whole_is_one_line_exit_2(tmp_path, how):
    (tmp_path / "refused.props.yaml").write_text(REFUSED)  # every drawn force_limit_max is below the force limit
    done = verify("hard", "--properties", "refused.props.yaml", *how, cwd=tmp_path)
    assert done.returncode == 2, done.stdout + done.stderr
    (line,) = done.stderr.strip().splitlines()[-1:]
    assert line.startswith("proactive verify: ") and "the plant refused every one of the " in line, done.stderr
    assert "force_limit_max: must be >= force_limit" in line and "scenario.yaml" not in line
    assert "Traceback" not in done.stderr


@pytest.mark.parametrize("how", [("--estimate", "--trials", "5"), ("--examples", "5", "--no-plot")])
def test_a_missing_population_file_is_blamed_where_given_names_it(tmp_path, how):
    (tmp_path / "lab.props.yaml").write_text(BY_PATH)  # pops/lab.yaml is not there
    done = verify("hard", "--properties", "lab.props.yaml", *how, cwd=tmp_path)
    assert done.returncode == 2
    assert done.stderr.strip().splitlines()[-1] == (
        "proactive verify: lab.props.yaml:4:85: given.partner.population: no population file 'pops/lab.yaml' "
        "(shipped: population)")


def _same_tree(a, b) -> bool:
    """The same values of the same types, mapping keys in the same order (NaN equal to NaN)."""
    if type(a) is not type(b):
        return False
    if isinstance(a, dict):
        return list(a) == list(b) and all(_same_tree(a[k], b[k]) for k in a)
    if isinstance(a, list):
        return len(a) == len(b) and all(_same_tree(x, y) for x, y in zip(a, b))
    return a == b or (a != a and b != b)


@pytest.mark.parametrize("chart", ["hard", "soft", "kcg", "follower"])
def test_a_trial_built_in_code_is_the_trial_its_written_config_reads_as(tmp_path, chart):
    """The estimate builds each trial's config from the drawn scenario directly; a failure is written
    as `trial_text`: reading that text back must give the very same config."""
    from proactive_hri.config.source import Where, located, parse_yaml
    from proactive_hri.runtime.config import trial_config_from
    from proactive_hri.runtime.verify.scenario import trial_text

    pf = load_properties(default_properties(chart_path(chart)))
    sampler, at = Sampler(pf.space, pf.path.parent), tmp_path / "scenario.yaml"
    for i in range(150):
        scenario = sampler.draw(3, i)
        built = located(scenario.trial(str(pf.chart), f"t{i}"), Where(str(at), 1, 1))
        read = parse_yaml(trial_text(scenario, str(pf.chart), f"t{i}"), str(at))
        assert _same_tree(built, read), (i, built, read)
        a, b = trial_config_from(built, at), trial_config_from(read, at)
        assert (a.name, a.behaviour_path, a.robot_goal, a.partner, a.plant, a.goals, a.seed, a.duration) == \
            (b.name, b.behaviour_path, b.robot_goal, b.partner, b.plant, b.goals, b.seed, b.duration)
        assert _same_tree(dict(a.overrides), dict(b.overrides))
