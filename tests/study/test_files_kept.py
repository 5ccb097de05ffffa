"""Files a user keeps survive a study: a planted lock, a folder of the user's own, a row of another
seed under a planned id, a name that is a path. And the plan a million-trial study reads lazily is
the plan it always was."""

import json
import os
import shutil
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import proactive_hri.runtime.cli.main as cli_main
from proactive_hri.config.source import SourceError
from proactive_hri.runtime.study.config import load_study_config, parse_study_config, trial_seeds
from proactive_hri.runtime.study.log import LOCK, REJECTED, RESULTS, FolderLock, LogError, check_log, read_rows, seal
from proactive_hri.runtime.study.runner import Planned, StudyError, StudyRun

HERE = Path(__file__).parent
SMALL = HERE / "small.yaml"
PRECIOUS = "the user's own words\n"
FAST = settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])


# ---------------------------------------------------------------- the lock


def plant(kind: str, lock: Path, precious: Path) -> None:
    """Put something that is not a lock of this study's at `lock`."""
    if kind == "symlink to the user's file":
        lock.symlink_to(precious)
    elif kind == "relative symlink to the user's file":
        lock.symlink_to(os.path.relpath(precious, lock.parent))
    elif kind == "hard link to the user's file":
        os.link(precious, lock)
    elif kind == "FIFO":
        os.mkfifo(lock)
    elif kind == "folder":
        lock.mkdir()
    elif kind == "symlink to a folder":
        lock.symlink_to(precious.parent)
    elif kind == "dangling symlink":
        lock.symlink_to(precious.parent / "nothing-here")
    else:
        raise AssertionError(kind)


KINDS = ["symlink to the user's file", "relative symlink to the user's file", "hard link to the user's file", "FIFO",
         "folder", "symlink to a folder", "dangling symlink"]


@FAST
@given(kind=st.sampled_from(KINDS), words=st.binary(min_size=1, max_size=200))
def test_a_planted_lock_is_refused_and_never_followed(tmp_path_factory, kind, words):
    root = tmp_path_factory.mktemp("lock")
    precious = root / "precious.txt"
    precious.write_bytes(words)
    (root / "out").mkdir()
    plant(kind, root / "out" / LOCK, precious)
    lock = FolderLock(root / "out")
    with pytest.raises(LogError, match=f"^{root / 'out' / LOCK} is .*; remove it or choose another --out$"):
        lock.acquire()  # a FIFO would block here if it were opened for reading or writing without O_NONBLOCK
    assert lock.fd is None and precious.read_bytes() == words
    assert not (root / "nothing-here").exists()  # a dangling symlink's target is not made either


def test_a_symlinked_lock_through_the_command_line_is_one_line_and_precious_keeps_its_text(tmp_path, capsys):
    precious = tmp_path / "precious.txt"
    precious.write_text(PRECIOUS)
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / LOCK).symlink_to("../precious.txt")
    code = cli_main.main(["study", str(SMALL), "--out", str(tmp_path / "out"), "--workers", "1", "--quiet"])
    err = capsys.readouterr().err
    assert code == 2 and len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    assert f"{LOCK} is not a file of this study's" in err or "is a symlink" in err
    assert precious.read_text() == PRECIOUS


@pytest.mark.parametrize("name", [RESULTS, REJECTED, "manifest.json"])
def test_the_other_files_of_the_protocol_are_never_followed_either(tmp_path, name):
    precious = tmp_path / "precious.txt"
    precious.write_text(PRECIOUS)
    out = tmp_path / "out"
    out.mkdir()
    (out / name).symlink_to(precious)
    with pytest.raises(StudyError, match=f"{name} is not a file of this study's"):
        StudyRun(load_study_config(SMALL), out, resume=True).check_out()
    assert precious.read_text() == PRECIOUS


# ---------------------------------------------------------------- a folder of the user's own


names = st.one_of(st.sampled_from(["report.md", "outcomes.png", "report.json", "dwell.png", "notes.txt", ".hidden"]),
                  st.from_regex(r"[a-z][a-z0-9_.-]{0,12}", fullmatch=True))


@FAST
@given(files=st.lists(names, min_size=1, max_size=5, unique=True), resume=st.booleans())
def test_a_folder_of_the_users_own_files_is_refused_and_left_as_it_was(tmp_path_factory, files, resume):
    out = tmp_path_factory.mktemp("mine")
    files = [f for f in files if f not in (LOCK, RESULTS, "manifest.json", REJECTED, RESULTS + ".tmp")] or ["mine.txt"]
    for f in files:
        (out / f).write_text(PRECIOUS + f)
    with pytest.raises(StudyError, match=f"^--out {out} holds files that are not a study's .*; choose a new or empty"):
        StudyRun(load_study_config(SMALL), out, resume=resume).check_out()
    assert sorted(p.name for p in out.iterdir()) == sorted(files)
    assert all((out / f).read_text() == PRECIOUS + f for f in files)


