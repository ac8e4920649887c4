# The full profile: python -m benchmarks.sweep benchmarks/configs/full.yml
# 6 tasks x 8 methods x 2 conditions (default, randomized visuals) x 20 seeds, plus the fast-human
# condition on the 3 human tasks: 2,400 episodes (fewer where no PPO / SAC run exists: those cells
# are skipped), and six dictionaries of 20 expert demonstrations each (5000 pairs, 300 words, as in
# the README). Materials (towel, unstretchable) and randomized physics are in the quick profile and
# in benchmarks/configs/conditions.yml.
name: full
tasks: all
seeds: 2000-2019
conditions:
  - name: default
  - name: visuals
    randomize_visuals: true
  - name: fast-human          # human tasks only; the robot tasks skip it
    human_speed: 1.5
methods:
  - method: expert
  - method: random
  - method: zero
  # servo gains per task (where they were chosen: docs/benchmarks.md)
  - method: how
    params: &gains
      gain: {ClothFlatten-v0: 4.0, ClothPlace-v0: 0.5, ClothFold-v0: 2.0, ClothHumanFold-v0: 1.0,
             ClothHumanShirt-v0: 1.0, ClothHumanStretch-v0: 1.0}
  - method: interaction
    params: *gains
  - method: broyden
    params: *gains
  - method: ppo
    params: {model: "outputs/rl/ppo/{task}/seed0"}
  - method: sac
    params: {model: "outputs/rl/sac/{task}/seed0"}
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
