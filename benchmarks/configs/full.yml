# The full profile: python -m benchmarks.sweep benchmarks/configs/full.yml
# 6 tasks x 9 methods x 5 conditions x 20 seeds, plus the fast-human condition on the 3 human tasks:
# 5,940 episodes (fewer where no PPO / SAC run exists: those cells are skipped), and six dictionaries
# of 20 expert demonstrations each (5000 pairs, 300 words, as in the README). Hours of CPU time.
name: full
tasks: all
seeds: 2000-2019
conditions:
  - name: default
  - name: stretchable
    material: stretchable
  - name: towel
    material: towel
  - name: visuals
    randomize_visuals: true
  - name: physics
    randomize_physics: true
  - name: fast-human          # human tasks only; the robot tasks skip it
    human_speed: 1.5
methods:
  - method: expert
  - method: random
  - method: smooth-random
  - method: zero
  # servo gains chosen on validation seeds 500-509 (scripts/compare_methods.py GAINS)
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
