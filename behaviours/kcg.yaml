# yaml-language-server: $schema=../statecharts/schema.json
# Known Common Goal (paper, "High-Level Reasoning", KCG; Fig. "State machines representing the HLC" (a)).
# "KCG is invoked when the two agents agree on a goal. The controller simply generates a static
# F_ref towards g_i and stops when the target is achieved ... it stops at any other goal location
# in case a user decides to overpower the robot." It is a sub-block of Follower, Hard and Soft.
statechart: kcg
doc: Both agents agree on the goal; push toward it with a static F_ref until the tray is on a goal site.
uses: common
parameters:
  robot_goal:
    value: null            # the goal to carry to (g1, g2, ...); bound by the trial or the including chart
    source: {paper: "The controller simply generates a static F_ref towards g_i and stops when the target is achieved", section: Known Common Goal (KCG)}
  kcg_odds:
    value: {weak: 0.8, medium: 0.15, strong: 0.05}   # level odds
    source: {assumption: "the paper: 'The KCG mode mostly samples from the weak level' (Robot Force Sampling), without odds: 0.8 weak"}
outcomes:   # how a trial of KCG alone is judged (paper: the tray must end on the common goal); the first rule that holds
  - {final: abort, class: abort, reason: the partner overpowered the robot (stretch force above F_abort)}
  - {final: stalemate, class: stalemate, reason: no goal site within stalemate_time; the robot stopped}
  - {goal: robot, class: success, reason: the tray ended on the common goal}
  - {class: failure, reason: the partner overpowered the robot to another goal}
initial: carry
states:
  carry:
    doc: Static F_ref toward the common goal, its magnitude drawn once, mostly weak.
    enter: [aim(robot_goal), sample_force(kcg_odds)]
    transitions:
      - to: abort
        when: stretch > F_abort
        doc: the partner overpowers the robot (stretch force above the safety threshold)
        source: {assumption: "the paper's KCG has no abort: it ends in Nominal or Forced Termination (Known Common Goal (KCG)). It is a sub-block of every controller, so Hard Goal's safety rule, 'If a human applies an excessive amount of force and overpowers the robot, the state machine transitions to the abort state', applies inside it too: no committed carry escapes the safety abort"}
      - to: nominal
        when: at_goal(robot_goal)
        doc: the tray is on the common goal
        source: {paper: "The controller simply generates a static F_ref towards g_i and stops when the target is achieved", section: Known Common Goal (KCG)}
      - to: forced
        when: at_other_goal(robot_goal)
        doc: the partner overpowered the robot to another goal
        source: {paper: "Also, it stops at any other goal location in case a user decides to overpower the robot.", section: Known Common Goal (KCG)}
      - to: stalemate
        after: stalemate_time
        doc: "no goal site reached: a partner holds the tray against the robot"
        source: {assumption: "not in the paper, whose KCG always ended on a goal site: a partner who holds the tray against the robot would keep the trial going forever; the robot stops after stalemate_time instead"}
  nominal:
    doc: Nominal Termination, the tray is on the common goal.
    enter: [release]
    final: true
  forced:
    doc: Forced Termination, the tray is on another goal.
    enter: [release]
    final: true
  abort:
    doc: Safety abort, as in Hard goal; the robot gradually slows down and stops.
    enter: [abort_ramp]
    final: true
  stalemate:
    doc: No goal site within stalemate_time (not in the paper, whose KCG always ended on a site); the robot gradually stops.
    enter: [abort_ramp]
    final: true
