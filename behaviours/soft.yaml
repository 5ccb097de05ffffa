# yaml-language-server: $schema=../statecharts/schema.json
# Soft goal (paper, "High-Level Reasoning", Soft Goal; Fig. "State machines representing the HLC" (d)).
# As Hard goal, plus the subtask Attempt Human Goal (AHG): "AHG is triggered if the stretch force
# F_str becomes large (but not large enough for abort). This threshold parameter is denoted as F^C.
# When triggering the AHG, the robot sets its goal to the perceived human intent and invokes the
# familiar agreement-disagreement cycle. However, if the robot misinterprets the human goal and
# spends too much time in the disagreement state, the robot switches to the Follower mode ... If the
# robot interprets the human intent correctly then the subtask terminates by transitioning to the KCG mode."
statechart: soft
doc: Take the initiative toward the robot's goal, but defer to the human (AHG) when the stretch force exceeds F_C.
uses: common
parameters:
  robot_goal: null                                   # the robot's goal g_R (g1, g2, ...); bound by the trial (robot_goal)
  soft_odds: {weak: 0.3, medium: 0.5, strong: 0.2}   # level odds; paper: soft is less likely than hard to sample strong (values chosen)
  ramp_up: 3.0          # N/s, |F_ref| rise in disagreement with the tray at rest (chosen: gentler than hard's 4 N/s)
  ramp_up_max: 6.0      # N/s, fastest rise, when the tray moves away from the aimed goal (chosen: 2 x ramp_up)
  ramp_speed_ref: 0.2   # m/s, speed toward the aimed goal at which the rise stops (chosen: free speed 6 N / B_x of common.yaml)
  ramp_down: 2.0        # N/s, |F_ref| fall in agreement (chosen, as hard)
  switch_hold: 0.3      # s a (dis)agreement must persist before the cycle switches: the paper's "timer thresholds" that
                        # make it robust against misread samples (chosen: a human reaction time, cf. T_transient = 0.2 s);
                        # also the non-idle readings the perception step votes over before entering the cycle
  agree_hold: 1.0       # s of agreement before KCG, which then waits for an active, agreeing human (chosen; the paper's mean soft agreement dwell is 1.6 s)
  ahg_patience: 2.0     # s in AHG disagreement before switching to Follower: "too much time in the disagreement state"
                        # (chosen: > 2 x the paper's mean soft disagreement dwell of 0.9 s)
constraints:
  - check: switch_hold < agree_hold
    doc: a disagreement must be able to register before sustained agreement commits, else conflicts go unseen
  - check: F_C < F_abort
    doc: "paper: AHG starts on a large stretch force, but not large enough for abort"
tags:        # what the dwell and switch statistics count (the Follower mode brings its own perception tag)
  perception: [negotiate.perceive, ahg.perceive]
  agreement: [negotiate.agreement, ahg.agreement]
  disagreement: [negotiate.disagreement, ahg.disagreement]
