"""`proactive vocabulary`: every declared input, function and action, and the language's own names."""

import json
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from proactive_hri.runtime.control.vocabulary import ROBOT_VOCABULARY
from proactive_hri.statecharts.expressions import BUILTINS, LITERALS
from proactive_hri.statecharts.vocabulary import TYPES


def vocabulary(*args):
    out = subprocess.run([sys.executable, "-m", "proactive_hri", "vocabulary", *args], capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 0 and not out.stderr, out.stderr
    return out.stdout


def test_json_lists_every_declared_name_with_its_type_unit_and_doc():
    ref = json.loads(vocabulary("--json"))
    inputs = {d["name"]: d for d in ref["inputs"]}
    assert set(inputs) == set(ROBOT_VOCABULARY.inputs)
    for name, decl in ROBOT_VOCABULARY.inputs.items():
        assert (inputs[name]["type"], inputs[name]["unit"], inputs[name]["doc"]) == (decl.type, decl.unit, decl.doc)
    for key in ("functions", "actions"):
        listed = {d["name"]: d for d in ref[key]}
        declared = getattr(ROBOT_VOCABULARY, key)
        assert set(listed) == set(declared)
        for name, decl in declared.items():
            assert listed[name]["doc"] == decl.doc
            assert [(a["name"], a["type"], a["unit"]) for a in listed[name]["args"]] == \
                [(a.name, a.type, a.unit) for a in decl.args]
    assert {d["name"] for d in ref["language"]["functions"]} == set(BUILTINS) == {"min", "max", "abs", "clip"}
    assert set(ref["language"]["literals"]) == set(LITERALS)
    assert "g1 ... gN" in ref["language"]["goals"] and "and, or, not" in ref["language"]["operators"]
    assert set(ref["types"]) == set(TYPES)


def test_every_number_input_states_its_unit():
    assert all(d.unit for d in ROBOT_VOCABULARY.inputs.values() if d.type == "number")


def test_the_text_names_everything_the_json_does():
    text = vocabulary()
    names = [*ROBOT_VOCABULARY.inputs, *ROBOT_VOCABULARY.functions, *ROBOT_VOCABULARY.actions, *BUILTINS, *LITERALS]
    missing = [n for n in names if n not in text]
    assert not missing
    assert "ramp_force(rate: number [N/s])" in text and "stretch                 number [N]" in text
    assert "g1 ... gN" in text and "and, or, not" in text


def test_a_reader_that_leaves_early_gets_no_traceback():
    import subprocess
    import sys

    shell = f"{sys.executable} -m proactive_hri vocabulary --json | head -c 10"
    out = subprocess.run(["bash", "-c", shell], capture_output=True, text=True, timeout=60)
    assert out.stdout.startswith("{") and "Traceback" not in out.stderr, out.stderr


# ---------------------------------------------------------------- proactive vocabulary --properties

PROBE_OF_TYPE = {"number": "{n} >= {n}", "bool": "{n} or not {n}", "goal": "{n} == none or {n} != none"}


def test_properties_lists_every_signal_and_function_with_its_declaration():
    from proactive_hri.plant.humans.params import DECLARED
    from proactive_hri.runtime.verify.signals import FUNCTIONS, ROW_SIGNALS, TRIAL_SIGNALS

    ref = json.loads(vocabulary("--properties", "--json"))
    for key, decls in (("per_period", ROW_SIGNALS), ("per_trial", TRIAL_SIGNALS)):
        assert [(d["name"], d["type"], d["unit"], d["doc"]) for d in ref[key]] == \
            [(d.name, d.type, d.unit, d.doc) for d in decls]
    assert [(d["name"], d["unit"]) for d in ref["subject"]] == [(f"human_{n}", d.unit) for n, d in DECLARED.items()]
    assert [(f["name"], f["doc"], [a["type"] for a in f["args"]]) for f in ref["functions"]] == \
        [(f.name, f.doc, [a.type for a in f.args]) for f in FUNCTIONS]
    assert "v_max_x" in ref["chart_parameters"]  # without a chart: how they are named


def test_properties_of_a_chart_lists_exactly_what_a_properties_file_may_read(tmp_path):
    """Every listed signal compiles in a property of that chart; what is not listed does not."""
    from proactive_hri.runtime.verify import load_properties
    from proactive_hri.runtime.verify.scenario import chart_path, chart_spec
    from proactive_hri.runtime.verify.signals import vocabulary_for

    ref = json.loads(vocabulary("--properties", "hard", "--json"))
    listed = [*ref["per_period"], *ref["per_trial"], *ref["subject"], *ref["chart_parameters"]]
    names = [d["name"] for d in listed]
    assert len(names) == len(set(names))
    assert set(names) == set(vocabulary_for(chart_spec(str(chart_path("hard"))).parameters).inputs)
    assert "commit.carry" in ref["states"] and {"F_abort", "agree_hold", "v_max_x"} <= set(names)
    lines = [f"  p{i}: {{at_end: '{PROBE_OF_TYPE[d['type']].format(n=d['name'])}'}}" for i, d in enumerate(listed)]
    scenario = [f"  w{i}: {{where: '{PROBE_OF_TYPE[d['type']].format(n=d['name'])}', always: true}}"
                for i, d in enumerate(listed) if d["scenario"]]
    props = tmp_path / "all.props.yaml"
    props.write_text("behaviour: hard\nproperties:\n" + "\n".join(lines + scenario) + "\n")
    assert len(load_properties(props).properties) == len(lines) + len(scenario)
    # a per-period signal is not the scenario: a `where:` may not read it, and the listing says so
    t = next(d for d in ref["per_period"] if d["name"] == "stretch")
    assert not t["scenario"]
    props.write_text("behaviour: hard\nproperties:\n  x: {where: 'stretch > 1', always: true}\n")
    with pytest.raises(Exception, match="stretch"):
        load_properties(props)


def test_properties_text_names_every_signal_and_a_missing_chart_is_one_line():
    text = vocabulary("--properties", "hard")
    ref = json.loads(vocabulary("--properties", "hard", "--json"))
    for d in [*ref["per_period"], *ref["per_trial"], *ref["subject"], *ref["chart_parameters"], *ref["functions"]]:
        assert f"  {d['name']}" in text
    assert "stretch                     number [N]" in text and "partner_is(kind: text) -> bool  (scenario)" in text
    out = subprocess.run([sys.executable, "-m", "proactive_hri", "vocabulary", "--properties", "no_such_chart"],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 2 and out.stdout == "" and len(out.stderr.splitlines()) == 1
    assert "unknown behaviour 'no_such_chart'" in out.stderr


KINDS_OF_FILE = {"trial": "trial: t\nbehaviour: kcg\n", "study": "study: s\npopulation: population\n"
                 "trials_per_subject: 1\nroles: []\n", "properties": "behaviour: kcg\nproperties: {}\n",
                 "list": "- a\n- b\n", "empty": ""}


@settings(max_examples=25)
@given(kind=st.sampled_from(sorted(KINDS_OF_FILE)), junk=st.text(max_size=80))
def test_properties_of_anything_but_a_chart_is_located_lines_and_exit_2(kind, junk):
    """A file of another kind, or any text at all, as --properties CHART: lines naming it, exit 2, no traceback."""
    import contextlib
    import io
    import tempfile

    from proactive_hri.runtime.cli.main import main

    with tempfile.TemporaryDirectory() as folder:
        for text in (KINDS_OF_FILE[kind], junk):
            path = Path(folder) / "x.yaml"
            path.write_text(text)
            err, out = io.StringIO(), io.StringIO()
            with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
                code = main(["vocabulary", "--properties", str(path)])
            assert code == 2 and out.getvalue() == "", (text, err.getvalue())
            lines = err.getvalue().splitlines()
            assert lines and all(line.startswith("proactive vocabulary: ") for line in lines), err.getvalue()
            if text is KINDS_OF_FILE[kind] and kind in ("trial", "study", "properties"):
                named = "properties file" if kind == "properties" else f"{kind} config"
                assert len(lines) == 1 and lines[0].startswith(
                    f"proactive vocabulary: --properties {path}: this is a {named}, not a chart"), lines
