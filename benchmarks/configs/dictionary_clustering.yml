# The lead place row's servo (the best recipe) with dictionaries clustered by K-means on the full features
# and on their first 128 principal components (kmeans_dims), four dictionary seeds each:
#   python -m benchmarks.sweep benchmarks/configs/dictionary_clustering.yml
# (hold_converged: false is the servo's default, named because the rows were hashed with it named)
name: dictionary_clustering
tasks: [ClothPlace-v0]
seeds: 2000-2019
conditions:
  - name: default
methods:
  - {recipe: best, name: how-chosen-kmeans-dict0, dictionary: {seed: 0}, params: {hold_converged: false}}
  - {recipe: best, name: how-chosen-kmeans-dict1, dictionary: {seed: 1}, params: {hold_converged: false}}
  - {recipe: best, name: how-chosen-kmeans-dict2, dictionary: {seed: 2}, params: {hold_converged: false}}
  - {recipe: best, name: how-chosen-kmeans-dict3, dictionary: {seed: 3}, params: {hold_converged: false}}
  - {recipe: best, name: how-chosen-pca128-dict0, dictionary: {seed: 0, kmeans_dims: 128}, params: {hold_converged: false}}
  - {recipe: best, name: how-chosen-pca128-dict1, dictionary: {seed: 1, kmeans_dims: 128}, params: {hold_converged: false}}
  - {recipe: best, name: how-chosen-pca128-dict2, dictionary: {seed: 2, kmeans_dims: 128}, params: {hold_converged: false}}
  - {recipe: best, name: how-chosen-pca128-dict3, dictionary: {seed: 3, kmeans_dims: 128}, params: {hold_converged: false}}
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
  pools:
    kmeans: [how-chosen-kmeans-dict0, how-chosen-kmeans-dict1, how-chosen-kmeans-dict2, how-chosen-kmeans-dict3]
    pca128: [how-chosen-pca128-dict0, how-chosen-pca128-dict1, how-chosen-pca128-dict2, how-chosen-pca128-dict3]
