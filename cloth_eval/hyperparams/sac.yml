# SAC on the cloth tasks' pixels, in rl-baselines3-zoo's hyperparams format (one key per env id).
#   python -m scripts.train_rl --algo sac --env ClothFold-v0
#   python -m rl_zoo3.train --algo sac --env ClothFold-v0 --gym-packages cloth_envs -conf cloth_eval/hyperparams/sac.yml
# Budget of the full profile: 4k env steps per task at 64x64 images. SAC is pixel-bound here: at
# 128x128 one gradient step (batch 64 through the actor, the critics and the target critics, each
# pass a NatureCNN) takes ~0.3 s on one core, 3.6 env steps/s with 1 env measured (`python -m
# benchmarks.perf rl`; 13.3 at 64x64), so it trains at 64x64 with one shared CNN, one gradient
# step per 2 transitions, and far fewer steps than PPO. The replay buffer holds them all (4k x 2 x
# 12 KiB images = 0.1 GiB).
cloth-defaults: &defaults
  policy: CnnPolicy
  n_envs: 2
  n_timesteps: 4000
  env_kwargs:
    obs_mode: rgb
    image_size: 64
  buffer_size: 4000
  learning_starts: 500
  batch_size: 64
  train_freq: 1         # per VecEnv step, i.e. per 2 transitions
  gradient_steps: 1
  learning_rate: 0.0003
  gamma: 0.95
  tau: 0.02
  ent_coef: auto
  policy_kwargs:
    share_features_extractor: true   # one CNN for actor and critics (the critic loss trains it)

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
