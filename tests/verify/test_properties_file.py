"""Properties files: every problem is one file:line:col line and exit 2; the shipped ones check clean."""

import re

import pytest

from proactive_hri.runtime.cli.main import main
from proactive_hri.runtime.paths import behaviours_dir, specs_dir
from proactive_hri.runtime.schemas import schema_text

GOOD = """\
behaviour: hard
given:
  partner:
    commitment: [hard, soft]
    parameters:
      force_limit: [5, 18]
properties:
  fine:
    always: F_act <= F_max
"""


def _verify(tmp_path, capsys, text: str) -> tuple[int, list[str]]:
    path = tmp_path / "p.props.yaml"
    path.write_text(text)
    code = main(["verify", "hard", "--properties", str(path), "--examples", "1"])
    err = [line for line in capsys.readouterr().err.splitlines() if line.startswith("proactive verify: ")]
    return code, err


@pytest.mark.parametrize("old, new, line, col, message", [
    ("F_act <= F_max", "F_akt <= F_max", 9, 13, "unknown name 'F_akt'"),  # an unknown signal
    ("F_act <= F_max", "F_act + 1", 9, 13, "must be bool, got number"),  # a wrong type
    ("F_act <= F_max", "in_state('negotiate') and intent > 2", 9, 13, "`>` needs numbers, got goal"),
    ("F_act <= F_max", "in_state('negociate')", 9, 13, "unknown state 'negociate'"),
    ("[5, 18]", "[5, 300]", 6, 24, "force_limit[1]: needs a finite number > 0 and <= 200 N, got 300"),  # outside DECLARED
    ("[5, 18]", "[18, 5]", 6, 20, "the range [18, 5] is empty"),
    ("[hard, soft]", "[hard, stubborn]", 4, 24, "needs one of hard, soft, none, got 'stubborn'"),
])
def test_each_problem_is_one_located_line_and_exit_2(tmp_path, capsys, old, new, line, col, message):
    assert old in GOOD
    code, err = _verify(tmp_path, capsys, GOOD.replace(old, new))
    assert code == 2
    assert len(err) == 1, err
    assert re.match(rf"proactive verify: .*p\.props\.yaml:{line}:{col}: ", err[0]), err[0]
    assert message in err[0]


def test_every_problem_of_a_file_is_listed(tmp_path, capsys):
    text = GOOD.replace("F_act <= F_max", "F_akt <= F_max") + "  other:\n    never: stretch\n    within: 2\n"
    code, err = _verify(tmp_path, capsys, text)
    assert code == 2 and len(err) == 2, err


def test_a_where_reads_only_the_scenario(tmp_path, capsys):
    text = GOOD.replace("    always: F_act <= F_max", "    where: stretch > 3\n    always: F_act <= F_max")
    code, err = _verify(tmp_path, capsys, text)
    assert code == 2 and len(err) == 1 and ":9:12: unknown name 'stretch'" in err[0], err


def test_a_chart_refuses_quoted_names(tmp_path):
    from proactive_hri import statecharts

    chart = (behaviours_dir() / "kcg.yaml").read_text().replace("at_goal(robot_goal)", "at_goal('g1')")
    (tmp_path / "common.yaml").write_text((behaviours_dir() / "common.yaml").read_text())
    (tmp_path / "kcg.yaml").write_text(chart)
    with pytest.raises(statecharts.SpecError, match="only numbers are literals"):
        statecharts.load(tmp_path / "kcg.yaml", require_bound=False)


def test_the_shipped_properties_check_clean_and_their_schema_is_current(capsys):
    shipped = sorted(behaviours_dir().glob("*.props.yaml"))
    assert {p.name for p in shipped} >= {"hard.props.yaml", "soft.props.yaml", "follower.props.yaml", "kcg.props.yaml"}
    assert main(["check", *map(str, shipped)]) == 0, capsys.readouterr()
    assert (specs_dir() / "schemas" / "properties.json").read_text() == schema_text("properties")


def test_the_shipped_properties_validate_against_their_json_schema():
    jsonschema = pytest.importorskip("jsonschema", reason="jsonschema is not installed")
    import json

    import yaml

    schema = json.loads((specs_dir() / "schemas" / "properties.json").read_text())
    for path in behaviours_dir().glob("*.props.yaml"):
        jsonschema.validate(yaml.safe_load(path.read_text()), schema)


@pytest.mark.parametrize("text, line", [("behaviour: hard\nproperties:\n", 2), ("# c\nbehaviour: hard\nproperties: {}\n", 3),
                                        ("behaviour: hard\ngiven: {duration: 3}\nproperties: null\n", 3)])
@pytest.mark.parametrize("mode", [[], ["--estimate"]])
def test_a_file_of_no_properties_is_one_line_naming_it_and_exit_2(tmp_path, capsys, monkeypatch, text, line, mode):
    """It would 'hold' (0 of 0) or be estimated over trials that check nothing; `check` still accepts it."""
    monkeypatch.chdir(tmp_path)
    path = tmp_path / "none.props.yaml"
    path.write_text(text)
    assert main(["verify", "hard", "--properties", str(path), *mode]) == 2
    err = capsys.readouterr().err.splitlines()
    assert err[-1] == (f"proactive verify: {path}:{line}:1: {path} declares no properties: nothing to verify "
                       "(name one under `properties:`)"), err
    assert not any("held" in e for e in err) and not (tmp_path / "counterexamples").exists()
    assert main(["check", str(path)]) == 0
