# The human fold's dictionary servo over the main and top cameras (benchmarks/configs/human_fold.yml's
# how-two-views) under the person's disturbance: the axes and levels of disturbance_fold.yml, held-out
# seeds 2000-2019. 1 task x 1 method x 16 conditions x 20 seeds = 320 episodes (1 dictionary).
#   python -m benchmarks.sweep benchmarks/configs/disturbance_fold_views.yml
# Its line joins the other methods' in the human fold's plot:
#   python -m benchmarks.disturbance_plots benchmarks/results/disturbance benchmarks/results/disturbance-fold \
#       benchmarks/results/disturbance-stretch outputs/sweeps/disturbance-fold-views --out benchmarks/results/disturbance
name: disturbance-fold-views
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
  - method: how
    name: how-two-views
    goal_mode: set
    camera: main+top
    dictionary: {seeds: 0-59, n_pairs: 15000, n_words: 500, pairs: final}
    params: {gain: 2.0, rho: 0.03}
report:
  bootstrap_reps: 2000
  seed: 0
