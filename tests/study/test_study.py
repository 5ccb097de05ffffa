"""The study runner end to end: expansion, results on disk, resume, errors, determinism, executors."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from proactive_hri.runtime.study.log import RESULTS, read_rows
from proactive_hri.runtime.study.runner import StudyError, StudyRun
from proactive_hri.runtime.study.config import load_study_config, parse_study_config
from proactive_hri.runtime.study.report import COLUMNS, markdown, summarise_rows

HERE = Path(__file__).parent
SMALL = HERE / "small.yaml"


def comparable(rows):
    return sorted((json.dumps(r, sort_keys=True) for r in rows))


def run(out, workers=1, resume=False, config=None, executor="process", scheduler=None):
    with StudyRun(config or load_study_config(SMALL), out, workers, executor, scheduler, resume, progress=False) as study:
        study.execute(study.prepare())
    return study


def test_expansion_is_deterministic_and_follows_the_role_table():
    a, b = load_study_config(SMALL).tasks(), load_study_config(SMALL).tasks()
    assert a == b
    assert len(a) == 6
    pairs = sorted((t.robot_role, t.human) for t in a)
    assert pairs == sorted([("hard", "soft")] * 2 + [("soft", "soft")] * 2 + [("follower", "hard"), ("soft", "none")])
    for t in a:
        assert 0 <= t.subject < 2
        if t.robot_role == "follower":
            assert t.robot_goal is None and t.human_goal is not None
        if t.human == "none":
            assert t.human_goal is None
        if (t.robot_role, t.human) in (("hard", "soft"), ("soft", "soft")):
            assert t.robot_goal != t.human_goal  # different_goals: 1.0
    assert len({t.seed for t in a}) == len(a)


def test_sweep_runs_the_grid():
    text = SMALL.read_text() + "sweep:\n  common.F_C: [20, 30]\n  hard.agree_hold: [0.5]\n"
    config = parse_study_config(text, SMALL)
    tasks = config.tasks()
    assert len(tasks) == 12
    assert {t.overrides for t in tasks} == {(("common.F_C", 20), ("hard.agree_hold", 0.5)),
                                             (("common.F_C", 30), ("hard.agree_hold", 0.5))}


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    out = tmp_path_factory.mktemp("study")
    with StudyRun(load_study_config(SMALL), out, 2, progress=False) as study:
        study.execute(study.prepare())
        report = study.finish()
    return out, study, report


def test_every_trial_has_a_row_and_the_report_counts_every_row(finished):
    out, study, report = finished
    rows = read_rows(out / RESULTS)
    assert len(rows) == 6 and all(r["error"] is None for r in rows)
    assert {r["id"] for r in rows} == {t.id for t in study.config.tasks()}
    summary = report["points"][0]["summary"]
    assert list(summary["roles"]) == ["hard", "soft", "follower"]  # the roles' order in the config
    assert sum(o["trials"] for o in summary["roles"].values()) == len(rows)
    for o in summary["roles"].values():
        assert o["trials"] == sum(o[c] for c in COLUMNS)
    text = (out / "report.md").read_text()
    assert "| hard | hard | 2 |" in text and "parentheses" not in text  # no reference declared: none shown
    for name in ("outcomes.png", "dwell.png"):
        assert (out / name).stat().st_size > 5000
    assert len(list(out.glob("example_*.png"))) == 2


REFERENCE = """reference:
  label: paper
  roles:
    hard: {trials: 90, success: 78, abort: 8, failure: 4, causes: {the robot did not reach its goal: 4},
           episode_s: {agreement: 1.37}, switches: 0.8}
    soft: {trials: 130, success: 117, goals_differ: {soft: {trials: 60, robot_goal: 34, human_goal: 26}}}
  intent_accuracy: 0.9347
