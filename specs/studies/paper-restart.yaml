# yaml-language-server: $schema=../schemas/study.json
# paper.yaml with `restart: true`: a simulated hard human in a standoff may stop, wait and restart toward its
# goal (plant/humans/restart.py, the population's restart_* parameters), as the paper says people
# 'restart the interaction'. It differs from paper.yaml only there (and in its name).
# The paper's human-robot study, in simulation ("Human-Robot Study and Results").
# 10 subjects x 24 trials = 240. Robot roles as the paper counts them: follower 20 (the human
# 9 hard, 11 soft), hard 90, soft 130 of which soft-vs-soft 60. The paper does not give the
# human roles inside hard and soft beyond that; the rest is split evenly (assumption, in `source:`).
study: paper-restart
doc: The paper's 240-trial study with hard humans who stop and restart in a standoff (restart on).
population: population          # specs/humans/population.yaml: 10 subjects drawn from seeded distributions
trials_per_subject: 24          # paper
seed: 2024
different_goals: 0.6667         # robot and human goals drawn independently and uniformly: they differ 2/3 of the time
roles:                          # the split of human commitments within each robot role, each with its source
  - {robot: follower, human: hard, trials: 9, source: {paper: "During all of the Follower controller instances, the human subject was assigned to different levels of commitment (9 Hard, 11 Soft) and actively applied force on the object.", section: Follower Controller}}
  - {robot: follower, human: soft, trials: 11, source: {paper: "During all of the Follower controller instances, the human subject was assigned to different levels of commitment (9 Hard, 11 Soft) and actively applied force on the object.", section: Follower Controller}}
  - {robot: hard, human: none, trials: 30, source: {assumption: "the paper gives the hard robot 90 trials ('In 90 trials, the robot was assigned a hard goal.', Hard Goal Controller) but not the human commitments in them: split evenly, 30 / 30 / 30 (the report shows the row over the splits the paper's counts allow)"}}
  - {robot: hard, human: soft, trials: 30, source: {assumption: "the paper gives the hard robot 90 trials ('In 90 trials, the robot was assigned a hard goal.', Hard Goal Controller) but not the human commitments in them: split evenly, 30 / 30 / 30 (the report shows the row over the splits the paper's counts allow)"}}
  - {robot: hard, human: hard, trials: 30, source: {assumption: "the paper gives the hard robot 90 trials ('In 90 trials, the robot was assigned a hard goal.', Hard Goal Controller) but not the human commitments in them: split evenly, 30 / 30 / 30 (the report shows the row over the splits the paper's counts allow)"}}
  - {robot: soft, human: soft, trials: 60, different_goals: 1.0, source: {paper: "We also report who prevailed in soft-soft trials (60 trials).", section: Soft Goal Controller}}
  - {robot: soft, human: none, trials: 35, source: {assumption: "the paper gives the soft robot 130 trials, 60 of them soft vs soft, but not the human commitments in the other 70 (only that 2 had a hard human who swapped goals, Soft Goal Controller): split evenly, 35 / 35"}}
  - {robot: soft, human: hard, trials: 35, source: {assumption: "the paper gives the soft robot 130 trials, 60 of them soft vs soft, but not the human commitments in the other 70 (only that 2 had a hard human who swapped goals, Soft Goal Controller): split evenly, 35 / 35"}}
behaviours: {follower: follower, hard: hard, soft: soft}
overrides: {}
trial:
  goals: {distance: 0.5, angles_deg: [-40, 0, 40], site_radius: 0.05}   # m, deg, m (paper)
  plant: {kind: sim, tray: {sensor_noise: 0.2, sensor_torque_noise: 0.005}}   # N, N m: as the recogniser's training protocol (specs/intent/train.yaml)
  limits: {duration: 30.0}      # s, per trial
