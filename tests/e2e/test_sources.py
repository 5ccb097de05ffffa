"""`proactive check --sources`: where each number and rule of a chart or a population comes from, run as a
user runs it (from a folder outside the checkout); every shipped file keeps its sources complete."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from proactive_hri.runtime.check import check_file, sources_of
from proactive_hri.runtime.paths import behaviours_dir, specs_dir

SHIPPED = sorted(p for p in behaviours_dir().glob("*.yaml") if not p.name.endswith(".props.yaml")) + \
    sorted((specs_dir() / "humans").glob("*.yaml"))


def proactive(*args, cwd):
    return subprocess.run([sys.executable, "-m", "proactive_hri", *map(str, args)], capture_output=True, text=True,
                          cwd=cwd, timeout=300)


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.name)
def test_every_shipped_item_names_its_source(path):
    kind, errors, rows = sources_of(path)
    assert kind in ("chart", "population") and not errors and rows
    assert [r.item for r in rows if r.source is None] == []
    assert not [w for w in check_file(path)[2] if "source" in w]  # and check has nothing to warn about


def test_the_table_lists_item_value_class_and_source(tmp_path):
    out = proactive("check", "--sources", behaviours_dir() / "kcg.yaml", specs_dir() / "humans" / "population.yaml",
                    cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    lines = out.stdout.splitlines()
    assert lines[0] == f"{behaviours_dir() / 'kcg.yaml'} (chart)" and lines[1].split() == ["item", "value", "class", "source"]
    forced = next(line for line in lines if line.startswith("carry -> forced"))
    assert forced.split()[3:6] == ["when", "at_other_goal(robot_goal)", "paper"]
    assert forced.endswith('"Also, it stops at any other goal location in case a user decides to overpower the robot." '
                           "(Known Common Goal (KCG))")
    assert lines[1].index("class") == forced.index("paper")  # aligned
    assert any(line.startswith("target_width") and "fixed 0.1 m" in line and "literature" in line for line in lines)
    assert "0 without a source" in out.stderr


def test_json_has_every_item_with_its_class_and_section(tmp_path):
    out = proactive("check", "--sources", "--json", behaviours_dir(), cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    files = json.loads(out.stdout)["files"]
    assert {f["kind"] for f in files} == {"chart"} and len(files) == 5  # the properties files carry no sources
    items = [item for f in files for item in f["items"]]
    assert {item["class"] for item in items} == {"paper", "assumption"}
    assert all(item["section"] for item in items if item["class"] == "paper")
    abort = next(item for f in files if f["file"].endswith("kcg.yaml") for item in f["items"]
                 if item["item"] == "carry -> abort")
    assert abort["class"] == "assumption" and abort["value"] == "when stretch > F_abort" and abort["line"] > 1


def test_a_users_chart_may_leave_sources_out(tmp_path):
    chart = tmp_path / "mine.yaml"
    chart.write_text("statechart: mine\nparameters:\n  hold: 1.0\ninitial: a\nstates:\n"
                     "  a: {enter: [release], transitions: [{to: b, after: hold}]}\n  b: {final: true}\n")
    checked = proactive("check", chart, cwd=tmp_path)
    assert checked.returncode == 0 and "source" not in checked.stdout + checked.stderr, checked.stdout
    table = proactive("check", "--sources", chart, cwd=tmp_path)
    assert table.returncode == 0
    assert [line.split() for line in table.stdout.splitlines()[2:]] == [["hold", "1.0", "-", "-"],
                                                                        ["a", "->", "b", "after", "hold", "-", "-"]]
    assert "2 without a source" in table.stderr


def test_a_bad_source_is_one_line_exit_2(tmp_path):
    chart = tmp_path / "mine.yaml"
    chart.write_text("statechart: mine\nparameters:\n  hold: {value: 1.0, source: 'lit: Fitts 1954'}\n")
    for args in (("check", chart), ("check", "--sources", chart), ("check", "--sources", "--json", chart)):
        out = proactive(*args, cwd=tmp_path)
        text = out.stdout if "--json" not in args else out.stderr
        assert out.returncode == 2 and "Traceback" not in out.stderr
        (line,) = [line for line in text.splitlines() if "mine.yaml" in line]
        assert line.startswith(f"{chart}:3:30: hold.source: needs {{paper: <quote>, section: <section>}}"), line


def test_a_population_with_a_bad_source_names_its_line(tmp_path):
    text = (specs_dir() / "humans" / "population.yaml").read_text()
    bad = text.replace('source: {assumption: "below 5 cm/s', 'source: {assumption: "below 5 cm/s', 1).replace(
        'source: {assumption: "an indecisive subject', 'source: {paper: "an indecisive subject', 1)
    people = tmp_path / "people.yaml"
    people.write_text(bad)
    out = proactive("check", people, cwd=tmp_path)
    line = next(i for i, l in enumerate(bad.splitlines(), 1) if "an indecisive subject" in l)
    assert out.returncode == 2 and out.stdout.splitlines() == [
        f"{people}:{line}:6: parameters.indecision_scale.source: a paper source names its section "
        "(add `section: <the section the sentence is in>`)"], out.stdout
