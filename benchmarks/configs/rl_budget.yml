# PPO from pixels at the budget of issue 30 (300k env steps, seed 0; the full profile's runs had 30k)
# on held-out seeds, beside the task's `best` recipe and the scripted expert. The PPO weights are
# committed (benchmarks/results/rl-budget/ppo/<task>), so the rows run from a fresh clone:
#   python -m benchmarks.sweep benchmarks/configs/rl_budget.yml
# Training: python -m scripts.train_rl --algo ppo --env ClothFold-v0 --timesteps 300000
name: rl-budget
tasks: [ClothFold-v0]
seeds: 2000-2019
conditions:
  - name: default
methods:
  - method: ppo
    name: ppo-long
    params: {model: "benchmarks/results/rl-budget/ppo/{task}"}
  - recipe: best
  - method: expert
report:
  bootstrap_reps: 2000
  seed: 0
