# PPO with the per-camera scoring policy on calibrated-predictor features (agents.rl.camera_features,
# agents.rl.actor_critic.scoring), trained on procedural train scenes of every family with domain
# randomisation. Training keys: see agents.rl.common.config.TrainingConfig; every other key is a
# stable_baselines3.PPO constructor argument.
ManySensor/Procedural-v0:
  n_timesteps: 32000
  n_envs: 2
  vec_env: subproc
  env_kwargs:
    # the fast config of the held-out benchmark (scene_benchmark --episode-length 100
    # --resolution 0.1 --image-scale 0.5, k_max = 1)
    image_scale: 0.5
    resolution: 0.1
    episode_length: 100
    k_max: 1
    family: [corridor, ladder, reveal, room, rubble, stairs, terrain]  # one drawn per reset
    split: train
    difficulty: 0.5
    # per reset: axial noise coefficient x U(0.5, 2) (dimensionless), each camera turned by
    # U(0, 3) degrees about a random axis through its optical centre
    randomisation: {noise_scale: [0.5, 2.0], rotation_jitter_deg: 3.0}
  normalize: {norm_obs: false, norm_reward: true}  # rewards are 1e2-1e4 bits per step
  eval_freq: 8000
  n_eval_episodes: 3
  checkpoint_freq: 4000
  keep_checkpoints: 2
  reference_agents: [round_robin, calibrated]
  n_steps: 100
  batch_size: 100
  n_epochs: 10
  learning_rate: 3.0e-4
  gamma: 0.99
  gae_lambda: 0.95
  ent_coef: 0.01
  clip_range: 0.2
  policy_kwargs:
    features_extractor_kwargs: {camera_dim: 32, global_dim: 32}
