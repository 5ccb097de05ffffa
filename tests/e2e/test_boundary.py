"""The config boundary, attacked: every kind of file, broken on purpose, gives located lines and exit 2.

Hand-written regressions of defects found by trying proactive as a hostile user would, then
hypothesis mutations of every shipped config (deleted keys, wrong types, NaN and infinities, huge
numbers, aliases, duplicate keys): whatever the mutation, `proactive check` either accepts the
file or names each problem at `file:line[:col]`, and never raises. How long the checks take is
`proactive bench`'s to report, not a test's.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from proactive_hri.runtime.check import check_file
from proactive_hri.runtime.schemas import KINDS, kind_of, schema_text, shipped_schema
from proactive_hri.config.source import load_yaml

ROOT = Path(__file__).resolve().parents[2]
SPECS = ROOT / "specs"
KCG = SPECS / "trials" / "kcg.yaml"
SHIPPED = {  # kind -> shipped files of that kind
    "trial": sorted((SPECS / "trials").glob("*.yaml")),
    "study": sorted((SPECS / "studies").glob("*.yaml")),
    "population": sorted((SPECS / "humans").glob("*.yaml")),
    "hardware": sorted((SPECS / "hardware").glob("*.yaml")),
    "baseline": sorted((SPECS / "baseline").glob("*.yaml")),
}


def proactive(*args, timeout=120):
    return subprocess.run([sys.executable, "-m", "proactive_hri", *map(str, args)], capture_output=True, text=True,
                          timeout=timeout, cwd=ROOT)


# ---- the declarations are what editors get ----
@pytest.mark.parametrize("kind", sorted(KINDS))
def test_shipped_schema_files_are_what_the_declarations_make(kind):
    assert shipped_schema(kind).read_text() == schema_text(kind), f"run: proactive schema --kind {kind} -o {shipped_schema(kind)}"


@pytest.mark.parametrize("kind", sorted(SHIPPED))
def test_every_shipped_config_validates_against_the_schema_its_modeline_names(kind):
    jsonschema = pytest.importorskip("jsonschema")
    schema = json.loads(shipped_schema(kind).read_text())
    jsonschema.Draft202012Validator.check_schema(schema)
    validator = jsonschema.Draft202012Validator(schema)
    for path in SHIPPED[kind]:
        first = path.read_text().splitlines()[0]
        assert first == f"# yaml-language-server: $schema=../schemas/{kind}.json", path
        assert kind_of(load_yaml(path)) == kind, path
        errors = [e.message for e in validator.iter_errors(yaml.safe_load(path.read_text()))]
        assert not errors, (path, errors[:3])


def test_check_accepts_every_shipped_file_and_folder():
    out = proactive("check", "specs", "behaviours", "runtime/intent/models/default.json")
    assert out.returncode == 0, out.stdout + out.stderr
    assert "error" not in out.stdout
    assert re.search(r"checked \d+ files: 0 errors", out.stderr)


# ---- regressions: each was a traceback, a hang, a signal or a silent acceptance ----
def _trial(tmp_path, text: str) -> Path:
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    return path


@pytest.mark.parametrize("kind", ["simm", "Sim", "mars", "UR"])
def test_a_typo_in_the_plant_kind_never_reaches_the_robot(tmp_path, kind):
    path = _trial(tmp_path, f"behaviour: kcg\nrobot_goal: g2\nplant: {{kind: {kind}}}\n")
    out = proactive("run", path, timeout=30)
    assert out.returncode == 2 and "Traceback" not in out.stderr
    assert f"{path}:3:9: plant.kind: needs one of sim, ur, got '{kind}'" in out.stderr


@pytest.mark.parametrize("value", [".nan", ".inf", "-.inf", "1.0e+999"])
@pytest.mark.parametrize("key", ["F_abort", "stalemate_time", "kcg.F_C"])
def test_a_non_finite_override_is_refused_not_compared(tmp_path, key, value):
    """NaN compares false with everything: an F_abort of NaN would switch the safety abort off."""
    path = _trial(tmp_path, f"behaviour: hard\nrobot_goal: g2\noverrides:\n  {key}: {value}\n")
    out = proactive("run", path, timeout=30)
    assert out.returncode == 2 and "Traceback" not in out.stderr
    assert f"{path}:4:3: overrides.{key}: needs a finite number" in out.stderr


@pytest.mark.parametrize("text, position, message", [
    ("goals: {distance: half}\n", "3:9", "goals.distance: needs a finite number > 0"),
    ("goals: {angles_deg: 40}\n", "3:9", "goals.angles_deg: needs a list"),
    ("goals: {angles_deg: [0, .nan]}\n", "3:25", "goals.angles_deg[1]: needs a finite number"),
    ("limits: {duration: .inf}\n", "3:10", "limits.duration: needs a finite number > 0 and <= 3600 s"),
    ("limits: {duration: 1e9}\n", "3:10", "limits.duration: needs a finite number > 0 and <= 3600 s"),
    ("overrides: {1: 2}\n", "3:13", "overrides.1: is not a valid key"),
    ("plant: {kind: sim, tray: {mass: .inf}}\n", "3:27", "plant.tray.mass: needs a finite number >= 0.1"),
    ("seed: -3\n", "3:1", "seed: needs an integer >= 0"),
    ("seed: 1.5\n", "3:1", "seed: needs an integer >= 0"),
    ("partner: {kind: human, commitment: firm}\n", "3:24", "partner.commitment: needs one of hard, soft, none"),
    ("partner: {kind: scripted, goal: g2, profile: [[0, .nan]]}\n", "3:51", "partner.profile[0][1]: needs a finite"),
    ("partner: {kind: robot}\n", "3:11", "partner.kind: needs one of human, scripted, none"),
    ("overrides: {robot_goal: 7}\n", "3:13", "overrides.robot_goal: the trial's robot_goal already binds it"),
    ("overrides: {F_abort: {a: {b: [1, 2, .nan]}}}\n", "3:37", "overrides.F_abort.a.b[2]: needs a finite number"),
])
def test_plain_mistakes_are_one_located_line(tmp_path, text, position, message):
    path = _trial(tmp_path, "behaviour: kcg\nrobot_goal: g2\n" + text)
    out = proactive("run", path, timeout=30)
    assert out.returncode == 2 and "Traceback" not in out.stderr, out.stderr
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1, out.stderr
    assert f"{path}:{position}: {message}" in lines[0], lines[0]


@pytest.mark.parametrize("value, goal", [("7", "g8"), ("g7", "g7")])
def test_a_goal_outside_the_layout_is_refused_before_the_trial(tmp_path, value, goal):
    path = _trial(tmp_path, f"behaviour: kcg\noverrides: {{robot_goal: {value}}}\n"
                            "partner: {kind: scripted, goal: g1, profile: [[0, 5]]}\n")
    out = proactive("run", path, timeout=30)
    assert out.returncode == 2 and "Traceback" not in out.stderr, out.stderr
    assert f"{path}:2:13: goal {goal} is not a goal of this trial's layout (it has g1 to g3)" in out.stderr


def test_every_problem_of_a_file_is_its_own_line(tmp_path):
    path = _trial(tmp_path, "behaviour: kcg\nrobot_goal: g2\nseed: -1\nlimits: {duration: .nan}\nplant: {kind: mars}\n")
    lines = proactive("run", path, timeout=30).stderr.strip().splitlines()
    assert [line.split(": ", 2)[1].split(":")[1] for line in lines] == ["3", "4", "5"], lines


@pytest.mark.parametrize("flag, value, message", [
    ("--record", "/no/such/dir/x.csv", "--record /no/such/dir/x.csv: no folder '/no/such/dir'"),
    ("--plot", "x.badext", "--plot x.badext: unknown format '.badext'"),
    ("--plot", "/no/such/dir/x.png", "--plot /no/such/dir/x.png: no folder"),
    ("--record", ".", "--record .: is a folder, not a file"),
])
def test_output_paths_are_checked_before_the_trial_runs(flag, value, message):
    out = proactive("run", KCG, flag, value, timeout=30)
    assert out.returncode == 2 and "Traceback" not in out.stderr
    assert out.stderr.strip() == f"proactive run: {message}" or message in out.stderr
    assert "nominal" not in out.stdout  # nothing ran


def test_check_tells_the_kind_and_refuses_what_it_cannot_tell(tmp_path):
    path = tmp_path / "what.yaml"
    path.write_text("colour: blue\n")
    out = proactive("check", path)
    assert out.returncode == 2 and "cannot tell what kind of config this is" in out.stdout


# ---- hypothesis: mutations of every shipped config ----
LOCATED = re.compile(r"^(?P<file>[^:]+):\d+(:\d+)?: \S")
HOSTILE_VALUES = st.sampled_from([
    float("nan"), float("inf"), -float("inf"), 1e308, -1e308, 10**30, -1, 0, "", "x" * 5000, True, None, [], {},
    [[[[]]]], "g99", "g0", {"kind": "simm"}, 0.5, "half", "\u0441im",  # the last: a Cyrillic c
])


def _paths(node, prefix=()):
    yield prefix
    if isinstance(node, dict):
        for key, value in node.items():
            yield from _paths(value, prefix + (key,))
    elif isinstance(node, list):
        for i, value in enumerate(node):
            yield from _paths(value, prefix + (i,))


def _mutate(tree, path, op, value):
    if not path:
        return value if op == "replace" else tree
    parent = tree
    for key in path[:-1]:
        parent = parent[key]
    last = path[-1]
    if op == "delete":
        del parent[last]
    elif op == "replace":
        parent[last] = value
    elif op == "rename" and isinstance(parent, dict):
        parent[f"{last}x"] = parent.pop(last)
    return tree


def _assert_located_or_clean(path: Path):
    kind, errors, _ = check_file(path)  # raising here is a traceback for the user: the test fails
    for line in errors:  # located in the file, or in the chart or population it names
        assert LOCATED.match(line), line


SHIPPED_FILES = [p for kind in sorted(SHIPPED) for p in SHIPPED[kind]]  # shipped names they use resolve anywhere


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data(), source=st.sampled_from(SHIPPED_FILES), op=st.sampled_from(["delete", "replace", "rename"]),
       value=HOSTILE_VALUES)
def test_mutated_shipped_configs_are_accepted_or_located(tmp_path, data, source, op, value):
    tree = yaml.safe_load(source.read_text())
    path = data.draw(st.sampled_from(list(_paths(tree))))
    mutated = _mutate(tree, path, op, value)
    target = tmp_path / source.name
    target.write_text(yaml.safe_dump(mutated, allow_unicode=True) if mutated is not None else "")
    _assert_located_or_clean(target)


TEXT_ATTACKS = {
    "duplicate top key": lambda text: text + "\n" + text.splitlines()[-1] + "\n",
    "alias bomb": lambda text: text + "\nx0: &a0 [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]\n" + "".join(
        f"x{i}: &a{i} [{', '.join(f'*a{i - 1}' for _ in range(10))}]\n" for i in range(1, 9)),
    "deep nesting": lambda text: text + "\ndeep: " + "[" * 5000 + "]" * 5000 + "\n",
    "tab indentation": lambda text: text.replace("  ", "\t", 1),
    "binary junk": lambda text: text + "\n\x00\x01\x02\n",
    "unterminated": lambda text: text + "\nkey: [1, 2\n",
    "empty": lambda text: "",
    "a list": lambda text: "- 1\n- 2\n",
}


@pytest.mark.parametrize("attack", sorted(TEXT_ATTACKS))
@pytest.mark.parametrize("source", SHIPPED_FILES, ids=lambda p: p.name)
def test_text_attacks_on_shipped_configs_are_located(tmp_path, attack, source):
    target = tmp_path / source.name
    target.write_text(TEXT_ATTACKS[attack](source.read_text()))
    kind, errors, _ = check_file(target)
    if attack != "tab indentation":  # a tab may land in a comment, which is harmless
        assert errors, (attack, source)
    for line in errors:
        assert LOCATED.match(line) or line.startswith(f"{target}:"), line
