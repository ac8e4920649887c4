# The RL baselines on held-out seeds beside each task's `best` recipe and the scripted expert, from the
# committed models (no training): python -m benchmarks.sweep benchmarks/configs/rl_baselines.yml
# Budgets (cloth_eval/hyperparams/*.yml): PPO from pixels 300k env steps (the fold's is
# benchmarks/results/rl-budget's), SAC from pixels with DrQ's random shift 50k, PPO on the state 300k
# (robot-only tasks). Trained by `python -m benchmarks.rl_baselines`; a model not committed yet is
# skipped with a message.
name: rl-baselines
tasks: [ClothFlatten-v0, ClothPlace-v0, ClothFold-v0, ClothHumanFold-v0, ClothHumanShirt-v0, ClothHumanStretch-v0]
seeds: 2000-2019
conditions:
  - name: default
methods:
  - method: ppo
    name: ppo
    params:
      model: {ClothFold-v0: benchmarks/results/rl-budget/ppo/ClothFold-v0,
              default: "benchmarks/results/rl-baselines/ppo/{task}"}
  - method: sac
    name: sac
    params: {model: "benchmarks/results/rl-baselines/sac/{task}"}
  - method: ppo
    name: ppo-state
    params: {model: "benchmarks/results/rl-baselines/ppo-state/{task}"}
  - recipe: best
  - method: expert
report:
  bootstrap_reps: 2000
  seed: 0
