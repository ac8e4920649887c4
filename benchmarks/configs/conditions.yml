# Robustness of the dictionary servo beside the expert: materials and randomized physics.
#   python -m benchmarks.sweep benchmarks/configs/conditions.yml
# 6 tasks x 2 methods x 5 conditions x 20 seeds = 1,200 episodes, plus the six dictionaries of the
# full profile (the same cache keys). Give it its own --out: a folder's summary.md and plan.json
# belong to the last config run there (rows of other configs in rows.jsonl are kept and ignored).
name: conditions
tasks: all
seeds: 2000-2019
conditions:
  - name: default
  # each task's default material is one of these three (flatten, place, fold, shirt: stretchable;
  # human fold: towel; stretch: unstretchable), so one of them repeats the default there
  - name: stretchable
    material: stretchable
  - name: unstretchable
    material: unstretchable
  - name: towel
    material: towel
  - name: physics
    randomize_physics: true
methods:
  - method: expert
  - method: how
    params:
      gain: {ClothFlatten-v0: 4.0, ClothPlace-v0: 0.5, ClothFold-v0: 2.0, ClothHumanFold-v0: 1.0,
             ClothHumanShirt-v0: 1.0, ClothHumanStretch-v0: 1.0}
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
