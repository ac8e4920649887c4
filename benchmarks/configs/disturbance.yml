# The person's disturbance as axes: python -m benchmarks.sweep benchmarks/configs/disturbance.yml
# The three human-in-the-loop tasks, each in its own goal mode, under five axes of the scripted person
# at four levels each (the default level included): how far they move (human_amplitude), how hard they
# pull (human_tug), how often they pause (human_pause) and change their mind (human_switch), and how
# much of the cloth their hands cover (human_hand_size).
# PPO: the committed models (30k env steps, benchmarks/results/rl/ppo/<task>).
# Plots: python -m benchmarks.disturbance_plots outputs/sweeps/disturbance
name: disturbance
tasks: [ClothHumanFold-v0, ClothHumanShirt-v0, ClothHumanStretch-v0]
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
  - method: how
    params: &gains
      gain: 1.0
  - method: interaction
    params: *gains
  - method: ppo
    params: {model: "benchmarks/results/rl/ppo/{task}"}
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
