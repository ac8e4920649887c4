# The servo profile (issue 7's closed-loop table): python -m benchmarks.sweep benchmarks/configs/servo.yml
# The robot-only tasks, the dictionary servo with one goal (single) and with the task's goal sequence
# (goals from the task geometry, switched on the paper's i* rule plus the convergence rule), the L+ and
# Broyden servos on the same goal list, the scripted expert and random motion; default and randomized
# visuals; held-out seeds 2000-2019. 3 tasks x 6 methods x 2 conditions x 20 seeds = 720 episodes.
name: servo
tasks: [ClothFlatten-v0, ClothPlace-v0, ClothFold-v0]
seeds: 2000-2019
conditions:
  - name: default
  - name: visuals
    randomize_visuals: true
methods:
  - method: expert
  - method: random
  # gains chosen on validation seeds 500-509 (by mean normalized performance among 0.5, 1, 2, 4)
  - method: how
    name: how-single
    goal_mode: single
    params: &gains
      gain: {ClothFlatten-v0: 4.0, ClothPlace-v0: 0.5, ClothFold-v0: 2.0}
  - method: how
    name: how-sequence
    goal_mode: sequence
    params: *gains
  - method: interaction
    name: interaction-sequence
    goal_mode: sequence
    params: *gains
  - method: broyden
    name: broyden-sequence
    goal_mode: sequence
    params: *gains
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
