"""A property that holds whatever a trial does, or that no scenario meets, proved nothing: `vacuous`, not `passed`."""

from __future__ import annotations

from pathlib import Path

from proactive_hri.runtime.verify import verify

ROOT = Path(__file__).resolve().parents[2]

PROPS = """behaviour: {chart}
given:
  robot_goal: g2
  partner: {{kind: human, commitment: hard, goal: same, subject: typical}}
  seed: [0, 3]
  duration: 10
properties:
  ends_in_a_final_state:
    at_end: final
  tautology:
    always: 1 < 2
  never_false:
    never: 2 < 1
  trigger_never_true:
    whenever: false
    then: stretch > 1000
    within: 0
  nobody_meets_where:
    where: partner_goal != robot_goal
    at_end: goal_reached == robot_goal
"""


def test_tautologies_and_unmet_wheres_are_vacuous_and_do_not_fail_the_run(tmp_path):
    path = tmp_path / "kcg.props.yaml"
    path.write_text(PROPS.format(chart=ROOT / "behaviours" / "kcg.yaml"))
    report = verify(ROOT / "behaviours" / "kcg.yaml", path, examples=3, database=None, out=tmp_path / "out", plot=False)
    status = {r.name: r.status for r in report.results}
    assert status == {"ends_in_a_final_state": "passed", "tautology": "vacuous", "never_false": "vacuous",
                      "trigger_never_true": "vacuous", "nobody_meets_where": "vacuous"}, status
    reasons = {r.name: r.violation for r in report.results}
    assert "holds whatever the trial does" in reasons["tautology"]
    assert "never checked" in reasons["nobody_meets_where"]
    assert not report.failed
