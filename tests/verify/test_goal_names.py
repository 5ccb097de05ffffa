"""A violation shows goals by name, as the properties and configs write them (g1, ..., none)."""

from proactive_hri.runtime.verify import Scenario, load_properties, run_scenario


def test_a_violation_names_goals(tmp_path):
    (tmp_path / "p.props.yaml").write_text(
        "behaviour: kcg\n"
        "given: {robot_goal: [g2], partner: {kind: human, commitment: hard, goal: [same], subject: [typical]}}\n"
        "properties:\n"
        "  never_on_the_robots_goal:\n"
        "    at_end: goal_reached != robot_goal and intent != robot_goal\n", encoding="utf-8")
    props = load_properties(tmp_path / "p.props.yaml")
    trace = run_scenario(Scenario(robot_goal="g2", partner={"kind": "human", "commitment": "hard", "goal": "g2",
                                                             "population": "population", "subject": "typical"}), "kcg")
    violation = props.property("never_on_the_robots_goal").check(trace)
    assert violation is not None
    assert "goal_reached = g2" in violation.message and "robot_goal = g2" in violation.message, violation.message
    assert "intent = " in violation.message and "intent = 1" not in violation.message, violation.message
