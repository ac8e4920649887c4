# The `paper` recipe: the seed paper's construction, Algorithm 2's random pairs from 20 demonstrations
# (5,000 pairs, 300 words: the dictionary defaults) and one goal image, with the gains of the full profile.
format: cloth_servo_suite.recipe/1
tasks:
  ClothFlatten-v0: {goal_mode: single, params: {gain: 4.0}}
  ClothPlace-v0: {goal_mode: single, params: {gain: 0.5}}
  ClothFold-v0: {goal_mode: single, params: {gain: 2.0}}
