# The `best` recipe: each task's lead configuration of the dictionary servo (cloth_eval.recipes).
# Robot-only tasks: the servo profile's lead row (benchmarks/configs/servo.yml, how-sequence-chosen-dict0):
# the goal sequence with each task's camera, word pairing and final-approach settings, 15,000 pairs and
# 500 words. ClothHumanShirt-v0: the full profile's servo (benchmarks/configs/full.yml: the goal sequence,
# gain 1). ClothHumanStretch-v0: the goal set that follows the person, its goal chosen by the image's top
# rows (the person's side). ClothHumanFold-v0: the hand-meeting servo (the robot's corners to the
# person's hands, located in two calibrated views).
format: cloth_servo_suite.recipe/1
tasks:
  ClothFlatten-v0:
    goal_mode: sequence
    camera: wide
    dictionary: {n_pairs: 15000, n_words: 500, seed: 0, seeds: 0-59, pairs: final}
    params: {gain: 4.0, stall_speed: 1.0}
  ClothPlace-v0:
    goal_mode: sequence
    camera: wide
    env: {intermediate_goals: [carried], carried_overshoot: 1.1}
    dictionary: {n_pairs: 15000, n_words: 500, seed: 0, seeds: 0-59, pairs: final, local_stride: 3}
    params: {gain: 4.0, stall_speed: 0.5, approach_error: 0.6, local_demos: 10, approach_speed: 0.4,
             keep_separation: true, stall_drop: 0.2, pose_words: 80}
  ClothFold-v0:
    goal_mode: sequence
    dictionary: {n_pairs: 15000, n_words: 500, seed: 0, seeds: 0-99, pairs: next, randomize_visuals: true}
    params: {gain: 4.0, stall_speed: 1.0, hold_converged: true}
  ClothHumanFold-v0:
    method: meet
  ClothHumanShirt-v0:
    goal_mode: sequence
    dictionary: {seeds: 0-19, n_pairs: 5000, n_words: 300, seed: 0}
    params: {gain: 1.0}
  ClothHumanStretch-v0:
    goal_mode: set
    dictionary: {n_pairs: 15000, n_words: 500, seed: 0, seeds: 0-59, pairs: next}
    params: {gain: 8.0, set_choice_rows: 0.2}
