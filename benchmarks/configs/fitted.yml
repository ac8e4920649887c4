# The recipes the recipe search fitted on each task's own cloth (benchmarks/results/fits/default-cloth.yml,
# from the fits in benchmarks/results/fits/<fit>/, docs/fit.md) beside
# each task's `best` recipe and the scripted expert, on held-out seeds under the conditions of
# docs/results.md "Materials and randomized physics" and randomized visuals:
#   python -m benchmarks.sweep benchmarks/configs/fitted.yml --cache outputs/cache
name: fitted
tasks: [ClothFlatten-v0, ClothFold-v0]
seeds: 2000-2019
conditions:
  - name: default
  - name: towel
    material: towel
  - name: unstretchable
    material: unstretchable
  - name: physics
    randomize_physics: true
  - name: visuals
    randomize_visuals: true
methods:
  - {recipe: benchmarks/results/fits/default-cloth.yml, name: fitted-default-cloth}
  - {recipe: best}
  - method: expert
report:
  bootstrap_reps: 2000
  seed: 0
