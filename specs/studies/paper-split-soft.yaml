# yaml-language-server: $schema=../schemas/study.json
# The paper's study (paper.yaml) with another split of the human roles inside hard and soft, which
# the paper does not publish: fewer hard humans (none 30, soft 45, hard 15 against the hard
# robot; none 45, hard 25 besides soft vs soft's 60). It differs from paper.yaml only
# in `roles:` (and its name): an analysis of how much that assumption decides, not a fit.
study: paper-split-soft
doc: The paper's 240-trial study with fewer hard humans inside hard and soft than paper.yaml's even split.
population: population          # specs/humans/population.yaml: 10 subjects drawn from seeded distributions
trials_per_subject: 24          # paper
seed: 2024
different_goals: 0.6667         # robot and human goals drawn independently and uniformly: they differ 2/3 of the time
roles:
  - {robot: follower, human: hard, trials: 9}      # paper: 9 hard
  - {robot: follower, human: soft, trials: 11}     # paper: 11 soft
  - {robot: hard, human: none, trials: 30}         # assumption: fewer hard humans than paper.yaml's even split
  - {robot: hard, human: soft, trials: 45}
  - {robot: hard, human: hard, trials: 15}
  - {robot: soft, human: soft, trials: 60, different_goals: 1.0}   # paper: 60, skewed toward conflict
  - {robot: soft, human: none, trials: 45}         # assumption: the other 70, fewer hard humans
  - {robot: soft, human: hard, trials: 25}
behaviours: {follower: follower, hard: hard, soft: soft}
overrides: {}
trial:
  goals: {distance: 0.5, angles_deg: [-40, 0, 40], site_radius: 0.05}   # m, deg, m (paper)
  plant: {kind: sim, tray: {sensor_noise: 0.2, sensor_torque_noise: 0.005}}   # N, N m: as the recogniser's training protocol (specs/intent/train.yaml)
  limits: {duration: 30.0}      # s, per trial
examples: ["00-010", "00-002"]  # the report's example figures: the first hard-vs-soft and soft-vs-soft trials with different goals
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
    soft:
      trials: 130
      success: 117
      abort: 5
      failure: 8
      causes: {goal swap: 2, misunderstanding: 6}
      episode_s: {agreement: 1.6, disagreement: 0.9}   # per episode, as hard's
      switches: 0.7
      goals_differ: {soft: {trials: 60, robot_goal: 34, human_goal: 26}}   # soft vs soft: whose goal won
  intent_accuracy: 0.9347       # the recogniser's test accuracy on passive trials, the paper's only figure
