# The servo profile (issue 7's closed-loop table): python -m benchmarks.sweep benchmarks/configs/servo.yml
# The robot-only tasks, the dictionary servo with one goal (single) and with the task's goal sequence
# (goals from the task geometry, switched on the paper's i* rule plus the convergence rule), the L+ and
# Broyden servos on the same goal list, the scripted expert and random motion; default and randomized
# visuals; held-out seeds 2000-2019. 3 tasks x 17 methods x 2 conditions x 20 seeds = 2,040 episodes.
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
  # single goal: the gains of the full profile
  - method: how
    name: how-single
    goal_mode: single
    params:
      gain: {ClothFlatten-v0: 4.0, ClothPlace-v0: 0.5, ClothFold-v0: 2.0}
  # goal sequence: gain and stall_speed per task, hold_converged for fold, the final approach for
  # place (where each was chosen: docs/benchmarks.md); the L+ and Broyden rows below use these settings
  - method: how
    name: how-sequence
    goal_mode: sequence
    params: &sequence
      gain: 4.0
      stall_speed: {ClothFlatten-v0: 1.0, ClothPlace-v0: 0.5, ClothFold-v0: 1.0}
      hold_converged: {ClothFold-v0: true, default: false}
      approach_error: {ClothPlace-v0: 0.6, default: null}
  # the same with dictionaries that differ only in their random seed (word-pair sampling and K-means;
  # 0 above): how much of the row is the dictionary's draw (validation: benchmarks/configs/dictionary_seeds.yml)
  - method: how
    name: how-sequence-dict1
    goal_mode: sequence
    params: *sequence
    dictionary: {seed: 1}
  - method: how
    name: how-sequence-dict2
    goal_mode: sequence
    params: *sequence
    dictionary: {seed: 2}
  - method: how
    name: how-sequence-dict3
    goal_mode: sequence
    params: *sequence
    dictionary: {seed: 3}
  # each task's camera, dictionary and word pairing (dictionary `pairs`; random pairs above): flatten
  # and place through the wide camera with 60 demos, each frame paired with its demonstration's last
  # frame (`final`: a word is (s - s*, r - r*) toward where the demonstration ends); fold through the
  # main camera, each frame paired with the next frame where its demonstration passes a goal of the
  # sequence (`next`: lifted, upright, over, folded); 500 words from 15000 pairs
  - &pairs
    method: how
    name: how-sequence-pairs-dict0
    goal_mode: sequence
    params: *sequence
    camera: {ClothFold-v0: null, default: wide}
    dictionary:
      ClothFlatten-v0: {seed: 0, seeds: 0-59, n_pairs: 15000, n_words: 500, pairs: final}
      ClothFold-v0: {seed: 0, n_pairs: 15000, n_words: 500, pairs: next}
      ClothPlace-v0: {seed: 0, seeds: 0-59, n_pairs: 15000, n_words: 500, pairs: final}
  - <<: *pairs
    name: how-sequence-pairs-dict1
    dictionary:
      ClothFlatten-v0: {seed: 1, seeds: 0-59, n_pairs: 15000, n_words: 500, pairs: final}
      ClothFold-v0: {seed: 1, n_pairs: 15000, n_words: 500, pairs: next}
      ClothPlace-v0: {seed: 1, seeds: 0-59, n_pairs: 15000, n_words: 500, pairs: final}
  - <<: *pairs
    name: how-sequence-pairs-dict2
    dictionary:
      ClothFlatten-v0: {seed: 2, seeds: 0-59, n_pairs: 15000, n_words: 500, pairs: final}
      ClothFold-v0: {seed: 2, n_pairs: 15000, n_words: 500, pairs: next}
      ClothPlace-v0: {seed: 2, seeds: 0-59, n_pairs: 15000, n_words: 500, pairs: final}
  - <<: *pairs
    name: how-sequence-pairs-dict3
    dictionary:
      ClothFlatten-v0: {seed: 3, seeds: 0-59, n_pairs: 15000, n_words: 500, pairs: final}
      ClothFold-v0: {seed: 3, n_pairs: 15000, n_words: 500, pairs: next}
      ClothPlace-v0: {seed: 3, seeds: 0-59, n_pairs: 15000, n_words: 500, pairs: final}
  # the lead row: flatten as in the pairing row (the same episodes to the last bit); fold's dictionary
  # from 100 demonstrations (seeds 0-99) recorded under randomized visuals; place's sequence without the lift
  # stage (carried, placed) and its carried goal 1.1 cloth lengths beyond the target (`env`), on its
  # last goal the goal-local words of the 10 demonstrations whose last frame is nearest the goal
  # image's feature (`local_demos: 10`; the dictionary stores the final pairs of every 3rd frame,
  # `local_stride: 3`), the final approach at approach_speed 0.4, the held edge kept at its length
  # (`keep_separation`), a goal left by the stall rule only once its error has fallen by a fifth
  # (`stall_drop: 0.2`) and 80 pose words on the final approach (where each was chosen:
  # docs/benchmarks.md). The L+ and Broyden rows below get the same goal list.
  - &local
    <<: *pairs
    name: how-sequence-chosen-dict0
    params: &local_params
      <<: *sequence
      local_demos: {ClothPlace-v0: 10, default: null}
      approach_speed: {ClothPlace-v0: 0.4, default: null}
      keep_separation: {ClothPlace-v0: true, default: null}
      stall_drop: {ClothPlace-v0: 0.2, default: null}
      pose_words: {ClothPlace-v0: 80, default: null}
    env: &carried {ClothPlace-v0: {intermediate_goals: [carried], carried_overshoot: 1.1}, default: {}}
    dictionary:
      ClothFlatten-v0: {seed: 0, seeds: 0-59, n_pairs: 15000, n_words: 500, pairs: final}
      ClothFold-v0: {seed: 0, seeds: 0-99, n_pairs: 15000, n_words: 500, pairs: next, randomize_visuals: true}
      ClothPlace-v0: {seed: 0, seeds: 0-59, n_pairs: 15000, n_words: 500, pairs: final, local_stride: 3}
  - <<: *local
    name: how-sequence-chosen-dict1
    dictionary:
      ClothFlatten-v0: {seed: 1, seeds: 0-59, n_pairs: 15000, n_words: 500, pairs: final}
      ClothFold-v0: {seed: 1, seeds: 0-99, n_pairs: 15000, n_words: 500, pairs: next, randomize_visuals: true}
      ClothPlace-v0: {seed: 1, seeds: 0-59, n_pairs: 15000, n_words: 500, pairs: final, local_stride: 3}
  - <<: *local
    name: how-sequence-chosen-dict2
    dictionary:
      ClothFlatten-v0: {seed: 2, seeds: 0-59, n_pairs: 15000, n_words: 500, pairs: final}
      ClothFold-v0: {seed: 2, seeds: 0-99, n_pairs: 15000, n_words: 500, pairs: next, randomize_visuals: true}
      ClothPlace-v0: {seed: 2, seeds: 0-59, n_pairs: 15000, n_words: 500, pairs: final, local_stride: 3}
  - <<: *local
    name: how-sequence-chosen-dict3
    dictionary:
      ClothFlatten-v0: {seed: 3, seeds: 0-59, n_pairs: 15000, n_words: 500, pairs: final}
      ClothFold-v0: {seed: 3, seeds: 0-99, n_pairs: 15000, n_words: 500, pairs: next, randomize_visuals: true}
      ClothPlace-v0: {seed: 3, seeds: 0-59, n_pairs: 15000, n_words: 500, pairs: final, local_stride: 3}
  # the L+ and Broyden servos on the lead row's goal list (place: carried, placed) and settings
  - method: interaction
    name: interaction-sequence
    goal_mode: sequence
    params: *sequence
    env: *carried
  - method: broyden
    name: broyden-sequence
    goal_mode: sequence
    params: *sequence
    env: *carried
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
    how-sequence-dicts0-3: [how-sequence, how-sequence-dict1, how-sequence-dict2, how-sequence-dict3]
    how-sequence-pairs-dicts0-3: [how-sequence-pairs-dict0, how-sequence-pairs-dict1, how-sequence-pairs-dict2,
                                  how-sequence-pairs-dict3]
    how-sequence-chosen-dicts0-3: [how-sequence-chosen-dict0, how-sequence-chosen-dict1, how-sequence-chosen-dict2,
                                  how-sequence-chosen-dict3]