"""


def test_a_reference_is_shown_only_where_the_study_declares_it(finished):
    out, _, _ = finished
    config = parse_study_config(SMALL.read_text() + REFERENCE, SMALL)
    rows = read_rows(out / RESULTS)
    text = markdown(config, [({}, summarise_rows(rows, list(config.behaviours)))], [])
    assert "Numbers in parentheses are the paper's." in text
    hard = next(line for line in text.splitlines() if line.startswith("| hard | hard |"))
    assert hard.startswith("| hard | hard | 2 (90) |") and "(78 (87 %))" in hard and "(8 (9 %))" in hard
    assert "(the robot did not reach its goal 4)" in hard
    follower = next(line for line in text.splitlines() if line.startswith("| follower | follower |"))
    assert "(" not in follower.replace("(0 %)", "").replace("(100 %)", "")  # no reference for it
    assert "(34 (57 %))" in text and "(1.37)" in text and "(0.8)" in text
    assert "93.47 % in the paper's, with people" in text  # the passive test set's figure, labelled as such


def test_time_in_a_tag_is_reported_per_trial_and_per_episode():
    def row(dwell, visits):
        return {"robot_role": "hard", "class": "success", "error": None, "human": "soft", "success": True,
                "reason": "why", "dwell_s": dwell, "visits": visits, "switches": 1}

    # two trials: one with two 1 s stays in agreement, one that never entered it
    rows = [row({"agreement": 2.0, "disagreement": 1.0}, {"agreement": 2, "disagreement": 1}),
            row({"agreement": 0.0, "disagreement": 3.0}, {"agreement": 0, "disagreement": 1})]
    s = summarise_rows(rows, ["hard"])["roles"]["hard"]
    assert s["dwell_s"] == {"agreement": 1.0, "disagreement": 2.0}  # per trial, the empty trial counting 0 s
    assert s["episode_s"] == {"agreement": 1.0, "disagreement": 2.0}  # per stay
    rows[1]["dwell_s"]["agreement"], rows[1]["visits"]["agreement"] = 0.5, 1
    assert summarise_rows(rows, ["hard"])["roles"]["hard"]["episode_s"]["agreement"] == pytest.approx(2.5 / 3)
    old = [{k: v for k, v in r.items() if k != "visits"} for r in rows]  # rows written before visits were counted
    assert summarise_rows(old, ["hard"])["roles"]["hard"]["episode_s"]["agreement"] is None


def test_no_row_is_left_out_of_the_report():
    def row(role, cls, error=None, human="soft"):
        return {"robot_role": role, "class": cls, "error": error, "human": human, "success": cls == "success",
                "reason": "why", "dwell_s": {}, "switches": 0}

    rows = [row("a", "success"), row("a", "failure"), row("a", "abort"), row("b", "stalemate"), row("b", None),
            row("b", None, error="RuntimeError: boom"), row("stray", "success")]
    summary = summarise_rows(rows, ["b", "a"])
    assert list(summary["roles"]) == ["b", "a", "stray"]  # a role only the rows name is still counted
    assert sum(o["trials"] for o in summary["roles"].values()) == len(rows)
    b = summary["roles"]["b"]
    assert (b["stalemate"], b["not_judged"], b["errors"], b["abort"]) == (1, 1, 1, 0)
    assert summary["roles"]["a"]["causes"] == {"why": 1}


def test_each_chart_says_where_its_success_may_end():
    config = load_study_config(SMALL)
    assert config.success_goals["hard"]["hard"] == {"robot"}
    assert config.success_goals["soft"]["hard"] == {"human"}
    assert config.success_goals["soft"]["soft"] == {"robot", "human"}
    assert config.success_goals["follower"]["hard"] == {"human"}


def test_pairings_are_counted_apart_with_the_ceiling_a_never_yielding_hard_human_sets():
    def row(human, robot_goal, human_goal, cls):
        return {"robot_role": "hard", "class": cls, "error": None, "human": human, "success": cls == "success",
                "robot_goal": robot_goal, "human_goal": human_goal, "reason": "why", "dwell_s": {}, "switches": 0}

    rows = [row("hard", "g1", "g2", "abort"), row("hard", "g1", "g3", "failure"), row("hard", "g2", "g2", "success"),
            row("soft", "g1", "g2", "success"), row("none", "g1", None, "success")]
    goals = load_study_config(SMALL).success_goals
    hard = summarise_rows(rows, ["hard"], goals)["roles"]["hard"]
    by = {(g["human"], g["goals"]): g for g in hard["pairings"]}
    assert sum(g["trials"] for g in hard["pairings"]) == len(rows)
    assert by[("hard", "different goals")]["ceiling"] == 0 and by[("hard", "different goals")]["abort"] == 1
    assert by[("hard", "same goal")]["ceiling"] is None and by[("soft", "different goals")]["ceiling"] is None
    assert by[("none", "human has no goal")]["success"] == 1
    assert hard["success_ceiling"] == 3  # the two trials against a hard human heading elsewhere cannot succeed
    soft = summarise_rows([{**r, "robot_role": "soft"} for r in rows], ["soft"], goals)["roles"]["soft"]
    assert soft["success_ceiling"] is None  # soft succeeds by yielding to a hard human: nothing bounds it


def test_conflict_detection_is_scored_apart_from_goal_identity(finished):
    out, _, report = finished
    for r in read_rows(out / RESULTS):
        if r["robot_goal"] is None:
            assert r["conflict_judged"] == 0
        else:  # the same samples; a right goal is always a right conflict, not the other way round
            assert r["conflict_judged"] == r["intent_judged"] and r["conflict_correct"] >= r["intent_correct"]
    summary = report["points"][0]["summary"]
    assert summary["recogniser"]["conflict_samples"] > 0
    text = (out / "report.md").read_text()
    assert "| robot role | goal identity | samples | conflict detection | samples |" in text


def test_results_do_not_depend_on_worker_count(finished, tmp_path):
    out, _, _ = finished
    run(tmp_path, workers=1)
    assert comparable(read_rows(tmp_path / RESULTS)) == comparable(read_rows(out / RESULTS))


def test_resume_skips_finished_trials_and_drops_a_cut_line(finished, tmp_path):
    out, _, _ = finished
    lines = (out / RESULTS).read_text().splitlines()
    (tmp_path / RESULTS).write_text("\n".join(lines[:3]) + "\n" + lines[3][:40])  # interrupted mid-write
    (tmp_path / "manifest.json").write_text((out / "manifest.json").read_text())
    with StudyRun(load_study_config(SMALL), tmp_path, 1, resume=True, progress=False) as study:
        pending = study.prepare()
        assert len(pending) == 3
        study.execute(pending)
    assert comparable(read_rows(tmp_path / RESULTS)) == comparable(read_rows(out / RESULTS))


def test_an_existing_directory_needs_resume_and_the_same_config(finished, tmp_path):
    out, _, _ = finished
    with pytest.raises(StudyError, match="--resume"):
        StudyRun(load_study_config(SMALL), out, 1).prepare()
    other = parse_study_config(SMALL.read_text().replace("seed: 7", "seed: 8"), SMALL)
    with pytest.raises(StudyError, match="^tests/study/small.yaml changed since this study started; start a new --out$"):
        StudyRun(other, out, 1, resume=True).prepare()


@pytest.fixture
def trial_raises(monkeypatch):
    """`trial_raises("00-002")`: that trial's loop raises RuntimeError in this process; the others run."""
    import proactive_hri.runtime.trial as trial_module

    real = trial_module._run_alone

    def patch(task_id: str) -> None:
        def flaky(config, spec, layout, robot_goal, plant, loop):
            if config.name.endswith(f"-{task_id}"):
                def explode(duration):
                    raise RuntimeError("the plant exploded")

                loop.run = explode
            return real(config, spec, layout, robot_goal, plant, loop)

        monkeypatch.setattr(trial_module, "_run_alone", flaky)

    return patch


