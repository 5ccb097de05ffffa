# yaml-language-server: $schema=../schemas/population.json
# The simulated study population: 10 subjects, each parameter drawn from its own seeded stream
# (plant/humans/population.py). Every entry states its unit and, in `source:`, where its value comes from
# (`proactive check --sources` lists them):
#   {paper: "<sentence>", section: ...} - Rysbek, Li, Mehri Shervedani, Zefran, "Proactive Robot Control for
#       Collaborative Manipulation Using Human Intent", where it states the value (it gives none for people)
#   {literature: "<citation>"} - named work: the authors' earlier human-human study (Rysbek et al. 2023, its
#       public analysis code), the Koc University HHI dataset (20 dyads negotiating a shared object), others
#   {assumption: "<why>"} - chosen, with the reason; change it when data says otherwise
# Values are not tuned to the paper's human-robot success, abort or swap counts.
population: lab
doc: Ten healthy adults carrying the tray with the robot, as in the paper's study design.
seed: 20240513
size: 10
parameters:
  # ---- protocol timing ----
  grasp_reaction:
    {dist: lognormal, median: 0.35, gsd: 1.25, low: 0.2, high: 0.8, unit: s,
     source: {assumption: "a simple reaction to the first beep (0.15-0.3 s, the human reaction time the paper takes from Murchison 1934 for T_transient) plus closing the hand on a handle already within reach"}}
  reaction_time:
    {dist: lognormal, median: 0.25, gsd: 1.15, low: 0.18, high: 0.35, unit: s,
     source: {literature: "human reaction time 0.2-0.3 s: Murchison 1934, the handbook the paper cites for T_transient = 0.2 s"}}
  onset_delay:
    {dist: lognormal, median: 0.6, gsd: 1.4, low: 0.2, high: 2.0, unit: s,
     source: {assumption: "the subject, told the goal before the trial, moves after the second beep (grasp detected, the trial starts): a simple auditory reaction, 0.15-0.3 s (Murchison 1934), plus starting a whole-body move; the arm is relaxed meanwhile (hold)"}}
  move_duration:
    {dist: lognormal, median: 11.5, gsd: 1.2, low: 8.0, high: 16.0, unit: s,
     source: {literature: "the authors' earlier human-human study (Rysbek et al. 2023, which the paper cites for its task; its public analysis code, 2020-21 trials): human-human trials took 7.9-13.8 s, median 10.3 s, not a figure of this paper; the simulated human-human baseline (specs/baseline/hh.yaml) with this value puts its dyads' durations there. Shape: minimum jerk, Flash & Hogan 1985, which dyads carrying an object also follow (Mielke, Townsend & Killpack 2017; Noohi, Zefran & Patton 2016)"}}
  target_width:
    {dist: fixed, value: 0.1, unit: m,
     source: {literature: "Fitts 1954, in the Shannon form of MacKenzie 1992: movement time grows with log2(1 + distance / width); the width is the goal sites subjects aim at, the study configs' site_radius 0.05 m (that the sites are marked so on the floor is an assumption)"}}
  # ---- arm ----
  stiffness:
    {dist: lognormal, median: 300.0, gsd: 1.4, low: 100.0, high: 800.0, unit: N/m,
     source: {literature: "planar hand stiffness of the order of 100-1000 N/m: Mussa-Ivaldi, Hogan & Bizzi 1985"}}
  damping:
    {dist: lognormal, median: 15.0, gsd: 1.4, low: 5.0, high: 40.0, unit: N s/m,
     source: {literature: "hand damping of the order of 5-30 N s/m in a maintained posture: Tsuji et al. 1995"}}
  force_limit:
    {dist: lognormal, median: 10.0, gsd: 1.3, low: 5.0, high: 18.0, unit: N,
     source: {literature: "partners leading and following each other by the hands exchange 10-30 N: Sawers et al. 2017, J NeuroEng Rehabil 14:8 (partnered stepping); a comfortable, unresisted push sits at the low end of that range"}}
  wrist_stiffness:
    {dist: fixed, value: 1.0, unit: N m/rad,
     source: {assumption: "a light hold of the tray's orientation, small against the robot's yaw admittance"}}
  wrist_damping:
    {dist: fixed, value: 0.3, unit: N m s/rad,
     source: {assumption: "small against the robot's yaw damping (common.yaml B.yaw = 2.5 N m s/rad)"}}
  follow_damping:
    {dist: uniform, low: 1.0, high: 4.0, unit: N s/m,
     source: {assumption: "a following (or holding, waiting to go) relaxed hand still drags a little; an order below the robot's damping (30 N s/m)"}}
  # ---- perception ----
  perception_rate:
    {dist: fixed, value: 100.0, unit: Hz,
     source: {assumption: "a model discretisation: the partner is re-read every 10 ms, well above haptic perceptual bandwidth"}}
  perception_tau:
    {dist: lognormal, median: 0.15, gsd: 1.3, low: 0.08, high: 0.3, unit: s,
     source: {assumption: "haptic cues integrated over about 0.1-0.2 s, below the reaction time"}}
  perception_noise:
    {dist: uniform, low: 0.5, high: 2.0, unit: N,
     source: {literature: "force discrimination threshold about 7-10 % of the reference force at 5-20 N: Jones 1989; Pang, Tan & Durlach 1991"}}
  partner_damping:
    {dist: lognormal, median: 30.0, gsd: 1.2, low: 18.0, high: 50.0, unit: N s/m,
     source: {assumption: "subjects practised with the robot before the study (paper, Human-Robot Study and Results: 'the subjects were given time to practice, adapt to the robot'), so they know roughly what moving it costs: the robot's B = 30 N s/m (common.yaml), with individual error"}}
  decisive_force:
    {dist: uniform, low: 1.5, high: 3.0, unit: N,
     source: {assumption: "a partner force below about 2 N is not read as intent (the paper's own recogniser also idles below a threshold on |F_H|, whose value it does not give)"}}
  perceive_time:
    {dist: lognormal, median: 0.8, gsd: 1.3, low: 0.4, high: 1.6, unit: s,
     source: {assumption: "the time a person needs to perceive the partner's intent, which the paper's Follower timer emulates (Follower: 'the open-loop behavior of the human', after Kawato 1999); the paper gives no value; the human-human decisions 2.5-7.9 s after the start (the authors' earlier study, Rysbek et al. 2023) bound it above"}}
  initiative_after:
    {dist: lognormal, median: 3.0, gsd: 1.3, low: 1.5, high: 6.0, unit: s,
     source: {literature: "passive agreement segments last 2.7 s (median) in the Koc University HHI dataset (20 dyads negotiating a shared object through a haptic maze, 4,513 annotated segments); a follower without a lead acts after about that"}}
  # ---- commitment ----
  escalation_rate:
    {dist: lognormal, median: 6.0, gsd: 1.4, low: 2.0, high: 15.0, unit: N/s,
     source: {assumption: "no published rate for haptic negotiation: a resisted push climbs from the comfortable force (about 10 N) to the ceiling (about 28 N) within one persistent conflict (2.9 s median in the Koc University HHI dataset), about 6 N/s"}}
  release_time:
    {dist: lognormal, median: 0.3, gsd: 1.3, low: 0.15, high: 0.6, unit: s,
     source: {assumption: "letting go of an effort once it is no longer needed is one deliberate change of force, on the time scale the paper gives its own force changes (T_transient = 0.2 s, after the human reaction time, Murchison 1934)"}}
  force_limit_max:
    {dist: lognormal, median: 28.0, gsd: 1.2, low: 18.0, high: 40.0, unit: N,
     source: {literature: "interaction forces between partners 10-30 N (Sawers et al. 2017, J NeuroEng Rehabil 14:8): a committed partner in conflict pushes to the top of that range, far below the maximal voluntary push of standing adults (74-386 N, Maximum voluntary strengths of male adults in some lifting, pushing and pulling activities, Ergonomics)"}}
  patience_time:
    {dist: lognormal, median: 2.9, gsd: 1.35, low: 1.2, high: 6.0, unit: s,
     source: {literature: "persistent conflict segments last 2.9 s (median) before they resolve in the Koc University HHI dataset (20 dyads, 4,513 annotated segments)"}}
  patience_force:
    {dist: lognormal, median: 14.0, gsd: 1.25, low: 9.0, high: 22.0, unit: N,
     source: {assumption: "a soft subject will not push much past its comfortable force (force_limit) to win"}}
  # ---- bodies ----
  grasp_force:
    {dist: lognormal, median: 1.5, gsd: 1.3, low: 1.1, high: 3.0, unit: N,
     source: {assumption: "every grasp was detected by the tray's sensors (paper, Hardware Setup: the second beep), and grasping loads the handle (paper, Introduction: 'the interaction forces are influenced by the grasping forces'), so a grasp loads it above the detection threshold (common.yaml grasp_force = 1 N); the spread is chosen"}}
  stretch_prob:
    {dist: uniform, low: 0.2, high: 0.8, unit: "1",
     source: {assumption: "some subjects pull the tray toward themselves, others push it; no data on the split"}}
  gait_amplitude:
    {dist: uniform, low: 0.3, high: 1.5, unit: N,
     source: {assumption: "walking loads the handle a little (paper, Introduction: 'the interaction forces are influenced by the grasping forces and walking patterns', after Rysbek et al. 2023); the amplitude is chosen, no figure is published"}}
  gait_frequency:
    {dist: normal, mean: 1.7, sd: 0.15, low: 1.3, high: 2.2, unit: Hz,
     source: {literature: "walking step frequency about 1.6-2.0 Hz, slower when carrying: e.g. Pachi & Ji 2005"}}
  walking_speed:
    {dist: fixed, value: 0.05, unit: m/s,
     source: {assumption: "below 5 cm/s a subject shifts weight rather than steps"}}
  # ---- mistakes ----
  swap_prob:
    {dist: uniform, low: 0.0, high: 0.06, unit: "1",
     source: {assumption: "an occasional left/right confusion of the assigned goal: the paper reports that swaps happen, its counts are not fitted"}}
  indecision_prob:
    {dist: uniform, low: 0.0, high: 0.06, unit: "1",
     source: {assumption: "an occasional indecisive trial: the paper reports one, its counts are not fitted"}}
  indecision_scale:
    {dist: uniform, low: 0.25, high: 0.5, unit: "1",
     source: {assumption: "an indecisive subject pushes with a quarter to a half of its usual force"}}
  # ---- restarting (hard humans, only where a study turns `restart:` on) ----
  restart_prob:
    {dist: fixed, value: 0.5, unit: "1",
     source: {assumption: "the paper: in a conflict where one overpowers the other, humans 'either initiate a dialogue or use other nonverbal cues such as body language, and restart the interaction' (Hard Goal, of the human-human experiments), while its human-robot study still counts 8 safety aborts among 90 hard-robot trials; no odds are given: even, half of the hard humans in a standoff stop to restart, the others push on"}}
  restart_after:
    {dist: lognormal, median: 2.9, gsd: 1.4, low: 1.0, high: 8.0, unit: s,
     source: {assumption: "how long a standoff lasts before a hard human stops: the median persistent-conflict segment of real dyads negotiating a shared object, 2.9 s (Koc University HHI dataset, a different task: a 2D virtual maze with haptic devices); that they stop then is this rule's reading of the paper's 'restart the interaction' (Hard Goal)"}}
  restart_pause:
    {dist: lognormal, median: 1.0, gsd: 1.5, low: 0.3, high: 4.0, unit: s,
     source: {assumption: "the paper gives no duration for 'initiate a dialogue or use other nonverbal cues such as body language' (Hard Goal); the robot study allows touch alone, so a short pause with a relaxed hand, a few reaction times (0.2-0.3 s, Murchison 1934)"}}
