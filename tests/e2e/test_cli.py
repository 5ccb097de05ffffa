"""The `proactive` command as a user runs it: a subprocess, its output and its exit code."""

import json
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from proactive_hri.runtime.cli.main import main
from proactive_hri.runtime.cli.ur import HOST
from proactive_hri.runtime.paths import specs_dir
from proactive_hri.runtime.schemas import MAX_SEED

KCG = specs_dir() / "trials" / "kcg.yaml"


def proactive(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "proactive_hri", *map(str, args)], capture_output=True, text=True,
                          cwd=cwd, timeout=300)


def test_run_prints_the_outcome():
    out = proactive("run", KCG)
    assert out.returncode == 0, out.stderr
    assert out.stdout.startswith("kcg: nominal (nominal), tray on g2, ")
    assert out.stdout.splitlines()[0].endswith(" s; success: the tray ended on the common goal")  # the chart's class and reason


@settings(suppress_health_check=[HealthCheck.function_scoped_fixture])  # capsys read out per example
@given(seed=st.integers(max_value=-1) | st.integers(min_value=MAX_SEED + 1))
def test_a_bad_seed_is_blamed_on_the_flag(seed, capsys):
    assert main(["run", str(KCG), "--seed", str(seed)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("proactive run: --seed: needs an integer >= 0") and len(err.splitlines()) == 1, err
    assert str(KCG) not in err  # not the config's line: the config is fine


@settings(suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(host=st.text(min_size=1, max_size=300).filter(lambda h: h == h.strip() and not HOST.fullmatch(h)))
def test_a_bad_host_is_blamed_on_the_flag(host, capsys):
    assert main(["run", str(KCG), "--plant", "ur", "--host", host, "--dry-run"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("proactive run: --host: ") and len(err.splitlines()) == 1, err


def test_run_json_plot_and_record(tmp_path):
    out = proactive("run", KCG, "--json", "--plot", tmp_path / "t.png", "--record", tmp_path / "t.csv")
    assert out.returncode == 0, out.stderr
    summary = json.loads(out.stdout)
    assert summary["outcome"] == "nominal" and summary["final_state"] == "nominal"
    assert summary["goal_reached"] == "g2" and summary["duration_s"] > 0
    assert (tmp_path / "t.png").stat().st_size > 10_000
    header, *rows = (tmp_path / "t.csv").read_text().splitlines()
    assert header.split(",")[:4] == ["t", "x", "y", "yaw"]
    assert len(rows) > 100 and rows[-1].endswith(",nominal")


def test_installed_console_script_runs(tmp_path):
    exe = Path(sys.executable).with_name("proactive")
    if not exe.exists():
        pytest.skip("the proactive console script is not installed next to this interpreter")
    out = subprocess.run([str(exe), "run", str(KCG), "--json"], capture_output=True, text=True, timeout=300,
                         cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout)["outcome"] == "nominal"


BAD = {
    "unknown behaviour": ("trial: x\nbehaviour: flier\n", "2:1", "unknown behaviour 'flier'"),
    "unknown key": ("behaviour: kcg\nrobot_goal: g2\nlimts: {duration: 3}\n", "3:1", "did you mean 'limits'"),
    "malformed yaml": ("behaviour: kcg\nrobot_goal: [g2\n", "", "YAML syntax"),
    "negative mass": ("behaviour: kcg\nrobot_goal: g2\nplant:\n  kind: sim\n  tray: {mass: -2.1}\n", "5:10",
                      "plant.tray.mass: needs a finite number >= 0.1"),
    "negative time constant": ("behaviour: kcg\nrobot_goal: g2\noverrides:\n  T_transient: -0.2\n", "4:3",
                               "T_transient must be > 0"),
    "unknown goal": ("trial: x\nbehaviour: kcg\nrobot_goal: g7\n", "3:1", "g7 is not a goal of this layout"),
    "missing behaviour": ("robot_goal: g2\n", "", "missing key 'behaviour'"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_configs_print_one_line_with_file_and_key_and_exit_2(tmp_path, case):
    text, position, message = BAD[case]
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    out = proactive("run", path)
    assert out.returncode == 2
    assert "Traceback" not in out.stderr
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1, out.stderr
    assert str(path) in lines[0] and message in lines[0]
    if position:
        assert f"{path}:{position}:" in lines[0]


def test_missing_config_file_is_a_clear_error():
    out = proactive("run", "no/such/trial.yaml")
    assert out.returncode == 2
    assert "no/such/trial.yaml: no such file" in out.stderr and "Traceback" not in out.stderr


def test_bench_prints_its_figures_as_json():
    out = proactive("bench", "--json", "--repeat", "1")
    assert out.returncode == 0, out.stderr
    figures = json.loads(out.stdout)
    assert figures["KCG trial, simulated real-time factor (1 core)"] > 1
    assert figures["closed loop, us per 500 Hz step (HLC included)"] > 0


def test_bench_times_a_whole_study_as_a_user_runs_it():
    small = Path(__file__).parents[1] / "study" / "small.yaml"
    out = proactive("bench", "--study", small, "--repeat", "1", "--workers", "2", "--json")
    assert out.returncode == 0, out.stderr
    figures = json.loads(out.stdout)
    assert figures["study small.yaml: trials"] == 6
    assert figures["study wall s, min"] <= figures["study wall s, 2 workers (median of 1)"] <= figures["study wall s, max"]
    assert figures["study CPU s, all processes (median)"] > 0


def test_bench_of_a_missing_or_failing_study_is_one_line(tmp_path):
    out = proactive("bench", "--study", tmp_path / "nope.yaml")
    assert out.returncode == 2 and "no such study config" in out.stderr and "Traceback" not in out.stderr
    bad = tmp_path / "bad.yaml"
    bad.write_text("population: nobody\ntrials_per_subject: 1\nroles: {}\n")
    out = proactive("bench", "--study", bad, "--repeat", "1")
    assert out.returncode == 2 and "the study failed (exit 2)" in out.stderr and "Traceback" not in out.stderr
