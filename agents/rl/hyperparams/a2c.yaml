# A2C on the native CameraSelection action (capped-Bernoulli policy), zoo style:
# one entry per environment id. Training keys: see agents.rl.common.config.TrainingConfig;
# every other key is a stable_baselines3.A2C constructor argument.
ManySensor/LadderScan-v0: &default
  n_timesteps: 50000
  n_envs: 2
  vec_env: subproc
  env_kwargs: {image_scale: 0.5, resolution: 0.1}  # the fast config (~2x the default's steps/s)
  normalize: {norm_obs: false, norm_reward: true}  # rewards are 1e2-1e4 bits per step
  eval_freq: 5000
  n_eval_episodes: 3
  checkpoint_freq: 5000
  n_steps: 20
  learning_rate: 7.0e-4
  gamma: 0.99
  gae_lambda: 0.95
  ent_coef: 0.01
  policy_kwargs:
    net_arch: {pi: [128, 128], vf: [128, 128]}
    activation_fn: tanh
    features_extractor_kwargs: {camera_dim: 16, global_dim: 64, grid_encoder: mlp}  # conv3d: ~20x slower updates on 1 CPU thread
ManySensor/SurpriseValve-v0: *default
ManySensor/StairClimb-v0: *default
