"""A robot session's logic (runtime/study/session.py) without a robot or a terminal: a scripted
console and a runner that returns made-up rows. What must hold: the subject's planned trials in the
plan's order, one counted row each in results.jsonl (verified against the plan), repeats, skips and
invalid marks as rows of their own in session.jsonl, nothing overwritten, a resume that loses no
finished trial and runs no counted trial twice, whenever the process dies."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from proactive_hri.runtime.study.config import load_study_config
from proactive_hri.runtime.study.log import check_log
from proactive_hri.runtime.study.runner import Planned, StudyError, StudyRun
from proactive_hri.runtime.study.session import SESSION_LOG, Choice, Interrupted, Session

STUDY = """study: rehearsal
population: population
trials_per_subject: 3
seed: 11
practice: {practice}
roles:
  - {{robot: hard, human: soft, trials: 2, different_goals: 1.0}}
  - {{robot: soft, human: soft, trials: 2, different_goals: 1.0}}
  - {{robot: follower, human: hard, trials: 1}}
  - {{robot: soft, human: none, trials: 1}}
trial:
  limits: {{duration: 12.0}}
"""


class Died(BaseException):
    """The session's process killed: nothing after it runs."""


class Console:
    def __init__(self, *keys):
        self.keys = list(keys)
        self.cards, self.told, self.allowed = [], [], []

    def card(self, card):
        self.cards.append(card)

    def choose(self, allowed):
        self.allowed.append(allowed)
        key = self.keys.pop(0) if self.keys else next(k for k in ("start", "done", "quit") if k in allowed)  # as --yes
        if key == "die":
            raise Died
        name, _, reason = key.partition(":")
        assert name in allowed, (name, allowed)
        return Choice(name, reason)

    def tell(self, line):
        self.told.append(line)


class Runner:
    """Each trial ends `nominal` on the participant's goal; `script` may say, per call, `die` or `fault`."""

    def __init__(self, *script):
        self.script = list(script)
        self.ran = []

    def where(self):
        return {"host": "127.0.0.1", "hardware": "0" * 16, "participant": "emulated"}

    def run(self, task, recording: Path):
        self.ran.append(task.id)
        step = self.script.pop(0) if self.script else "ok"
        if step == "die":
            raise Died
        if step == "fault":
            raise Interrupted("the robot stopped: link: the RTDE connection dropped")
        recording.write_bytes(b"mcap")
        return {"outcome": "nominal", "class": "success", "tray_goal": task.human_goal, "error": None}, True


@pytest.fixture
def study(tmp_path):
    def make(practice: int = 0):
        path = tmp_path / f"rehearsal{practice}.yaml"
        path.write_text(STUDY.format(practice=practice))
        return load_study_config(path)

    return make


def session(config, out, console, runner, subject=0, resume=False):
    s = Session(config, out, subject, runner, console, resume=resume, say=lambda line: None)
    s.open()
    return s


def run(config, out, console, runner, subject=0, resume=False):
    with session(config, out, console, runner, subject, resume) as s:
        return s.run(), s


def counted(config, out) -> dict:
    check = check_log(out / "results.jsonl", Planned(config))
    assert not check.rejected, check.rejected
    return check.rows


def events(out) -> list[dict]:
    return [json.loads(line) for line in (out / SESSION_LOG).read_text().splitlines()]


def test_a_session_runs_the_subjects_planned_trials_in_the_plans_order(study, tmp_path):
    config, out = study(), tmp_path / "out"
    how, s = run(config, out, Console("start", "start", "start", "quit"), runner := Runner())
    planned = [t.id for t in config.subject_tasks(0)]
    assert how == "quit" and runner.ran == planned
    rows = counted(config, out)
    assert list(rows) == planned
    for trial, row in rows.items():
        assert row["plant"] == "ur" and row["attempt"] == 1 and row["session"] == s.started
        assert row["seed"] == config.task_by_id(trial).seed  # the simulated study's plan, to the seed
        assert (out / row["recording"]).is_file()
    assert json.loads((out / "manifest.json").read_text())["plant"] == "ur"


