# SAC on the cloth tasks' pixels, in rl-baselines3-zoo's hyperparams format (one key per env id).
#   python -m scripts.train_rl --algo sac --env ClothFold-v0
#   python -m rl_zoo3.train --algo sac --env ClothFold-v0 --gym-packages cloth_envs -conf cloth_eval/hyperparams/sac.yml
# Budget of the full profile: 15k env steps per task at 64x64 images: one gradient step (batch 64,
# an actor and two critics, each behind a NatureCNN) per 2 transitions makes SAC several times
# slower per env step than PPO on 2 cores, so it gets fewer steps, and the replay buffer holds
# them all (15k x 2 x 12 KiB images = 0.35 GiB).
cloth-defaults: &defaults
  policy: CnnPolicy
  n_envs: 2
  n_timesteps: 15000
  env_kwargs:
    obs_mode: rgb
    image_size: 64
  buffer_size: 15000
  learning_starts: 500
  batch_size: 64
  train_freq: 1         # per VecEnv step, i.e. per 2 transitions
  gradient_steps: 1
  learning_rate: 0.0003
  gamma: 0.95
  tau: 0.02
  ent_coef: auto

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
