# The human fold from vision: python -m benchmarks.sweep benchmarks/configs/human_fold.yml
# The `best` recipe (the hand-meeting servo: the robot's corners to the person's hands, located in
# the main and top views) beside the full profile's dictionary servos (300-word dictionaries from 20
# demonstrations, gain 1, the goal set), holding still and the scripted expert; default and randomized
# visuals, the person 1.5x faster; held-out seeds 2000-2019.
# 1 task x 6 methods x 3 conditions x 20 seeds = 360 episodes (2 dictionaries).
name: human-fold
tasks: [ClothHumanFold-v0]
seeds: 2000-2019
conditions:
  - name: default
  - name: visuals
    randomize_visuals: true
  - name: fast-human
    human_speed: 1.5
methods:
  - method: expert
  - method: zero
  - method: how
    goal_mode: set
    params: {gain: 1.0}
  - method: interaction
    goal_mode: set
    params: {gain: 1.0}
  - recipe: best
  # the dictionary servo over the main and top cameras (their views side by side; docs/controller.md
  # "Several cameras"), chosen on validation seeds 500-529 pooled over dictionary seeds 0 and 1
  - method: how
    name: how-two-views
    goal_mode: set
    camera: main+top
    dictionary: {seeds: 0-59, n_pairs: 15000, n_words: 500, pairs: final}
    params: {gain: 2.0, rho: 0.03}
dictionary:
  seeds: 0-19
  feature: how+hog
  n_pairs: 5000
  n_words: 300
  fit_frames: 64
  seed: 0
report:
  bootstrap_reps: 2000
  seed: 0
