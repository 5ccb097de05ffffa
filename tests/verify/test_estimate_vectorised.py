"""The estimate's array checks give the verdicts and the lines of the period-by-period check.

Real trials of hard, against properties of every form that some trials break (a `where:` among
them), checked both ways: `vectorised.check` over a batch of the trials end to end, and
`Property.check` one trial and one period at a time. A violating trial the estimate writes is a
trial config that, run again, breaks the property at the same period with the same line.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from proactive_hri.runtime.paths import behaviours_dir
from proactive_hri.runtime.trial import run_trials
from proactive_hri.runtime.verify import load_properties
from proactive_hri.runtime.verify.estimate import estimate
from proactive_hri.runtime.verify.properties import check_trace
from proactive_hri.runtime.verify.sampling import Sampler
from proactive_hri.runtime.verify.scenario import human_values, run_text
from proactive_hri.runtime.verify.signals import Trace
from proactive_hri.runtime.verify.vectorised import Batch, check

from .drawn import drawn_configs

FORMS = """\
behaviour: {chart}
given:
  robot_goal: [g1, g2, g3]
  partner:
    commitment: {{one_of: [hard, soft, none], weights: [2, 2, 1]}}
    goal: [g1, g2, g3, same]
    subject: population
    parameters: {{force_limit_max: {{uniform: [18, 40]}}}}
  overrides: {{F_abort: {{normal: [28, 4], within: [20, 36]}}}}
  duration: {{one_of: [3, 6]}}
properties:
  never_disagrees:
    never: in_state('negotiate.disagreement')
  stays_slow:
    always: speed < 0.05 or not final
  commits_soon:
    eventually: in_state('commit')
    within: 1.5
  relaxes_after_a_push:
    whenever: stretch > 8
    then: stretch < 4
    within: 0.3
  reaches_its_goal:
    where: partner_goal == robot_goal
    at_end: goal_reached == robot_goal
  entered_abort_with_stretch:
    never: entered('abort') and stretch < F_abort and not happened('goal_swap')
  strong_subjects_never_abort:
    where: human_force_limit > 12
    at_end: not abort
"""


@pytest.fixture(scope="module")
def traces(tmp_path_factory):
    folder = tmp_path_factory.mktemp("vectorised")
    pf, scenarios, configs = drawn_configs(folder, "forms.props.yaml", FORMS, 2, 60)
    results = run_trials(configs)
    return pf, [Trace(r, pf.shape, human_values(s.partner, folder)) for r, s in zip(results, scenarios)]


def test_array_verdicts_equal_the_period_by_period_verdicts(traces):
    pf, trials = traces
    batch = Batch(trials)
    verdicts = {p.name: check(p, batch) for p in pf.properties}
    broken = set()
    for i, trace in enumerate(trials):
        for name, scalar in check_trace(pf, trace).items():
            v = verdicts[name]
            if scalar == "n/a":
                assert not v.applies[i], (name, i)
                continue
            assert v.applies[i], (name, i)
            assert bool(v.violated[i]) == (scalar is not None), (name, i)
            if scalar is not None:
                broken.add(name)
                assert v.row[i] - batch.starts[i] == scalar.row, (name, i)
                assert v.messages[i] == scalar.line(), (name, i)
    assert {"never_disagrees", "commits_soon", "relaxes_after_a_push"} <= broken  # every form was exercised


def test_a_batch_of_one_trial_gives_that_trials_verdicts(traces):
    pf, trials = traces
    whole = Batch(trials)
    for i in (0, 7, len(trials) - 1):
        alone = Batch([trials[i]])
        for prop in pf.properties:
            a, w = check(prop, alone), check(prop, whole)
            assert (bool(a.applies[0]), bool(a.violated[0])) == (bool(w.applies[i]), bool(w.violated[i]))


def test_a_written_violation_breaks_the_property_again_when_run(tmp_path):
    props = tmp_path / "forms.props.yaml"
    props.write_text(FORMS.format(chart=os.path.relpath(behaviours_dir() / "hard.yaml", tmp_path)))
    report = estimate(behaviours_dir() / "hard.yaml", props, trials=24, seed=5, out=tmp_path / "written", write=True)
    result = next(r for r in report.results if r.name == "never_disagrees")
    assert result.violating and set(result.written) == set(result.violating)
    assert "population 'lab'" in " ".join(report.population)  # what the number is about
    pf = load_properties(props)
    i = result.violating[0]
    path = Path(result.written[i])
    text = path.read_text()
    assert "subject: typical" in text and "force_limit:" in text  # the new subject, value by value
    trace = Trace(run_text(text, path.resolve()), pf.shape, human_values(Sampler(pf.space, tmp_path).draw(5, i).partner,
                                                                        tmp_path))
    again = pf.property("never_disagrees").check(trace)
    assert again is not None and again.line() == result.messages[i]
