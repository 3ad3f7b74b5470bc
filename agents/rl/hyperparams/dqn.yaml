# DQN behind the DiscreteCamera wrapper (k_max = 1), rl-baselines3-zoo style: one entry per
# environment id. Training keys: see agents.rl.common.config.TrainingConfig; every other key is
# a stable_baselines3.DQN constructor argument.
ManySensor/LadderScan-v0: &default
  n_timesteps: 50000
  n_envs: 2
  vec_env: subproc
  env_kwargs: {image_scale: 0.5, resolution: 0.1}  # the fast config (~2x the default's steps/s)
  normalize: {norm_obs: false, norm_reward: true}  # rewards are 1e2-1e4 bits per step
  eval_freq: 5000
  n_eval_episodes: 3
  checkpoint_freq: 5000
  buffer_size: 50000
  learning_starts: 1000
  batch_size: 64
  learning_rate: 1.0e-4
  gamma: 0.99
  train_freq: 4
  gradient_steps: 1
  target_update_interval: 1000
  exploration_fraction: 0.3
  exploration_final_eps: 0.05
  policy_kwargs:
    net_arch: [128, 128]
    activation_fn: relu
    features_extractor_kwargs: {camera_dim: 16, global_dim: 64, grid_encoder: mlp}
ManySensor/SurpriseValve-v0: *default
ManySensor/StairClimb-v0: *default