restart: true                   # hard humans stop and restart in a standoff
examples: ["00-010", "00-002"]  # the report's example figures: the first hard-vs-soft and soft-vs-soft trials with different goals
sources:                        # where the config's other numbers come from
  restart: {assumption: "the paper: when a human overpowers the robot 'the robot will gradually slow down and stop', and in the human-human experiments people then 'either initiate a dialogue or use other nonverbal cues such as body language, and restart the interaction' (Hard Goal); a trial ends at the robot's abort, so the restart is modelled before it, in the standoff (plant/humans/restart.py)"}
  trials_per_subject: {paper: "Each subject completed 24 trials, totaling 240 trials.", section: Human-Robot Study and Results}
  different_goals: {assumption: "the paper: 'The goal assignment for the human-robot dyad was drawn randomly but skewed so more soft vs. soft conflicting interactions occurred' (Human-Robot Study and Results), without the odds: each goal drawn uniformly and independently of the other, so they differ 2/3 of the time"}
  roles.5.different_goals: {assumption: "soft vs soft always with different goals: the paper reports whose goal won in all 60 (34 the robot's, 26 the human's, Soft Goal Controller), which a trial with one shared goal could not tell, and skewed the draw toward 'soft vs. soft conflicting interactions'"}
  trial.goals.distance: {paper: "Three goal locations (n=3) were chosen to resemble human-human experiments in ..., with a ... separation angle and 0.5m away from the starting point to accommodate for the reachable workspace of the manipulator.", section: Hardware Setup}
  trial.goals.angles_deg: {assumption: "the paper: 'Three goal locations (n=3) were chosen ... with a 40 degree separation angle' (Hardware Setup): the middle goal straight ahead, the others 40 degrees to either side, a layout the paper's figures would show but its text does not state"}
  trial.goals.site_radius: {assumption: "the paper gives no size of a goal site: 5 cm, a marked spot a person can place the tray's centre on"}
  trial.plant.tray.sensor_noise: {assumption: "the force sensors' noise, as the recogniser's training protocol (specs/intent/train.yaml) simulates it; the paper gives none for its RFT60s"}
  trial.plant.tray.sensor_torque_noise: {assumption: "as sensor_noise, for the torque"}
  trial.limits.duration: {assumption: "the paper gives no time limit: its trials ended on a goal site or in an abort; 30 s is beyond the longest human-human trial of the authors' earlier study (13.8 s, Rysbek et al. 2023)"}
reference:                      # the paper's numbers ("Human-Robot Study and Results"), shown beside ours
  label: paper
  doc: Rysbek, Li, Mehri Shervedani, Žefran, "Proactive Robot Control for Collaborative Manipulation Using Human Intent"
  roles:
    follower: {trials: 20, success: 16, failure: 4, causes: {goal swap: 3, indecision: 1}}   # the paper gives no abort count
    hard:
      trials: 90
      success: 78
      abort: 8
      failure: 4
      causes: {the robot did not reach its goal: 4}
      # Results, Switching Frequency: "we report the frequency of switches in the agreement-disagreement cycle
      # and their average duration ... the average duration of agreement and disagreement states": the length
      # of a stay in the state, per episode (a trial that never entered a state has no duration of it)
      episode_s: {agreement: 1.37, disagreement: 1.44}
      switches: 0.8
      # implied, not counted: "one transition in 8 out of 10 cases" of 90 trials is 72, "no transitions" 18
      switch_counts: {"0": 18, "1": 72, "2": 0, "3+": 0, source: {paper: "In other words, the hard goal controller made one transition in 8 out of 10 cases, and no transitions in the remaining 2 cases.", section: Switching Frequency}}
    soft:
      trials: 130
      success: 117
      abort: 5
      failure: 8
      causes: {goal swap: 2, misunderstanding: 6}
      episode_s: {agreement: 1.6, disagreement: 0.9}   # per episode, as hard's
      switches: 0.7
      goals_differ: {soft: {trials: 60, robot_goal: 34, human_goal: 26}}   # soft vs soft: whose goal won
      hard_humans_at_least: {count: 2, source: {paper: "... participants failed to reach the hard goal because they mistakenly swapped the goal location.", section: Soft Goal Controller}}
  intent_accuracy: 0.9347       # the recogniser's test accuracy on passive trials, the paper's only figure
