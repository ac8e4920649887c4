# SAC on the cloth tasks' pixels, in rl-baselines3-zoo's hyperparams format (one key per env id).
#   python -m scripts.train_rl --algo sac --env ClothFold-v0
#   python -m rl_zoo3.train --algo sac --env ClothFold-v0 --gym-packages cloth_envs -conf cloth_eval/hyperparams/sac.yml
# DrQ-style: each replay image shifted by up to 4 pixels in the actor's and critic's updates
# (cloth_eval.rl_augment.ShiftedNatureCNN; rl_zoo3 needs the class as a Python object, so this file
# drives cloth_eval.rl.train only). Budget: 50k env steps per task at 64x64 images (the committed
# baselines, benchmarks/rl_baselines.py), one shared CNN, one gradient step per 2 transitions (its
# gradient steps bound its rate: docs/evaluation.md). The replay buffer holds them all (~0.6 GB).
# `default`: the shared settings, and the entry of a registered task without a key of its own
# (cloth_eval.rl.load_hyperparams; rl_zoo3 reads only the task's own key: add one to use the zoo).
default: &defaults
  policy: CnnPolicy
  n_envs: 2
  n_timesteps: 50000
  env_kwargs:
    obs_mode: rgb
    image_size: 64
  buffer_size: 50000
  learning_starts: 1000
  batch_size: 64
  train_freq: 1         # per VecEnv step, i.e. per 2 transitions
  gradient_steps: 1
  learning_rate: 0.0003
  gamma: 0.95
  tau: 0.02
  ent_coef: auto
  policy_kwargs:
    share_features_extractor: true   # one CNN for actor and critics (the critic loss trains it)
    features_extractor_class: cloth_eval.rl_augment.ShiftedNatureCNN
    features_extractor_kwargs: {pad: 4}

ClothFlatten-v0:
  <<: *defaults
ClothPlace-v0:
  <<: *defaults
ClothFold-v0:
  <<: *defaults
ClothHumanFold-v0:
  <<: *defaults
ClothHumanShirt-v0:
  <<: *defaults
ClothHumanStretch-v0:
  <<: *defaults
