# PPO on the cloth tasks' pixels, in rl-baselines3-zoo's hyperparams format (one key per env id).
#   python -m scripts.train_rl --algo ppo --env ClothFold-v0
#   python -m rl_zoo3.train --algo ppo --env ClothFold-v0 --gym-packages cloth_envs -conf cloth_eval/hyperparams/ppo.yml
# Budget: 300k env steps per task (the committed baselines, benchmarks/rl_baselines.py), 2 envs
# (scripts.train_rl's --vec-env), 64x64 images (CnnPolicy = NatureCNN; 128x128 renders and convolves
# ~4x the pixels).
# No frame stack and no VecNormalize: the image shows the grippers and the cloth, and SB3 scales
# pixels to [0, 1] itself.
# `default`: the shared settings, and the entry of a registered task without a key of its own
# (cloth_eval.rl.load_hyperparams; rl_zoo3 reads only the task's own key: add one to use the zoo).
default: &defaults
  policy: CnnPolicy
  n_envs: 2
  n_timesteps: 300000
  env_kwargs:
    obs_mode: rgb
    image_size: 64
  n_steps: 256          # x 2 envs = 512 transitions per update (5-8 episodes)
  batch_size: 64
  n_epochs: 4
  learning_rate: 0.0003
  gamma: 0.95           # episodes are 60-100 control steps
  gae_lambda: 0.9
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
  policy_kwargs:
    log_std_init: -1.0  # std 0.37 of the [-1, 1] actions: explores without saturating every step
    ortho_init: false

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
