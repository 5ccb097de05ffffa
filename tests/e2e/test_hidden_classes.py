"""Inputs of the kinds that once ended in a traceback end in one line, exit 2: a hardware config
that is no mapping (named by a trial config or by --hardware), an intent model with any field of the
wrong shape (as `intent evaluate --plot ''` loads it)."""

import copy
import json
import subprocess
import sys

import pytest
import yaml
from hypothesis import given
from hypothesis import strategies as st

from proactive_hri.plant.ur.config import HardwareConfigError
from proactive_hri.plant.ur.factory import load_for_trial
from proactive_hri.runtime.cli.main import main
from proactive_hri.runtime.intent.factory import DEFAULT_MODEL
from proactive_hri.runtime.intent.model import IntentModelError, model_from_dict
from proactive_hri.runtime.paths import specs_dir

UR_TRIAL = specs_dir() / "trials" / "ur10e_kcg.yaml"
NOT_A_MAPPING = st.one_of(st.none(), st.lists(st.integers() | st.text(max_size=5), max_size=3), st.integers(),
                          st.text(max_size=8))


def one_line(argv, capsys) -> str:
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    assert code == 2 and out == "" and len(err.splitlines()) == 1, (code, out, err)
    return err


def proactive(*args, cwd):
    return subprocess.run([sys.executable, "-m", "proactive_hri", *map(str, args)], capture_output=True, text=True,
                          cwd=cwd, timeout=120)


@given(top=NOT_A_MAPPING, host=st.sampled_from([None, "127.0.0.1"]))
def test_a_hardware_config_that_is_no_mapping_is_a_hardware_config_error(top, host, tmp_path_factory):
    hardware = tmp_path_factory.mktemp("hw") / "hw.yaml"
    hardware.write_text("" if top is None else yaml.safe_dump(top), encoding="utf-8")
    with pytest.raises(HardwareConfigError, match="not a hardware config"):
        load_for_trial({"kind": "ur", "hardware": str(hardware), **({"host": host} if host else {})})


@pytest.mark.parametrize("text", ["", "- robot\n- limits\n"], ids=["empty", "list"])
def test_run_names_a_hardware_config_that_is_no_mapping_in_one_line(text, tmp_path):
    (tmp_path / "hw.yaml").write_text(text, encoding="utf-8")
    trial = yaml.safe_load(UR_TRIAL.read_text())
    trial["plant"]["hardware"] = "hw.yaml"
    (tmp_path / "t.yaml").write_text(yaml.safe_dump(trial), encoding="utf-8")
    out = proactive("run", "t.yaml", "--host", "127.0.0.1", "--dry-run", cwd=tmp_path)
    assert out.returncode == 2 and out.stdout == "" and len(out.stderr.splitlines()) == 1, out.stderr
    assert "hw.yaml:1: the file is" in out.stderr and "not a hardware config" in out.stderr, out.stderr


SHIPPED = json.loads(DEFAULT_MODEL.read_text(encoding="utf-8"))
FIELDS = [(k,) for k in SHIPPED] + [(k, sub) for k in ("goals", "projection") for sub in SHIPPED[k]] + [("features", 0)]
HOSTILE = st.recursive(st.none() | st.booleans() | st.integers(-3, 3) | st.floats(allow_nan=False, allow_infinity=False)
                       | st.text(max_size=4), lambda inner: st.lists(inner, max_size=3) | st.dictionaries(
                           st.text(max_size=4), inner, max_size=3), max_leaves=6)


@given(field=st.sampled_from(FIELDS), value=HOSTILE)
def test_an_intent_model_with_any_field_malformed_loads_or_says_which(field, value):
    data = copy.deepcopy(SHIPPED)
    node = data
    for key in field[:-1]:
        node = node[key]
    node[field[-1]] = value
    try:
        model_from_dict(data, "m.json")
    except IntentModelError as exc:
        assert str(exc).startswith("m.json: ") and "\n" not in str(exc), exc


def test_evaluate_names_the_malformed_field(tmp_path, capsys):
    data = copy.deepcopy(SHIPPED)
    data["projection"]["scalings"] = -1
    (tmp_path / "m.json").write_text(json.dumps(data))
    err = one_line(["intent", "evaluate", "--model", tmp_path / "m.json", "--data", tmp_path / "none", "--plot", ""], capsys)
    assert "projection.scalings" in err, err


FOLDER_AS_CHART = {  # where a chart file is named: the file that names it, and the command reading it
    "behaviour": ("t.yaml", "trial: t\nbehaviour: box.yaml\n", "run"),
    "uses": ("c.yaml", "statechart: c\nuses: box.yaml\ninitial: a\nstates:\n  a: {final: true}\n", "check"),
    "include": ("c.yaml", "statechart: c\ninitial: a\nstates:\n  a: {include: box.yaml}\n", "check"),
    "study behaviours": ("s.yaml", "study: s\npopulation: population\ntrials_per_subject: 1\nbehaviours: {hard: box.yaml}\n"
                         "roles:\n  - {robot: hard, human: soft, trials: 1}\n", "check"),
}


@pytest.mark.parametrize("case", sorted(FOLDER_AS_CHART))
def test_a_folder_where_a_chart_file_is_named_is_one_line(case, tmp_path, capsys, monkeypatch):
    name, text, command = FOLDER_AS_CHART[case]
    monkeypatch.chdir(tmp_path)
    (tmp_path / "box.yaml").mkdir()
    (tmp_path / name).write_text(text, encoding="utf-8")
    code = main([command, name])
    out, err = capsys.readouterr()
    lines = (out + err).strip().splitlines()
    assert code == 2 and "Traceback" not in out + err, out + err
    assert "box.yaml is a folder, not a chart file" in lines[0] and f"{name}:" in lines[0], lines
