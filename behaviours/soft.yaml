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
  robot_goal:
    value: null           # the robot's goal g_R (g1, g2, ...); bound by the trial (robot_goal)
    source: {paper: "Each state machine is triggered according to a predefined robot goal g_R and responds to human intent feedback", section: Architecture}
  soft_odds:
    value: {weak: 0.3, medium: 0.5, strong: 0.2}   # level odds
    source: {assumption: "the paper: 'the hard goal controller is more likely to sample (mu_H) at a strong level than a soft goal controller (mu_S)' (Robot Force Sampling), without odds: strong at 0.2, against hard's 0.6"}
  ramp_up:
    value: 3.0            # N/s, |F_ref| rise in disagreement with the tray at rest
    source: {assumption: "the paper gives no rate: gentler than hard's 4 N/s, as a soft goal 'can be given up and the partner followed instead' (Approach)"}
  ramp_up_max:
    value: 6.0            # N/s, fastest rise, when the tray moves away from the aimed goal
    source: {assumption: "2 x ramp_up, the rise when the tray moves away from the goal: the paper's 'The rate of increase depends on the current speed towards robot goal g_R' (Hard Goal) gives no law, so a linear one in the speed, clipped to [0, ramp_up_max]"}
  ramp_speed_ref:
    value: 0.2            # m/s, speed toward the aimed goal at which the rise stops
    source: {assumption: "the free speed of the tray under a 6 N push, 6 N / B_x = 0.2 m/s (common.yaml), as hard"}
  ramp_down:
    value: 2.0            # N/s, |F_ref| fall in agreement
    source: {assumption: "the paper: otherwise (g_R = g_H) F_ref 'decreases' (Hard Goal), at no stated rate: as hard"}
  switch_hold:
    value: 0.3            # s a (dis)agreement must persist before the cycle switches
    source: {assumption: "the paper credits 'accurate tuning of timer thresholds' for its few false switches (Switching Frequency) without values: a human reaction time (cf. T_transient = 0.2 s), so a misread sample does not switch the cycle; also the non-idle readings the perception step votes over"}
  agree_hold:
    value: 1.0            # s of agreement before KCG, which then waits for an active, agreeing human
    source: {assumption: "no value in the paper: 1 s of agreement, as hard, below its mean soft agreement dwell of 1.6 s (Switching Frequency)"}
  ahg_patience:
    value: 2.0            # s in AHG disagreement before switching to Follower
    source: {assumption: "the paper: 'if the robot misinterprets the human goal and spends too much time in the disagreement state, the robot switches to the Follower mode' (Soft Goal), without a time: more than twice its mean soft disagreement dwell of 0.9 s (Switching Frequency)"}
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
            when: human_active and intent == aimed_goal and stretch <= F_C
            doc: sustained agreement on g_R, the human active and agreeing (the stretch checks of negotiate take precedence)
            source: {assumption: "the paper: 'KCG is invoked when the two agents agree on a goal' (Known Common Goal (KCG)); that the agreement must hold for agree_hold with an active human who reads as the aimed goal (an idle partner has agreed to nothing) is this reproduction's reading, after Hard Goal Controller: 'Shortly after, the negotiated goal settles at g_1, the controller transitions to the KCG mode'"}
      disagreement:
        doc: g_H != g_R; |F_ref| increases, faster the less the tray moves toward g_R. The readings keep accumulating (perceive's with them) for AHG's vote.
        during:
          - ramp_force(clip(ramp_up * (1 - speed_to_goal / ramp_speed_ref), 0, ramp_up_max))
          - accumulate_intent
        transitions:
          - to: agreement
            when: not conflict and no_conflict_for >= switch_hold
            doc: the human gives up and follows
            source: {paper: "In the conflicting phase, the controller correctly increases the F_act in a disagreement mode and switches to the agreement phase as soon as the human partner decides to give up", section: Soft Goal Controller}
    transitions:
      - to: abort
        when: stretch > F_abort
        doc: safety abort (stretch force above the abort threshold)
        source: {paper: "If a human applies an excessive amount of force and overpowers the robot, the state machine transitions to the abort state, where the robot will gradually slow down and stop.", section: Hard Goal}
      - to: ahg
        when: stretch > F_C
        doc: "large stretch force, below abort: attempt the human's goal"
        source: {paper: "AHG is triggered if the stretch force F_str becomes large (but not large enough for abort). This threshold parameter is denoted as F^C.", section: Soft Goal}
      - to: stalemate
        after: stalemate_time
        doc: the negotiation does not settle; stop rather than push forever
        source: {assumption: "the stalemate timer is not in the paper, whose trials all ended on a goal site or in an abort: a negotiation neither agent gives in to stops after stalemate_time, where people would 'restart the interaction' (Hard Goal)"}
      - to: on_goal_site
        when: at_any_goal()
        doc: the tray reached a goal site before the negotiation settled
        source: {paper: "The third beep was played when the object reached one of the goal locations.", section: Hardware Setup}
  ahg:
    doc: Attempt Human Goal. F_ref turns to the human goal the negotiation's readings voted for; the same cycle runs toward it.
    enter: [adopt_perceived_goal]
    source: {assumption: "the paper: 'When triggering the AHG, the robot sets its goal to the perceived human intent' (Soft Goal); that this is the vote of the readings accumulated over the negotiation (the robot's own goal left out), not the one sample read as the stretch force crossed F^C, is this reproduction's reading"}
    initial: perceive   # "invokes the familiar agreement-disagreement cycle" (Soft Goal): entered as negotiate's is
    states:
      perceive:
        doc: >-
          A short perception step, as the Follower's perception block: |F_ref| holds while the recogniser's
          non-idle readings of the human's action accumulate (those an idle spell of action_gap separates from
          the present are dropped); switch_hold s of them pick the phase by their vote.
        enter: reset_intent
        during: [drop_intent_after_idle(action_gap), accumulate_intent]
        source: {assumption: "the perception step before the agreement-disagreement cycle is not in the paper's method; AHG 'invokes the familiar agreement-disagreement cycle' (Soft Goal), so it enters the cycle as negotiate does, and negotiate's step is read from a result (Switching Frequency: 'the hard goal controller made one transition in 8 out of 10 cases, and no transitions in the remaining 2 cases', impossible if every conflict must first leave agreement): the cycle enters whichever phase the first sustained readings support"}
        transitions:
          - to: agreement
            when: evidence_time >= switch_hold and likely_goal != none and likely_goal == aimed_goal
            doc: "the readings say g_H = the adopted goal"
            source: {assumption: "the perception step's vote (not in the paper's method): switch_hold s of non-idle readings, most of them for the aimed goal, enter agreement, as 'otherwise (g_R = g_H) decreases' (Hard Goal) would have it"}
          - to: disagreement
            when: evidence_time >= switch_hold and likely_goal != none and likely_goal != aimed_goal
            doc: "the readings say g_H != the adopted goal"
            source: {assumption: "the perception step's vote (not in the paper's method): switch_hold s of non-idle readings, most of them for another goal, enter disagreement, as 'If a conflict is perceived via intent recognition at each control step (g_R != g_H), then the magnitude of F_ref increases' (Hard Goal) would have it"}
      agreement:
        doc: The human agrees with the adopted goal; |F_ref| decreases.
        during: ramp_force(-ramp_down)
        transitions:
          - to: disagreement
            when: conflict and conflict_for >= switch_hold
            doc: the human's intent differs from the adopted goal
            source: {paper: "When triggering the AHG, the robot sets its goal to the perceived human intent and invokes the familiar agreement-disagreement cycle.", section: Soft Goal}
          - to: commit_human
            after: agree_hold
            when: human_active and intent == aimed_goal and stretch <= F_abort
            doc: the human intent was interpreted correctly (an active human agrees with it); KCG toward it
            source: {assumption: "the paper: 'If the robot interprets the human intent correctly then the subtask terminates by transitioning to the KCG mode' (Soft Goal); that it is so interpreted once an active human reads as the adopted goal for agree_hold is this reproduction's reading, as in negotiate's way to KCG"}
      disagreement:
        doc: The adopted goal was misread, or the human changed it; |F_ref| increases.
        during: ramp_force(clip(ramp_up * (1 - speed_to_goal / ramp_speed_ref), 0, ramp_up_max))
        transitions:
          - to: agreement
            when: not conflict and no_conflict_for >= switch_hold
            source: {paper: "When triggering the AHG, the robot sets its goal to the perceived human intent and invokes the familiar agreement-disagreement cycle.", section: Soft Goal}
          - to: follow
            after: ahg_patience
            when: conflict and stretch <= F_abort
            doc: too much time in disagreement; re-interpret the human as a Follower (the abort check of ahg takes precedence)
            source: {paper: "However, if the robot misinterprets the human goal and spends too much time in the disagreement state, the robot switches to the Follower mode, trying to re-interpret human intent.", section: Soft Goal}
    transitions:
      - to: abort
        when: stretch > F_abort
        doc: safety abort
        source: {paper: "If a human applies an excessive amount of force and overpowers the robot, the state machine transitions to the abort state, where the robot will gradually slow down and stop.", section: Hard Goal}
      - to: stalemate
        after: stalemate_time
        doc: the attempt does not settle either; stop
        source: {assumption: "the stalemate timer is not in the paper, whose trials all ended on a goal site or in an abort: a negotiation neither agent gives in to stops after stalemate_time, where people would 'restart the interaction' (Hard Goal)"}
      - to: on_goal_site
        when: at_any_goal()
        doc: the tray reached a goal site during the attempt
        source: {paper: "The third beep was played when the object reached one of the goal locations.", section: Hardware Setup}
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
