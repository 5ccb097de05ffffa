"""The lock-step engine gives every trial the bits it gets alone, whatever shares its batch."""

import functools
import math
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from proactive_hri.plant.goals import GoalLayout
from proactive_hri.runtime.control import lockstep
from proactive_hri.runtime.intent.recognizer import LdaRecognizer
from proactive_hri.runtime.config import copy_located, load_trial_config, trial_config_from
from proactive_hri.runtime.paths import specs_dir
from proactive_hri.runtime.study.config import parse_study_config
from proactive_hri.runtime.study.runner import batches
from proactive_hri.runtime.trial import build, run_trials

STUDY = specs_dir() / "studies" / "paper.yaml"


def _configs():
    """Two subjects of the paper study (every robot role against every human commitment, with
    sensor noise), and the shipped single trials (scripted and absent partners, no noise), some
    cut short so that one batch holds trials that time out, never grasp, abort and end on a goal."""
    study = parse_study_config(STUDY.read_text(), STUDY)
    configs = [trial_config_from(study.trial_raw(task), study.path) for task in study.tasks()[:48]]
    for i, path in enumerate(sorted((specs_dir() / "trials").glob("*.yaml"))):
        config = load_trial_config(path)
        if config.plant.get("kind", "sim") != "sim":
            continue
        configs.append(replace(config, duration=(0.2, 1.5, 30.0)[i % 3]))
    return configs


def _with(overrides, **values):
    """The trial's overrides plus `values` (their positions kept)."""
    overrides = copy_located(overrides)
    overrides.update(values)
    return overrides


def _fingerprint(result):
    assert not isinstance(result, BaseException), result
    rec = result.recorder
    return (repr(result.summary()), repr(rec.rows), rec.states, repr(result.robot_events),
            repr(result.partner_events), repr(result.end), result.goal_reached)


@functools.cache
def _alone(record_every: int):
    """The configs and their fingerprints in the scalar loop."""
    configs = _configs()
    if record_every > 1:  # aborts come to rest between the periods whose readings are read
        configs = [replace(c, overrides=_with(c.overrides, abort_stop_time=0.513)) for c in configs]
    return configs, [_fingerprint(r) for r in run_trials(configs, batch=1, record_every=record_every)]


@pytest.mark.slow
@pytest.mark.parametrize("record_every, tail", [(1, 0), (1, lockstep.TAIL), (10, lockstep.TAIL), (10, 10_000)])
def test_batch_size_changes_no_bit(record_every, tail, monkeypatch):
    """Every row recorded, and 1 in 10 as a study records (the engine then computes only the
    readings the HLC and the rows read, and the last of a trial coming to rest); the last
    trials in the engine to their end (tail 0), handed over to the scalar loop as the engine
    does, or handed over right after their first period."""
    monkeypatch.setattr(lockstep, "TAIL", tail)
    configs, alone = _alone(record_every)
    ends = {a[5].split("(")[1].split(",")[0] for a in alone}
    assert {"reason='final'", "reason='timeout'", "reason='no-grasp'", "reason='abort'"} <= ends
    for size in (7, len(configs)):
        together = [_fingerprint(r) for r in run_trials(configs, batch=size, narrowest=2, record_every=record_every)]
        for i, (a, b) in enumerate(zip(alone, together)):
            assert a == b, f"trial {i} differs at batch size {size}"


def _flickering(fx):
    """A stand-in decision that changes with every reading: a goal from the human's filtered
    (noisy) F_x, to 0.1 mN."""
    return np.floor(np.abs(fx) * 1e4) % 3


