"""The protocol file: the shipped one, the plan, and errors that point at the line."""

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from proactive_hri.runtime.check import check_file
from proactive_hri.runtime.control.vocabulary import ROBOT_VOCABULARY
from proactive_hri.runtime.intent.annotation import action_phase
from proactive_hri.runtime.cli.intent import default_protocol
from proactive_hri.runtime.intent.protocol import ProtocolError, load_protocol, plan

from .conftest import PROTOCOL


def test_the_shipped_protocol_is_the_papers():
    protocol = load_protocol(default_protocol())
    trials = plan(protocol)
    passive = [t for t in trials if t.split != "active"]
    assert len(passive) == 18 and sum(t.split == "test" for t in passive) == 6
    assert len({t.subject for t in passive}) == 2
    for split in ("train", "test"):  # goals uniform in both splits
        goals = [t.goal for t in passive if t.split == split]
        assert goals.count(0) == goals.count(1) == goals.count(2)
    assert protocol.partner["kind"] == "human" and protocol.partner["commitment"] in ("hard", "soft")
    assert all(t.robot_goal is None for t in passive)


def test_the_plan_is_a_function_of_the_seed():
    a, b = plan(load_protocol(PROTOCOL)), plan(load_protocol(PROTOCOL))
    assert a == b
    active = [(t.goal, t.robot_goal) for t in a if t.split == "active"]
    assert sorted(active) == [(h, r) for h in range(3) for r in range(3)]


def _protocol(tmp_path, old, new):
    text = PROTOCOL.read_text().replace("../../specs", str(PROTOCOL.parent.parent.parent / "specs"))
    assert old in text
    path = tmp_path / "p.yaml"
    path.write_text(text.replace(old, new))
    return path


@pytest.mark.parametrize("old, new, message", [
    ("seed: 7", "seeds: 7", "unknown key 'seeds'"),
    ("trials_per_subject: 6", "trials_per_subject: 5", "multiples"),
    ("kind: scripted", "kind: robot", "needs one of human, scripted"),
    ("force: [3.0, 8.0]", "force: [8.0, 3.0]", "partner.force"),
    ("solver: svd", "solver: lsqr", "needs one of svd, eigen"),
    ("action_force: 1.5", "action_force: -1", "action_force"),
])
def test_bad_protocols_fail_with_the_line(tmp_path, old, new, message):
    path = _protocol(tmp_path, old, new)
    with pytest.raises(ProtocolError, match=message.replace("[", r"\[")) as info:
        load_protocol(path)
    assert str(path) in str(info.value)


def test_action_phase_needs_a_sustained_push_after_the_onset():
    import numpy as np

    rate = 250.0
    t = np.arange(500) / rate
    force = np.zeros(500)
    force[10:20] = 5.0  # a blip: too short
    force[100:400] = 5.0
    force[250:255] = 0.0  # a dip inside the phase
    assert action_phase(t, force, rate, 1.5, 0.2) == (100, 400)
    assert action_phase(t, force, rate, 1.5, 0.2, onset=1.2) == (300, 400)
    assert action_phase(t, force * 0, rate, 1.5, 0.2) is None


ACTIONS = set(ROBOT_VOCABULARY.actions)
BEHAVIOURS = PROTOCOL.parent.parent.parent / "behaviours"


@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(section=st.sampled_from(["passive", "active"]),
       action=st.from_regex(r"[a-z][a-z_]{2,12}", fullmatch=True).filter(lambda a: a not in ACTIONS))
def test_check_finds_a_protocol_chart_that_does_not_compile_at_the_charts_line(tmp_path_factory, section, action):
    """`check` builds the first trial of each kind a protocol runs, as `intent collect` would: a chart
    it names with an action no runtime has is one error at the chart's own line (it said `protocol: ok`)."""
    specs = PROTOCOL.parent.parent.parent / "specs" / "intent"
    chart = (specs / f"{section}.yaml").read_text().replace("../../behaviours/", f"{BEHAVIOURS}/")
    bad = chart.replace("enter: [release]", f"enter: [{action}(3)]", 1) if section == "passive" else \
        chart.replace("  push:\n", f"  push:\n    enter: [{action}(3)]\n", 1)
    assert bad != chart
    folder = tmp_path_factory.mktemp("protocol")
    (folder / "mine.yaml").write_text(bad)
    path = _protocol(folder, f"{section}: {{behaviour: {specs}/{section}.yaml",
                     f"{section}: {{behaviour: {folder / 'mine.yaml'}")
    kind, errors, _ = check_file(path)
    assert kind == "protocol" and len(errors) == 1, errors
    assert errors[0].startswith(f"{folder / 'mine.yaml'}:") and f"unknown action '{action}'" in errors[0], errors
    (folder / "mine.yaml").write_text(chart)
    assert check_file(path)[:2] == ("protocol", [])


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(name=st.text(alphabet="abcdefghijklmnopqrstuvwxyz_", min_size=1, max_size=14))
def test_an_annotation_starts_only_on_an_event_a_partner_logs(tmp_path, name):
    """`start_event: leadx` collected trials with no action phase ("action from nan s"): a name no
    partner logs is one located line, with the nearest event when there is one."""
    from proactive_hri.plant.humans.model import EVENTS

    path = _protocol(tmp_path, "start_event: null", f"start_event: {name}")
    if name in EVENTS:
        assert load_protocol(path)
        return
    with pytest.raises(ProtocolError, match="annotation.start_event: needs one of start_signal, ") as info:
        load_protocol(path)
    assert f"{path}:12:" in str(info.value)


def test_every_event_the_simulated_humans_log_is_declared():
    """The declared events are what the partners log: each shipped pairing's trial, every event it
    logged in EVENTS."""
    from proactive_hri.plant.humans.model import EVENTS
    from proactive_hri.runtime.config import load_trial_config
    from proactive_hri.runtime.paths import specs_dir
    from proactive_hri.runtime.trial import run_trial

    logged = set()
    for trial in sorted((specs_dir() / "trials").glob("*_vs_*.yaml")):
        result = run_trial(load_trial_config(trial))
        logged |= {name for _, name, _ in result.partner_events}
    assert logged and logged <= set(EVENTS), sorted(logged - set(EVENTS))
    assert {"grasp", "lead", "follow"} <= logged
