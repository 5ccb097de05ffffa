"""`proactive vocabulary`: every declared input, function and action, and the language's own names."""

import json
import subprocess
import sys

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
