# The main job (make demo): the servo's best recipe (cloth_eval.recipes) on the three robot-only tasks
# and the human stretch beside the scripted expert and random motion, held-out seeds 2000-2004,
# default cloth and visuals. 4 tasks x 3 methods x 5 seeds = 60 episodes, after recording the
# recipe's demonstrations and building its four dictionaries.
name: demo
tasks: [ClothHumanStretch-v0, ClothFlatten-v0, ClothPlace-v0, ClothFold-v0]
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
