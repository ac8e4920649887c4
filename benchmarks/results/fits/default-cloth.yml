# The recipes the recipe search fitted on each task's own cloth (cloth-fit from the settings' defaults),
# one file for the fitted profile (benchmarks/configs/fitted.yml); each fit's provenance is in its own file.
format: cloth_servo_suite.recipe/1
tasks:
  ClothFlatten-v0:
    method: how
    goal_mode: single
    camera: wide
    env: {}
    dictionary:
      kmeans_dims: 64
      seeds: 0-19
      pairs: final
      n_pairs: 5000
      n_words: 300
    params:
      gain: 4.274609698262146
      hold_converged: false
  ClothFold-v0:
    method: how
    goal_mode: sequence
    camera: main
    env:
      over_height: 0.02095744399407437
    dictionary:
      kmeans_dims: 64
      seeds: 0-59
      pairs: next
      n_pairs: 5000
      n_words: 300
    params:
      gain: 3.5624769716416624
      stall_speed: 0.40600161793119327
      hold_converged: false
provenance:
  fits:
    ClothFlatten-v0: benchmarks/results/fits/flatten/recipe.yml
    ClothFold-v0: benchmarks/results/fits/fold/recipe.yml
