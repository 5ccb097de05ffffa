"""A planted bug is found, shrunk, written as a trial config that `proactive run` reproduces; the fixed chart passes."""

import json
import shutil
from pathlib import Path

import pytest
import yaml

from proactive_hri.runtime.cli.main import main
from proactive_hri.runtime.paths import behaviours_dir

pytestmark = pytest.mark.slow

PROPS = behaviours_dir() / "hard.props.yaml"
ABORT = next(line for line in (behaviours_dir() / "hard.yaml").read_text().splitlines(keepends=True)
             if line.startswith("      - {to: abort, when: stretch > F_abort"))  # the negotiation's, with its source
PROPERTY = "aborts_exactly_when_stretch_crosses_F_abort"


def _charts(folder: Path, planted: bool) -> Path:
    """hard.yaml beside its library and include; planted: the negotiation's abort transition moved to the carry."""
    for name in ("common.yaml", "kcg.yaml"):
        shutil.copy(behaviours_dir() / name, folder / name)
    text = (behaviours_dir() / "hard.yaml").read_text()
    if planted:
        assert ABORT in text
        text = text.replace(ABORT, "").replace("    with: {robot_goal: robot_goal}\n",
                                               "    with: {robot_goal: robot_goal}\n    transitions:\n" + ABORT, 1)
    path = folder / "hard_copy.yaml"
    path.write_text(text)
    return path


def test_a_removed_abort_transition_is_found_shrunk_and_reproduced(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    chart = _charts(tmp_path, planted=True)
    code = main(["verify", str(chart), "--properties", str(PROPS), "--examples", "30", "--json", "--no-plot"])
    assert code == 1
    report = json.loads(capsys.readouterr().out)
    results = {r["name"]: r for r in report["results"]}
    failed = results[PROPERTY]
    assert failed["status"] == "failed" and failed["reproduced"]
    assert all(r["status"] == "passed" for name, r in results.items() if name != PROPERTY)

    # Shrunk: the smallest F_abort of the range, the typical subject, seed 0.
    path = Path(failed["counterexample"])
    config = yaml.safe_load(path.read_text())
    assert config["overrides"]["F_abort"] == 20.0 and config["partner"]["subject"] == "typical" and config["seed"] == 0

    # `proactive run --json` on the written config shows the violation: above F_abort while negotiating, no abort.
    assert main(["run", str(path), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert not summary["abort"] and summary["peak_stretch_N"] > config["overrides"]["F_abort"]
    t_violation = float(failed["violation"].split("t = ")[1].split(" s")[0])
    assert all(target != "abort" for t, _, target in summary["transitions"] if t <= t_violation)

    # The fixed chart passes, the stored failure replayed first from the example database.
    fixed = _charts(tmp_path, planted=False)
    assert main(["verify", str(fixed), "--properties", str(PROPS), "--examples", "30", "--json", "--no-plot"]) == 0
    assert json.loads(capsys.readouterr().out)["failed"] is False


def test_the_counterexample_reproduces_bit_for_bit(tmp_path, monkeypatch):
    from proactive_hri.runtime.verify.runner import check_property, trial_name
    from proactive_hri.runtime.verify import load_properties, run_scenario
    from proactive_hri.runtime.verify.scenario import Scenario

    monkeypatch.chdir(tmp_path)
    chart = _charts(tmp_path, planted=True)
    result = check_property(str(PROPS), str(chart), PROPERTY, 20, 0, None, "out", plot=True)
    assert result.status == "failed" and result.reproduced
    assert Path(result.plot).is_file()
    # The written file and the scenario run in memory give the same recording, row for row.
    from proactive_hri.runtime.config import load_trial_config
    from proactive_hri.runtime.trial import run_trial

    from_file = run_trial(load_trial_config(result.counterexample))
    in_memory = run_scenario(Scenario(**result.scenario), chart).result
    assert from_file.recorder.rows == in_memory.recorder.rows
    assert Path(result.counterexample).stem == trial_name(load_properties(PROPS, chart), PROPERTY)
