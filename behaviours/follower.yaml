# yaml-language-server: $schema=../statecharts/schema.json
# Follower (paper, "High-Level Reasoning", Follower; Fig. "State machines representing the HLC" (b)).
# "This module builds on the KCG with an added human intent perception block ... [it] accumulates
# the output of the intent recognizer, and when the timer threshold is met it switches to KCG by
# selecting the most likely goal. ... the Follower controller does not require g_R as an input."
statechart: follower
doc: Follow passively while perceiving the human's intent; then carry the tray to the most likely goal (KCG).
uses: common
parameters:
  perceive_time:
    value: 1.0           # s of non-idle intent evidence before choosing a goal: the paper's timer threshold
    source: {assumption: "the paper's timer threshold 'is designed to emulate the open-loop behavior of the human to have enough time to perceive the partner's intent' (Follower) and has no value: 5 x T_transient, a few human reaction times of evidence"}
tags:        # what the dwell statistics count
  perception: [perceive]
outcomes:    # paper: the tray must end on the human's goal (a human with no goal: the one it chose, any if it never chose)
  - {final: commit.abort, class: abort, reason: the human overpowered the robot (stretch force above F_abort)}
  - {final: [stalemate, commit.stalemate], class: stalemate, reason: nobody led to a goal site within stalemate_time}
  - {goal: human, class: success, reason: the tray ended on the human's goal}
  - {class: failure, reason: the tray did not end on the human's goal}
initial: perceive
states:
  perceive:
    doc: Human intent perception block. F_ref = 0 (passive admittance, the robot follows) while the recogniser's output accumulates.
    enter: [release, reset_intent]
    during: [drop_intent_after_idle(action_gap), accumulate_intent]
    source: {paper: "The human intent perception block accumulates the output of the intent recognizer", section: Follower}
    transitions:
      - to: commit
        when: evidence_time >= perceive_time and likely_goal != none
        doc: the timer threshold is met; select the most likely goal
        source: {paper: "The human intent perception block accumulates the output of the intent recognizer, and when the timer threshold is met it switches to KCG by selecting the most likely goal.", section: Follower}
      - to: on_goal_site
        when: at_any_goal()
        doc: the human carried the tray onto a goal site before the robot chose one
        source: {paper: "The third beep was played when the object reached one of the goal locations.", section: Hardware Setup}
      - to: stalemate
        after: stalemate_time
        doc: "nobody leads: no intent to perceive within stalemate_time"
        source: {assumption: "not in the paper: with nobody leading there is no intent to perceive, and the Follower stops after stalemate_time rather than wait forever"}
  commit:
    doc: KCG toward the goal perceived as most likely when the threshold was met (bound on entry). A misread or a
      changed human goal still ends, in Forced Termination.
    include: kcg
    with: {robot_goal: likely_goal}
  on_goal_site:
    doc: The tray is on a goal site before the perception block chose a goal; the protocol ends the trial there.
    final: true
  stalemate:
    doc: No human intent perceived within stalemate_time (nobody leads); the robot gradually stops.
    enter: [abort_ramp]
    final: true
