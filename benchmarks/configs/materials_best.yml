# The best recipe across materials and randomized physics (issue 29): the recipe's own dictionary
# (demonstrations on the task's default cloth) against the same construction from demonstrations
# recorded once on each of the three material presets, beside the scripted expert.
#   python -m benchmarks.sweep benchmarks/configs/materials_best.yml
# 3 tasks x 3 methods x 4 conditions x 20 seeds = 720 episodes, plus three mixed-material
# dictionaries (the recipe's demonstrations three times over). Settings are chosen on the same
# profile with seeds 500-519 (seed_split: validation).
name: materials-best
tasks: [ClothFlatten-v0, ClothPlace-v0, ClothFold-v0]
seeds: 2000-2019
conditions:
  - name: default
  - name: towel
    material: towel
  - name: unstretchable
    material: unstretchable
  - name: physics
    randomize_physics: true
methods:
  - method: expert
  - recipe: best
  - recipe: best
    name: best-mixed
    dictionary:
      materials: [stretchable, towel, unstretchable]
report:
  bootstrap_reps: 2000
  seed: 0