@pytest.mark.slow
@pytest.mark.parametrize("hand_over", [False, True])
@pytest.mark.parametrize("stop_time", [0.505, 0.513])  # at rest 253 and 257 periods after an HLC tick
def test_a_trial_coming_to_rest_after_an_unread_reading_records_its_intent(hand_over, stop_time, monkeypatch):
    """A trial aborted in the engine comes to rest in a period without a reading, after one that
    neither an HLC tick nor a recorded row reads: the row it records carries that reading's
    intent, recognised then, in the engine or for the hand-over to the scalar loop in that very
    period (`hand_over`). The decision is a stand-in that changes with every reading, in both
    loops alike."""
    monkeypatch.setattr(LdaRecognizer, "__call__", lambda self, force, pose, twist, stretch: int(_flickering(force[0])))
    monkeypatch.setattr(lockstep.LockStep, "_recognise",
                        lambda self, rows, fx, *rest: _flickering(fx).astype(np.int64))
    configs = [replace(c, overrides=_with(c.overrides, abort_stop_time=stop_time)) for c in _configs()]
    alone = [_fingerprint(r) for r in run_trials(configs, batch=1, record_every=10)]
    rates = build(configs[0])[4].rates
    rests = [int(a[5].split("steps=")[1].split(",")[0]) - 1 for a in alone if "reason='abort'" in a[5]]
    # rest in a period without a reading, after a reading neither an HLC tick nor a recorded row reads
    unread = [r for r in rests if r % rates.intent_every and (r - r % rates.intent_every) % rates.hlc_every]
    assert unread, "no abort comes to rest after an unread reading"
    step = lockstep.LockStep._step

    def step_then_go_alone(self, k, *args):  # the hand-over follows the period before that rest
        step(self, k, *args)
        if hand_over and k == unread[0] - 1:
            monkeypatch.setattr(lockstep, "TAIL", 10_000)

    monkeypatch.setattr(lockstep.LockStep, "_step", step_then_go_alone)
    monkeypatch.setattr(lockstep, "TAIL", 0)
    together = [_fingerprint(r) for r in run_trials(configs, batch=len(configs), narrowest=2, record_every=10)]
    for i, (a, b) in enumerate(zip(alone, together)):
        assert a == b, f"trial {i} differs"


@given(st.lists(st.tuples(st.floats(-1, 1) | st.just(math.nan), st.floats(-1, 1)), min_size=1, max_size=20),
       st.floats(0.1, 2.0), st.floats(0.001, 0.3))
def test_the_engines_goal_site_is_the_layouts(points, distance, radius):
    """Points anywhere, near the sites' edges and NaN: the engine's site test (without the layout's
    ring test) names the site `GoalLayout.at_goal` names."""
    assume(radius < distance * math.sin(math.radians(20)))  # a layout keeps its sites apart
    layout = GoalLayout(distance=distance, site_radius=radius)
    g = layout.positions[1]
    points = [*points, g, (g[0] + radius, g[1]), (g[0] + radius * (1 + 1e-15), g[1])]
    n = len(points)
    goals = np.array(layout.positions).T[:, :, None] * np.ones(n)  # (2, G, n)
    x, y = np.array(points).T
    site = lockstep.at_goal(x, y, goals, np.full((len(layout.positions), n), radius * radius)).tolist()
    assert site == [-1 if (s := layout.at_goal(px, py)) is None else s for px, py in points]


def test_unrecorded_trials_end_as_alone():
    """Nothing recorded (`run_trials(record=False)`): the same ends, and no trial fails for want of a recorder."""
    configs = _configs()
    alone = [repr((r.summary(), r.end)) for r in run_trials(configs, record=False, batch=1)]
    together = run_trials(configs, record=False, batch=len(configs), narrowest=2)
    assert all(r.recorder is None for r in together)
    assert [repr((r.summary(), r.end)) for r in together] == alone


def test_a_failing_trial_leaves_its_batch_alone():
    configs = _configs()[:6]
    bad = replace(configs[2], overrides={**configs[2].overrides, "filter_cutoff": 1e6})  # above Nyquist: no build
    results = run_trials([*configs[:2], bad, *configs[3:]], batch=6, narrowest=2)
    assert isinstance(results[2], Exception)
    again = run_trials(configs[:2] + configs[3:], batch=1)
    assert [_fingerprint(r) for r in results[:2] + results[3:]] == [_fingerprint(r) for r in again]