def test_a_trial_that_raises_is_an_error_row_and_the_study_goes_on(tmp_path, trial_raises):
    trial_raises("00-002")
    run(tmp_path)  # in-process (one worker), so the patch applies
    rows = read_rows(tmp_path / RESULTS)
    assert len(rows) == 6
    assert [r["error"] for r in rows if r["error"]] == ["RuntimeError: the plant exploded"]


def test_overrides_reach_only_the_charts_they_name():
    text = SMALL.read_text() + "overrides: {hard.agree_hold: 0.7, kcg.kcg_odds: {weak: 1.0}, F_max: 11.0}\n"
    config = parse_study_config(text, SMALL)
    assert dict(config.overrides_for("soft")) == {"kcg.kcg_odds": {"weak": 1.0}, "F_max": 11.0}
    assert dict(config.overrides_for("hard")) == {"hard.agree_hold": 0.7, "kcg.kcg_odds": {"weak": 1.0}, "F_max": 11.0}


def test_dask_executor_gives_the_same_results(finished, tmp_path):
    distributed = pytest.importorskip("distributed")
    out, _, _ = finished
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster:
        run(tmp_path, executor="dask", scheduler=cluster.scheduler_address)
    assert comparable(read_rows(tmp_path / RESULTS)) == comparable(read_rows(out / RESULTS))


def cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "proactive_hri", "study", *map(str, args)], capture_output=True,
                          text=True, timeout=600, cwd=cwd)


@pytest.mark.parametrize("extra, message", [
    ("behaviours: {hard: flier}\n", "unknown behaviour 'flier'"),
    ("overrides: {hard.no_such_parameter: 1}\n", "no_such_parameter"),
    ("bogus: 1\n", "unknown key 'bogus'"),
    ("overrides: {hard.agree_hold: -1.0}\n", "agree_hold"),
    ("overrides: {filter_cutoff: 150.0}\n", "bad.yaml:14:13: parameter filter_cutoff: filter cutoff must be in (0, 100.0) Hz"),
    ("reference: {roles: {hrad: {trials: 1}}}\n", "bad.yaml:14:21: unknown key 'hrad' in reference.roles (did you mean 'hard'?)"),
    ("sweep: {hard.switch_hold: [0.2, 2.0]}\n",
     "bad.yaml:14:9: constraint `switch_hold < agree_hold` ("),  # at the sweep's line, the chart's constraint named
])
def test_bad_study_configs_exit_2_with_one_line(tmp_path, extra, message):
    path = tmp_path / "bad.yaml"
    path.write_text(SMALL.read_text() + extra)
    out = cli(path, "--out", tmp_path / "out", "--quiet")
    assert out.returncode == 2, out.stdout + out.stderr
    assert "Traceback" not in out.stderr
    assert message in out.stderr and len(out.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "out" / "report.md").exists()


def test_a_study_with_error_rows_writes_its_report_and_exits_1(tmp_path, trial_raises):
    import proactive_hri.runtime.cli.main as cli_module

    trial_raises("00-001")
    code = cli_module.main(["study", str(SMALL), "--out", str(tmp_path / "out"), "--workers", "1", "--quiet"])
    assert code == 1 and (tmp_path / "out" / "report.md").exists()


def test_an_unknown_population_or_one_too_small_is_one_line_before_any_trial(tmp_path):
    from proactive_hri.runtime.paths import specs_dir

    unknown = tmp_path / "unknown.yaml"
    unknown.write_text(SMALL.read_text().replace("population: population", "population: nobody"))
    out = cli(unknown, "--out", tmp_path / "a", "--quiet")
    assert out.returncode == 2 and "no population file" in out.stderr and "unknown.yaml:4:" in out.stderr, out.stderr
    assert not (tmp_path / "a").exists()
    shipped = (specs_dir() / "humans" / "population.yaml").read_text()
    (tmp_path / "one.yaml").write_text(shipped.replace("size: 10", "size: 1"))
    small = tmp_path / "small.yaml"
    small.write_text(SMALL.read_text().replace("population: population", "population: one.yaml"))
    out = cli(small, "--out", tmp_path / "b", "--quiet")
    assert out.returncode == 2 and "the roles need 2 subjects, population 'one.yaml' has 1" in out.stderr, out.stderr
    assert "Traceback" not in out.stderr and not (tmp_path / "b").exists()


def test_worker_count_below_one_and_unreachable_scheduler_exit_2(tmp_path):
    out = cli(SMALL, "--out", tmp_path / "a", "--workers", "0", "--quiet")
    assert out.returncode == 2 and "--workers must be >= 1" in out.stderr
    pytest.importorskip("distributed")
    import socket

    with socket.socket() as free:  # a port nothing listens on (a fixed one, like 9, may be taken on a shared machine)
        free.bind(("127.0.0.1", 0))
        port = free.getsockname()[1]
    out = cli(SMALL, "--out", tmp_path / "b", "--executor", "dask", "--scheduler", f"tcp://127.0.0.1:{port}", "--quiet")
    assert out.returncode == 2 and "cannot reach the Dask scheduler" in out.stderr, out.stderr
    assert len(out.stderr.strip().splitlines()) == 1 and not (tmp_path / "a").exists() and not (tmp_path / "b").exists()
