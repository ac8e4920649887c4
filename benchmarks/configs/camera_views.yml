# One camera or two: each robot task's `best` recipe beside the same recipe over its camera and the top
# camera (the dictionary servo reads both views side by side), validation seeds 500-519:
#   python -m benchmarks.sweep benchmarks/configs/camera_views.yml
# Pose words read one camera's view and table homography, so the two-camera place runs without them;
# `best-no-pose-words` is its one-camera twin.
name: camera-views
tasks: [ClothFlatten-v0, ClothPlace-v0, ClothFold-v0]
seed_split: validation
seeds: 500-519
conditions:
  - name: default
methods:
  - recipe: best
  - recipe: best
    name: best-no-pose-words
    params: {pose_words: null}
  - recipe: best
    name: best-and-top
    params: {pose_words: null}
    task_env: {camera: {ClothFold-v0: main+top, default: wide+top}}
report:
  bootstrap_reps: 2000
  seed: 0
