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
  # Rows run in this profile until 2026-12-17 and dropped since (their dictionaries are in the git
  # history of this file; held-out seeds 2000-2019, pooled over dictionary seeds 0-3 where so named,
  # success default / randomized visuals, flatten, place, fold): 500 words from 15000 pairs of the 20
  # demos (pooled) 56 / 56%, 25 / 20%, 50 / 40%; demos recorded under randomized visuals 55 / 55%,
  # 15 / 5%, 25 / 25%; the wide camera with 60 demos and 500 words 80 / 75%, 45 / 50%, 20 / 15%; each
  # task's camera and dictionary (flatten and place wide with 60 demos, fold main, 500 words, random
  # pairs; pooled) 69 / 68%, 39 / 41%, 50 / 40%. Validation that chose the settings below: flatten and
  # place through the wide camera with 60 demos and 500 words (seeds 500-559, dictionary seeds 0 / 1:
  # flatten 60.0 / 61.7% against 58.3 / 46.7% through the main camera with 300 words; place 50.0 /
  # 45.0% against 10.0 / 11.7%), fold through the main camera with 500 words from 15000 pairs (pooled
  # over dictionary seeds 0-3: 52.5% against 49.2% with 300 words; the wide camera 15% against 60% on
  # 500-519).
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
  # the same with the settings chosen last (flatten as above, to the last bit). Fold's dictionary from
  # its 20 demonstrations recorded under randomized visuals (`randomize_visuals: true`; validation seeds
  # 500-559, dictionary seeds 0 / 1, success default / randomized visuals: 70.0 / 70.0% and 65.0 /
  # 63.3%, against 65.0 / 53.3% and 73.3 / 73.3% from the default demos: pooled 67.5 / 66.7% against
  # 69.2 / 63.3%, the gap 0.8 points against 5.8). Place's final approach on goal-local words and
  # without the lift stage: ClothPlace-v0's sequence is carried, placed (`env:
  # {intermediate_goals: [carried]}`; with the lift the servo reached the last goal at steps 33-58,
  # without it at 12-48), and on the last goal the servo codes the error over the goal-local words of
  # the 10 demonstrations whose last frame is nearest the goal image's feature (`local_demos: 10`; the
  # dictionary stores the final pairs of every 3rd frame, `local_stride: 3`). Validation seeds 500-559,
  # place, success with dictionary seeds 0 / 1 / 2 / 3 (pooled), against 55.0 / 63.3 / 56.7 / 60.0%
  # (58.8%) for the row above: without the lift 60.0 / 68.3 / 58.3 / 66.7% (63.3%); with it and the
  # goal-local words 65.0 / 68.3 / 68.3 / 68.3% (67.5%). local_demos 5 / 10 / 15 / 20 (seed 0): 51.7 /
  # 66.7 / 65.0 / 63.3%; only the N words of the 10 nearest demos: 60.0% (seed 0); words within 0.3 m
  # of the goal instead of the nearest demos: 43.3%; 150 demonstrations (seeds 0-149) with local_demos
  # 10 / 20 / 30: 63.8 / 67.5 / 69.6% (pooled over seeds 0-3), within noise of 67.5%, so 60 stay. With the true r - r* in place of the coded one
  # the same loop reaches 87.5% (seeds 500-539): the visual estimate is what is left (the cosine of the
  # coded and the true r - r* falls from 0.94-0.99 beyond 20 cm to 0.13-0.26 within 10 cm, N words).
  # Since the second session of 2026-12-17: fold's dictionary from 100 demonstrations (seeds 0-99, still
  # under randomized visuals) and place's final approach at approach_speed 0.3. Validation seeds
  # 500-559, success with dictionary seeds 0 / 1 / 2 / 3 (pooled), default / randomized visuals. Fold,
  # 20 demos (the row before): 70.0 / 65.0% and 70.0 / 63.3% (seeds 0 / 1); 60 demos: 68.3 / 80.0 / 76.7
  # / 81.7% (76.7%) and 70.0 / 76.7 / 73.3 / 73.3% (73.3%); 100 demos: 93.3 / 83.3 / 90.0 / 80.0%
  # (86.7%) and 76.7 / 81.7 / 85.0 / 68.3% (77.9%). Place, approach_speed 0.2 (the row before): 65.0 /
  # 68.3 / 68.3 / 68.3% (67.5%); 0.3: 68.3 / 71.7 / 70.0 / 70.0% (70.0%); 0.4: 68.3 / 70.0% (seeds 0 /
  # 1); 0.3 with approach_error 0.5: 73.3 / 71.7 / 66.7 / 70.0% (70.4%), with 0.7: 61.7 / 68.3%. Tried
  # there and left out (seeds 0 / 1 unless named): place's demonstrations with exploration noise 0.04
  # (58.3 / 65.0%); place with stall_window 10 (71.7 / 65.0 / 61.7 / 60.0%, 64.6%) or 15 (50% on seed
  # 0); 60 demonstrations whose expert, after laying the cloth down, drags it 5 cm / 0.3 rad away and
  # back (130 steps; 60.0 / 60.0%); 100 demonstrations under randomized visuals (68.3 / 60.0%); goal
  # images settled for 1 s instead of 0.25 (`goal_settle: 1.0`, with approach_speed 0.3: 70.0 / 71.7%);
  # goal-local words grouped by goal passage (place 48.3 / 58.3%, 13.3 / 13.3% when every goal of the
  # sequence used them; fold 60.0% on seed 0); fold with goal-local words on its last goal (56.7 /
  # 53.3%), with them only from the frames after the demonstration passed "over" (73.3 / 66.7%), with
  # the final approach (approach_error 0.6: 65.0 / 61.7%, also with approach_rise 0: 65.0 / 61.7%),
  # stall_window 3 (63.3 / 51.7%) or 8 (68.3% on seed 0).
  # Since 2026-12-17 (third session), place only: the held edge keeps its length (`keep_separation`:
  # the two grippers' distance stays what it was at the first step; the servo reads the robot's own
  # configuration for it, never the cloth), a goal is left by the stall rule only once its relative
  # error has fallen by a fifth (`stall_drop: 0.2`), and the final approach runs at approach_speed 0.4.
  # Why: with the true r - r* the loop reached 93.3% on seeds 500-559 (dictionary 0), and all 4 of its
  # failures had left the carried goal 21-38 cm off at steps 12-20, while the feature error still sat
  # at 0.93-1.00 (the cloth and the goal image did not overlap yet); with stall_drop 0.2: 60 / 60. The
  # coded loop's failures ended with the separation at 0.27-0.56 m against 0.40 in 14 of 19.
  # Validation seeds 500-559, success with dictionary seeds 0 / 1 / 2 / 3 (pooled), against 68.3 /
  # 71.7 / 70.0 / 70.0% (70.0%) for the row before: keep_separation and stall_drop 0.2 75.0 / 71.7 /
  # 80.0 / 68.3% (73.8%); the same with approach_speed 0.4 80.0 / 73.3 / 80.0 / 66.7% (75.0%), with
  # 0.5 78.3 / 75.0% (seeds 0 / 1). On dictionary 0: keep_separation alone 70.0%, stall_drop alone
  # 68.3%; stall_drop 0.1 and 0.3 (with keep_separation, seeds 0 / 1): 70.0 / 71.7% and 70.0 / 66.7%.
  # Not for flatten (its grippers start at the corners of a crumpled cloth: keeping that distance kept
  # it from being pulled flat, 0% on seeds 0 / 1) nor fold (90.0 / 90.0% against 93.3 / 83.3%);
  # stall_drop 0.2 alone lowered flatten to 18.3 / 23.3 / 30.0 / 28.3% (against 68.3 / 76.7 / 81.7 /
  # 73.3%).
  # Tried beside it and left out (place, dictionary seeds 0 / 1, against 80.0 / 73.3%): approach_rise
  # 0.05 (75.0 / 78.3%) and 0.1 (73.3 / 73.3%); rho 0.05 (75.0 / 71.7%) and 0.2 (70.0 / 70.0%);
  # local_demos 20 (78.3 / 76.7%); gain 6 (80.0 / 76.7%); on the last goal, the servo's own last 30 or
  # 10 transitions added to the goal-local words as words (seed 0: 75.0% and 78.3%); keep_separation
  # that also keeps the held edge level (both grippers at one height: 73.3 / 71.7%); goal-local words
  # on the carried goal too (seed 0: 70.0%). stall_speed 1.0 or 0.7 instead of 0.5 gave the same
  # 80.0 / 73.3%: with stall_drop it no longer binds, and it stays as it was.
  # Since 2026-12-17 (fourth session), place only: pose words on the final approach (`pose_words: 80`:
  # the goal image's cloth moved on the table plane by 80 known shifts within 6 cm and turns within
  # 0.15 rad, through the reset info's table homography; the grippers' planar motion from that pose
  # estimate, their height from the goal-local words but never upward). Why: within 10 cm of the goal
  # the goal-local words' direction was lost, and the pose words' shift estimate followed the cloth's
  # (within 1 cm at 2-4 cm on seed 502); and the goal-local words raised the grippers on the final
  # approach (2.6 -> 8.6 cm on seed 502, the cloth slid back while held in the air). Validation seeds
  # 500-559, success with dictionary seeds 0 / 1 / 2 / 3 (pooled), against 80.0 / 73.3 / 80.0 / 66.7%
  # (75.0%) for the row before: 88.3 / 81.7 / 86.7 / 80.0% (84.2%). The pose words' planar motion alone
  # (heights as before, a prototype): 80.0% on seed 0; never upward alone: 80.0 / 75.0% (seeds 0 / 1).
  # Measured beside it and left as they were (seeds 0 / 1): in a prototype (its own draws and a
  # colour-difference mask; 86.7 / 80.0% at the settings adopted) 40 or 160 words 85.0 / 80.0% and
  # 88.3 / 80.0%, shifts within 4 or 10 cm 85.0 / 78.3% and 86.7 / 81.7%, turns within 0.08 or 0.25
  # rad 85.0 / 83.3% and 86.7 / 81.7%, pose words from a relative error of 0.8 or 0.9 with the approach
  # speed still from 0.6 83.3 / 81.7% and 80.0 / 80.0%; with pose words as adopted (88.3 / 81.7%)
  # approach_rise None or 0.1 88.3 / 81.7% and 88.3 / 83.3%, approach_speed 0.3 or 0.6 85.0 / 81.7% and
  # 88.3 / 83.3%, approach_error 0.5 or 0.7 80.0 / 80.0% and 85.0 / 81.7%. Tried for the carried goal,
  # whose failures leave it 13-16 cm too low: pose words on it below a relative error of 0.75 (85.0 /
  # 78.3%), no descent before the last goal (85.0 / 85.0%), the lift stage back (58.3 / 65.0% with no
  # descent, 55.0 / 51.7% without).
  # Then the carried goal nearer the target: `carried_overshoot: 1.1` (ClothPlace-v0's env: the edge
  # held 1.1 cloth lengths beyond the target instead of the expert's 1.3; the demonstrations keep
  # their expert). Validation seeds 500-559, success with dictionary seeds 0 / 1 (mean) at overshoot
  # 0.9 / 1.0 / 1.1 / 1.2 / 1.3 / 1.5: 41 + 40 / 52 + 54 / 55 + 56 / 53 + 53 / 53 + 49 / 41 + 41 of
  # 60; at 1.1 with dictionary seeds 0 / 1 / 2 / 3: 91.7 / 93.3 / 95.0 / 86.7% (91.7%, against 84.2%).
  # The L+ and Broyden rows below get the same goal list.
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
