# The human fold's `best` recipe under the person's disturbance:
# python -m benchmarks.sweep benchmarks/configs/disturbance_fold.yml
# The axes and levels of benchmarks/configs/disturbance.yml on ClothHumanFold-v0, the `best` recipe
# (the hand-meeting servo) beside the scripted expert; held-out seeds 2000-2019.
# 1 task x 2 methods x 16 conditions x 20 seeds = 640 episodes (no dictionary).
# Plots: python -m benchmarks.disturbance_plots outputs/sweeps/disturbance-fold --out benchmarks/results/disturbance-fold
name: disturbance-fold
tasks: [ClothHumanFold-v0]
seeds: 2000-2019
conditions:
  - name: default
  - {name: amplitude-0.5, human_amplitude: 0.5}
  - {name: amplitude-1.5, human_amplitude: 1.5}
  - {name: amplitude-2.0, human_amplitude: 2.0}
  - {name: tug-1.5, human_tug: 1.5}
  - {name: tug-2.0, human_tug: 2.0}
  - {name: tug-3.0, human_tug: 3.0}
  - {name: pause-0.0, human_pause: 0.0}
  - {name: pause-0.7, human_pause: 0.7}
  - {name: pause-1.0, human_pause: 1.0}
  - {name: switch-0.0, human_switch: 0.0}
  - {name: switch-0.6, human_switch: 0.6}
  - {name: switch-1.0, human_switch: 1.0}
  - {name: hands-1.5, human_hand_size: 1.5}
  - {name: hands-2.0, human_hand_size: 2.0}
  - {name: hands-3.0, human_hand_size: 3.0}
methods:
  - method: expert
  - recipe: best
report:
  bootstrap_reps: 2000
  seed: 0
