"""Charts by name: the naming file's folder, the config's `charts:`, PROACTIVE_CHARTS, the shipped behaviours."""

import os
import subprocess
import sys

import pytest

from proactive_hri import statecharts
from proactive_hri.runtime.charts import ENV, search_path
from proactive_hri.runtime.config import ConfigError, load_trial_config
from proactive_hri.runtime.control.vocabulary import ROBOT_VOCABULARY
from proactive_hri.runtime.paths import behaviours_dir, specs_dir
from proactive_hri.runtime.study.config import parse_study_config

# A chart of the user's own, outside the checkout: it inherits the shipped `common` and inlines
# the shipped `kcg`, both by name.
CAUTIOUS = """statechart: cautious
uses: common
parameters:
  robot_goal: null
  wait: 0.5
initial: hold
states:
  hold:
    enter: [release]
    transitions: [{to: carry, after: wait}]
  carry:
    include: kcg
    with: {robot_goal: robot_goal}
"""


def chart(folder, name, marker=1.0):
    """A library chart `name` in `folder` whose parameter `marker` tells which copy was found."""
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{name}.yaml"
    path.write_text(f"statechart: {name}\nparameters:\n  marker: {marker}\n")
    return path


def trial(folder, behaviour="probe", charts=None):
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "trial.yaml"
    text = f"trial: t\nbehaviour: {behaviour}\n" + (f"charts: {charts}\n" if charts is not None else "")
    path.write_text(text)
    return path


@pytest.fixture
def layout(tmp_path, monkeypatch):
    """The trial in tmp/trials, `charts: [../mine]`, PROACTIVE_CHARTS = tmp/env."""
    monkeypatch.setenv(ENV, str(tmp_path / "env"))
    (tmp_path / "mine").mkdir()
    return tmp_path, trial(tmp_path / "trials", charts="[../mine]")


def test_the_config_folder_comes_first(layout):
    root, path = layout
    for folder, marker in (("trials", 1), ("mine", 2), ("env", 3)):
        chart(root / folder, "probe", marker)
    assert load_trial_config(path).behaviour_path == root / "trials" / "probe.yaml"


def test_then_the_configs_charts_folders(layout):
    root, path = layout
    chart(root / "mine", "probe", 2)
    chart(root / "env", "probe", 3)
    assert load_trial_config(path).behaviour_path == root / "trials" / ".." / "mine" / "probe.yaml"


def test_then_proactive_charts(layout):
    root, path = layout
    chart(root / "env", "probe", 3)
    assert load_trial_config(path).behaviour_path == root / "env" / "probe.yaml"


def test_proactive_charts_holds_several_folders(tmp_path, monkeypatch):
    monkeypatch.setenv(ENV, os.pathsep.join([str(tmp_path / "a"), str(tmp_path / "b")]))
    chart(tmp_path / "b", "probe")
    assert load_trial_config(trial(tmp_path / "t")).behaviour_path == tmp_path / "b" / "probe.yaml"


def test_last_the_shipped_behaviours(layout):
    _, path = layout
    path.write_text(path.read_text().replace("probe", "soft"))
    assert load_trial_config(path).behaviour_path == behaviours_dir() / "soft.yaml"


def test_a_config_of_the_same_name_is_not_a_chart(tmp_path, monkeypatch):
    monkeypatch.delenv(ENV, raising=False)
    (tmp_path / "kcg.yaml").write_text("trial: kcg\nbehaviour: kcg\n")  # a trial called kcg beside the trial
    assert load_trial_config(tmp_path / "kcg.yaml").behaviour_path == behaviours_dir() / "kcg.yaml"


def test_a_path_is_relative_to_the_config(tmp_path):
    chart(tmp_path / "elsewhere", "probe")
    path = trial(tmp_path / "t", behaviour="../elsewhere/probe.yaml")
    assert load_trial_config(path).behaviour_path == tmp_path / "t" / "../elsewhere/probe.yaml"


def test_an_unknown_behaviour_says_where_it_looked_and_lists_only_charts(layout):
    root, path = layout
    chart(root / "mine", "prob")
    (root / "mine" / "notes.yaml").write_text("trial: x\nbehaviour: soft\n")  # not a chart: never listed
    with pytest.raises(ConfigError) as err:
        load_trial_config(path)
    line = str(err.value)
    assert line.startswith(f"{path}:2:1: unknown behaviour 'probe' (looked for probe.yaml in {root / 'trials'}, "
                           f"{root / 'trials' / '..' / 'mine'}, {root / 'env'}, {behaviours_dir()}")
    assert "did you mean 'prob'?" in line and "notes" not in line