def test_the_last_trial_counts_only_once_the_experimenter_moves_on(study, tmp_path):
    config, out = study(), tmp_path / "out"
    with session(config, out, Console("start", "die"), Runner()) as s:
        with pytest.raises(Died):
            s.run()
    assert counted(config, out) == {}  # the trial ended, its row waits in session.jsonl for a mark
    assert [e["event"] for e in events(out)] == ["session", "begin", "end"]
    how, _ = run(config, out, Console("start", "quit"), runner := Runner(), resume=True)
    first, second = (t.id for t in config.subject_tasks(0)[:2])
    assert runner.ran == [second] and list(counted(config, out)) == [first, second]


def test_repeat_and_invalid_keep_every_attempt_and_count_the_last(study, tmp_path):
    config, out = study(), tmp_path / "out"
    t0, t1, t2 = (t.id for t in config.subject_tasks(0))
    console = Console("start", "repeat:she let go too early", "start", "invalid:wrong card read", "start", "start",
                      "quit")
    how, _ = run(config, out, console, runner := Runner())
    assert runner.ran == [t0, t0, t1, t1, t2]
    rows = counted(config, out)
    assert {t: r["attempt"] for t, r in rows.items()} == {t0: 2, t1: 2, t2: 1}
    assert sorted(p.name for p in (out / "recordings").iterdir()) == sorted(
        [f"{t0}.mcap", f"{t0}.attempt2.mcap", f"{t1}.mcap", f"{t1}.attempt2.mcap", f"{t2}.mcap"])
    marks = [(e["event"], e["trial"], e["attempt"], e["reason"]) for e in events(out) if e["event"] in ("repeat", "invalid")]
    assert marks == [("repeat", t0, 1, "she let go too early"), ("invalid", t1, 1, "wrong card read")]
    assert [(c["trial"], c["attempt"]) for c in console.cards] == [(t0, 1), (t1, 1), (t1, 1), (t2, 1), (t1, 2), (t2, 1)]


def test_a_skip_is_a_row_of_its_own_and_the_trial_is_done(study, tmp_path):
    config, out = study(), tmp_path / "out"
    t0, t1, t2 = (t.id for t in config.subject_tasks(0))
    how, s = run(config, out, Console("skip:the participant asked for a break"), Runner())
    assert how == "done" and list(counted(config, out)) == [t1, t2]
    assert s.summary()["skipped"] == [{"id": t0, "reason": "the participant asked for a break"}]
    again, s = run(config, out, Console(), runner := Runner(), resume=True)
    assert again == "done" and runner.ran == []


def test_a_fault_stops_the_trial_and_the_experimenter_runs_it_again(study, tmp_path):
    config, out = study(), tmp_path / "out"
    t0 = config.subject_tasks(0)[0].id
    console = Console("start", "start", "quit")
    how, _ = run(config, out, console, Runner("fault"))
    assert list(counted(config, out)) == [t0] and counted(config, out)[t0]["attempt"] == 2
    assert any("interrupted" in line for line in console.told)
    assert [e["event"] for e in events(out)][:3] == ["session", "begin", "interrupted"]


def test_a_session_killed_mid_trial_resumes_without_a_duplicate(study, tmp_path):
    config, out = study(), tmp_path / "out"
    planned = [t.id for t in config.subject_tasks(0)]
    with session(config, out, Console("start", "start"), Runner("ok", "die")) as s:
        with pytest.raises(Died):
            s.run()
    how, _ = run(config, out, Console(), runner := Runner(), resume=True)
    assert how == "done"
    assert runner.ran == planned[1:]  # the first, ended, counts; the second, killed, runs again
    rows = counted(config, out)
    assert list(rows) == planned and rows[planned[1]]["attempt"] == 2
    interrupted = [e for e in events(out) if e["event"] == "interrupted"]
    assert [(e["trial"], e["attempt"]) for e in interrupted] == [(planned[1], 1)]


def test_a_torn_session_line_is_set_aside_and_the_session_goes_on(study, tmp_path):
    config, out = study(), tmp_path / "out"
    run(config, out, Console("start", "quit"), Runner())
    with open(out / SESSION_LOG, "ab") as f:
        f.write(b'{"id": "event-0000')  # the line a kill cut
    how, _ = run(config, out, Console(), Runner(), resume=True)
    assert how == "done" and len(counted(config, out)) == 3
    assert "cut short" in (out / "session.rejected.jsonl").read_text()


