# The servo profile (issue 7's closed-loop table): python -m benchmarks.sweep benchmarks/configs/servo.yml
# The robot-only tasks, the dictionary servo with one goal (single) and with the task's goal sequence
# (goals from the task geometry, switched on the paper's i* rule plus the convergence rule), the L+ and
# Broyden servos on the same goal list, the scripted expert and random motion; default and randomized
# visuals; held-out seeds 2000-2019. 3 tasks x 23 methods x 2 conditions x 20 seeds = 2,760 episodes.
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
  # single goal: the gains of the full profile (validation seeds 500-509, among 0.5, 1, 2, 4)
  - method: how
    name: how-single
    goal_mode: single
    params:
      gain: {ClothFlatten-v0: 4.0, ClothPlace-v0: 0.5, ClothFold-v0: 2.0}
  # goal sequence: gain and stall_speed chosen on validation seeds 500-509 (gains 1, 2, 4, 6, 8;
  # stall_speed 0.5, 0.7, 1): place 4 / 0.5, flatten 4 / 1, fold 4 / 1. hold_converged (stop once
  # converged on the last goal) on validation seeds 500-519, after the settled goal images: fold 45%
  # -> 60% success, flatten 65% -> 25%, place 30% -> 25% (+0.50 -> +0.21), so fold only. The final
  # approach (approach_error 0.6, with the defaults approach_speed 0.2 and approach_rise 0.03) on
  # validation seeds 500-539, wide camera: place 42.5% -> 55% success (main camera 22.5% -> 30%),
  # fold 55% -> 50% and flatten 65% -> 65% (500-519), so place only. The L+ and Broyden servos get
  # the same goal list and settings.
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
  # the same with 500 words from 15000 pairs (the same 20 demonstrations), dictionary seeds 0-3. Validation
  # seeds 500-559, pooled over the four dictionaries (240 episodes a task), against 300 words from 5000
  # pairs: fold 45.0% -> 53.8% (seeds 520-559 alone, which an earlier 20-seed check on 500-519 had not
  # seen: 43.8% -> 52.5%), flatten 51.2% -> 44.2%, place 19.6% -> 21.2%
  - method: how
    name: how-sequence-w500-dict0
    goal_mode: sequence
    params: *sequence
    dictionary: {seed: 0, n_pairs: 15000, n_words: 500}
  - method: how
    name: how-sequence-w500-dict1
    goal_mode: sequence
    params: *sequence
    dictionary: {seed: 1, n_pairs: 15000, n_words: 500}
  - method: how
    name: how-sequence-w500-dict2
    goal_mode: sequence
    params: *sequence
    dictionary: {seed: 2, n_pairs: 15000, n_words: 500}
  - method: how
    name: how-sequence-w500-dict3
    goal_mode: sequence
    params: *sequence
    dictionary: {seed: 3, n_pairs: 15000, n_words: 500}
  # the same with a dictionary from demonstrations recorded under randomized visuals (validation
  # seeds 500-519, default / randomized visuals, without hold_converged: fold 45 / 30% -> 60 / 50%,
  # place 30 / 30% -> 15 / 50%, flatten 65 / 55% -> 55 / 40%; measured before the paired draws of
  # 2026-12-16, when the demonstrations and the randomized-visuals episodes had other starts)
  - method: how
    name: how-sequence-visdemos
    goal_mode: sequence
    params: *sequence
    dictionary:
      randomize_visuals: true
  # the same through the wide camera (cloth_envs' camera="wide": the whole cloth and both grippers
  # in every expert frame), its dictionary from 60 demonstrations (seeds 0-59), 15000 pairs, 500
  # words. Validation seeds 500-519, place: main camera 30% (20 demos) / 20% (60 demos), wide 30%
  # (20 demos) / 50% (60 demos) / 45% (100 demos, 500 words); fold with it 15% (main: 60%).
  - method: how
    name: how-sequence-wide
    camera: wide
    goal_mode: sequence
    params: *sequence
    dictionary:
      seeds: 0-59
      n_pairs: 15000
      n_words: 500
  # the goal-sequence servo with each task's camera and dictionary chosen on validation seeds 500-559
  # (success with dictionary seeds 0 / 1; measured on 2026-12-17 on an AMD EPYC, whose servo rows
  # differ from the earlier machine's, see the README): flatten and place through the wide camera with
  # 60 demos and 500 words (flatten 60.0 / 61.7%, against 58.3 / 46.7% through the main camera with 300
  # words; place 50.0 / 45.0%, against 10.0 / 11.7%), fold through the main camera with 500 words from
  # 15000 pairs (pooled over dictionary seeds 0-3, 240 episodes: 52.5% against 49.2% with 300 words;
  # the earlier machine 53.8% against 45.0%; the wide camera scored 15% against 60% on 500-519 there).
  # Dictionary seeds 0-3, pooled below.
  - &tasks
    method: how
    name: how-sequence-tasks-dict0
    goal_mode: sequence
    params: *sequence
    camera: {ClothFold-v0: null, default: wide}
    dictionary:
      ClothFlatten-v0: {seed: 0, seeds: 0-59, n_pairs: 15000, n_words: 500}
      ClothFold-v0: {seed: 0, n_pairs: 15000, n_words: 500}
      ClothPlace-v0: {seed: 0, seeds: 0-59, n_pairs: 15000, n_words: 500}
  - <<: *tasks
    name: how-sequence-tasks-dict1
    dictionary:
      ClothFlatten-v0: {seed: 1, seeds: 0-59, n_pairs: 15000, n_words: 500}
      ClothFold-v0: {seed: 1, n_pairs: 15000, n_words: 500}
      ClothPlace-v0: {seed: 1, seeds: 0-59, n_pairs: 15000, n_words: 500}
  - <<: *tasks
    name: how-sequence-tasks-dict2
    dictionary:
      ClothFlatten-v0: {seed: 2, seeds: 0-59, n_pairs: 15000, n_words: 500}
      ClothFold-v0: {seed: 2, n_pairs: 15000, n_words: 500}
      ClothPlace-v0: {seed: 2, seeds: 0-59, n_pairs: 15000, n_words: 500}
  - <<: *tasks
    name: how-sequence-tasks-dict3
    dictionary:
      ClothFlatten-v0: {seed: 3, seeds: 0-59, n_pairs: 15000, n_words: 500}
      ClothFold-v0: {seed: 3, n_pairs: 15000, n_words: 500}
      ClothPlace-v0: {seed: 3, seeds: 0-59, n_pairs: 15000, n_words: 500}
  # the same with each task's word pairing (dictionary `pairs`; random pairs above): flatten and place
  # pair each frame with its demonstration's last frame (`final`: a word is (s - s*, r - r*) toward
  # where the demonstration ends, the paper's definition of a word), fold with the next frame where its
  # demonstration passes a goal of the sequence (`next`: lifted, upright, over, folded). Validation seeds
  # 500-559 on 2026-12-17 (AMD EPYC), success with dictionary seeds 0 / 1 / 2 / 3 (pooled):
  #   place   random 50.0 / 45.0 / 38.3 / 46.7% (45.0%), final 55.0 / 63.3 / 56.7 / 60.0% (58.8%),
  #           next 25.0 / 8.3% (seeds 0 / 1)
  #   flatten random 60.0 / 61.7 / 63.3 / 43.3% (57.1%), final 68.3 / 76.7 / 81.7 / 73.3% (75.0%),
  #           next 38.3 / 30.0%
  #   fold    random 56.7 / 48.3% (52.5% over seeds 0-3 in the session before), final 40.0 / 38.3%,
  #           next 65.0 / 73.3 / 75.0 / 58.3% (67.9%), half random and half final 53.3 / 58.3%
  # Place without the final approach (final pairs): 60.0 / 63.3 / 60.0 / 56.7% (60.0%), within noise
  # of it, so the settings stay.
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
  - method: interaction
    name: interaction-sequence
    goal_mode: sequence
    params: *sequence
  - method: broyden
    name: broyden-sequence
    goal_mode: sequence
    params: *sequence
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
    how-sequence-w500-dicts0-3: [how-sequence-w500-dict0, how-sequence-w500-dict1, how-sequence-w500-dict2,
                                 how-sequence-w500-dict3]
    how-sequence-tasks-dicts0-3: [how-sequence-tasks-dict0, how-sequence-tasks-dict1, how-sequence-tasks-dict2,
                                  how-sequence-tasks-dict3]
    how-sequence-pairs-dicts0-3: [how-sequence-pairs-dict0, how-sequence-pairs-dict1, how-sequence-pairs-dict2,
                                  how-sequence-pairs-dict3]
