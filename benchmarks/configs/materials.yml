# The materials profile (issue 7's materials rows): python -m benchmarks.sweep benchmarks/configs/materials.yml
# Fold and place on the three material presets, the goal-sequence servo with the default dictionary
# (demonstrations on the task's own stretchable cloth) against one built from demonstrations of all
# three materials (the same 20 seeds recorded once per material), beside the scripted expert;
# held-out seeds 2000-2019. 2 tasks x 3 methods x 3 conditions x 20 seeds = 360 episodes.
name: materials
tasks: [ClothPlace-v0, ClothFold-v0]
seeds: 2000-2019
conditions:
  - name: stretchable
    material: stretchable
  - name: towel
    material: towel
  - name: unstretchable
    material: unstretchable
methods:
  - method: expert
  # the goal-sequence settings of benchmarks/configs/servo.yml's how-sequence row
  - method: how
    name: how-sequence
    goal_mode: sequence
    params: &sequence
      gain: 4.0
      stall_speed: {ClothPlace-v0: 0.5, ClothFold-v0: 1.0}
      hold_converged: {ClothPlace-v0: false, ClothFold-v0: true}
      approach_error: {ClothPlace-v0: 0.6, ClothFold-v0: null}
  - method: how
    name: how-sequence-mixed
    goal_mode: sequence
    params: *sequence
    dictionary:
      materials: [stretchable, towel, unstretchable]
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
