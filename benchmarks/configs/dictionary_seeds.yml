# How much does a servo row depend on the dictionary's random seed (the sampling of its word pairs
# and its K-means)? python -m benchmarks.sweep benchmarks/configs/dictionary_seeds.yml
# The servo profile's goal-sequence servo (main camera, its settings) with dictionaries that differ
# only in `dictionary: {seed: k}`, k = 0-3 (0 is the servo profile's), on validation seeds 500-519.
# 3 tasks x 4 dictionaries x 20 seeds = 240 episodes (9 new dictionaries).
name: dictionary_seeds
tasks: [ClothFlatten-v0, ClothPlace-v0, ClothFold-v0]
seeds: 500-519
seed_split: validation
conditions:
  - name: default
methods:
  - method: how
    name: how-sequence-dict0
    goal_mode: sequence
    params: &sequence
      gain: 4.0
      stall_speed: {ClothFlatten-v0: 1.0, ClothPlace-v0: 0.5, ClothFold-v0: 1.0}
      hold_converged: {ClothFold-v0: true, default: false}
      approach_error: {ClothPlace-v0: 0.6, default: null}
    dictionary:
      seed: 0
  - method: how
    name: how-sequence-dict1
    goal_mode: sequence
    params: *sequence
    dictionary:
      seed: 1
  - method: how
    name: how-sequence-dict2
    goal_mode: sequence
    params: *sequence
    dictionary:
      seed: 2
  - method: how
    name: how-sequence-dict3
    goal_mode: sequence
    params: *sequence
    dictionary:
      seed: 3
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
  # the goal-sequence servo over its four dictionaries (80 episodes a task): a row less tied to one
  # dictionary's draw; its interval resamples the episodes, so it holds the dictionaries as sampled
  pools:
    how-sequence-dicts0-3: [how-sequence-dict0, how-sequence-dict1, how-sequence-dict2, how-sequence-dict3]
