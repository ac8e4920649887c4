# The quick profile: python -m benchmarks.sweep --quick
# 2 tasks x 4 methods x 2 conditions x 5 seeds = 80 episodes (about 6,400 env steps) plus two small
# dictionaries (10 expert demonstrations each); meant to finish in well under 10 minutes on 2 free cores.
name: quick
tasks: [ClothFold-v0, ClothPlace-v0]
seeds: 2000-2004
conditions:
  - name: default
  - name: towel             # heavier, stiffer, more friction than the tasks' default stretchable cloth
    material: towel
methods:
  - method: expert
  - method: random
  - method: zero
  - method: how
    params:
      # the full profile's gains (where they were chosen: docs/benchmarks.md)
      gain: {ClothFold-v0: 2.0, ClothPlace-v0: 0.5}
dictionary:
  seeds: 0-9
  feature: how+hog
  n_pairs: 2000
  n_words: 100
  fit_frames: 32
  seed: 0
report:
  bootstrap_reps: 1000
  seed: 0
