# yaml-language-server: $schema=../statecharts/schema.json
# Hard goal (paper, "High-Level Reasoning", Hard Goal; Fig. "State machines representing the HLC" (c)).
# "First, the robot initializes the action force in the direction of the robot's goal. If a conflict
# is perceived via intent recognition at each control step (g_R != g_H), then the magnitude of F_ref
# increases, otherwise (g_R = g_H) decreases. The rate of increase depends on the current speed
# towards robot goal g_R." Stretch force above the abort threshold -> abort (gradual stop).
statechart: hard
doc: Insist on the robot's goal; escalate |F_ref| while the human disagrees, relax while they agree, then KCG.
uses: common
parameters:
  robot_goal: null                                   # the robot's goal g_R (g1, g2, ...); bound by the trial (robot_goal)
  hard_odds: {weak: 0.1, medium: 0.3, strong: 0.6}   # level odds; paper: hard "is more likely to sample ... at a strong level" (values chosen)
  ramp_up: 4.0          # N/s, |F_ref| rise in disagreement with the tray at rest (chosen: F_min -> F_max in 2.5 s; the paper's disagreements last 1.44 s on average)
  ramp_up_max: 8.0      # N/s, fastest rise, when the tray moves away from g_R (chosen: 2 x ramp_up)
  ramp_speed_ref: 0.2   # m/s, speed toward g_R at which the rise stops (chosen: the free speed 6 N / B_x = 0.2 m/s of common.yaml)
  ramp_down: 2.0        # N/s, |F_ref| fall in agreement (chosen: half of ramp_up, the robot yields slower than it insists)
  switch_hold: 0.3      # s a (dis)agreement must persist before the cycle switches: the paper's "timer thresholds" that
                        # make it robust against misread samples (chosen: a human reaction time, cf. T_transient = 0.2 s);
                        # also the non-idle readings the perception step votes over before entering the cycle
  agree_hold: 1.0       # s of agreement before KCG, which then waits for an active, agreeing human (chosen; the paper's mean agreement dwell is 1.37 s)
constraints:
  - check: switch_hold < agree_hold
    doc: a disagreement must be able to register before sustained agreement commits, else conflicts go unseen
tags:        # what the dwell and switch statistics count
  perception: [negotiate.perceive]
  agreement: [negotiate.agreement]
  disagreement: [negotiate.disagreement]
outcomes:    # paper: the tray must end on the robot's goal; a safety abort is not a failure
  - {final: [abort, commit.abort], class: abort, reason: the human overpowered the robot (stretch force above F_abort)}
  - {final: [stalemate, commit.stalemate], class: stalemate, reason: neither agent gave in within stalemate_time}
  - {goal: robot, class: success, reason: the tray ended on the robot's goal}
  - {class: failure, reason: the robot did not reach its goal}
initial: negotiate
states:
  negotiate:
    doc: The agreement-disagreement cycle toward g_R. F_ref starts toward g_R, its magnitude drawn favouring strong.
    enter: [aim(robot_goal), sample_force(hard_odds)]
    # paper (Results, Switching Frequency): "the hard goal controller made one transition in 8 out of 10
    # cases, and no transitions in the remaining 2 cases" -- impossible if every conflict must first
    # leave agreement; so the cycle enters from a short perception step, whichever phase the first
    # sustained reading supports ("If a conflict is perceived via intent recognition ... then the
    # magnitude of F_ref increases, otherwise ... decreases", High-Level Reasoning, Hard Goal).
    initial: perceive
    states:
      perceive:
        doc: >-
          A short perception step, as the Follower's perception block: |F_ref| holds while the recogniser's
          non-idle readings of the human's action accumulate (those an idle spell of action_gap separates from
          the present are dropped); switch_hold s of them pick the phase by their vote.
        enter: reset_intent
        during: [drop_intent_after_idle(action_gap), accumulate_intent]
        transitions:
          - {to: agreement, when: evidence_time >= switch_hold and likely_goal != none and likely_goal == aimed_goal, doc: "the readings say g_H = g_R"}
          - {to: disagreement, when: evidence_time >= switch_hold and likely_goal != none and likely_goal != aimed_goal, doc: "the readings say g_H != g_R"}
      agreement:
        doc: g_H = g_R, or the human is idle after agreeing; |F_ref| decreases.
        during: ramp_force(-ramp_down)
        transitions:
          - {to: disagreement, when: conflict and conflict_for >= switch_hold, doc: intent recognition perceives g_H != g_R}
          # paper (High-Level Reasoning, KCG): "KCG is invoked when the two agents agree on a goal": an
          # idle partner has agreed to nothing, so KCG waits, after agree_hold, for an active human who reads
          # as the aimed goal (Results, Hard Goal: the human "decides to give up and follow the robot lead ...
          # Shortly after, the negotiated goal settles at g_1, the controller transitions to the KCG mode").
          - to: commit
            after: agree_hold
            when: human_active and intent == aimed_goal and stretch <= F_abort
            doc: sustained agreement, the human active and agreeing; the negotiated goal settled at g_R (the abort check of negotiate takes precedence)
      disagreement:
        doc: g_H != g_R; |F_ref| increases, faster the less the tray moves toward g_R.
        during: ramp_force(clip(ramp_up * (1 - speed_to_goal / ramp_speed_ref), 0, ramp_up_max))
        transitions:
          - {to: agreement, when: not conflict and no_conflict_for >= switch_hold, doc: the human gives up and follows the robot's lead}
    transitions:
      - {to: abort, when: stretch > F_abort, doc: the human overpowers the robot (stretch force above the safety threshold)}
      - {to: stalemate, after: stalemate_time, doc: the negotiation does not settle; stop rather than push forever}
      - {to: on_goal_site, when: at_any_goal(), doc: the tray reached a goal site before the negotiation settled}
  commit:
    doc: KCG toward g_R.
    include: kcg
    with: {robot_goal: robot_goal}
  abort:
    doc: Safety abort; the robot gradually slows down and stops.
    enter: [abort_ramp]
    final: true
  stalemate:
    doc: Neither agent gave in within stalemate_time; the robot gradually slows down and stops (counted as a stop, not an overpowering).
    enter: [abort_ramp]
    final: true
  on_goal_site:
    doc: The tray is on a goal site while still negotiating; the protocol ends the trial there (third beep).
    enter: [release]
    final: true
