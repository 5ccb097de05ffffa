# A 12-trial study for the replay tests: hard partners against every robot role, so some trials abort.
study: replay12
population: population
trials_per_subject: 6
seed: 11
roles:
  - {robot: hard, human: hard, trials: 4, different_goals: 1.0}
  - {robot: soft, human: hard, trials: 4, different_goals: 1.0}
  - {robot: follower, human: hard, trials: 2}
  - {robot: hard, human: soft, trials: 2, different_goals: 1.0}
trial:
  limits: {duration: 12.0}
