# yaml-language-server: $schema=../statecharts/schema.json
# Parameters every robot behaviour shares. A parameter library: no states, used by `uses: common`.
# Values from the paper where it gives them; the others are marked "chosen" with the reason.
statechart: common
doc: Rates, admittance gains, action-force limits and the safety thresholds shared by all controllers.
constraints:
  - check: action_gap > 0
    doc: with no idle spell at all every reading would be dropped as it comes, and no perception step could ever decide
  - check: abort_stop_time <= 1.0
    doc: the abort ramp brings the robot to rest within 1 s, which the UR adapter's speedL acceleration is checked to follow (plant/ur/config.py ABORT_RAMP); a longer ramp is an abort that keeps moving
  - check: sensor_timeout <= 0.3
    doc: force data may be at most 0.3 s old, the adapter's bound on every silence (plant/ur/config.py PROMPT, a person's reaction time); a longer timeout switches the stale-data stop off
  - check: F_abort > 0
    doc: "paper (High-Level Reasoning): the stretch force is monitored for safety and aborts when a human applies an excessive amount of force; at 0 or below, a trial aborts the moment the tray is held"
  - check: F_abort > F_max
    doc: "paper: the abort is for a human who overpowers the robot; at or below the robot's own strongest push F_max, the robot pushing against a holding hand would abort the trial itself"
  - check: control_rate <= 1000
    doc: "paper: the UR's twist controller runs at 500 Hz (the e-Series' RTDE rate); up to twice that, an hour-long trial (the longest limits.duration) is 3.6 M periods, about a minute of CPU, and past it a trial never ends in reasonable time"
parameters:
  # ---- rates ----
  control_rate: 500        # Hz, admittance + action force (paper: 500 Hz twist controller)
  intent_rate: 250         # Hz, intent recognition (paper)
  hlc_rate: 50             # Hz, high-level state machines (paper)
  # ---- admittance  M xdd + B xd = F_act + F_R, per axis (x, y in N; yaw in N m) ----
  M: {x: 8.0, y: 8.0, yaw: 0.6}        # kg, kg, kg m^2 (chosen: > tray mass 2.1 kg for a stable rigid grip)
  B: {x: 30.0, y: 30.0, yaw: 2.5}      # N s/m, N s/m, N m s/rad (chosen: 6 N -> 0.2 m/s)
  v_max: {x: 0.5, y: 0.5, yaw: 1.0}    # m/s, m/s, rad/s speed saturation (paper: "safe limits")
  a_max: {x: 2.0, y: 2.0, yaw: 4.0}    # m/s^2, m/s^2, rad/s^2 acceleration saturation
  # ---- robot action force ----
  T_transient: 0.2         # s, F_act reaches F_ref in about this time (paper)
  F_min: 2.0               # N, smallest |F_ref| (chosen)
  F_max: 12.0              # N, largest |F_ref| (chosen)
  level_sigma: 0.6         # N, spread of each force level (paper)
  levels: [weak, medium, strong]   # weakest first; their means spread uniformly in [F_min, F_max] (paper)
  # ---- force filter (5 Hz real-time Butterworth on the 200 Hz sensor stream, paper) ----
  filter_cutoff: 5.0       # Hz
  filter_order: 2
  # ---- intent and safety ----
  grasp_force: 1.0         # N, |F_H| that counts as the human's grasp: the trial (and the HLC) starts there (paper: second beep)
  idle_force: 1.5          # N, |F_H| below this is "idle" (no human action)
  action_gap: 0.5          # s idle that ends the human's action phase, in every perception step (the Follower's block, the
                           # opening step of Hard and Soft goal, AHG's). Paper (Intent Recognition Training): the recogniser
                           # was trained on "an action phase where a participant actively applied force to move the object",
                           # and (Results, Follower Controller) "the human subject ... actively applied force on the object":
                           # a perception step perceives the action, so readings an idle spell separates from the present (a
                           # holding hand's load before the move, whose slow start then idles) are dropped (chosen: longer
                           # than the human reaction time, 0.2-0.3 s, the paper's T_transient after Murchison 1934, so a
                           # moving hand's brief dips below the idle threshold do not end it)
  F_abort: 32.0            # N, stretch force that aborts every controller (KCG too). With the robot resisting, |F_str| ~ 2 |F_H|
                           # (tests/runtime/test_loop.py): 32 N is a human pushing ~16 N, beyond the robot's strongest
                           # push F_max = 12 N: "the human overpowers the robot" (paper) (chosen: F_max + 4 N)
  F_C: 24.0                # N, stretch force that starts Attempt-Human-Goal in Soft, below F_abort (paper): a human pushing
                           # ~12 N, as hard as the robot's strongest push F_max (chosen)
  stalemate_time: 12.0     # s a negotiation or a carry may last without reaching a goal before the robot stops (chosen:
                           # beyond the human-human trials' median duration of 10.3 s (the authors' earlier study); the paper: humans then
                           # "restart the interaction")
  abort_stop_time: 1.0     # s, the abort ramp brings the robot to rest in this time
  sensor_timeout: 0.05     # s, force data older than this trips the safety supervisor (10 sensor periods)
