# yaml-language-server: $schema=../schemas/hardware.json
# The UR10e config pointed at the loopback emulator (`proactive ur-emulator --sensor-target 127.0.0.1:5005`).
# Same limits as ur10e.yaml; the emulator's fake Pi streams both tray sensors to 127.0.0.1:5005.
# Units: m, s, rad, N. Check order (any violation stops before the robot moves, exit 2):
#   limits <= safety <= robot.capabilities.
robot:
  host: 127.0.0.1               # the loopback emulator (proactive ur-emulator)
  model: UR10                   # what the dashboard's `get robot model` answers on a UR10e
  controller:                   # PolyScope version the adapter accepts (e-Series: RTDE at 500 Hz)
    min_version: "5.4"
    max_major: 5
  frequency: 500.0              # Hz, RTDE and control period (125-500: what a UR serves RTDE at)
  connect_timeout: 2.0          # s, per port probe before ur_rtde is asked to connect
  capabilities:                 # what the arm itself can do (UR10e datasheet, ur_rtde's bounds)
    tool_speed: 1.0             # m/s, typical TCP speed
    tool_acceleration: 150.0    # m/s^2, ur_rtde's speedL bound
    yaw_rate: 3.14              # rad/s, wrist joints 180 deg/s
    yaw_acceleration: 40.0      # rad/s^2

safety:                         # must equal the robot's safety configuration in PolyScope
  tool_speed: 0.5               # m/s, "Tool speed" limit
  tool_force: 100.0             # N, "Tool force" limit

limits:                         # what this adapter lets the runtime command
  speed: 0.3                    # m/s at the grip
  acceleration: 1.0             # m/s^2 (speedL acceleration); at least limits.speed / 1 s, so the
                                # arm follows the abort ramp (common.yaml abort_stop_time <= 1 s)
  yaw_rate: 1.0                 # rad/s
  force: 60.0                   # N, |robot-side force| above which the adapter stops the arm
  workspace_radius: 0.75        # m from the task origin; beyond it the adapter stops the arm
                                # (at most the UR10e's reach, 1.3 m)
  stop_deceleration: 2.0        # m/s^2 for speedStop on any fault; at least limits.speed / 0.3 s,
                                # limits.acceleration and 1.0 (plant/ur/config.py: PROMPT)

task_frame:                     # the tray plane = the base XY plane
  origin: start                 # `start`: the tray's pose at reset is the trial's start pose;
                                # or [x, y] in the base frame (m), checked against the TCP at reset
  x_axis_yaw: 0.0               # rad, the task x axis (toward the middle goal) in the base frame
  start_tolerance: 0.02         # m, with an explicit origin: how far the tray may be from start
  plane_hold_gain: 2.0          # 1/s, vertical correction holding the start height
  plane_hold_speed: 0.02        # m/s, its bound

tray:
  grip_offset: 0.2275           # m, tray centre -> robot grip along the tray's x axis
  handle_offset: 0.2275         # m, tray centre -> human handle along -x

forces:                         # where each wrench of a Sample comes from
  robot: {source: udp, sensor: robot}     # or {source: ur_tcp, sign: 1.0}
  human: {source: udp, sensor: human}     # or {source: none}

sensor_stream:                  # the tray's Raspberry Pi: UDP datagrams, see plant/ur/sensor_packet.py
  # Readings count only from `source`, each with a sequence number above the last (no replays).
  bind: 127.0.0.1               # this computer's loopback (0.0.0.0 needs allow_any_interface: true)
  port: 5005                    # where readings arrive
  source: {host: 127.0.0.1, port: 5006}   # the emulator sends from its --host, port 5006
  key_file: null                # or a file with a hex key shared with the sender (chmod 600): readings
                                # must then carry an HMAC-SHA256 under it (README, "On a UR10e")
  rate: 200.0                   # Hz, readings per sensor (RFT60 default)
  stale_after: 0.1              # s without a reading -> stop (ur10e.yaml: 25 ms; the emulator shares 2 cores)
  bias_samples: 100             # readings averaged at reset and subtracted (0.5 s at 200 Hz)
  bias_timeout: 2.0             # s to collect them
  bias_request: true            # also ask the Pi to bias the sensors (RFT60 command 0x11)
  max_force: 300.0              # N per component; a reading past it is refused (chosen: 5 x limits.force)
  max_torque: 30.0              # N m per component (chosen: max_force at 0.1 m)
  sensors:                      # sensor id on the wire, mounting yaw in the tray frame, sign
    robot: {id: 0, yaw: 0.0, sign: -1.0}  # reads the robot's push on the tray; we want the reverse
    human: {id: 1, yaw: 0.0, sign: 1.0}   # reads the hand's push on the tray

watchdog:
  min_frequency: 50.0           # Hz: the arm stops if no command arrives for 20 ms (at least
                                # 1 / 0.3 s: no silence lasts longer, plant/ur/config.py: PROMPT)

checks:
  stale_cycles: 10              # (20 ms) the emulator is a Python process on a shared machine (at most 0.3 s)
  overrun_factor: 1.5           # a period longer than this x 2 ms counts as a missed cycle

beeps:                          # the paper's three beeps, on the host computer
  enabled: false               # no sound from rehearsals
  frequency: 880.0              # Hz
  duration: 0.15                # s
  grasp_force: 3.0              # N of |human force| that counts as "grasp detected"
