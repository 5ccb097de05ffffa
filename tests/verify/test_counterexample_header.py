"""A counterexample's trial config names its schema by the command that prints it, not by a path
into wherever the package is installed."""

from proactive_hri.runtime.paths import specs_dir
from proactive_hri.runtime.schemas import schema_text
from proactive_hri.runtime.verify.scenario import Scenario, run_text, trial_text

from .in_process import proactive


def test_the_header_names_no_path_and_its_command_prints_the_trial_schema(tmp_path):
    at = tmp_path / "deep" / "counterexamples" / "kcg-x.yaml"
    text = trial_text(Scenario(robot_goal="g1", seed=3, duration=2.0), "kcg", at.stem, "why it failed", at=at)
    header = [line for line in text.splitlines() if line.startswith("#")]
    assert header == ["# a proactive trial config; its JSON Schema: proactive schema --kind trial", "# why it failed"]
    assert str(specs_dir()) not in text and "site-packages" not in text and "$schema" not in text
    command = header[0].split(": ", 1)[1].split()
    out = proactive(*command[1:], cwd=tmp_path)
    assert out.returncode == 0 and out.stdout == schema_text("trial")
    at.parent.mkdir(parents=True)
    at.write_text(text)
    assert run_text(text, at, record=False).duration_s >= 0  # still a trial config proactive run takes
