"""Outputs never cost the user a file: an output that is an input, two outputs on one file, a folder
of the user's own, a disk that refuses the write (/dev/full), a terminal that cannot show a name.
Each is one line and an exit code, with no traceback, and nothing the user kept is changed."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import proactive_hri.runtime.cli.main as cli_main
from proactive_hri.runtime.cli.errors import UserError
from proactive_hri.runtime.cli.outputs import distinct

ROOT = Path(__file__).resolve().parents[2]
KCG = ROOT / "specs" / "trials" / "kcg.yaml"
HARD = ROOT / "behaviours" / "hard.yaml"
FAST = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])


def spell(kind: str, target: Path, where: Path) -> Path:
    """Another name for `target` (made in `where` if it is a link)."""
    if kind == "as given":
        return target
    if kind == "relative":
        return Path(os.path.relpath(target))
    if kind == "through ..":
        return target.parent / ".." / target.parent.name / target.name
    if kind == "through .":
        return target.parent / "." / target.name
    link = where / f"link-{len(list(where.iterdir()))}"
    if kind == "symlink":
        link.symlink_to(target)
    elif kind == "hard link":
        os.link(target, link)
    else:
        raise AssertionError(kind)
    return link


SPELLINGS = ["as given", "relative", "through ..", "through .", "symlink", "hard link"]


@FAST
@given(first=st.sampled_from(SPELLINGS), second=st.sampled_from(SPELLINGS), exists=st.booleans(),
       role=st.sampled_from(["input", "output"]))
def test_two_names_of_one_file_are_refused_however_spelled(tmp_path_factory, first, second, exists, role):
    where = tmp_path_factory.mktemp("names")
    target = where / "file.csv"
    if exists or role == "input" or "hard link" in (first, second):
        target.write_text("kept\n")
    cwd = os.getcwd()
    os.chdir(where)
    try:
        a, b = spell(first, target, where), spell(second, target, where)
        with pytest.raises(UserError, match="which the command reads" if role == "input" else "is also --one"):
            if role == "input":
                distinct({"--out": b}, {"CONFIG": a})
            else:
                distinct({"--one": a, "--two": b})
    finally:
        os.chdir(cwd)
    if target.exists():
        assert target.read_text() == "kept\n"


@FAST
@given(names=st.lists(st.from_regex(r"[a-z]{1,8}\.(csv|png|yaml)", fullmatch=True), min_size=2, max_size=4, unique=True))
def test_distinct_files_pass_and_dev_null_may_take_several(tmp_path_factory, names):
    where = tmp_path_factory.mktemp("distinct")
    (where / names[0]).write_text("input")
    distinct({f"--o{i}": where / n for i, n in enumerate(names[1:])}, {"CONFIG": where / names[0]})
    distinct({"--plot": os.devnull, "--record": os.devnull}, {"CONFIG": where / names[0]})


def test_run_never_replaces_its_config_nor_loses_the_csv_to_the_plot(tmp_path, capsys):
    mine = tmp_path / "mine.yaml"
    mine.write_text(KCG.read_text())
    for other in ("mine.csv", "link.csv"):  # the config under a CSV's name: a hard link, a symlink
        os.link(mine, tmp_path / other) if other == "mine.csv" else (tmp_path / other).symlink_to(mine)
        assert cli_main.main(["run", str(tmp_path / other), "--record", str(tmp_path / other)]) == 2
        assert cli_main.main(["run", str(mine), "--record", str(tmp_path / other)]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert err == [f"proactive run: --record {tmp_path / other}: is CONFIG, which the command reads; "
                       "name another file for the output"] * 2
    assert mine.read_text() == KCG.read_text()
    (tmp_path / "same.png").symlink_to("same.csv")  # --plot same.png --record same.csv: one file
    assert cli_main.main(["run", str(mine), "--plot", str(tmp_path / "same.png"), "--record", str(tmp_path / "same.csv")]) == 2
    err = capsys.readouterr().err
    assert "is also --record" in err and len(err.strip().splitlines()) == 1 and not (tmp_path / "same.csv").exists()


def test_diagram_and_baseline_and_intent_refuse_outputs_that_are_inputs(tmp_path, capsys):
    chart = tmp_path / "hard.yaml"
    chart.write_text(HARD.read_text())
    assert cli_main.main(["diagram", str(chart), "-o", str(chart)]) == 2
    assert chart.read_text() == HARD.read_text()
    folder = tmp_path / "b"
    folder.mkdir()
    (folder / "rows.jsonl").write_text("")  # a baseline's folder, with its config saved as its report
    config = folder / "report.md"
    config.write_text((ROOT / "specs" / "baseline" / "hh.yaml").read_text())
    assert cli_main.main(["baseline", str(config), "--out", str(folder)]) == 2
    assert config.read_text() == (ROOT / "specs" / "baseline" / "hh.yaml").read_text()
    data = tmp_path / "data"
    data.mkdir()
    (data / "dataset.json").write_text("{}")
    assert cli_main.main(["intent", "train", "--data", str(data), "--out", str(data / "dataset.json")]) == 2
    assert (data / "dataset.json").read_text() == "{}"
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 3 and all("which the command reads" in line for line in err), err


@pytest.mark.parametrize("command", [["baseline", "--out"], ["intent", "collect", "--quiet", "--out"]])
def test_a_folder_of_the_users_own_files_is_not_filled(tmp_path, capsys, command):
    (tmp_path / "report.md").write_text("mine")
    assert cli_main.main([*command, str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "holds files that are not" in err and "(report.md)" in err and len(err.strip().splitlines()) == 1
    assert [p.name for p in tmp_path.iterdir()] == ["report.md"] and (tmp_path / "report.md").read_text() == "mine"


def test_verify_finds_an_unusable_out_or_database_before_the_search(capsys):
    for flag in ("--out", "--database"):
        assert cli_main.main(["verify", "hard", flag, "/dev/full/x", "--examples", "1"]) == 2
        err = capsys.readouterr().err
        assert err.strip() == f"proactive verify: {flag} /dev/full/x: '/dev/full' is a file, not a folder", err


# ---------------------------------------------------------------- a disk that refuses the write


def proactive(*args, stdout=None, env=None, cwd=None):
    return subprocess.run([sys.executable, "-m", "proactive_hri", *map(str, args)], stdout=stdout or subprocess.PIPE,
                          stderr=subprocess.PIPE, text=True, timeout=300, env=env, cwd=cwd)


FULL = [["vocabulary"], ["vocabulary", "--json"], ["schema"], ["schema", "--kind", "study", "-o", "/dev/full"],
        ["diagram", HARD, "-o", "/dev/full"], ["diagram", HARD], ["run", KCG, "--json"], ["run", KCG, "--record", "full.csv"]]  # full.csv: /dev/full under a CSV's name


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="needs /dev/full")
@pytest.mark.parametrize("args", FULL, ids=lambda a: " ".join(map(str, a)).replace(str(ROOT) + "/", ""))
def test_every_output_to_a_full_disk_is_one_line_exit_1(args, tmp_path):
    (tmp_path / "full.csv").symlink_to("/dev/full")
    with open("/dev/full", "w") as full:
        done = proactive(*args, stdout=full, cwd=tmp_path)
    assert done.returncode == 1, done.stderr
    assert "Traceback" not in done.stderr and "Exception ignored" not in done.stderr, done.stderr
    assert done.stderr.strip().endswith("No space left on device") and len(done.stderr.strip().splitlines()) == 1, \
        done.stderr


def test_a_name_the_terminal_cannot_show_is_escaped_not_a_traceback(tmp_path):
    trial = tmp_path / "essai.yaml"
    trial.write_text(KCG.read_text().replace("trial: kcg", "trial: essai_é_ü"))
    assert "trial: essai_é_ü" in trial.read_text()
    done = proactive("run", trial, env={**os.environ, "PYTHONIOENCODING": "ascii"})
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("essai_\\xe9_\\xfc: ") and "Traceback" not in done.stderr


def test_a_read_only_verify_out_is_found_before_the_search(tmp_path, monkeypatch, capsys):
    import proactive_hri.runtime.verify.runner as verify_runner

    read_only = tmp_path / "ro"
    read_only.mkdir()
    if os.geteuid() == 0:  # root may write anywhere: answer as the kernel answers a user for a 0555 folder
        real = os.access
        monkeypatch.setattr(os, "access", lambda path, mode: False if Path(path) == read_only and mode & os.W_OK
                            else real(path, mode))
    else:
        read_only.chmod(0o555)
    monkeypatch.setattr(verify_runner, "verify", lambda *a, **k: pytest.fail("the search started"))
    assert cli_main.main(["verify", "hard", "--out", str(read_only), "--examples", "1"]) == 2
    assert capsys.readouterr().err.strip() == f"proactive verify: --out {read_only}: cannot write in {str(read_only)!r}"


def test_collect_never_empties_a_trials_folder_reached_through_a_symlink(tmp_path, capsys):
    data, kept = tmp_path / "data", tmp_path / "kept"
    data.mkdir()
    kept.mkdir()
    (data / "dataset.json").write_text("{}")  # a dataset folder, whose trials/ collect replaces
    (kept / "mine.yaml").write_text("mine")
    (data / "trials").symlink_to(kept)
    assert cli_main.main(["intent", "collect", "--out", str(data), "--quiet"]) == 2
    assert "its trials is not a folder of collect's own" in capsys.readouterr().err
    assert (kept / "mine.yaml").read_text() == "mine"
