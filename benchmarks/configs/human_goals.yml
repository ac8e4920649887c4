# Goals that follow the person on ClothHumanStretch-v0: python -m benchmarks.sweep benchmarks/configs/human_goals.yml
# The full profile's servos (300-word dictionaries from 20 demonstrations, gain 1) with the task's one
# goal (the sheet at its reset pose) and with its goal set (the sheet moved with the person's edge,
# the goal of smallest feature error chosen every step), and the `best` recipe (the goal set, chosen
# by the image's top rows); default and randomized visuals, the person 1.5x faster; held-out seeds
# 2000-2019. 1 task x 7 methods x 3 conditions x 20 seeds = 420 episodes (1 dictionary).
name: human-goals
tasks: [ClothHumanStretch-v0]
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
    name: how-single
    goal_mode: single
    params: {gain: 1.0}
  - method: how
    name: how-set
    goal_mode: set
    params: {gain: 1.0}
  - method: interaction
    name: interaction-single
    goal_mode: single
    params: {gain: 1.0}
  - method: interaction
    name: interaction-set
    goal_mode: set
    params: {gain: 1.0}
  - recipe: best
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
