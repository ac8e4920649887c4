# The main job (make demo): each task's best recipe (cloth_eval.recipes: the dictionary servo on the
# three robot-only tasks and the human stretch, the hand-meeting servo on the human fold) beside the
# scripted expert and random motion, held-out seeds 2000-2004, default cloth and visuals.
# 5 tasks x 3 methods x 5 seeds = 75 episodes, after recording the recipe's demonstrations and
# building its four dictionaries.
name: demo
tasks: [ClothHumanFold-v0, ClothHumanStretch-v0, ClothFlatten-v0, ClothPlace-v0, ClothFold-v0]
seeds: 2000-2004
conditions:
  - name: default
methods:
  - method: expert
  - method: random
  - recipe: best
    name: servo-best
report:
  bootstrap_reps: 2000
  seed: 0
