# PPO on the robot-only tasks' state (obs_mode="state": every gripper, keypoint and particle
# position, 450 floats): the privileged RL reference beside the pixel baselines, in
# rl-baselines3-zoo's hyperparams format (one key per env id).
#   python -m scripts.train_rl --algo ppo --hyperparams cloth_eval/hyperparams/ppo_state.yml \
#       --env ClothFold-v0 --out outputs/rl/ppo-state/ClothFold-v0/seed0
# Budget: 300k env steps per task, 2 envs. Positions are in metres (|x| < 1), so no VecNormalize.
# `default`: the shared settings, and the entry of a registered task without a key of its own.
default: &defaults
  policy: MlpPolicy
  n_envs: 2
  n_timesteps: 300000
  env_kwargs:
    obs_mode: state
  n_steps: 512          # x 2 envs = 1024 transitions per update (10-17 episodes)
  batch_size: 128
  n_epochs: 10
  learning_rate: 0.0003
  gamma: 0.95           # episodes are 60-100 control steps
  gae_lambda: 0.9
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
  policy_kwargs:
    log_std_init: -1.0  # std 0.37 of the [-1, 1] actions
    ortho_init: false
    net_arch: [256, 256]

ClothFlatten-v0:
  <<: *defaults
ClothPlace-v0:
  <<: *defaults
ClothFold-v0:
  <<: *defaults