def test_trays_share_a_space_without_touching():
    from proactive_hri.plant.trays import TrayBatch

    worlds = [build(c)[3] for c in _configs()[:3]]
    batch = TrayBatch(worlds)
    batch.reset()
    assert not batch.space.shapes  # nothing to collide
    assert len(batch.space.bodies) == 2 * len(worlds) and len(batch.space.constraints) == 2 * len(worlds)
    batch.close()


def test_batches_one_per_worker_and_every_task():
    tasks = list(range(241))
    cut = batches(tasks, workers=2)
    assert len(cut) == 2 and [t for b in cut for t in b] == tasks
    assert batches([], workers=2) == [] and batches(tasks, workers=1, largest=50)[0] == tasks[:50]


def _fails_alone(monkeypatch, method: str, commitment: str, goal: int, message: str) -> None:
    """Make HumanPartner.`method` raise `message` from t = 1 s for one kind of human: those trials
    fail alone, in a batch as one by one, and every other trial keeps its bits."""
    from proactive_hri.plant.humans.model import HumanPartner

    real = getattr(HumanPartner, method)

    def failing(self, t, *args):
        if t >= 1.0 and self.commitment == commitment and self.goal == goal:
            raise RuntimeError(message)
        return real(self, t, *args)

    monkeypatch.setattr(HumanPartner, method, failing)
    configs = _configs()[:24]
    alone = run_trials(configs, batch=1)
    together = run_trials(configs, batch=len(configs), narrowest=2)
    assert any(isinstance(r, RuntimeError) for r in alone)
    for a, b in zip(alone, together):
        if isinstance(a, Exception):
            assert isinstance(b, RuntimeError) and str(b) == str(a) == message
        else:
            assert _fingerprint(a) == _fingerprint(b)


def test_a_trial_that_raises_mid_batch_fails_alone(monkeypatch):
    _fails_alone(monkeypatch, "act", "hard", 0, "the hand slipped")  # a patched act: the per-trial path


def test_a_human_whose_decision_raises_mid_batch_fails_alone(monkeypatch):
    _fails_alone(monkeypatch, "_look", "soft", 1, "lost the thread")  # inside the human batch


def test_the_simulated_humans_act_as_one_batch():
    from proactive_hri.plant.humans.model import HumanPartner
    from proactive_hri.plant.trays import TrayBatch

    worlds = [build(c)[3] for c in _configs()]
    batch = TrayBatch(worlds)
    batch.reset()
    humans = [w.partner for w in worlds if isinstance(w.partner, HumanPartner)]
    assert humans and batch._humans.partners == humans  # the others (scripted) act on their own
    assert len(batch._acting) == sum(1 for w in worlds if w.partner is not None) - len(humans)
    batch.close()


def test_humans_batched_to_the_last_give_the_same_bits(monkeypatch):
    import proactive_hri.plant.trays as trays

    monkeypatch.setattr(trays, "HUMANS_NARROWEST", 1)  # the human batch however few are left
    configs = _configs()[:24]
    alone = [_fingerprint(r) for r in run_trials(configs, batch=1)]
    together = [_fingerprint(r) for r in run_trials(configs, batch=len(configs), narrowest=2)]
    assert alone == together


@pytest.mark.parametrize("humans_narrowest, parked_most", [(None, None), (1, None), (None, 1)])
def test_trials_joining_freed_lanes_give_the_same_bits(monkeypatch, humans_narrowest, parked_most):
    import proactive_hri.plant.trays as trays

    if humans_narrowest is not None:
        monkeypatch.setattr(trays, "HUMANS_NARROWEST", humans_narrowest)  # joining humans enter the human batch
    if parked_most is not None:
        monkeypatch.setattr(trays, "PARKED_MOST", parked_most)  # finished trays leave the space, reordering its bodies
    configs = [replace(c, duration=(0.0, 0.3, 1.1, 2.5, 30.0, 0.73)[i % 6]) if i % 4 else c
               for i, c in enumerate(_configs()[:40])]
    alone = [_fingerprint(r) for r in run_trials(configs, batch=1)]
    seen = []
    together = run_trials(configs, batch=8, narrowest=2, on_result=lambda i, r: seen.append(i))
    assert sorted(seen) == list(range(len(configs))) and seen != sorted(seen)  # streamed as each ends
    for i, (a, b) in enumerate(zip(alone, together)):
        assert a == _fingerprint(b), f"trial {i} differs when joining freed lanes"


