"""One chart resolver: every command finds a chart, and what it uses and includes, the same way.

Each command (check, run, study, verify, diagram) x where the chart lives: in the checkout (the
shipped `hard`), in a folder outside it (`wary.yaml`, which says `uses: common` and `include: kcg`,
and a copy of the shipped hard with one threshold changed), and on PROACTIVE_CHARTS (named only,
including a chart found only there). Every command runs as a subprocess from a folder outside the
checkout. The same against an installed wheel: tests/test_packaging.py.
"""

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from proactive_hri.runtime.paths import behaviours_dir

COMMANDS = ("check", "run", "study", "verify", "diagram")
PLACES = ("checkout", "outside", "outside-copy", "env")

# The chart's final states an abort ramp enters are classed as stopped, before the goal rules.
WARY = """statechart: {name}
doc: Wait a moment, then carry the tray to the robot's goal.
uses: common
parameters:
  robot_goal: null
  wait: 0.2               # s before carrying
outcomes:
  - {{final: [agree.abort, agree.stalemate], class: abort, reason: stopped}}
  - {{goal: robot, class: success, reason: on the robot's goal}}
  - {{class: failure, reason: elsewhere}}
initial: wait_a_bit
states:
  wait_a_bit:
    enter: [release]
    transitions:
      - {{to: agree, after: wait}}
  agree:
    include: {include}
    with: {{robot_goal: robot_goal}}
"""

PROPS = """behaviour: {behaviour}
given:
  robot_goal: [g1, g3]
  partner: {{kind: human, commitment: [none, soft], goal: same, subject: typical}}
  duration: 6
properties:
  force_within_F_max:
    always: F_act <= F_max + 1e-9
"""


def user_folder(root: Path, shipped: Path = behaviours_dir()) -> dict:
    """Charts of a user's own in `root`; place -> (chart as a file, chart as a trial names it, env).
    `shipped`: the shipped behaviours of the proactive under test (the checkout's, or a wheel's)."""
    (root / "charts").mkdir(parents=True)
    (root / "charts" / "wary.yaml").write_text(WARY.format(name="wary", include="kcg"))
    hard = (shipped / "hard.yaml").read_text()
    changed = re.sub(r"^(  agree_hold:\n    value:) 1\.0 ", r"\1 0.8 ", hard, count=1, flags=re.M)  # with its source
    assert changed != hard
    (root / "charts" / "myhard.yaml").write_text(changed)
    # On PROACTIVE_CHARTS: wary_env includes careful_kcg, found only in a second folder of it.
    for folder in ("env1", "env2"):
        (root / folder).mkdir()
    (root / "env1" / "wary_env.yaml").write_text(WARY.format(name="wary_env", include="careful_kcg"))
    kcg = (shipped / "kcg.yaml").read_text().replace("statechart: kcg", "statechart: careful_kcg")
    (root / "env2" / "careful_kcg.yaml").write_text(kcg)
    env = {"PROACTIVE_CHARTS": os.pathsep.join([str(root / "env1"), str(root / "env2")])}
    return {"checkout": (shipped / "hard.yaml", "hard", {}),
            "outside": (root / "charts" / "wary.yaml", "charts/wary.yaml", {}),
            "outside-copy": (root / "charts" / "myhard.yaml", "charts/myhard.yaml", {}),
            "env": (root / "env1" / "wary_env.yaml", "wary_env", env)}


def configs(root: Path, place: str, behaviour: str) -> dict:
    """A trial, a study and a properties file naming the chart as a user would, in `root`."""
    trial = root / f"{place}_trial.yaml"
    trial.write_text(f"trial: mine\nbehaviour: {behaviour}\nrobot_goal: g1\nseed: 3\n"
                     "partner: {kind: human, commitment: soft, goal: g1, population: population, subject: 1}\n"
                     "limits: {duration: 8}\n")
    study = root / f"{place}_study.yaml"
    study.write_text(f"study: mine\npopulation: population\ntrials_per_subject: 2\nseed: 7\n"
                     f"behaviours: {{mine: {behaviour}}}\n"
                     "roles:\n  - {robot: mine, human: soft, trials: 2}\ntrial:\n  limits: {duration: 8}\n")
    props = root / f"{place}.props.yaml"
    props.write_text(PROPS.format(behaviour=behaviour))
    return {"trial": trial, "study": study, "props": props}