def test_practice_trials_run_first_once_per_subject_and_are_not_counted(study, tmp_path):
    config, out = study(practice=2), tmp_path / "out"
    practice = [t.id for t in config.practice_tasks(0)]
    assert practice == ["p00-000", "p00-001"]
    assert {t.id for t in config.practice_tasks(0)}.isdisjoint(config.task_ids())
    how, _ = run(config, out, Console("start", "start", "start", "quit"), runner := Runner())
    assert runner.ran == [*practice, config.subject_tasks(0)[0].id]
    assert list(counted(config, out)) == [config.subject_tasks(0)[0].id]
    how, _ = run(config, out, Console(), runner := Runner(), resume=True)
    assert runner.ran == [t.id for t in config.subject_tasks(0)[1:]]  # practised already
    assert config.practice_tasks(0) == load_study_config(config.path).practice_tasks(0)  # seeded: the same cards
    assert config.practice_tasks(1)[0].seed != config.practice_tasks(0)[0].seed


def test_subjects_share_a_folder_and_one_subjects_open_trial_stays_its_own(study, tmp_path):
    config, out = study(), tmp_path / "out"
    with session(config, out, Console("start", "die"), Runner(), subject=0) as s:
        with pytest.raises(Died):
            s.run()
    how, _ = run(config, out, Console(), runner := Runner(), subject=1, resume=True)
    assert how == "done" and runner.ran == [t.id for t in config.subject_tasks(1)]
    how, _ = run(config, out, Console(), runner := Runner(), subject=0, resume=True)
    assert runner.ran == [t.id for t in config.subject_tasks(0)[1:]]  # subject 0's ended trial counted on its return
    assert len(counted(config, out)) == 6


def test_a_robot_folder_and_a_simulated_one_stay_apart(study, tmp_path):
    config, out = study(), tmp_path / "out"
    run(config, out, Console("start", "quit"), Runner())
    with pytest.raises(StudyError, match="robot study"):
        StudyRun(config, out, resume=True).check_out()
    sim = tmp_path / "sim"
    sim.mkdir()
    (sim / "manifest.json").write_text(json.dumps({"study": "rehearsal", "inputs": {}}))
    (sim / "results.jsonl").write_text("")
    with pytest.raises(StudyError, match="simulated study"):
        Session(config, sim, 0, Runner(), Console(), resume=True).open()


def test_a_second_session_needs_resume(study, tmp_path):
    config, out = study(), tmp_path / "out"
    run(config, out, Console("start", "quit"), Runner())
    with pytest.raises(StudyError, match="--resume"):
        Session(config, out, 1, Runner(), Console()).open()


# ---------------------------------------------------------------- the console and the command's flags


def test_the_console_reads_keys_asks_a_reason_and_takes_the_end_of_input_for_a_quit():
    import io

    from proactive_hri.runtime.cli.console import TerminalConsole

    out = io.StringIO()
    console = TerminalConsole(goal_angles={"g1": -40.0}, stdin=io.StringIO("x\nr\n\nr\nshe slipped\ns\n"), stdout=out)
    console.card({"trial": "00-004", "practice": False, "subject": 0, "of": "2 of 4", "commitment": "soft",
                  "goal": "g1", "robot_role": "hard", "robot_goal": "g2", "attempt": 2})
    assert console.choose(("start", "repeat", "quit")) == Choice("repeat", "she slipped")
    assert console.choose(("start", "quit")) == Choice("start")
    assert console.choose(("start", "quit")) == Choice("quit")  # no more input
    text = out.getvalue()
    assert "g1 (-40 deg)" in text and "SOFT" in text and "robot hard, its goal g2" in text and "attempt 2" in text
    assert "not a key here: 'x'" in text and "repeat needs a reason" in text
    assert TerminalConsole(yes=True).choose(("repeat", "done", "quit")) == Choice("done")


