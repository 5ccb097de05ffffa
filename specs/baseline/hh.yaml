# yaml-language-server: $schema=../schemas/baseline.json
# The human-human baseline: two simulated subjects of the population carry the tray together,
# one at each handle (plant/dyad.py), with the paper's goal and commitment assignments, and the
# figures are set beside the authors' human-human study. `proactive baseline` runs it.
# This is how the population is calibrated: against people with people, never against the
# paper's human-robot counts.
baseline: hh
doc: Two simulated subjects per trial, each pairing of commitments with different and with the same goals.
population: population           # specs/humans/population.yaml
seed: 2024                       # every subject pair, goal draw and trial seed derives from it
trials: 12                       # per pairing
duration: 30.0                   # s, time limit of a trial (the robot study's limit; the authors' earlier human-human trials, Rysbek et al. 2023, took at most 13.8 s)
body_damping: 15.0               # N s/m per partner: a walking body does not let the tray run ahead of it, so each
                                 # hand also resists the handle's motion over the ground (assumption: the order of
                                 # hand damping, 5-30 N s/m, Tsuji et al. 1995; two partners together cost the
                                 # population's partner_damping median, 30 N s/m, what subjects expect moving a partner costs)
goals: {distance: 0.5, angles_deg: [-40, 0, 40], site_radius: 0.05}   # m, deg, m (paper; HH had the same layout)
tray: {length: 0.61, width: 0.31, mass: 2.1}                         # m, m, kg (paper)
pairings:                        # a holds the -x handle, b the +x end; goals: different | same (none has no goal)
  - {a: hard, b: hard, goals: different}
  - {a: hard, b: soft, goals: different}
  - {a: soft, b: soft, goals: different}
  - {a: hard, b: none}
  - {a: soft, b: none}
  - {a: hard, b: hard, goals: same}
  - {a: soft, b: soft, goals: same}
sources:                         # where the config's own numbers come from
  trials: {assumption: "12 per pairing: enough for a median per pairing, a few seconds of CPU; the human-human study's own counts are not used"}
  duration: {assumption: "the robot study's 30 s limit, beyond the longest human-human trial of the authors' earlier study (13.8 s, Rysbek et al. 2023)"}
  body_damping: {assumption: "a walking body does not let the tray run ahead of it: the order of hand damping, 5-30 N s/m (Tsuji et al. 1995), two partners together costing the population's partner_damping median, 30 N s/m"}
  goals.distance: {paper: "Three goal locations (n=3) were chosen to resemble human-human experiments in ..., with a ... separation angle and 0.5m away from the starting point to accommodate for the reachable workspace of the manipulator.", section: Hardware Setup}
  goals.site_radius: {assumption: "the paper gives no size of a goal site: 5 cm, as the study configs"}
  tray.mass: {paper: "We use a UR10e robot (Universal Robots), and a wooden tray with dimensions 61cmx31cmx10cm and weight m=2.1kg.", section: Hardware Setup}
human_human:                     # what the simulated dyads are compared with
  duration_s: {low: 7.9, median: 10.3, high: 13.8, source: {literature: "the authors' earlier human-human study (Rysbek et al. 2023, which the paper cites for its task and its human-human experiments; its public analysis code, 2020-21 trials): trial durations, start (grasp detected) to goal reached; not a figure of this paper"}}
  decision_s: {low: 2.5, high: 7.9, source: {literature: "the authors' earlier human-human study (Rysbek et al. 2023; its public analysis code): the decision came 2.5-7.9 s after the start"}}
  conflict_s: {median: 2.9, source: {literature: "Koc University HHI dataset (20 dyads, 399 trials, annotated segments): persistent-conflict segments, median (a different task: a 2D virtual maze with haptic devices)"}}