def command(name: str, chart: Path, behaviour: str, files: dict, root: Path) -> list:
    return {
        "check": ["check", chart, files["trial"], files["study"], files["props"]],
        "run": ["run", files["trial"], "--json"],
        "study": ["study", files["study"], "--workers", "1", "--out", root / f"out-{files['study'].stem}", "--quiet",
                  "--json"],
        "verify": ["verify", behaviour, "--properties", files["props"], "--examples", "3", "--database", "",
                   "--no-plot", "--out", root / "counterexamples", "--json"],
        "diagram": ["diagram", behaviour, "--format", "mermaid"],  # a name, as verify takes it
    }[name]


def expect(name: str, out, chart: Path, files: dict, root: Path) -> None:
    """What each command must have done, beyond exit 0 and a clean stderr."""
    if name == "check":
        assert "0 errors" in out.stderr
    elif name == "run":
        data = json.loads(out.stdout)
        assert data["duration_s"] > 0 and data["class"] is not None, data
    elif name == "study":
        json.loads(out.stdout)  # the report
        rows = [json.loads(line) for line in (root / f"out-{files['study'].stem}" / "results.jsonl").open()]
        assert len(rows) == 2 and all(not r.get("error") and r["robot_role"] == "mine" for r in rows), rows
    elif name == "verify":
        report = json.loads(out.stdout)
        assert not report["failed"] and [r["examples"] for r in report["results"]] == [3]
        assert Path(report["chart"]).name == chart.name or report["chart"] == chart.stem
    elif name == "diagram":
        assert "carry" in out.stdout  # the included KCG's state, drawn


def proactive(args, cwd: Path, env: dict, python=sys.executable, pythonpath=None):
    full = {k: v for k, v in os.environ.items() if k != "PROACTIVE_CHARTS"}  # only the leg's own
    full.update(env)
    if pythonpath:
        full["PYTHONPATH"] = pythonpath
    return subprocess.run([python, "-m", "proactive_hri", *map(str, args)], capture_output=True, text=True,
                          cwd=cwd, env=full, timeout=600)


@pytest.fixture(scope="module")
def user(tmp_path_factory):
    root = tmp_path_factory.mktemp("user")
    places = user_folder(root)
    return root, {p: (*places[p], configs(root, p, places[p][1])) for p in places}


@pytest.mark.parametrize("place", PLACES)
@pytest.mark.parametrize("name", COMMANDS)
def test_every_command_finds_the_chart_from_outside_the_checkout(user, name, place):
    root, places = user
    chart, behaviour, env, files = places[place]
    out = proactive(command(name, chart, behaviour, files, root), root, env)
    assert out.returncode == 0, f"{name} {place}: {out.stderr}"
    assert "Traceback" not in out.stderr
    expect(name, out, chart, files, root)


def test_a_chart_only_on_proactive_charts_is_not_found_without_it(user):
    """The env leg proves something: without the variable, the same commands fail, one line each."""
    root, places = user
    chart, behaviour, _, files = places["env"]
    for name in ("check", "run", "verify", "diagram"):
        out = proactive(command(name, chart, behaviour, files, root), root, {})
        said = out.stdout + out.stderr  # check lists its problems on stdout
        assert out.returncode == 2, f"{name}: {said}"
        assert "Traceback" not in said and ("careful_kcg" in said or "wary_env" in said), said


@pytest.mark.parametrize("place", PLACES)
def test_the_python_api_and_the_plugin_find_the_chart_as_the_commands_do(user, place, monkeypatch):
    """load_properties, scenarios, run_scenario and the plugin's route (trace_of, what trial_of runs)
    resolve the chart, its uses: and its include: along the same path as the commands."""
    from hypothesis import given, settings

    from proactive_hri.runtime.verify import check_trace, load_properties, run_scenario, scenarios
    from proactive_hri.runtime.verify.runner import trace_of
    from proactive_hri.runtime.verify.properties import Violation

    root, places = user
    chart, behaviour, env, files = places[place]
    monkeypatch.delenv("PROACTIVE_CHARTS", raising=False)
    for key, value in env.items():
        monkeypatch.setenv(key, value)
    monkeypatch.chdir(root)
    props = load_properties(files["props"])
    traces = []

    @settings(max_examples=1, database=None, deadline=None)
    @given(scenario=scenarios(props))
    def one(scenario):
        traces.append(run_scenario(scenario, behaviour))
        traces.append(trace_of(props, scenario, root / "counterexamples" / "scenario.yaml"))

    one()
    assert len(traces) == 2
    for trace in traces:
        assert not any(isinstance(v, Violation) for v in check_trace(props, trace).values())
    assert traces[0].stretch.tolist() == traces[1].stretch.tolist()  # one chart, however it was reached