def test_the_users_report_and_plot_are_not_overwritten_through_the_command_line(tmp_path, capsys):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "report.md").write_text(PRECIOUS)
    (out / "outcomes.png").write_bytes(b"\x89PNG mine")
    code = cli_main.main(["study", str(SMALL), "--out", str(out), "--workers", "1", "--quiet"])
    err = capsys.readouterr().err
    assert code == 2 and err.strip() == (f"proactive study: --out {out} holds files that are not a study's "
                                         "(outcomes.png, report.md); choose a new or empty folder for the study")
    assert (out / "report.md").read_text() == PRECIOUS and (out / "outcomes.png").read_bytes() == b"\x89PNG mine"
    assert sorted(p.name for p in out.iterdir()) == ["outcomes.png", "report.md"]


def test_an_empty_folder_or_one_left_with_only_a_lock_is_a_study_folder(tmp_path):
    for files in ([], [LOCK]):
        out = tmp_path / f"out{len(files)}"
        out.mkdir()
        for f in files:
            (out / f).write_text("")
        StudyRun(load_study_config(SMALL), out).check_out()  # raises nothing


def test_another_studys_folder_is_named_as_such_on_resume(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "manifest.json").write_text(json.dumps({"study": "paper", "inputs": {}}))
    with pytest.raises(StudyError, match=f"^{out} holds the study 'paper', not 'small'; choose another --out$"):
        StudyRun(load_study_config(SMALL), out, resume=True).check_out()


def test_an_input_of_the_study_that_is_one_of_its_outputs_is_refused(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "manifest.json").write_text("{}")
    study = out / "report.md"
    study.write_text(SMALL.read_text())
    with pytest.raises(StudyError, match="is an input of the study and one of the files it writes"):
        StudyRun(load_study_config(study), out, resume=True)._check_inputs_outside(out)
    assert study.read_text() == SMALL.read_text()


# ---------------------------------------------------------------- rows held to the plan


PLANNED_FIELDS = ["seed", "subject", "robot_role", "human", "robot_goal", "human_goal", "grid", "index", "sweep"]


def other_value(value):
    """A value of the row's field that the plan did not give it."""
    if isinstance(value, bool) or value is None:
        return st.sampled_from(["g1", "g2", 0])
    if isinstance(value, int):
        return st.integers(min_value=0, max_value=2**32).filter(lambda v: v != value)
    if isinstance(value, str):
        return st.sampled_from(["g1", "g2", "g3", "hard", "soft", "none", "follower", ""]).filter(lambda v: v != value)
    return st.just({"F_C": 20})


@pytest.fixture(scope="module")
def planned_rows():
    """Rows as a study writes them, made without running a trial: each task's fields, sealed."""
    config = load_study_config(SMALL)
    return config, [seal({**t.to_dict(), "outcome": "nominal", "error": None}) for t in config.tasks()]


@FAST
@given(data=st.data())
def test_a_sealed_row_that_is_not_the_planned_trial_is_rejected_naming_its_line(planned_rows, tmp_path_factory, data):
    config, rows = planned_rows
    which = data.draw(st.integers(0, len(rows) - 1))
    field = data.draw(st.sampled_from(PLANNED_FIELDS))
    forged = dict(rows[which])
    forged[field] = data.draw(other_value(forged[field]))
    lines = [json.dumps(r) for r in rows]
    lines[which] = json.dumps(seal(forged))  # a valid checksum: only the plan can tell
    path = tmp_path_factory.mktemp("log") / RESULTS
    path.write_text("\n".join(lines) + "\n")
    check = check_log(path, Planned(config))
    assert [r.line for r in check.rejected] == [which + 1]
    assert check.rejected[0].reason.startswith(f"trial {rows[which]['id']}: {field} ")
    assert set(check.rows) == {r["id"] for r in rows} - {rows[which]["id"]}
    assert check_log(path, {r["id"] for r in rows}).rejected == []  # ids and checksums alone let it through


MILLION = (SMALL.read_text().replace("trials_per_subject: 3", "trials_per_subject: 100000")  # 10 subjects
           .replace("trials: 2,", "trials: 400000,").replace("trials: 1}", "trials: 100000}"))


