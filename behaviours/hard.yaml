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
  robot_goal:
    value: null           # the robot's goal g_R (g1, g2, ...); bound by the trial (robot_goal)
    source: {paper: "Each state machine is triggered according to a predefined robot goal g_R and responds to human intent feedback", section: Architecture}
  hard_odds:
    value: {weak: 0.1, medium: 0.3, strong: 0.6}   # level odds
    source: {assumption: "the paper: 'the hard goal controller is more likely to sample (mu_H) at a strong level than a soft goal controller (mu_S)' (Robot Force Sampling), without odds: strong the likeliest, 0.6"}
  ramp_up:
    value: 4.0            # N/s, |F_ref| rise in disagreement with the tray at rest
    source: {assumption: "the paper: in conflict 'the magnitude of F_ref increases' (Hard Goal), at no stated rate: F_min to F_max in 2.5 s with the tray at rest; the paper's disagreements last 1.44 s on average (Switching Frequency), so most end before the robot pushes its hardest"}
  ramp_up_max:
    value: 8.0            # N/s, fastest rise, when the tray moves away from g_R
    source: {assumption: "2 x ramp_up, the rise when the tray moves away from the goal: the paper's 'The rate of increase depends on the current speed towards robot goal g_R' (Hard Goal) gives no law, so a linear one in the speed, clipped to [0, ramp_up_max]"}
  ramp_speed_ref:
    value: 0.2            # m/s, speed toward g_R at which the rise stops
    source: {assumption: "the free speed of the tray under a 6 N push, 6 N / B_x = 0.2 m/s (common.yaml): moving toward g_R that fast, the robot need not push harder"}
  ramp_down:
    value: 2.0            # N/s, |F_ref| fall in agreement
    source: {assumption: "the paper: otherwise (g_R = g_H) F_ref 'decreases' (Hard Goal), at no stated rate: half of ramp_up, the robot yields slower than it insists"}
  switch_hold:
    value: 0.3            # s a (dis)agreement must persist before the cycle switches
    source: {assumption: "the paper credits 'accurate tuning of timer thresholds' for its few false switches (Switching Frequency) without values: a human reaction time (cf. T_transient = 0.2 s), so a misread sample does not switch the cycle; also the non-idle readings the perception step votes over"}
  agree_hold:
    value: 1.0            # s of agreement before KCG, which then waits for an active, agreeing human
    source: {assumption: "no value in the paper: 1 s of agreement, below its mean agreement dwell of 1.37 s in Hard goal (Switching Frequency), a dwell that includes the wait for an active, agreeing human"}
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
    initial: perceive
    states:
      perceive:
        doc: >-
          A short perception step, as the Follower's perception block: |F_ref| holds while the recogniser's
          non-idle readings of the human's action accumulate (those an idle spell of action_gap separates from
          the present are dropped); switch_hold s of them pick the phase by their vote.
        enter: reset_intent
        during: [drop_intent_after_idle(action_gap), accumulate_intent]
        source: {assumption: "the perception step before the agreement-disagreement cycle is not in the paper's method; it is read from a result (Switching Frequency: 'the hard goal controller made one transition in 8 out of 10 cases, and no transitions in the remaining 2 cases', impossible if every conflict must first leave agreement): the cycle enters whichever phase the first sustained readings support"}
        transitions:
          - to: agreement
            when: evidence_time >= switch_hold and likely_goal != none and likely_goal == aimed_goal
            doc: "the readings say g_H = g_R"
            source: {assumption: "the perception step's vote (not in the paper's method): switch_hold s of non-idle readings, most of them for the aimed goal, enter agreement, as 'otherwise (g_R = g_H) decreases' (Hard Goal) would have it"}
          - to: disagreement
            when: evidence_time >= switch_hold and likely_goal != none and likely_goal != aimed_goal
            doc: "the readings say g_H != g_R"
            source: {assumption: "the perception step's vote (not in the paper's method): switch_hold s of non-idle readings, most of them for another goal, enter disagreement, as 'If a conflict is perceived via intent recognition at each control step (g_R != g_H), then the magnitude of F_ref increases' (Hard Goal) would have it"}
      agreement:
        doc: g_H = g_R, or the human is idle after agreeing; |F_ref| decreases.
        during: ramp_force(-ramp_down)
        transitions:
          - to: disagreement
            when: conflict and conflict_for >= switch_hold
            doc: intent recognition perceives g_H != g_R
            source: {paper: "If a conflict is perceived via intent recognition at each control step (g_R != g_H), then the magnitude of F_ref increases, otherwise (g_R = g_H) decreases.", section: Hard Goal}
          - to: commit
            after: agree_hold
            when: human_active and intent == aimed_goal and stretch <= F_abort
            doc: sustained agreement, the human active and agreeing; the negotiated goal settled at g_R (the abort check of negotiate takes precedence)
            source: {assumption: "the paper: 'KCG is invoked when the two agents agree on a goal' (Known Common Goal (KCG)); that the agreement must hold for agree_hold with an active human who reads as the aimed goal (an idle partner has agreed to nothing) is this reproduction's reading, after Hard Goal Controller: 'Shortly after, the negotiated goal settles at g_1, the controller transitions to the KCG mode'"}
      disagreement:
        doc: g_H != g_R; |F_ref| increases, faster the less the tray moves toward g_R.
        during: ramp_force(clip(ramp_up * (1 - speed_to_goal / ramp_speed_ref), 0, ramp_up_max))
        transitions:
          - to: agreement
            when: not conflict and no_conflict_for >= switch_hold
            doc: the human gives up and follows the robot's lead
            source: {paper: "At around 2 seconds, the human partner decides to give up and follow the robot lead; the controller appropriately transitions to the agreement phase.", section: Hard Goal Controller}
    transitions:
      # one line: proactive bench --verify plants a failure by moving it into the carry
      - {to: abort, when: stretch > F_abort, doc: the human overpowers the robot (stretch force above the safety threshold), source: {paper: "If a human applies an excessive amount of force and overpowers the robot, the state machine transitions to the abort state, where the robot will gradually slow down and stop.", section: Hard Goal}}
      - to: stalemate
        after: stalemate_time
        doc: the negotiation does not settle; stop rather than push forever
        source: {assumption: "the stalemate timer is not in the paper, whose trials all ended on a goal site or in an abort: a negotiation neither agent gives in to stops after stalemate_time, where people would 'restart the interaction' (Hard Goal)"}
      - to: on_goal_site
        when: at_any_goal()
        doc: the tray reached a goal site before the negotiation settled
        source: {paper: "The third beep was played when the object reached one of the goal locations.", section: Hardware Setup}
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
