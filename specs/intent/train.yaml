# The intent-recognition training protocol, the paper's in simulation ("Intent Recognition Training"):
# 18 trials (12 train / 6 test) from 2 subjects, each moving the tray to one goal while the robot
# follows passively (F_act = 0), goals uniform. `proactive intent regenerate` turns this file into
# the shipped model (runtime/intent/models/default.json); README: runtime/intent/README.md.
protocol: intent_default
doc: Two simulated subjects of the lab population, hard-committed to their goal, the robot passive.
seed: 5                          # every trial seed and the goal order derive from it
goals: {distance: 0.5, angles_deg: [-40, 0, 40], site_radius: 0.05}   # m, deg, m (paper)
plant:
  kind: sim
  tray: {length: 0.61, width: 0.31, mass: 2.1,   # m, m, kg (paper)
         sensor_noise: 0.2,           # N, std per force channel of each 200 Hz reading (assumption: RFT60-class
                                      # strain-gauge sensor, ~0.1 N resolution; real readings also carry drift)
         sensor_torque_noise: 0.005}  # N m, std of each torque reading (assumption, same class of sensor)
duration: 20.0                   # s, time limit of a trial (the authors' earlier human-human study, Rysbek et al. 2023: trials took 7.9-13.8 s)
partner:                         # the simulated human; its goal is set per trial
  kind: human
  commitment: hard               # moves the tray to its goal whatever the robot does
  population: ../humans/population.yaml
  parameters:
    swap_prob: 0.0               # the paper's subjects were told one goal per training trial: no mistakes here
    indecision_prob: 0.0
subjects: [0, 1]                 # population subjects (paper: two participants)
passive:                         # the training data
  behaviour: passive.yaml        # the robot releases F_ref and follows
  trials_per_subject: 9          # each goal 3 times per subject
  test_per_subject: 3            # one trial per goal and subject held out: 12 train / 6 test (paper)
active:                          # generalisation: the robot actively pushing (KCG), not used for training
  behaviour: active.yaml
  repeats: 1                     # per subject, every (human goal, robot goal) pair once: 18 trials
annotation:                      # the action phase (runtime/intent/annotation.py)
  start_event: lead              # the simulated human logs `lead` when it starts moving toward its goal
  action_force: 1.5              # N, |F_H| that counts as actively pushing (= common.yaml idle_force)
  action_min_time: 0.2           # s, held this long to start the phase
training:                        # scikit-learn LinearDiscriminantAnalysis
  solver: eigen
  standardize: true              # features scaled to unit variance on the train samples (folded into W, b)
  shrinkage: ledoit-wolf-ess     # Ledoit-Wolf at the effective sample size (runtime/intent/train.py), train split only
evaluation:
  stable_time: 0.2               # s, a correct label held this long counts as recognised (latency)