@FAST
@given(data=st.data())
def test_a_studys_rows_come_in_its_order_without_walking_its_whole_plan(planned_rows, tmp_path_factory, data):
    """What an interrupted study counts and a report reads: the verified rows, in the plan's order
    whatever order they were written in. A million-trial study's plan is never listed whole for it
    (listing it cost an interrupted study seconds of CPU before it could stop)."""
    _, rows = planned_rows
    kept = data.draw(st.lists(st.sampled_from(rows), unique_by=lambda r: r["id"]))
    written = data.draw(st.permutations(kept))
    out = tmp_path_factory.mktemp("rows")
    (out / RESULTS).write_text("".join(json.dumps(r) + "\n" for r in written))
    config = load_study_config(SMALL)
    assert [r["id"] for r in StudyRun(config, out).rows()] == [t for t in config.task_ids() if t in {r["id"] for r in kept}]
    million = parse_study_config(MILLION, tmp_path_factory.mktemp("m") / "million.yaml")
    assert million.trial_count() == 1_000_000
    million.task_ids = None  # not called: rows() sorts the rows it found by their place in the plan
    ids = ["00-005", "00-002", "00-011"]
    (out / RESULTS).write_text("".join(json.dumps(seal({**million.task_by_id(t).to_dict(), "outcome": "nominal",
                                                             "error": None})) + "\n" for t in ids))
    assert [r["id"] for r in StudyRun(million, out).rows()] == ["00-002", "00-005", "00-011"]


@pytest.fixture(scope="module")
def clean(tmp_path_factory):
    out = tmp_path_factory.mktemp("clean") / "out"
    with StudyRun(load_study_config(SMALL), out, 1, progress=False) as study:
        study.execute(study.prepare())
        study.finish()
    return out


def test_a_finished_study_with_a_row_of_another_seed_resumes_by_running_that_trial_again(clean, tmp_path, capsys):
    out = tmp_path / "out"
    shutil.copytree(clean, out)
    lines = (out / RESULTS).read_text().splitlines()
    row = json.loads(lines[3])
    swapped = seal({**row, "seed": row["seed"] + 1, "outcome": "forged"})
    lines[3] = json.dumps(swapped)
    (out / RESULTS).write_text("\n".join(lines) + "\n")
    code = cli_main.main(["study", str(SMALL), "--out", str(out), "--resume", "--workers", "1", "--quiet", "--json"])
    err = capsys.readouterr().err
    assert code == 0, err
    assert f"{out / RESULTS}:4: trial {row['id']}: seed is {row['seed'] + 1}, the plan's is {row['seed']}" in err
    assert json.loads((out / REJECTED).read_text())["line"] == 4  # kept aside, not lost
    assert sorted(map(json.dumps, read_rows(out / RESULTS))) == sorted(map(json.dumps, read_rows(clean / RESULTS)))
    assert all(r["outcome"] != "forged" for r in read_rows(out / RESULTS))


# ---------------------------------------------------------------- a name is a name


BASE = SMALL.read_text().replace("study: small\n", "")


@FAST
@given(name=st.one_of(
    st.from_regex(r"[A-Za-z0-9_][A-Za-z0-9_.-]{0,20}(/|\\)[A-Za-z0-9_./-]{0,20}", fullmatch=True),
    st.from_regex(r"(\.|-)[A-Za-z0-9_.-]{0,20}", fullmatch=True),
    st.from_regex(r"/[A-Za-z0-9_./-]{0,30}", fullmatch=True),
    st.text(min_size=1, max_size=20).filter(lambda s: not s.isascii() or any(c in s for c in " :*?<>|\"'\\")),
    st.from_regex(r"[A-Za-z0-9_]{65,80}", fullmatch=True)))
def test_a_study_name_that_is_not_a_name_is_refused_at_its_line(name, tmp_path_factory):
    path = tmp_path_factory.mktemp("name") / "s.yaml"
    text = f"study: {json.dumps(name)}\n{BASE}"
    with pytest.raises(SourceError) as raised:
        parse_study_config(text, path)
    assert str(raised.value).startswith(f"{path}:1:"), raised.value
    assert len(str(raised.value).splitlines()) == 1


@FAST
@given(name=st.from_regex(r"[A-Za-z0-9_][A-Za-z0-9_.-]{0,63}", fullmatch=True))
def test_a_safe_name_is_accepted_as_given(name, tmp_path_factory):
    path = tmp_path_factory.mktemp("name") / "s.yaml"
    assert parse_study_config(f"study: {json.dumps(name)}\n{BASE}", path).name == name


