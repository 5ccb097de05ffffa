# yaml-language-server: $schema=../schemas/population.json
# The simulated study population: 10 subjects, each parameter drawn from its own seeded stream
# (plant/humans/population.py). Every entry states its unit and where its value comes from:
#   paper  - Rysbek, Li, Mehri Shervedani, Zefran, "Proactive Robot Control for Collaborative Manipulation Using Human Intent": the human-robot study's protocol (never its success counts)
#   HH     - the authors' earlier human-human study (2020-21, their public analysis code)
#   KocHHI - the Koc University HHI dataset (annotations of 20 dyads negotiating a shared object)
#   lit    - the literature, named
#   assumption - chosen, with the reason; change it when data says otherwise
# Values are not tuned to the paper's human-robot success, abort or swap counts.
population: lab
doc: Ten healthy adults carrying the tray with the robot, as in the paper's study design.
seed: 20240513
size: 10
parameters:
  # ---- protocol timing ----
  grasp_reaction:
    {dist: lognormal, median: 0.35, gsd: 1.25, low: 0.2, high: 0.8, unit: s,
     source: "lit: simple reaction time to a tone 0.15-0.3 s, plus closing the hand on a handle already within reach (assumption)"}
  reaction_time:
    {dist: lognormal, median: 0.25, gsd: 1.15, low: 0.18, high: 0.35, unit: s,
     source: "lit: human reaction time 0.2-0.3 s (the paper's T_transient = 0.2 s cites Murchison 1934 for it)"}
  onset_delay:
    {dist: lognormal, median: 0.6, gsd: 1.4, low: 0.2, high: 2.0, unit: s,
     source: "paper: the second beep sounds when the grasp is detected and starts the trial; the subject, told the goal before the trial, moves on it: lit simple auditory reaction 0.15-0.3 s (the paper's T_transient cites Murchison 1934) plus starting a whole-body move (assumption for that remainder); the arm is relaxed meanwhile (hold)"}
  move_duration:
    {dist: lognormal, median: 11.5, gsd: 1.2, low: 8.0, high: 16.0, unit: s,
     source: "HH: human-human trials took 7.9-13.8 s (median 10.3): the simulated human-human baseline (specs/baseline/hh.yaml) with this value puts its dyads' durations there; shape: lit Flash & Hogan 1985 minimum jerk, which dyads carrying an object together also follow (Mielke, Townsend & Killpack 2017, lateral co-manipulation; Noohi, Zefran & Patton 2016)"}
  target_width:
    {dist: fixed, value: 0.1, unit: m,
     source: "lit: Fitts 1954, Shannon form MacKenzie 1992: movement time grows with log2(1 + distance / width); width: the goal sites subjects aim at (the study configs' site_radius 0.05 m, assumption: as marked on the floor)"}
  # ---- arm ----
  stiffness:
    {dist: lognormal, median: 300.0, gsd: 1.4, low: 100.0, high: 800.0, unit: N/m,
     source: "lit: planar hand stiffness of the order of 100-1000 N/m (Mussa-Ivaldi, Hogan & Bizzi 1985)"}
  damping:
    {dist: lognormal, median: 15.0, gsd: 1.4, low: 5.0, high: 40.0, unit: N s/m,
     source: "lit: hand damping of the order of 5-30 N s/m (Tsuji et al. 1995, maintained posture)"}
  force_limit:
    {dist: lognormal, median: 10.0, gsd: 1.3, low: 5.0, high: 18.0, unit: N,
     source: "lit: partners leading and following each other by the hands exchange 10-30 N (Sawers et al. 2017, J NeuroEng Rehabil 14:8, partnered stepping); a comfortable, unresisted push sits at the low end of that range"}
  wrist_stiffness:
    {dist: fixed, value: 1.0, unit: N m/rad,
     source: "assumption: a light hold of the tray's orientation; small against the robot's yaw admittance"}
  wrist_damping:
    {dist: fixed, value: 0.3, unit: N m s/rad,
     source: "assumption: small against the robot's yaw damping (common.yaml B.yaw = 2.5 N m s/rad)"}
  follow_damping:
    {dist: uniform, low: 1.0, high: 4.0, unit: N s/m,
     source: "assumption: a following (or holding, waiting to go) relaxed hand still drags a little; an order below the robot's damping (30 N s/m)"}
  # ---- perception ----
  perception_rate:
    {dist: fixed, value: 100.0, unit: Hz,
     source: "model discretisation: re-read the partner every 10 ms, well above haptic perceptual bandwidth"}
  perception_tau:
    {dist: lognormal, median: 0.15, gsd: 1.3, low: 0.08, high: 0.3, unit: s,
     source: "assumption: haptic cues integrated over ~0.1-0.2 s, below the reaction time"}
  perception_noise:
    {dist: uniform, low: 0.5, high: 2.0, unit: N,
     source: "lit: force discrimination threshold ~7-10 % of the reference (Jones 1989; Pang, Tan & Durlach 1991) at 5-20 N"}
  partner_damping:
    {dist: lognormal, median: 30.0, gsd: 1.2, low: 18.0, high: 50.0, unit: N s/m,
     source: "paper: subjects practised with the robot before the study, so they know roughly what moving it costs (the robot's B = 30 N s/m, common.yaml), with individual error"}
  decisive_force:
    {dist: uniform, low: 1.5, high: 3.0, unit: N,
     source: "assumption: a partner force below ~2 N is not read as intent (the paper's intent recogniser also idles below a threshold on |F_H|)"}
  perceive_time:
    {dist: lognormal, median: 0.8, gsd: 1.3, low: 0.4, high: 1.6, unit: s,
     source: "paper: the follower's timer emulates the open-loop time people need to perceive the partner's intent (Kawato 1999); HH: decisions 2.5-7.9 s after start bound it above"}
  initiative_after:
    {dist: lognormal, median: 3.0, gsd: 1.3, low: 1.5, high: 6.0, unit: s,
     source: "KocHHI: passive agreement segments last 2.7 s (median); a follower without a lead acts after about that"}
  # ---- commitment ----
  escalation_rate:
    {dist: lognormal, median: 6.0, gsd: 1.4, low: 2.0, high: 15.0, unit: N/s,
     source: "assumption (no published rate for haptic negotiation): a resisted push climbs from the comfortable force (~10 N) to the ceiling (~28 N) within one persistent conflict (KocHHI: 2.9 s median), ~6 N/s"}
  release_time:
    {dist: lognormal, median: 0.3, gsd: 1.3, low: 0.15, high: 0.6, unit: s,
     source: "assumption: letting go of an effort once it is no longer needed is one deliberate change of force, on the human time scale the paper gives its own force changes (T_transient = 0.2 s, after the human reaction time, Murchison 1934)"}
  force_limit_max:
    {dist: lognormal, median: 28.0, gsd: 1.2, low: 18.0, high: 40.0, unit: N,
     source: "lit: interaction forces between partners 10-30 N (Sawers et al. 2017); a committed partner in conflict pushes to the top of that range, far below the maximal voluntary push of standing adults (74-386 N, 'Maximum voluntary strengths of male adults in some lifting, pushing and pulling activities', Ergonomics)"}
  patience_time:
    {dist: lognormal, median: 2.9, gsd: 1.35, low: 1.2, high: 6.0, unit: s,
     source: "KocHHI: persistent conflict segments last 2.9 s (median) before they resolve"}
  patience_force:
    {dist: lognormal, median: 14.0, gsd: 1.25, low: 9.0, high: 22.0, unit: N,
     source: "assumption: a soft subject will not push much past its comfortable force (force_limit) to win"}
  # ---- bodies ----
  grasp_force:
    {dist: lognormal, median: 1.5, gsd: 1.3, low: 1.1, high: 3.0, unit: N,
     source: "paper: interaction forces are influenced by grasping forces (Rysbek et al. 2023), and every grasp was detected by the tray's sensors (second beep), so a grasp loads the handle above the detection threshold (common.yaml grasp_force = 1 N); spread: assumption"}
  stretch_prob:
    {dist: uniform, low: 0.2, high: 0.8, unit: "1",
     source: "assumption: some subjects pull the tray toward themselves, others push it; no data on the split"}
  gait_amplitude:
    {dist: uniform, low: 0.3, high: 1.5, unit: N,
     source: "paper: interaction forces are influenced by walking patterns (Rysbek et al. 2023); amplitude: assumption"}
  gait_frequency:
    {dist: normal, mean: 1.7, sd: 0.15, low: 1.3, high: 2.2, unit: Hz,
     source: "lit: walking step frequency ~1.6-2.0 Hz, slower when carrying (e.g. Pachi & Ji 2005)"}
  walking_speed:
    {dist: fixed, value: 0.05, unit: m/s,
     source: "assumption: below 5 cm/s a subject shifts weight rather than steps"}
  # ---- mistakes ----
  swap_prob:
    {dist: uniform, low: 0.0, high: 0.06, unit: "1",
     source: "assumption: occasional left/right confusion of the assigned goal (the paper reports that swaps happen; its counts are not fitted)"}
  indecision_prob:
    {dist: uniform, low: 0.0, high: 0.06, unit: "1",
     source: "assumption: occasional indecisive trials (the paper reports one; its counts are not fitted)"}
  indecision_scale:
    {dist: uniform, low: 0.25, high: 0.5, unit: "1",
     source: "assumption: an indecisive subject pushes with a quarter to a half of its usual force"}
