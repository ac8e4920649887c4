# The lead place row's servo with dictionaries clustered by K-means on the full features and on their
# first 128 principal components (kmeans_dims), four dictionary seeds each:
#   python -m benchmarks.sweep benchmarks/configs/dictionary_clustering.yml
name: dictionary_clustering
tasks: [ClothPlace-v0]
seeds: 2000-2019
conditions:
  - name: default
methods:
  - method: how
    name: how-chosen-kmeans-dict0
    goal_mode: sequence
    camera: {ClothFold-v0: null, default: wide}
    params: 
      gain: 4.0
      stall_speed: {ClothFlatten-v0: 1.0, ClothPlace-v0: 0.5, ClothFold-v0: 1.0}
      hold_converged: {ClothFold-v0: true, default: false}
      approach_error: {ClothPlace-v0: 0.6, default: null}
      local_demos: {ClothPlace-v0: 10, default: null}
      approach_speed: {ClothPlace-v0: 0.4, default: null}
      keep_separation: {ClothPlace-v0: true, default: null}
      stall_drop: {ClothPlace-v0: 0.2, default: null}
      pose_words: {ClothPlace-v0: 80, default: null}
    env: {ClothPlace-v0: {intermediate_goals: [carried], carried_overshoot: 1.1}, default: {}}
    dictionary:
      ClothPlace-v0: {seed: 0, seeds: 0-59, n_pairs: 15000, n_words: 500, pairs: final, local_stride: 3}
  - method: how
    name: how-chosen-kmeans-dict1
    goal_mode: sequence
    camera: {ClothFold-v0: null, default: wide}
    params: 
      gain: 4.0
      stall_speed: {ClothFlatten-v0: 1.0, ClothPlace-v0: 0.5, ClothFold-v0: 1.0}
      hold_converged: {ClothFold-v0: true, default: false}
      approach_error: {ClothPlace-v0: 0.6, default: null}
      local_demos: {ClothPlace-v0: 10, default: null}
      approach_speed: {ClothPlace-v0: 0.4, default: null}
      keep_separation: {ClothPlace-v0: true, default: null}
      stall_drop: {ClothPlace-v0: 0.2, default: null}
      pose_words: {ClothPlace-v0: 80, default: null}
    env: {ClothPlace-v0: {intermediate_goals: [carried], carried_overshoot: 1.1}, default: {}}
    dictionary:
      ClothPlace-v0: {seed: 1, seeds: 0-59, n_pairs: 15000, n_words: 500, pairs: final, local_stride: 3}
  - method: how
    name: how-chosen-kmeans-dict2
    goal_mode: sequence
    camera: {ClothFold-v0: null, default: wide}
    params: 
      gain: 4.0
      stall_speed: {ClothFlatten-v0: 1.0, ClothPlace-v0: 0.5, ClothFold-v0: 1.0}
      hold_converged: {ClothFold-v0: true, default: false}
      approach_error: {ClothPlace-v0: 0.6, default: null}
      local_demos: {ClothPlace-v0: 10, default: null}
      approach_speed: {ClothPlace-v0: 0.4, default: null}
      keep_separation: {ClothPlace-v0: true, default: null}
      stall_drop: {ClothPlace-v0: 0.2, default: null}
      pose_words: {ClothPlace-v0: 80, default: null}
    env: {ClothPlace-v0: {intermediate_goals: [carried], carried_overshoot: 1.1}, default: {}}
    dictionary:
      ClothPlace-v0: {seed: 2, seeds: 0-59, n_pairs: 15000, n_words: 500, pairs: final, local_stride: 3}
  - method: how
    name: how-chosen-kmeans-dict3
    goal_mode: sequence
    camera: {ClothFold-v0: null, default: wide}
    params: 
      gain: 4.0
      stall_speed: {ClothFlatten-v0: 1.0, ClothPlace-v0: 0.5, ClothFold-v0: 1.0}
      hold_converged: {ClothFold-v0: true, default: false}
      approach_error: {ClothPlace-v0: 0.6, default: null}
      local_demos: {ClothPlace-v0: 10, default: null}
      approach_speed: {ClothPlace-v0: 0.4, default: null}
      keep_separation: {ClothPlace-v0: true, default: null}
      stall_drop: {ClothPlace-v0: 0.2, default: null}
      pose_words: {ClothPlace-v0: 80, default: null}
    env: {ClothPlace-v0: {intermediate_goals: [carried], carried_overshoot: 1.1}, default: {}}
    dictionary:
      ClothPlace-v0: {seed: 3, seeds: 0-59, n_pairs: 15000, n_words: 500, pairs: final, local_stride: 3}
  - method: how
    name: how-chosen-pca128-dict0
    goal_mode: sequence
    camera: {ClothFold-v0: null, default: wide}
    params: 
      gain: 4.0
      stall_speed: {ClothFlatten-v0: 1.0, ClothPlace-v0: 0.5, ClothFold-v0: 1.0}
      hold_converged: {ClothFold-v0: true, default: false}
      approach_error: {ClothPlace-v0: 0.6, default: null}
      local_demos: {ClothPlace-v0: 10, default: null}
      approach_speed: {ClothPlace-v0: 0.4, default: null}
      keep_separation: {ClothPlace-v0: true, default: null}
      stall_drop: {ClothPlace-v0: 0.2, default: null}
      pose_words: {ClothPlace-v0: 80, default: null}
    env: {ClothPlace-v0: {intermediate_goals: [carried], carried_overshoot: 1.1}, default: {}}
    dictionary:
      ClothPlace-v0: {seed: 0, seeds: 0-59, n_pairs: 15000, n_words: 500, pairs: final, local_stride: 3, kmeans_dims: 128}
  - method: how
    name: how-chosen-pca128-dict1
    goal_mode: sequence
    camera: {ClothFold-v0: null, default: wide}
    params: 
      gain: 4.0
      stall_speed: {ClothFlatten-v0: 1.0, ClothPlace-v0: 0.5, ClothFold-v0: 1.0}
      hold_converged: {ClothFold-v0: true, default: false}
      approach_error: {ClothPlace-v0: 0.6, default: null}
      local_demos: {ClothPlace-v0: 10, default: null}
      approach_speed: {ClothPlace-v0: 0.4, default: null}
      keep_separation: {ClothPlace-v0: true, default: null}
      stall_drop: {ClothPlace-v0: 0.2, default: null}
      pose_words: {ClothPlace-v0: 80, default: null}
    env: {ClothPlace-v0: {intermediate_goals: [carried], carried_overshoot: 1.1}, default: {}}
    dictionary:
      ClothPlace-v0: {seed: 1, seeds: 0-59, n_pairs: 15000, n_words: 500, pairs: final, local_stride: 3, kmeans_dims: 128}
  - method: how
    name: how-chosen-pca128-dict2
    goal_mode: sequence
    camera: {ClothFold-v0: null, default: wide}
    params: 
      gain: 4.0
      stall_speed: {ClothFlatten-v0: 1.0, ClothPlace-v0: 0.5, ClothFold-v0: 1.0}
      hold_converged: {ClothFold-v0: true, default: false}
      approach_error: {ClothPlace-v0: 0.6, default: null}
      local_demos: {ClothPlace-v0: 10, default: null}
      approach_speed: {ClothPlace-v0: 0.4, default: null}
      keep_separation: {ClothPlace-v0: true, default: null}
      stall_drop: {ClothPlace-v0: 0.2, default: null}
      pose_words: {ClothPlace-v0: 80, default: null}
    env: {ClothPlace-v0: {intermediate_goals: [carried], carried_overshoot: 1.1}, default: {}}
    dictionary:
      ClothPlace-v0: {seed: 2, seeds: 0-59, n_pairs: 15000, n_words: 500, pairs: final, local_stride: 3, kmeans_dims: 128}
  - method: how
    name: how-chosen-pca128-dict3
    goal_mode: sequence
    camera: {ClothFold-v0: null, default: wide}
    params: 
      gain: 4.0
      stall_speed: {ClothFlatten-v0: 1.0, ClothPlace-v0: 0.5, ClothFold-v0: 1.0}
      hold_converged: {ClothFold-v0: true, default: false}
      approach_error: {ClothPlace-v0: 0.6, default: null}
      local_demos: {ClothPlace-v0: 10, default: null}
      approach_speed: {ClothPlace-v0: 0.4, default: null}
      keep_separation: {ClothPlace-v0: true, default: null}
      stall_drop: {ClothPlace-v0: 0.2, default: null}
      pose_words: {ClothPlace-v0: 80, default: null}
    env: {ClothPlace-v0: {intermediate_goals: [carried], carried_overshoot: 1.1}, default: {}}
    dictionary:
      ClothPlace-v0: {seed: 3, seeds: 0-59, n_pairs: 15000, n_words: 500, pairs: final, local_stride: 3, kmeans_dims: 128}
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
  pools:
    kmeans: [how-chosen-kmeans-dict0, how-chosen-kmeans-dict1, how-chosen-kmeans-dict2, how-chosen-kmeans-dict3]
    pca128: [how-chosen-pca128-dict0, how-chosen-pca128-dict1, how-chosen-pca128-dict2, how-chosen-pca128-dict3]
