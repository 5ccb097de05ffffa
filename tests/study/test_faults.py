"""A study under faults loses nothing and reports nothing false: a second process on the folder,
damaged results, edited inputs, signals to the parent, bad requests found before the first trial."""

import json
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

import proactive_hri.runtime.cli.main as cli_main
from proactive_hri.config.wording import among
from proactive_hri.runtime.study.config import load_study_config
from proactive_hri.runtime.study.log import REJECTED, RESULTS, check_log, read_rows
from proactive_hri.runtime.study.runner import StudyError, StudyRun

HERE = Path(__file__).parent
SMALL = HERE / "small.yaml"
PAPER = HERE.parents[1] / "specs" / "studies" / "paper.yaml"


def cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "proactive_hri", "study", *map(str, args)], capture_output=True,
                          text=True, timeout=600, cwd=cwd)


def start(*args, **popen):
    return subprocess.Popen([sys.executable, "-m", "proactive_hri", "study", *map(str, args)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **popen)


def comparable(rows):
    return sorted(json.dumps(r, sort_keys=True) for r in rows)


def wait_for_rows(out: Path, child, at_least: int = 1, timeout: float = 120):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and len(read_rows(out / RESULTS)) < at_least and child.poll() is None:
        time.sleep(0.02)


@pytest.fixture(scope="module")
def clean(tmp_path_factory):
    """An uninterrupted run of the small study: (its folder, its rows)."""
    out = tmp_path_factory.mktemp("clean") / "out"
    done = cli(SMALL, "--out", out, "--workers", "2", "--quiet")
    assert done.returncode == 0, done.stderr
    return out, read_rows(out / RESULTS)


# ---------------------------------------------------------------- one owner per folder


def test_a_second_study_on_a_running_folder_is_refused_and_the_first_keeps_every_row(tmp_path):
    out = tmp_path / "out"
    first = start(PAPER, "--out", out, "--workers", "2", "--quiet")
    wait_for_rows(out, first)
    assert first.poll() is None, "the first study ended before the second could start"
    second = cli(PAPER, "--out", out, "--resume", "--workers", "1", "--quiet")
    assert first.poll() is None, "the first study ended before the second was refused: make it longer"
    assert second.returncode == 2, second.stderr
    assert f"in use by another study (pid {first.pid})" in second.stderr
    assert len(second.stderr.strip().splitlines()) == 1 and "Traceback" not in second.stderr
    _, err = first.communicate(timeout=300)
    assert first.returncode == 0, err
    check = check_log(out / RESULTS, {t.id for t in load_study_config(PAPER).tasks()})
    assert len(check.rows) == 240 and not check.rejected and check.tidy
    assert json.loads((out / "report.json").read_text())["rows"] == 240


def test_the_report_is_refused_unless_every_trial_has_exactly_one_row(clean, tmp_path):
    out, rows = clean
    shutil.copytree(out, tmp_path / "out")
    lines = (out / RESULTS).read_text().splitlines()
    (tmp_path / "out" / RESULTS).write_text("\n".join(lines[:-1]) + "\n")  # a row lost behind the runner's back
    with StudyRun(load_study_config(SMALL), tmp_path / "out", progress=False) as study:
        with pytest.raises(StudyError, match="5 of 6 trials have a verified row; no report written"):
            study.finish()


# ---------------------------------------------------------------- damaged results


def damage(lines: list[str], kind: str) -> tuple[bytes, list[int]]:
    """(damaged file, the 1-based lines that must be rejected)."""
    raw = [line.encode() for line in lines]
    row = json.loads(lines[2])
    if kind == "torn last line":
        return b"\n".join(raw[:5]) + b"\n" + raw[5][:40], [6]
    if kind == "a JSON number last":
        return b"\n".join(raw) + b"\n17\n", [7]
    if kind == "a row without id":
        del row["id"]
        return b"\n".join([*raw[:2], json.dumps(row).encode(), *raw[3:]]) + b"\n", [3]
    if kind == "binary junk at the end":
        return b"\n".join(raw) + b"\n\x00\xff\xfe\x9c junk \x81", [7]
    if kind == "garbage in the middle":
        return b"\n".join([*raw[:3], b"{not json at all", *raw[3:]]) + b"\n", [4]
    if kind == "an edited value":
        row["outcome"] = "nominal" if row["outcome"] != "nominal" else "timeout"
        return b"\n".join([*raw[:2], json.dumps(row).encode(), *raw[3:]]) + b"\n", [3]
    if kind == "an unknown trial id":
        row["id"] = "99-999"
        from proactive_hri.runtime.study.log import seal
        return b"\n".join([*raw, json.dumps(seal(row)).encode()]) + b"\n", [7]
    if kind == "a duplicated row":
        return b"\n".join([*raw, raw[1], raw[4]]) + b"\n", [7, 8]
    if kind == "a row without checksum":
        del row["checksum"]
        return b"\n".join([*raw[:2], json.dumps(row).encode(), *raw[3:]]) + b"\n", [3]
    if kind == "an array, not an object":
        return b"\n".join([*raw[:1], b"[1, 2, 3]", *raw[1:]]) + b"\n", [2]
    raise AssertionError(kind)


KINDS = ["torn last line", "a JSON number last", "a row without id", "binary junk at the end",
         "garbage in the middle", "an edited value", "an unknown trial id", "a duplicated row",
         "a row without checksum", "an array, not an object"]


@pytest.mark.parametrize("kind", KINDS)
def test_resume_rejects_damaged_lines_reruns_their_trials_and_ends_as_a_clean_run(clean, tmp_path, capsys, kind):
    out, rows = clean
    data, bad = damage((out / RESULTS).read_text().splitlines(), kind)
    target = tmp_path / "out"
    target.mkdir()
    shutil.copy(out / "manifest.json", target)
    (target / RESULTS).write_bytes(data)
    code = cli_main.main(["study", str(SMALL), "--out", str(target), "--resume", "--workers", "1", "--quiet", "--json"])
    err = capsys.readouterr().err
    assert code == 0, err
    assert "Traceback" not in err
    for line in bad:
        assert f"{RESULTS}:{line}: " in err
    assert f"{len(bad)} damaged, duplicated or off-plan lines moved to" in err
    rejected = [json.loads(line) for line in (target / REJECTED).read_text().splitlines()]
    assert [r["line"] for r in rejected] == bad
    assert (target / RESULTS).read_bytes().count(b"\n") == 6
    assert comparable(read_rows(target / RESULTS)) == comparable(rows)
    assert json.loads((target / "report.json").read_text())["rows"] == 6


def test_every_kind_of_damage_at_once_in_a_fresh_process(clean, tmp_path):
    out, rows = clean
    lines = (out / RESULTS).read_text().splitlines()
    mixed = [lines[0], "{\"id\": \"00-001\", \"grid\"", lines[1], "17", lines[1], lines[2] + "x", "[]", lines[3]]
    target = tmp_path / "out"
    target.mkdir()
    shutil.copy(out / "manifest.json", target)
    (target / RESULTS).write_bytes(("\n".join(mixed) + "\n").encode() + b"\xff\x00")
    done = cli(SMALL, "--out", target, "--resume", "--quiet")
    assert done.returncode == 0, done.stderr
    assert all(f"{RESULTS}:{n}: " in done.stderr for n in (2, 4, 5, 6, 7, 9))
    assert comparable(read_rows(target / RESULTS)) == comparable(rows)
    assert len((target / REJECTED).read_text().splitlines()) == 6


# ---------------------------------------------------------------- resume only the same experiment


@pytest.fixture
def own_copy(tmp_path):
    """The small study over copies of the shipped behaviours and population, which a test may edit."""
    from proactive_hri.runtime.paths import behaviours_dir, specs_dir

    shutil.copytree(behaviours_dir(), tmp_path / "behaviours", ignore=shutil.ignore_patterns("__pycache__", "*.py"))
    shutil.copy(specs_dir() / "humans" / "population.yaml", tmp_path / "people.yaml")
    text = SMALL.read_text().replace("population: population", "population: people.yaml")
    text += "behaviours: {follower: behaviours/follower.yaml, hard: behaviours/hard.yaml, soft: behaviours/soft.yaml}\n"
    (tmp_path / "study.yaml").write_text(text)
    return tmp_path


@pytest.mark.parametrize("edit, named", [
    ("behaviours/common.yaml", "behaviours/common.yaml changed since this study started; start a new --out"),
    ("behaviours/kcg.yaml", "behaviours/kcg.yaml changed since this study started; start a new --out"),
    ("people.yaml", "people.yaml changed since this study started; start a new --out"),
])
def test_resume_after_editing_an_input_is_refused_naming_it(own_copy, edit, named):
    out = own_copy / "out"
    first = cli(own_copy / "study.yaml", "--out", out, "--workers", "2", "--quiet")
    assert first.returncode == 0, first.stderr
    rows = (out / RESULTS).read_bytes()
    path = own_copy / edit
    text = path.read_text()
    if edit == "behaviours/common.yaml":
        assert "F_abort:\n    value: 32.0" in text
        text = text.replace("F_abort:\n    value: 32.0", "F_abort:\n    value: 31.0")
    else:
        text += "\n# edited\n"
    path.write_text(text)
    resumed = cli(own_copy / "study.yaml", "--out", out, "--resume", "--quiet", cwd=own_copy)
    assert resumed.returncode == 2 and resumed.stderr.strip() == f"proactive study: {named}", resumed.stderr
    assert (out / RESULTS).read_bytes() == rows


def test_the_manifest_names_every_input_and_a_new_version_or_model_is_refused(own_copy):
    from proactive_hri.runtime.study.inputs import inputs_of

    config = load_study_config(own_copy / "study.yaml")
    inputs = inputs_of(config)
    assert list(inputs.files) == ["study.yaml", "behaviours/follower.yaml", "behaviours/common.yaml",
                                  "behaviours/kcg.yaml", "behaviours/hard.yaml", "behaviours/soft.yaml",
                                  "people.yaml", "runtime/intent/models/default.json"]
    old = inputs.to_dict()
    assert inputs.changed_since(old) is None
    model = dict(old, files={**old["files"], "runtime/intent/models/default.json": "0" * 64})
    assert inputs.changed_since(model) == "runtime/intent/models/default.json changed since this study started"
    assert inputs.changed_since(dict(old, version="0.0.1")) == (
        f"proactive changed from version 0.0.1 to {inputs.version} since this study started")


# ---------------------------------------------------------------- errors found before the first trial


@pytest.mark.parametrize("extra, args, message", [
    ("examples: ['00-001', '00-042']\n", (), "bad.yaml:14:22: examples[1]: '00-042' is not a trial of this study"),
    ("sweep: {soft.F_C: [20, fast]}\n", (), "bad.yaml:14:"),
    ("", ("--workers", "0"), "--workers must be >= 1, got 0"),
    ("", ("--workers", "-3"), "--workers must be >= 1, got -3"),
    ("", ("--executor", "dask"), "--executor dask needs --scheduler ADDRESS"),
    ("", ("--scheduler", "tcp://127.0.0.1:8786"), "--scheduler is for --executor dask; the process executor has none"),
])  # an unreachable Dask scheduler: test_study.py
def test_a_bad_request_fails_before_any_trial_and_writes_nothing(tmp_path, extra, args, message):
    path = tmp_path / "bad.yaml"
    path.write_text(SMALL.read_text() + extra)
    out = tmp_path / "out"
    done = cli(path, "--out", out, "--quiet", *args)
    assert done.returncode == 2, done.stderr
    assert message in done.stderr and len(done.stderr.strip().splitlines()) == 1, done.stderr
    assert "Traceback" not in done.stderr and not out.exists()
    existing = tmp_path / "existing"
    existing.mkdir()
    assert cli(path, "--out", existing, "--quiet", *args).returncode == 2 and not any(existing.iterdir())


def test_a_failed_start_leaves_nothing_that_blocks_the_next_run(tmp_path):
    out = tmp_path / "out"
    assert cli(SMALL, "--out", out, "--workers", "0", "--quiet").returncode == 2
    done = cli(SMALL, "--out", out, "--quiet")  # no --resume needed: nothing was started
    assert done.returncode == 0, done.stderr


def test_an_out_that_is_a_file_is_one_line(tmp_path):
    (tmp_path / "out").write_text("not a folder")
    done = cli(SMALL, "--out", tmp_path / "out", "--quiet")
    assert done.returncode == 2 and done.stderr.strip() == f"proactive study: --out {tmp_path / 'out'} is not a directory"


def test_workers_are_capped_at_the_trials_with_a_warning_above_the_cpus(tmp_path):
    from proactive_hri.runtime.study.executors import cpu_count

    done = cli(SMALL, "--out", tmp_path / "out", "--workers", "1000", "--quiet")
    assert done.returncode == 0, done.stderr
    if cpu_count() < 6:
        assert f"proactive study: warning: 6 worker processes on {cpu_count()} CPUs" in done.stderr


# ---------------------------------------------------------------- signals to the parent


@pytest.fixture(scope="module")
def paper_rows(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper") / "out"
    done = cli(PAPER, "--out", out, "--workers", "2", "--quiet")
    assert done.returncode == 0, done.stderr
    return read_rows(out / RESULTS)


def alive(pids):
    psutil = pytest.importorskip("psutil")
    living = []
    for pid in pids:
        try:
            if psutil.Process(pid).status() != psutil.STATUS_ZOMBIE:
                living.append(pid)
        except psutil.NoSuchProcess:
            pass
    return living


@pytest.mark.parametrize("signal_name", ["SIGINT", "SIGTERM", "SIGKILL"])
def test_a_signalled_study_takes_its_workers_with_it_and_resume_completes_identically(tmp_path, paper_rows, signal_name):
    import os
    import signal

    psutil = pytest.importorskip("psutil")
    out = tmp_path / "out"
    # As from a terminal: Ctrl-C not ignored (a test runner's worker may ignore it, and a child inherits that)
    child = start(PAPER, "--out", out, "--workers", "2", "--quiet", start_new_session=True,
                  preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    wait_for_rows(out, child)
    workers = [p.pid for p in psutil.Process(child.pid).children(recursive=True)]
    assert child.poll() is None and len(workers) >= 3  # two trial workers, the figures' side process (and a figure it draws)
    if signal_name == "SIGINT":  # Ctrl-C: the terminal sends it to the whole process group
        os.killpg(child.pid, signal.SIGINT)
    else:  # the parent only, as `kill` or an OOM killer would
        os.kill(child.pid, getattr(signal, signal_name))
    _, err = child.communicate(timeout=60)
    deadline = time.monotonic() + 5
    while alive(workers) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not alive(workers)
    if signal_name in ("SIGINT", "SIGTERM"):
        how, code = ("interrupted", 130) if signal_name == "SIGINT" else ("terminated", 143)
        assert child.returncode == code, err
        kept = len(read_rows(out / RESULTS))
        assert err.strip() == (f"proactive study: {how}; {among(kept, 240, 'trial')} in {out / RESULTS}; "
                               "continue with --resume")
    else:
        assert child.returncode == -signal.SIGKILL
    assert 1 <= len(read_rows(out / RESULTS)) < 240 and not (out / "report.md").exists()
    resumed = cli(PAPER, "--out", out, "--resume", "--workers", "2", "--quiet")
    assert resumed.returncode == 0, resumed.stderr
    assert comparable(read_rows(out / RESULTS)) == comparable(paper_rows)


@pytest.mark.parametrize("platform", ["linux", "darwin"])
def test_a_worker_dies_with_its_parent_on_either_platform_path(tmp_path, platform):
    """A parent starts a 'worker' that runs the pool initializer (PR_SET_PDEATHSIG, or the getppid
    watcher the other platforms get), reports its pid, and the parent is SIGKILLed."""
    if not sys.platform.startswith("linux") and platform == "linux":
        pytest.skip("PR_SET_PDEATHSIG is Linux's")
    pid_file = tmp_path / "worker.pid"
    parent = subprocess.Popen([sys.executable, "-c", f"""
import os, signal, sys, time
pid = os.fork()
if pid == 0:
    sys.platform = {platform!r}
    from proactive_hri.runtime.study.executors import _worker_init
    _worker_init(os.getppid())
    open({str(pid_file)!r}, "w").write(str(os.getpid()))
    time.sleep(60)
    os._exit(0)
while not os.path.exists({str(pid_file)!r}) or not open({str(pid_file)!r}).read():
    time.sleep(0.01)
os.kill(os.getpid(), signal.SIGKILL)
"""])
    parent.wait(timeout=60)
    worker = int(pid_file.read_text())
    deadline = time.monotonic() + 5
    while alive([worker]) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not alive([worker])


# ---------------------------------------------------------------- faults that end a study: one line, rows kept


def test_a_killed_worker_is_one_line_keeps_the_finished_rows_and_resume_completes(tmp_path, paper_rows):
    import os
    import signal

    psutil = pytest.importorskip("psutil")
    out = tmp_path / "out"
    child = start(PAPER, "--out", out, "--workers", "2", "--quiet")
    wait_for_rows(out, child)
    workers = sorted(psutil.Process(child.pid).children(), key=lambda p: p.create_time())
    assert child.poll() is None and len(workers) >= 3  # the figures' side process first, then the trial workers
    os.kill(workers[-1].pid, signal.SIGKILL)  # a trial worker, as the OOM killer would
    _, err = child.communicate(timeout=120)
    kept = read_rows(out / RESULTS)
    assert child.returncode == 2, err
    assert err.strip() == (f"proactive study: a worker process died before its trials ended; "
                           f"{among(len(kept), 240, 'trial')} in {out / RESULTS}; continue with --resume"), err
    assert 1 <= len(kept) < 240 and not (out / "report.md").exists()
    resumed = cli(PAPER, "--out", out, "--resume", "--workers", "2", "--quiet")
    assert resumed.returncode == 0, resumed.stderr
    assert comparable(read_rows(out / RESULTS)) == comparable(paper_rows)


def _study_on_a_small_disk(target, limit: int) -> subprocess.CompletedProcess:
    """The small study into `target` with no file allowed past `limit` bytes (RLIMIT_FSIZE, with
    SIGXFSZ ignored so that the write fails with EFBIG, as on a full disk)."""
    import os
    import resource
    import signal

    def small_disk():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))

    return subprocess.run([sys.executable, "-m", "proactive_hri", "study", str(SMALL), "--out", str(target),
                           "--workers", "1", "--quiet"], capture_output=True, text=True, timeout=600,
                          preexec_fn=small_disk, env={**os.environ, "PYTHONDONTWRITEBYTECODE": "1"})


def test_a_full_disk_is_one_line_and_loses_no_finished_row(clean, tmp_path):
    """A file size limit that lets the manifest and two rows through: the third row's write fails."""
    out, rows = clean
    target = tmp_path / "out"
    done = _study_on_a_small_disk(target, limit=len((out / "manifest.json").read_bytes()) + 2000)
    kept = read_rows(target / RESULTS)
    assert done.returncode == 1, done.stderr
    assert done.stderr.strip() == (f"proactive study: {target / RESULTS}: cannot write a finished trial's row: File too "
                                   f"large; {among(len(kept), 6, 'trial')} in {target / RESULTS}; make room and continue "
                                   "with --resume"), done.stderr
    assert 1 <= len(kept) < 6 and all(r in rows for r in kept) and not (target / "report.md").exists()
    resumed = cli(SMALL, "--out", target, "--resume", "--quiet")
    assert resumed.returncode == 0, resumed.stderr
    assert comparable(read_rows(target / RESULTS)) == comparable(rows)


def test_a_disk_that_fills_at_the_report_keeps_every_row_and_resume_writes_it(clean, tmp_path):
    """Room for every row but not for the figures: one line, every row verified, the report on resume."""
    out, rows = clean
    limit = max(len((out / name).read_bytes()) for name in (RESULTS, "manifest.json")) + 1000
    assert limit < max(len(png.read_bytes()) for png in out.glob("*.png"))  # the figures come before the report
    target = tmp_path / "out"
    done = _study_on_a_small_disk(target, limit)
    assert done.returncode == 1 and "Traceback" not in done.stderr, done.stderr
    assert done.stderr.strip().endswith(f"cannot write the report: File too large; every trial's row is in "
                                        f"{target / RESULTS}; make room and run again with --resume"), done.stderr
    assert len(done.stderr.strip().splitlines()) == 1 and not (target / "report.md").exists()
    assert comparable(read_rows(target / RESULTS)) == comparable(rows)
    resumed = cli(SMALL, "--out", target, "--resume", "--quiet")
    assert resumed.returncode == 0, resumed.stderr
    assert (target / "report.md").exists() and comparable(read_rows(target / RESULTS)) == comparable(rows)


def test_a_study_whose_every_trial_raises_writes_its_report_and_exits_1_on_every_run(tmp_path, monkeypatch, capsys):
    """Even with an example named in `examples:` (a trial that raised has no figure to draw)."""
    import proactive_hri.runtime.trial as trial_module

    real = trial_module._run_alone

    def exploding(config, spec, layout, robot_goal, plant, loop):
        def explode(duration):
            raise RuntimeError("the plant exploded")

        loop.run = explode
        return real(config, spec, layout, robot_goal, plant, loop)

    monkeypatch.setattr(trial_module, "_run_alone", exploding)
    study = tmp_path / "study.yaml"
    study.write_text(SMALL.read_text() + "examples: ['00-001']\n")
    out = tmp_path / "out"
    for resume in ([], ["--resume"], ["--resume"]):
        code = cli_main.main(["study", str(study), "--out", str(out), "--workers", "1", "--quiet", *resume])
        captured = capsys.readouterr()
        assert code == 1, captured.err
        assert captured.err.strip() == (f"proactive study: 6 of 6 trials raised errors; see the rows with an `error` "
                                        f"in {out / RESULTS}"), captured.err
        report = json.loads((out / "report.json").read_text())
        assert report["rows"] == 6
        assert sum(role["errors"] for role in report["points"][0]["summary"]["roles"].values()) == 6
        assert not list(out.glob("example_*.png"))