outcomes:    # paper: the robot's or the human's goal if the human is soft, the robot's if it has none, the human's if hard
  - final: [abort, commit.abort, commit_human.abort, follow.commit.abort]
    class: abort
    reason: the human overpowered the robot (stretch force above F_abort)
  - final: [stalemate, commit.stalemate, commit_human.stalemate, follow.stalemate, follow.commit.stalemate]
    class: stalemate
    reason: nobody reached a goal site within stalemate_time
  - {human: soft, goal: [robot, human], class: success, reason: the tray ended on the robot's or the soft human's goal}
  - {human: soft, class: failure, reason: "misunderstanding: the tray ended on neither agent's goal"}
  - {human: none, goal: robot, class: success, reason: the tray ended on the robot's goal (the human had none)}
  - {human: none, class: failure, reason: deferred to a human with no goal}
  - {human: hard, goal: human, class: success, reason: the tray ended on the hard human's goal}
  - {human: hard, class: failure, reason: the robot did not yield to the hard human's goal}
initial: negotiate
states:
  negotiate:
    doc: The agreement-disagreement cycle toward g_R, as in Hard goal, with the magnitude drawn from soft odds.
    enter: [aim(robot_goal), sample_force(soft_odds)]
    # paper (Results, Switching Frequency): "the hard goal controller made one transition in 8 out of 10
    # cases, and no transitions in the remaining 2 cases", and soft's rate was lower still (0.7) --
    # impossible if every conflict must first leave agreement; so, as in Hard goal, the cycle enters
    # from a short perception step, whichever phase the first sustained reading supports ("If a
    # conflict is perceived via intent recognition ... then the magnitude of F_ref increases,
    # otherwise ... decreases", High-Level Reasoning, Hard Goal).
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
            when: human_active and intent == aimed_goal and stretch <= F_C
            doc: sustained agreement on g_R, the human active and agreeing (the stretch checks of negotiate take precedence)
      disagreement:
        doc: g_H != g_R; |F_ref| increases, faster the less the tray moves toward g_R. The readings keep accumulating (perceive's with them) for AHG's vote.
        during:
          - ramp_force(clip(ramp_up * (1 - speed_to_goal / ramp_speed_ref), 0, ramp_up_max))
          - accumulate_intent
        transitions:
          - {to: agreement, when: not conflict and no_conflict_for >= switch_hold, doc: the human gives up and follows}
    transitions:
      - {to: abort, when: stretch > F_abort, doc: safety abort (stretch force above the abort threshold)}
      - {to: ahg, when: stretch > F_C, doc: "large stretch force, below abort: attempt the human's goal"}
      - {to: stalemate, after: stalemate_time, doc: the negotiation does not settle; stop rather than push forever}
      - {to: on_goal_site, when: at_any_goal(), doc: the tray reached a goal site before the negotiation settled}
  ahg:
    doc: Attempt Human Goal. F_ref turns to the human goal the negotiation's readings voted for; the same cycle runs toward it.
    # paper (High-Level Reasoning, Soft Goal): "When triggering the AHG, the robot sets its goal to the
    # perceived human intent": the intent perceived over the disagreement, the vote of its readings (the
    # robot's own goal left out), not the one sample read as the stretch force crossed F^C.
    enter: [adopt_perceived_goal]
    initial: perceive   # "invokes the familiar agreement-disagreement cycle" (Soft Goal): entered as negotiate's is
    states:
      perceive:
        doc: >-
          A short perception step, as the Follower's perception block: |F_ref| holds while the recogniser's
          non-idle readings of the human's action accumulate (those an idle spell of action_gap separates from
          the present are dropped); switch_hold s of them pick the phase by their vote.
        enter: reset_intent
        during: [drop_intent_after_idle(action_gap), accumulate_intent]
        transitions:
          - {to: agreement, when: evidence_time >= switch_hold and likely_goal != none and likely_goal == aimed_goal, doc: "the readings say g_H = the adopted goal"}
          - {to: disagreement, when: evidence_time >= switch_hold and likely_goal != none and likely_goal != aimed_goal, doc: "the readings say g_H != the adopted goal"}
      agreement:
        doc: The human agrees with the adopted goal; |F_ref| decreases.
        during: ramp_force(-ramp_down)
        transitions:
          - {to: disagreement, when: conflict and conflict_for >= switch_hold, doc: the human's intent differs from the adopted goal}
          - to: commit_human
            after: agree_hold
            when: human_active and intent == aimed_goal and stretch <= F_abort
            doc: the human intent was interpreted correctly (an active human agrees with it); KCG toward it
      disagreement:
        doc: The adopted goal was misread, or the human changed it; |F_ref| increases.
        during: ramp_force(clip(ramp_up * (1 - speed_to_goal / ramp_speed_ref), 0, ramp_up_max))
        transitions:
          - {to: agreement, when: not conflict and no_conflict_for >= switch_hold}
          - to: follow
            after: ahg_patience
            when: conflict and stretch <= F_abort
            doc: too much time in disagreement; re-interpret the human as a Follower (the abort check of ahg takes precedence)
    transitions:
      - {to: abort, when: stretch > F_abort, doc: safety abort}
      - {to: stalemate, after: stalemate_time, doc: the attempt does not settle either; stop}
      - {to: on_goal_site, when: at_any_goal(), doc: the tray reached a goal site during the attempt}
  commit:
    doc: KCG toward g_R (the robot's goal prevailed).
    include: kcg
    with: {robot_goal: robot_goal}
  commit_human:
    doc: KCG toward the adopted human goal (the robot deferred).
    include: kcg
    with: {robot_goal: aimed_goal}
  follow:
    doc: Follower mode, trying to re-interpret the human's intent.
    include: follower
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
