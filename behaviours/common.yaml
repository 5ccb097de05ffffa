# yaml-language-server: $schema=../statecharts/schema.json
# Parameters every robot behaviour shares. A parameter library: no states, used by `uses: common`.
# Each value names its source: the paper's sentence where it gives the value, else an assumption with
# the reason (`proactive check --sources behaviours/common.yaml` lists them).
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
  control_rate:
    value: 500             # Hz, admittance + action force
    source: {paper: "In turn, it will interpolate and generate robot action force F_act at 500Hz directed towards g_i.", section: Robot Action Force}
  intent_rate:
    value: 250             # Hz, intent recognition
    source: {paper: "The input to the classifier was a 13-dimensional feature vector sampled at 250Hz.", section: Intent Recognition Training}
  hlc_rate:
    value: 50              # Hz, high-level state machines
    source: {paper: "Each state machine runs at 50Hz.", section: High-Level Reasoning}
  # ---- admittance  M xdd + B xd = F_act + F_R, per axis (x, y in N; yaw in N m) ----
  M:
    value: {x: 8.0, y: 8.0, yaw: 0.6}        # kg, kg, kg m^2
    source: {assumption: "the paper's law has inertia and damping terms (Admittance Control) but gives no values: 8 kg, above the tray's 2.1 kg, keeps the rigid grip stable"}
  B:
    value: {x: 30.0, y: 30.0, yaw: 2.5}      # N s/m, N s/m, N m s/rad
    source: {assumption: "no value in the paper: 30 N s/m moves the tray at 0.2 m/s under a 6 N push, a walking carry"}
  v_max:
    value: {x: 0.5, y: 0.5, yaw: 1.0}        # m/s, m/s, rad/s speed saturation
    source: {assumption: "the paper's saturation block keeps 'the speed of the robot within safe limits' (Admittance Control) without a value: 0.5 m/s, above the speed F_max gives the tray alone (0.4 m/s at B = 30 N s/m)"}
  a_max:
    value: {x: 2.0, y: 2.0, yaw: 4.0}        # m/s^2, m/s^2, rad/s^2 acceleration saturation
    source: {assumption: "not in the paper (its saturation limits speed): a bound on the commanded twist's change, so v_max is reached in 0.25 s and no step of force jerks the arm"}
  # ---- robot action force ----
  T_transient:
    value: 0.2             # s, F_act reaches F_ref in about this time
    source: {paper: "The value for T_transient is chosen to be 0.2 seconds considering the human reaction time.", section: Robot Action Force}
  F_min:
    value: 2.0             # N, smallest |F_ref|
    source: {assumption: "the paper confines F_ref to 'the safe limits [F_min, F_max]' (Robot Action Force) without values: 2 N, a push a partner feels, above the 1.5 N this reproduction counts as a human's idle (idle_force)"}
  F_max:
    value: 12.0            # N, largest |F_ref|
    source: {assumption: "no value in the paper: a firm push that moves the tray alone at 0.4 m/s (B = 30 N s/m), within v_max, and that a partner can still overpower"}
  level_sigma:
    value: 0.6             # N, spread of each force level
    source: {paper: "Each level is described by a normal distribution with means (mu) uniformly spread out within [F_min, F_max] and a fixed standard deviation of sigma_S=0.6N.", section: Robot Force Sampling}
  levels:
    value: [weak, medium, strong]   # weakest first; their means spread uniformly in [F_min, F_max]
    source: {paper: "In this work, we chose to sample F_mag from three different regions: weak, medium, and strong.", section: Robot Force Sampling}
  # ---- force filter (Butterworth on the 200 Hz sensor stream) ----
  filter_cutoff:
    value: 5.0             # Hz
    source: {paper: "To mitigate noise in the feedback system that causes a vibration in admittance control, the real-time Butterworth low-pass filter was implemented with a cutoff frequency of 5Hz.", section: Hardware Setup}
  filter_order:
    value: 2
    source: {assumption: "the paper gives the cutoff, not the order: second order, the least lag that still rolls off at 40 dB per decade"}
  # ---- intent and safety ----
  grasp_force:
    value: 1.0             # N, |F_H| that counts as the human's grasp: the trial (and the HLC) starts there
    source: {assumption: "the paper's second beep 'was automatically triggered when the sensors detected that the human grasped the tray handle' (Hardware Setup) at a threshold it does not give: 1 N, below any hand that holds the handle"}
  idle_force:
    value: 1.5             # N, |F_H| below this is "idle" (no human action)
    source: {assumption: "the paper: 'The idle state (no human action) was determined by a simple threshold on the magnitude of F_H' (Intent Recognition Training), without its value: 1.5 N, above the 1 N grasp threshold, so a light hold that starts the trial still reads idle"}
  action_gap:
    value: 0.5             # s idle that ends the human's action phase, in every perception step
    source: {assumption: "not in the paper's method: a perception step perceives the human's action, so readings an idle spell of action_gap separates from the present (a holding hand's load before the move, whose slow start then idles) are dropped; read from the paper's recogniser, trained on 'an action phase where a participant actively applied force to move the object' (Intent Recognition Training), and its Follower results, where 'the human subject ... actively applied force on the object' (Follower Controller). 0.5 s: longer than the human reaction time (0.2-0.3 s, the paper's T_transient after Murchison 1934), so a moving hand's brief dips below the idle threshold do not end it"}
  F_abort:
    value: 32.0            # N, stretch force that aborts every controller (KCG too)
    source: {assumption: "the paper states the rule, not the value: abort when a human 'applies an excessive amount of force and overpowers the robot' (Hard Goal). With the robot resisting, |F_str| is about 2 |F_H| (tests/runtime/test_loop.py): 32 N is a human pushing about 16 N, beyond the robot's strongest push F_max = 12 N (F_max + 4 N)"}
  F_C:
    value: 24.0            # N, stretch force that starts Attempt-Human-Goal in Soft, below F_abort
    source: {assumption: "the paper names the threshold ('This threshold parameter is denoted as F^C', Soft Goal), below abort, without a value: a human pushing about 12 N, as hard as the robot's strongest push F_max"}
  stalemate_time:
    value: 12.0            # s a negotiation or a carry may last without reaching a goal before the robot stops
    source: {assumption: "not in the paper, whose trials all ended on a goal site or in an abort: beyond the human-human trials' median of 10.3 s (7.9-13.8 s), figures of the authors' earlier human-human study (Rysbek et al. 2023, its public analysis code), not of this paper; people stuck in a conflict 'restart the interaction' (paper, Hard Goal)"}
  abort_stop_time:
    value: 1.0             # s, the abort ramp brings the robot to rest in this time
    source: {assumption: "the paper's abort state makes the robot 'gradually slow down and stop' (Hard Goal) in a time it does not give: 1 s, the bound the UR adapter's speedL acceleration is checked to follow"}
  sensor_timeout:
    value: 0.05            # s, force data older than this trips the safety supervisor
    source: {assumption: "not in the paper: 10 periods of its 200 Hz force stream (Hardware Setup) without a reading stop the robot"}