def test_a_file_whose_name_is_not_a_study_name_needs_a_study_key(tmp_path):
    path = tmp_path / ".hidden.yaml"
    with pytest.raises(SourceError, match=r"\.hidden\.yaml:2:1: the file's name '\.hidden' is not a study name"):
        parse_study_config(BASE, path)
    assert parse_study_config(BASE, tmp_path / "plain.yaml").name == "plain"


# ---------------------------------------------------------------- the plan, read lazily, is the plan


def reference_plan(config):
    """The plan as it was made before it was read lazily: one SeedSequence per trial, every draw in turn."""
    rng = np.random.default_rng(np.random.SeedSequence([config.seed, 0]))
    slots = [(r["robot"], r["human"], r["different_goals"]) for r in config.roles for _ in range(r["trials"])]
    order = rng.permutation(len(slots))
    goals = config.goal_names()
    planned = []
    for index, slot_index in enumerate(order):
        robot, human, p_diff = slots[slot_index]
        robot_goal = goals[int(rng.integers(len(goals)))] if config.takes_goal[robot] else None
        if human == "none":
            human_goal = None
        elif robot_goal is None:
            human_goal = goals[int(rng.integers(len(goals)))]
        elif rng.random() < p_diff:
            others = [g for g in goals if g != robot_goal]
            human_goal = others[int(rng.integers(len(others)))]
        else:
            human_goal = robot_goal
        seed = int(np.random.SeedSequence([config.seed, 1, index]).generate_state(1)[0])
        planned.append((f"00-{index:03d}", index // config.trials_per_subject, robot, human, robot_goal, human_goal, seed))
    return planned


@settings(max_examples=30, deadline=None)
@given(seed=st.one_of(st.integers(0, 2**32 + 5), st.integers(0, 2**130)),
       trials=st.lists(st.integers(0, 12), min_size=4, max_size=4).filter(lambda t: sum(t) > 0),
       different=st.sampled_from([0.0, 0.5, 1.0]), read=st.integers(0, 40))
def test_the_lazily_read_plan_is_the_plan_trial_by_trial(seed, trials, different, read):
    rows = "\n".join(f"  - {{robot: {r}, human: {h}, trials: {n}, different_goals: {different}}}"
                     for (r, h), n in zip([("hard", "soft"), ("soft", "soft"), ("follower", "hard"), ("soft", "none")],
                                          trials))
    text = f"study: s\npopulation: population\ntrials_per_subject: {sum(trials)}\nseed: {seed}\nroles:\n{rows}\n"
    config = parse_study_config(text, SMALL)
    expected = reference_plan(config)
    some = config.task_by_id(f"00-{min(read, sum(trials) - 1):03d}")  # read part of the plan first, out of order
    assert some is not None
    got = [(t.id, t.subject, t.robot_role, t.human, t.robot_goal, t.human_goal, t.seed) for t in config.iter_tasks()]
    assert got == expected
    assert [t.id for t in config.tasks()] == config.task_ids() and config.trial_count() == len(expected)


@settings(max_examples=50, deadline=None)
@given(seed=st.one_of(st.integers(0, 2**32), st.integers(0, 2**200)), count=st.integers(0, 300))
def test_trial_seeds_are_seedsequences_bits(seed, count):
    expected = [np.random.SeedSequence([seed, 1, i]).generate_state(1)[0] for i in range(count)]
    assert trial_seeds(seed, count).tolist() == [int(v) for v in expected]


def test_ids_of_other_studies_are_not_planned():
    config = load_study_config(SMALL)
    for trial in ("00-006", "01-000", "0-1", "00-01", "00-0001", "x", "", "-", "00--01", "٠٠-٠٠١"):
        assert config.locate(trial) is None and trial not in Planned(config)
    assert config.task_by_id("00-005") == config.tasks()[5]


def test_rows_of_a_sweep_with_nested_values_are_the_plans_after_json(tmp_path):
    text = SMALL.read_text() + "sweep:\n  common.F_C: [20, 30.5]\n  kcg.kcg_odds: [{weak: 1.0, medium: 0.0, strong: 0.0}]\n"
    config = parse_study_config(text, SMALL)
    path = tmp_path / RESULTS
    path.write_text("".join(json.dumps(seal({**t.to_dict(), "error": None})) + "\n" for t in config.tasks()))
    check = check_log(path, Planned(parse_study_config(text, SMALL)))
    assert not check.rejected and len(check.rows) == 12