def test_the_hint_lists_the_charts_there(layout):
    root, path = layout
    path.write_text(path.read_text().replace("probe", "zzzz"))
    with pytest.raises(ConfigError) as err:
        load_trial_config(path)
    assert str(err.value).endswith("; charts there: common, follower, hard, kcg, soft)")


def test_a_charts_folder_that_does_not_exist_is_an_error_at_its_line(tmp_path):
    path = trial(tmp_path, behaviour="soft", charts="[nowhere]")
    with pytest.raises(ConfigError) as err:
        load_trial_config(path)
    assert str(err.value).startswith(f"{path}:3:") and "charts[0]: nowhere is not a folder" in str(err.value)


def test_uses_and_include_find_the_shipped_charts_from_anywhere(tmp_path, monkeypatch):
    monkeypatch.delenv(ENV, raising=False)
    (tmp_path / "cautious.yaml").write_text(CAUTIOUS)
    spec = statecharts.load(tmp_path / "cautious.yaml", {"robot_goal": 0}, search=search_path())
    assert spec.uses[0].file == str(behaviours_dir() / "common.yaml")
    assert spec.states["carry"].include.spec.file == str(behaviours_dir() / "kcg.yaml")
    statecharts.compile(spec, ROBOT_VOCABULARY)


def test_uses_looks_along_the_trials_charts_folders(tmp_path, monkeypatch):
    monkeypatch.delenv(ENV, raising=False)
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "cautious.yaml").write_text(CAUTIOUS.replace("uses: common", "uses: [common, extra]"))
    chart(tmp_path / "lib", "extra", 7)
    path = tmp_path / "trial.yaml"
    path.write_text("behaviour: cautious\nrobot_goal: g1\ncharts: [mine, lib]\n")
    config = load_trial_config(path)
    spec = statecharts.load(config.behaviour_path, {"robot_goal": 0}, search=config.search)
    assert spec.parameters["marker"] == 7


def test_without_a_search_path_uses_looks_only_beside_the_chart(tmp_path):
    (tmp_path / "cautious.yaml").write_text(CAUTIOUS)
    with pytest.raises(statecharts.SpecError) as err:
        statecharts.load(tmp_path / "cautious.yaml", {"robot_goal": 0})
    assert err.value.message == f"`uses: common`: no such chart (looked for common.yaml in {tmp_path})"
    assert err.value.where.line == 2


def test_a_uses_error_lists_the_folders_and_their_charts(tmp_path, monkeypatch):
    monkeypatch.delenv(ENV, raising=False)
    (tmp_path / "cautious.yaml").write_text(CAUTIOUS.replace("uses: common", "uses: comon"))
    (tmp_path / "trial.yaml").write_text("behaviour: cautious\n")  # beside it, not a chart
    with pytest.raises(statecharts.SpecError) as err:
        statecharts.load(tmp_path / "cautious.yaml", search=search_path())
    assert err.value.message == f"`uses: comon`: no such chart (looked for comon.yaml in {tmp_path}, {behaviours_dir()})"
    assert err.value.hint == "did you mean 'common'?"


def test_a_study_resolves_its_behaviours_along_its_charts(tmp_path, monkeypatch):
    monkeypatch.delenv(ENV, raising=False)
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "cautious.yaml").write_text(CAUTIOUS)
    text = (f"study: s\npopulation: {specs_dir() / 'humans' / 'population.yaml'}\ntrials_per_subject: 1\n"
            "roles: [{robot: hard, human: none, trials: 1}]\nbehaviours: {hard: cautious}\ncharts: [mine]\n")
    config = parse_study_config(text, tmp_path / "study.yaml")
    assert config.charts["hard"] == {"cautious", "common", "kcg"}
    task = config.tasks()[0]
    from proactive_hri.runtime.config import trial_config_from

    trial_config = trial_config_from(config.trial_raw(task), config.path)
    assert trial_config.behaviour_path == tmp_path / "mine" / "cautious.yaml"


def test_proactive_check_finds_the_shipped_common_for_a_chart_anywhere(tmp_path):
    (tmp_path / "cautious.yaml").write_text(CAUTIOUS)
    env = {k: v for k, v in os.environ.items() if k != ENV}
    out = subprocess.run([sys.executable, "-m", "proactive_hri", "check", str(tmp_path / "cautious.yaml")],
                         capture_output=True, text=True, cwd=tmp_path, env=env, timeout=120)
    assert out.returncode == 0, out.stdout + out.stderr


def test_a_name_with_a_newline_stays_one_line(tmp_path):
    (tmp_path / "c.yaml").write_text('statechart: c\nuses: "common\\n"\n')
    with pytest.raises(statecharts.SpecError) as err:
        statecharts.load(tmp_path / "c.yaml", search=search_path())
    assert "\n" not in str(err.value) and "`uses: 'common\\n'`: no such chart (looked for 'common\\n.yaml' in" in str(err.value)