@pytest.mark.parametrize("flags, message", [
    (["--plant", "ur", "--host", "127.0.0.1"], "--subject: a session on the robot is one subject's"),
    (["--plant", "ur", "--host", "127.0.0.1", "--subject", "2"], "--subject: expects a subject from 0 to 1"),
    (["--plant", "ur", "--host", "127.0.0.1", "--subject", "-1"], "--subject: expects a subject from 0 to 1"),
    (["--plant", "ur", "--subject", "0"], "--host: a session on the robot needs the UR's address"),
    (["--plant", "ur", "--host", "bad host!", "--subject", "0"], "--host:"),
    (["--plant", "ur", "--host", "127.0.0.1", "--subject", "0", "--executor", "dask"], "--executor/--scheduler"),
    (["--subject", "0"], "--subject: for a session on the robot (--plant ur)"),
    (["--yes"], "--yes: for a session on the robot"),
    (["--plant", "ur", "--host", "127.0.0.50", "--subject", "0", "--participant", "emulated"],
     "--participant emulated: no UR emulator's control port at 127.0.0.50"),
])
def test_a_bad_session_flag_is_one_line_and_writes_nothing(study, tmp_path, capsys, flags, message):
    from proactive_hri.runtime.cli.main import main

    config = study()
    code = main(["study", str(config.path), "--out", str(tmp_path / "robot"), *flags])
    err = capsys.readouterr().err
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1, err
    assert not (tmp_path / "robot").exists()


# ---------------------------------------------------------------- any experimenter, any fault, any death


class AnyConsole(Console):
    """Keys drawn by hypothesis; one the moment does not allow is passed over."""

    def choose(self, allowed):
        while self.keys:
            key = self.keys.pop(0)
            if key == "die":
                raise Died
            if key.partition(":")[0] in allowed:
                name, _, reason = key.partition(":")
                return Choice(name, reason)
        return Choice(next(k for k in ("start", "done", "quit") if k in allowed))


class OnceRunner(Runner):
    """A Runner that fails the test if a recording is ever written twice."""

    def run(self, task, recording):
        assert not recording.exists(), f"{recording} overwritten"
        return super().run(task, recording)


KEYS = st.sampled_from(["start", "repeat:r", "skip:s", "invalid:i", "quit", "die"])
STEPS = st.sampled_from(["ok", "ok", "fault", "die"])


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(sessions=st.lists(st.tuples(st.lists(KEYS, max_size=8), st.lists(STEPS, max_size=4)), max_size=5))
def test_whatever_happens_every_trial_ends_counted_once_or_skipped(study, tmp_path_factory, sessions):
    config, out = study(practice=1), tmp_path_factory.mktemp("any") / "out"
    planned = {t.id for t in config.subject_tasks(0)}
    for keys, steps in sessions:
        try:
            run(config, out, AnyConsole(*keys), OnceRunner(*steps), resume=out.exists())
        except Died:
            pass
    how, s = run(config, out, AnyConsole(), OnceRunner(), resume=out.exists())  # an unattended session to the end
    assert how == "done"
    rows = counted(config, out)
    skipped = {e["trial"] for e in events(out) if e["event"] == "skip"}
    assert set(rows) | skipped == planned and not set(rows) & skipped
    for trial, row in rows.items():
        voided = {e["attempt"] for e in events(out) if e.get("trial") == trial and e["event"] in ("repeat", "invalid")}
        ended = [e["attempt"] for e in events(out) if e.get("trial") == trial and e["event"] == "end"]
        assert row["attempt"] == max(set(ended) - voided)  # the last attempt that ended and was not voided
        assert (out / row["recording"]).is_file()


@pytest.mark.parametrize("event", [
    {"event": "end", "trial": "00-000", "attempt": 1},  # no row
    {"event": "begin", "trial": 7, "attempt": 1},
    {"event": "skip", "trial": "00-000", "reason": None},
    {"event": "practice", "subject": "zero"},
    {"event": "begin", "trial": "00-000", "attempt": True},
])
def test_a_sealed_but_malformed_session_line_is_passed_over_with_one_line(study, tmp_path, event):
    from proactive_hri.runtime.study.log import seal

    config, out = study(), tmp_path / "out"
    run(config, out, Console("quit"), Runner())
    with open(out / SESSION_LOG, "a") as f:
        f.write(json.dumps(seal({"id": "event-999999", **event})) + "\n")
    said = []
    with Session(config, out, 0, Runner(), Console(), resume=True, say=said.append) as s:
        s.open()
        assert s.run() == "done"
    assert len(said) == 1 and "passed over" in said[0] and len(counted(config, out)) == 3, said