def _recorded_loops(configs) -> list:
    """Each trial's ControlLoop, recording every period, as run_trials builds it for the engine."""
    from proactive_hri.runtime.control.recorder import Recorder

    loops = [build(c)[-1] for c in configs]
    for loop in loops:
        loop.recorder = Recorder()
    return loops


def test_an_ended_trials_lane_reaches_nothing_of_its_trial(monkeypatch):
    """A trial's lane stays in the arrays after the trial ends, until enough have ended to take their
    columns out at once. Held there to the last (no trial joins, none goes alone, no compaction),
    with every partner's force NaN from t = 2 s (so the lanes of trials that ended before see a
    non-finite sample), nothing of an ended trial changes after it is heard to end: its end, its
    events, its safety, its recogniser's count of non-finite samples, its rows, its machine; no row
    is written for it; and every trial keeps the bits it has alone."""
    from proactive_hri.plant.humans.model import HumanPartner
    real = HumanPartner.act

    def nan_after(self, t, *args):
        wrench = real(self, t, *args)
        return type(wrench)(*[math.nan] * len(wrench)) if t >= 2.0 else wrench

    monkeypatch.setattr(HumanPartner, "act", nan_after)
    configs = [replace(c, duration=(0.3, 1.1, 1.5, 2.5, 4.0)[i % 5]) for i, c in enumerate(_configs()[:20])]
    alone = [_fingerprint(r) for r in run_trials(configs, batch=1)]
    monkeypatch.setattr(lockstep, "JOIN", 10**9)  # (the compaction waits for JOIN ended trials)
    monkeypatch.setattr(lockstep, "TAIL", 0)
    assert alone == [_fingerprint(r) for r in run_trials(configs, batch=len(configs), narrowest=2)]

    loops = _recorded_loops(configs)

    def seen(loop, end):
        machine, safety = loop.machine, loop.safety
        return (repr(end), len(loop.interface.events), repr((safety.tripped_at, safety.reason)), len(loop.recorder),
                loop.recognizer.nonfinite_samples, None if machine is None else (machine.leaf, len(machine.trace)))

    heard = {}
    engine = lockstep.LockStep(loops)
    ends = engine.run([c.duration for c in configs], on_end=lambda i, end, last: heard.setdefault(i, seen(loops[i], end)))
    reasons = {e.safety_reason for e in ends}
    assert "non-finite sensor data" in reasons and None in reasons  # tripped while running, and not
    assert [seen(loop, end) for loop, end in zip(loops, ends)] == [heard[i] for i in range(len(loops))]
    assert engine._rows.full == {}


def test_once_the_last_trials_have_joined_no_tray_is_parked(monkeypatch):
    """Finished trays wait in the space for the next trials to join; once the last have joined,
    they leave it, and so do those of trials ending later (Chipmunk steps every body in it)."""
    configs = [replace(c, duration=(0.3, 1.1, 2.5, 0.73)[i % 4]) for i, c in enumerate(_configs()[:30])]
    loops = _recorded_loops(configs)
    monkeypatch.setattr(lockstep, "TAIL", 0)  # the last trials end in the batch
    engine = lockstep.LockStep(loops, width=10)
    seen = []

    def heard(i, end, last):
        plant = engine.plant
        seen.append((engine._next == len(loops), len(plant._parked), len(plant.space.bodies), 2 * len(plant.lanes)))

    engine.run([c.duration for c in configs], on_end=heard)
    after = [(parked, bodies, trays) for last, parked, bodies, trays in seen if last]
    assert len(after) == 10 and all(parked == 0 and bodies == trays for parked, bodies, trays in after)
